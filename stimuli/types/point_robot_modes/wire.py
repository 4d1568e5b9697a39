"""What the point robot (``stimuli.worlds.point_robot``) sends: ``scene()`` and
``snapshot()``. Metres and radians (headings in (-pi, pi])."""

from __future__ import annotations

from pydantic import Field

from stimuli.types.wire import WireModel, WorldMode


class PointRobotWorkspace(WireModel):
    width: float
    height: float


class PointRobotGoal(WireModel):
    x: float
    y: float
    theta: float
    name: str | None


class PointRobotTurnLocation(WireModel):
    x: float
    y: float
    theta: float | None
    name: str | None


class PointRobotSpeedLimits(WireModel):
    x: float
    y: float
    theta: float


class PointRobotDiscretisation(WireModel):
    nx: int
    ny: int
    ntheta: int
    cell_width: float
    cell_height: float
    theta_bin: float
    theta_centres: list[float]
    n_modes: int
    shape: tuple[int, int, int, int]
    order: list[str]
    source: str


class PointRobotModesScene(WireModel):
    workspace: PointRobotWorkspace
    goals: list[PointRobotGoal]
    target_goal: int | None
    position_threshold: float
    angle_threshold: float
    time_limit: float | None
    control_axes: list[str]
    speed_limits: PointRobotSpeedLimits
    modes: list[WorldMode]
    mode_switching: str
    mode_actions: list[str]
    turn_locations: list[PointRobotTurnLocation]
    discretisation: PointRobotDiscretisation


class PointRobotPose(WireModel):
    x: float
    y: float
    theta: float


class PointRobotModesSnapshot(WireModel):
    time: float
    steps: int
    pose: PointRobotPose
    mode: int
    mode_switches: int
    waypoints_visited: int
    discrete: tuple[int, int, int, int] = Field(description="(ix, iy, itheta, mode).")
    path_length: float
    rotation: float
    collisions: int
    boundary_ticks: int
    in_contact: bool
    done: bool
    success: bool
    goal: int | None = Field(description="The goal reached (index), once one is.")


Scene = PointRobotModesScene
Snapshot = PointRobotModesSnapshot
