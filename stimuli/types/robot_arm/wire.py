"""What the planar arm (``stimuli.worlds.arm_planar``) sends: ``scene()`` and ``snapshot()``.

Metres and radians; x right, y up, the origin at the canvas's bottom-left corner; angles
counter-clockwise, 0 upright. Rectangles are given by their minimum corner.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from stimuli.types.wire import WireModel, WorldMode

Point = tuple[float, float]


class ArmCanvas(WireModel):
    width: float
    height: float
    pixels: float


class ArmRect(WireModel):
    x: float
    y: float
    width: float
    height: float


class ArmFreeArea(WireModel):
    xmin: float
    ymin: float
    xmax: float
    ymax: float


class PlanarArmLink(WireModel):
    color: str
    length: float
    spacing: float = Field(description="From this joint to the next one.")
    width: float
    radius: float


class ArmHand(WireModel):
    size: float
    color: str
    chamfer: float
    offset: float


class ArmGoalPose(WireModel):
    x: float
    y: float
    theta: float
    size: float


class PlanarArmSpeedLimits(WireModel):
    x: float
    y: float
    joint: float


class RobotArmScene(WireModel):
    units: Literal["m, rad"]
    frame: str
    metres_per_pixel: float
    canvas: ArmCanvas
    walls: list[ArmRect]
    free_area: ArmFreeArea
    base: Point
    joint_offset: float
    links: list[PlanarArmLink]
    hand: ArmHand
    goal: ArmGoalPose
    joint_limits: list[Point] = Field(description="[lower, upper] per joint, the hand's last.")
    control_axes: list[str]
    speed_limits: PlanarArmSpeedLimits
    modes: list[WorldMode]
    mode_actions: list[str]
    hand_frame: bool
    hold_hand_angle: bool
    win_position_threshold: float
    win_distance: float
    win_angle_threshold: float | None
    time_limit: float | None
    constraints_visible: bool


class ArmHandPose(WireModel):
    x: float
    y: float
    theta: float


class RobotArmSnapshot(WireModel):
    time: float
    steps: int
    ticks: int
    q: list[float]
    mode: int
    mode_name: Literal["joint", "hand"]
    joint: int = Field(description="The selected joint (joint mode).")
    held_angle: float
    hand: ArmHandPose
    pins: list[Point] = Field(description="Every joint's position, from the base.")
    closeness: float
    goal_distance: float
    mode_switches: int
    joint_selections: int
    path_length: float
    collisions: int
    blocked_ticks: int
    in_contact: bool
    done: bool
    success: bool


Scene = RobotArmScene
Snapshot = RobotArmSnapshot
