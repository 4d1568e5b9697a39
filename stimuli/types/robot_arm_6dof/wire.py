"""What the 6-DoF arm (``stimuli.worlds.arm_6dof``) sends: ``scene()`` and ``snapshot()``.

Metres and radians, quaternions ``[w, x, y, z]``; z up, x forward (towards the objects),
y left, the base on the table at the origin.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from stimuli.types.wire import WireModel, WorldMode

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]


class Arm6Pedestal(WireModel):
    height: float
    radius: float


class Arm6Link(WireModel):
    name: str
    parent: str | None
    offset: Vec3
    axis: Vec3
    limits: tuple[float, float]
    length: float
    radius: float
    color: str


class Arm6Table(WireModel):
    z: float


class Arm6Workspace(WireModel):
    min: Vec3
    max: Vec3


class Arm6GoalObject(WireModel):
    name: str | None
    position: Vec3
    orientation: Quat
    shape: Literal["box", "cylinder", "sphere"]
    size: Vec3
    color: str


class Arm6SpeedLimits(WireModel):
    x: float
    y: float
    z: float
    roll: float
    pitch: float
    yaw: float


class RobotArm6DofScene(WireModel):
    robot: str
    units: str
    frame: str
    pedestal: Arm6Pedestal
    links: list[Arm6Link]
    ee_offset: Vec3
    home: list[float]
    table: Arm6Table
    workspace: Arm6Workspace
    goals: list[Arm6GoalObject]
    target_goal: int | None
    position_threshold: float
    orientation_threshold: float
    time_limit: float | None
    control_axes: list[str]
    speed_limits: Arm6SpeedLimits
    max_joint_speed: float
    interface: str
    modes: list[WorldMode]
    mode_switching: str
    mode_actions: list[str]
    restrict_to_mode: bool


class Arm6Hand(WireModel):
    position: Vec3
    orientation: Quat


class RobotArm6DofSnapshot(WireModel):
    time: float
    steps: int
    ticks: int
    q: list[float]
    mode: int
    mode_axes: list[str]
    hand: Arm6Hand
    frames: list[tuple[float, float, float, float, float, float, float]] = Field(
        description="Each link's frame: position then quaternion, from the base."
    )
    goal_errors: list[tuple[float, float]] = Field(
        description="Per goal: position error (m) and orientation error (rad)."
    )
    mode_switches: int
    path_length: float
    rotation: float
    collisions: int
    blocked_ticks: int
    in_contact: bool
    done: bool
    success: bool
    goal: int | None = Field(description="The goal reached (index), once one is.")


Scene = RobotArm6DofScene
Snapshot = RobotArm6DofSnapshot
