"""What the differential-drive worlds (``stimuli.worlds.diff_drive``) send: ``scene()`` and
``snapshot()``.

Shared by ``continuous-world`` and ``continuous-world-dynamic`` (whose agents also carry
their accelerations and frictions). Lengths are px (the spec's), angles degrees, time s;
rectangles are given by their minimum corner. A snapshot has a ``human`` and/or an
``autonomous`` robot: those of the trial.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from stimuli.types.wire import WireModel

Point = tuple[float, float]


class DriveUnits(WireModel):
    length: Literal["px"]
    angle: Literal["deg"]
    time: Literal["s"]


class DriveFrame(WireModel):
    x_axis: str
    y_axis: str
    rect_origin: str
    angle: str


class DriveObstacle(WireModel):
    x: float
    y: float
    width: float
    height: float
    moving: bool


class DriveGoal(WireModel):
    x: float
    y: float
    width: float
    height: float
    angle: float | None = Field(description="The heading the goal needs (None: any).")
    angle_tolerance: float
    criterion: Literal["inside", "centre", "overlap"]


class DriveAgent(WireModel):
    """A robot's box and rates, in spec units (for display; the world uses SI)."""

    width: float
    height: float
    max_speed: float
    max_turn: float


class DriveDynamicAgent(DriveAgent):
    acceleration: float
    turn_acceleration: float
    friction: float
    turn_friction: float


class DriveAgents(WireModel):
    human: DriveAgent | None = None
    autonomous: DriveAgent | None = None


class DriveDynamicAgents(WireModel):
    human: DriveDynamicAgent | None = None
    autonomous: DriveDynamicAgent | None = None


class ContinuousWorldScene(WireModel):
    kind: Literal["continuous-world"]
    units: DriveUnits
    metres_per_px: float
    frame: DriveFrame
    width: float
    height: float
    obstacles: list[DriveObstacle]
    goal: DriveGoal
    agents: DriveAgents
    grid_cell: float
    fps: float
    control_axes: list[str]
    actions: list[str]
    substep_s: float


class ContinuousWorldDynamicScene(ContinuousWorldScene):
    kind: Literal["continuous-world-dynamic"]  # type: ignore[assignment]
    agents: DriveDynamicAgents  # type: ignore[assignment]


class DriveRobot(WireModel):
    x: float
    y: float
    angle: float
    v: float
    w: float
    vx: float
    vy: float
    contact: bool
    contacts: dict[str, float] = Field(description="Body in contact -> since when (s).")
    at_goal: bool
    goal_t: float | None
    path_length: float
    collisions: int


class DriveAutonomousRobot(DriveRobot):
    plan: list[Point] | None
    waypoint: int
    replan_at: float


class DriveMover(WireModel):
    """A moving obstacle: its index in the scene's obstacles, minimum corner and velocity."""

    index: int
    x: float
    y: float
    vx: float
    vy: float


class ContinuousWorldSnapshot(WireModel):
    t: float
    started: bool
    done: bool
    success: bool
    collisions: int
    collisions_by: dict[str, int]
    contact: bool
    human: DriveRobot | None = None
    autonomous: DriveAutonomousRobot | None = None
    obstacles: list[DriveMover]


Scene = ContinuousWorldScene
Snapshot = ContinuousWorldSnapshot
