"""Active stimuli (robot worlds) with RemoteHRI's keys.

Units are RemoteHRI's: grid cells, pixels of the world canvas, degrees, milliseconds. The
server-side simulations convert to SI inside ``stimuli.worlds``.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, ClassVar, Literal

from pydantic import Field, field_validator, model_validator

from stimuli.specs.base import SpecModel, refuse
from stimuli.specs.limits import (
    ARM_MAX_GOAL,
    ARM_MAX_HAND_RATE,
    ARM_MAX_JOINT_RATE,
    ARM_MAX_SIZE_PX,
    ARM_MAX_WALL_PX,
    ARM_MIN_SIZE_PX,
    CONTINUOUS_MAX_ANGULAR_ACCELERATION,
    CONTINUOUS_MAX_EXTENT_PX,
    CONTINUOUS_MAX_LINEAR_RATE,
    CONTINUOUS_MAX_MOVING_OBSTACLES,
    CONTINUOUS_MAX_OBSTACLES,
    CONTINUOUS_MAX_PLAN_CELLS,
    CONTINUOUS_MAX_ROTATION_MU,
    CONTINUOUS_MAX_SIZE_PX,
    CONTINUOUS_MAX_SPEED_PX_S,
    CONTINUOUS_MAX_TURN_DEG_S,
    CONTINUOUS_MIN_SIZE_PX,
    MAX_ANGLE_DEG,
    MAX_ANGLE_RAD,
    MAX_GRID_MOVING_OBSTACLES,
    MAX_GRID_OBSTACLES,
    MAX_GRID_SIDE,
    MAX_GRID_TICK_MS,
    MAX_TICK_HZ,
    MIN_GRID_TICK_MS,
    MIN_TICK_HZ,
    Bound,
    LiveSpec,
    extra_problems,
)

#: An angle in degrees (the worlds wrap it).
Degrees = Annotated[float, Field(ge=-MAX_ANGLE_DEG, le=MAX_ANGLE_DEG)]
#: A size in the continuous worlds' pixels (1 cm).
SizePx = Annotated[float, Field(ge=CONTINUOUS_MIN_SIZE_PX, le=CONTINUOUS_MAX_SIZE_PX)]
#: A position in the continuous worlds' pixels.
PositionPx = Annotated[float, Field(ge=-CONTINUOUS_MAX_EXTENT_PX, le=CONTINUOUS_MAX_EXTENT_PX)]
#: A size in the planar arm's pixels (2 mm).
ArmSizePx = Annotated[float, Field(ge=ARM_MIN_SIZE_PX, le=ARM_MAX_SIZE_PX)]


class GridCell(SpecModel):
    """An agent's cell; ``angle`` (degrees) only matters in the SE(2) grid world."""

    x: int
    y: int
    angle: Degrees | None = None


class GridObstacle(SpecModel):
    """A grid obstacle; a non-zero ``deltaX``/``deltaY`` moves it every ``tickTime`` (wrapping)."""

    locationX: int
    locationY: int
    deltaX: int = Field(default=0, ge=-MAX_GRID_SIDE, le=MAX_GRID_SIDE)
    deltaY: int = Field(default=0, ge=-MAX_GRID_SIDE, le=MAX_GRID_SIDE)


class GridWorldSpec(LiveSpec):
    """``grid-world``: RemoteHRI's discrete grid with a human agent and optional autonomous agent."""

    stimulusType: Literal["grid-world"] = "grid-world"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    width: int = Field(gt=0, le=MAX_GRID_SIDE)
    height: int = Field(gt=0, le=MAX_GRID_SIDE)
    goalLocationX: int
    goalLocationY: int
    obstacles: list[GridObstacle] = Field(default_factory=list, max_length=MAX_GRID_OBSTACLES)
    humanAgent: GridCell | None = None
    autonomousAgent: GridCell | None = None
    tickTime: float | None = Field(
        default=None,
        ge=MIN_GRID_TICK_MS,
        le=MAX_GRID_TICK_MS,
        description="ms between obstacle moves",
    )
    visualizeGridLines: bool = True

    legacy_paths: ClassVar[dict[str, str]] = {
        "humanAgent.x": "robotLocationX",
        "humanAgent.y": "robotLocationY",
    }

    @model_validator(mode="before")
    @classmethod
    def _legacy_robot_location(cls, data: Any) -> Any:
        """Map RemoteHRI's older ``robotLocationX/Y`` onto ``humanAgent`` (both keys are kept)."""
        if (
            isinstance(data, dict)
            and "humanAgent" not in data
            and ("robotLocationX" in data or "robotLocationY" in data)
        ):
            data = {
                **data,
                "humanAgent": {
                    "x": data.get("robotLocationX", 0),
                    "y": data.get("robotLocationY", 0),
                },
            }
        return data

    @model_validator(mode="after")
    def _inside(self) -> GridWorldSpec:
        def check(name: str, x: int, y: int) -> None:
            if not (0 <= x < self.width and 0 <= y < self.height):
                raise ValueError(
                    f"{name} ({x}, {y}) lies outside the {self.width} x {self.height} grid"
                )

        check("the goal", self.goalLocationX, self.goalLocationY)
        moving = sum(1 for o in self.obstacles if o.deltaX or o.deltaY)
        if moving > MAX_GRID_MOVING_OBSTACLES:
            refuse(
                [
                    (
                        ("obstacles",),
                        f"{moving} obstacles move, more than {MAX_GRID_MOVING_OBSTACLES}",
                    )
                ],
                moving,
            )
        if self.humanAgent is None and self.autonomousAgent is None:
            raise ValueError(
                "needs a 'humanAgent' (or legacy robotLocationX/Y) or an 'autonomousAgent'"
            )
        if self.humanAgent is not None:
            check("humanAgent", self.humanAgent.x, self.humanAgent.y)
        if self.autonomousAgent is not None:
            check("autonomousAgent", self.autonomousAgent.x, self.autonomousAgent.y)
        for i, obstacle in enumerate(self.obstacles):
            check(f"obstacles[{i}]", obstacle.locationX, obstacle.locationY)
        return self


class GridWorldModesSpec(GridWorldSpec):
    """``grid-world-modes``: movement restricted to the current control mode (``numModes`` modes)."""

    stimulusType: Literal["grid-world-modes"] = "grid-world-modes"  # type: ignore[assignment]
    numModes: int = Field(default=2, ge=1, le=10)
    currentMode: int = Field(default=1, ge=0, le=10)


class GridWorldSE2ModesSpec(GridWorldModesSpec):
    """``grid-world-se2-modes``: grid position plus heading; the goal has an angle too."""

    stimulusType: Literal["grid-world-se2-modes"] = "grid-world-se2-modes"  # type: ignore[assignment]
    numModes: int = Field(default=3, ge=1, le=10)
    goalAngle: Degrees = 0.0


def _rate(high: float) -> Any:
    return Field(default=None, ge=0, le=high)


class ContinuousAgent(SpecModel):
    """A differential-drive robot in world pixels; speeds in px/s and deg/s (bounds:
    ``stimuli.specs.limits``). ``lv`` (px/frame, RemoteHRI's initial speed of the dynamic
    world) is read as an extra key."""

    x: float
    y: float
    angle: Degrees = 0.0
    velocity: float | None = _rate(CONTINUOUS_MAX_SPEED_PX_S)
    angularVelocity: float | None = Field(
        default=None, ge=-CONTINUOUS_MAX_TURN_DEG_S, le=CONTINUOUS_MAX_TURN_DEG_S
    )
    width: SizePx = 50
    height: SizePx = 50
    maxLinearVelocity: float | None = _rate(CONTINUOUS_MAX_SPEED_PX_S)
    maxAngularVelocity: float | None = _rate(CONTINUOUS_MAX_TURN_DEG_S)
    linearAcceleration: float | None = _rate(CONTINUOUS_MAX_LINEAR_RATE)
    angularAcceleration: float | None = _rate(CONTINUOUS_MAX_ANGULAR_ACCELERATION)
    linearMu: float | None = _rate(CONTINUOUS_MAX_LINEAR_RATE)
    rotationMu: float | None = _rate(CONTINUOUS_MAX_ROTATION_MU)

    @model_validator(mode="after")
    def _extras(self) -> ContinuousAgent:
        speed = Bound(-CONTINUOUS_MAX_SPEED_PX_S, CONTINUOUS_MAX_SPEED_PX_S)
        refuse(extra_problems(self.model_extra, {"lv": speed}), self.model_extra)
        return self


#: A moving obstacle's velocity (px/s): ``velocityX``/``velocityY``, or RemoteHRI's
#: ``deltaX``/``deltaY`` read the same way.
OBSTACLE_VELOCITY = Bound(-CONTINUOUS_MAX_SPEED_PX_S, CONTINUOUS_MAX_SPEED_PX_S)
OBSTACLE_VELOCITY_KEYS = ("velocityX", "velocityY", "deltaX", "deltaY")


class RectObstacle(SpecModel):
    """An axis-aligned wall: top-left corner and size in world pixels; ``velocityX`` and
    ``velocityY`` (or ``deltaX``/``deltaY``, px/s, extra keys) move it."""

    locationX: PositionPx
    locationY: PositionPx
    width: SizePx
    height: SizePx

    @model_validator(mode="after")
    def _extras(self) -> RectObstacle:
        bounds = dict.fromkeys(OBSTACLE_VELOCITY_KEYS, OBSTACLE_VELOCITY)
        refuse(extra_problems(self.model_extra, bounds), self.model_extra)
        return self

    @property
    def moving(self) -> bool:
        """Whether a velocity key moves it."""
        extra = self.model_extra or {}
        return any(extra.get(key) not in (None, 0) for key in OBSTACLE_VELOCITY_KEYS)


class ContinuousWorldSpec(LiveSpec):
    """``continuous-world``: kinematic differential drive among rectangular obstacles."""

    stimulusType: Literal["continuous-world"] = "continuous-world"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    fps: float = Field(default=60, ge=MIN_TICK_HZ, le=MAX_TICK_HZ)
    worldWidth: float = Field(ge=1, le=CONTINUOUS_MAX_EXTENT_PX)
    worldHeight: float = Field(ge=1, le=CONTINUOUS_MAX_EXTENT_PX)
    gridApproximation: int = Field(default=3, ge=1, le=int(CONTINUOUS_MAX_EXTENT_PX))
    humanAgent: ContinuousAgent | None = None
    autonomousAgent: ContinuousAgent | None = None
    obstacles: list[RectObstacle] = Field(default_factory=list, max_length=CONTINUOUS_MAX_OBSTACLES)
    goalLocationX: float
    goalLocationY: float
    goalWidth: SizePx = 100
    goalHeight: SizePx = 100
    goalLocationAngle: Degrees | None = None

    @model_validator(mode="after")
    def _inside(self) -> ContinuousWorldSpec:
        refuse(
            extra_problems(
                self.model_extra, {"goalAngleTolerance": Bound(0.0, 360.0, open_low=True)}
            ),
            self.model_extra,
        )
        moving = sum(o.moving for o in self.obstacles)
        if moving > CONTINUOUS_MAX_MOVING_OBSTACLES:
            refuse(
                [
                    (
                        ("obstacles",),
                        f"{moving} obstacles move, more than {CONTINUOUS_MAX_MOVING_OBSTACLES}",
                    )
                ],
                moving,
            )
        if self.autonomousAgent is not None:
            cells = math.ceil(self.worldWidth / self.gridApproximation) * math.ceil(
                self.worldHeight / self.gridApproximation
            )
            if cells > CONTINUOUS_MAX_PLAN_CELLS:
                refuse(
                    [
                        (
                            ("gridApproximation",),
                            f"the autonomous agent would plan over {cells} cells of "
                            f"{self.gridApproximation} px, more than {CONTINUOUS_MAX_PLAN_CELLS}: "
                            "make the cells larger",
                        )
                    ],
                    self.gridApproximation,
                )
        if self.humanAgent is None and self.autonomousAgent is None:
            raise ValueError("needs a 'humanAgent' or an 'autonomousAgent'")
        for name, agent in (
            ("humanAgent", self.humanAgent),
            ("autonomousAgent", self.autonomousAgent),
        ):
            if agent is not None and not (
                0 <= agent.x <= self.worldWidth and 0 <= agent.y <= self.worldHeight
            ):
                raise ValueError(f"{name} ({agent.x:g}, {agent.y:g}) lies outside the world")
        if not (
            0 <= self.goalLocationX <= self.worldWidth
            and 0 <= self.goalLocationY <= self.worldHeight
        ):
            raise ValueError("the goal lies outside the world")
        return self


class ContinuousWorldDynamicSpec(ContinuousWorldSpec):
    """``continuous-world-dynamic``: accelerations, friction (``linearMu``, ``rotationMu``), limits."""

    stimulusType: Literal["continuous-world-dynamic"] = "continuous-world-dynamic"  # type: ignore[assignment]


class ArmLink(SpecModel):
    """One link of the planar arm."""

    color: str = "gray"
    length: ArmSizePx | None = None


class ArmGoal(SpecModel):
    """The reach target: position in ``unit`` (percent of the workspace or pixels), angle in rad."""

    x: float = Field(ge=-ARM_MAX_GOAL, le=ARM_MAX_GOAL)
    y: float = Field(ge=-ARM_MAX_GOAL, le=ARM_MAX_GOAL)
    theta: float = Field(default=0.0, ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD)
    unit: Literal["percent", "pixels"] = "percent"

    @field_validator("unit", mode="before")
    @classmethod
    def _unit_spellings(cls, value: Any) -> Any:
        return "pixels" if value in ("pixel", "px") else value


class RobotArmSpec(LiveSpec):
    """``robot-arm``: RemoteHRI's planar N-link arm with joint mode and hand (Cartesian) mode."""

    stimulusType: Literal["robot-arm"] = "robot-arm"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    links: list[ArmLink] = Field(min_length=1, max_length=10)
    jointAngularVelocity: float = Field(default=0.03, gt=0, le=ARM_MAX_JOINT_RATE)
    handVelocity: float = Field(default=5, gt=0, le=ARM_MAX_HAND_RATE)
    winPositionThreshold: float = Field(default=0.95, gt=0, le=1)
    wallWidth: float = Field(default=50, ge=0, le=ARM_MAX_WALL_PX)
    linkHeight: ArmSizePx = 100
    linkWidth: ArmSizePx = 25
    linkRadius: float = Field(default=10, ge=0, le=ARM_MAX_SIZE_PX)
    constraintsVisible: bool = False
    robotA: ArmSizePx = 75
    handColor: str = "pink"
    goal: ArmGoal

    @model_validator(mode="after")
    def _extras(self) -> RobotArmSpec:
        # Extra keys the world reads (``stimuli.worlds.arm_planar.PlanarArm.from_spec``).
        extra = self.model_extra or {}
        problems = extra_problems(extra, {"winAngleThreshold": Bound(0.0, math.pi, open_low=True)})
        problems += [
            ((key,), f"must be true or false, not {extra[key]!r}")
            for key in ("handFrame", "holdHandAngle")
            if key in extra and not isinstance(extra[key], bool)
        ]
        refuse(problems, extra)
        return self
