"""Active stimuli (robot worlds) with RemoteHRI's keys.

Units are RemoteHRI's: grid cells, pixels of the world canvas, degrees, milliseconds. The
server-side simulations convert to SI inside ``stimuli.worlds``.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

from pydantic import Field, field_validator, model_validator

from stimuli.specs.base import SpecModel, TrialSpec


class GridCell(SpecModel):
    """An agent's cell; ``angle`` (degrees) only matters in the SE(2) grid world."""

    x: int
    y: int
    angle: float | None = None


class GridObstacle(SpecModel):
    """A grid obstacle; a non-zero ``deltaX``/``deltaY`` moves it every ``tickTime`` (wrapping)."""

    locationX: int
    locationY: int
    deltaX: int = 0
    deltaY: int = 0


class GridWorldSpec(TrialSpec):
    """``grid-world``: RemoteHRI's discrete grid with a human agent and optional autonomous agent."""

    stimulusType: Literal["grid-world"] = "grid-world"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    width: int = Field(gt=0, le=500)
    height: int = Field(gt=0, le=500)
    goalLocationX: int
    goalLocationY: int
    obstacles: list[GridObstacle] = Field(default_factory=list)
    humanAgent: GridCell | None = None
    autonomousAgent: GridCell | None = None
    tickTime: float | None = Field(default=None, gt=0, description="ms between obstacle moves")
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
    currentMode: int = Field(default=1, ge=0)


class GridWorldSE2ModesSpec(GridWorldModesSpec):
    """``grid-world-se2-modes``: grid position plus heading; the goal has an angle too."""

    stimulusType: Literal["grid-world-se2-modes"] = "grid-world-se2-modes"  # type: ignore[assignment]
    numModes: int = Field(default=3, ge=1, le=10)
    goalAngle: float = 0.0


class ContinuousAgent(SpecModel):
    """A differential-drive robot in world pixels; speeds in px/s and deg/s."""

    x: float
    y: float
    angle: float = 0.0
    velocity: float | None = Field(default=None, ge=0)
    angularVelocity: float | None = None
    width: float = Field(default=50, gt=0)
    height: float = Field(default=50, gt=0)
    maxLinearVelocity: float | None = Field(default=None, ge=0)
    maxAngularVelocity: float | None = Field(default=None, ge=0)
    linearAcceleration: float | None = Field(default=None, ge=0)
    angularAcceleration: float | None = Field(default=None, ge=0)
    linearMu: float | None = Field(default=None, ge=0)
    rotationMu: float | None = Field(default=None, ge=0)


class RectObstacle(SpecModel):
    """An axis-aligned wall: top-left corner and size in world pixels."""

    locationX: float
    locationY: float
    width: float = Field(gt=0)
    height: float = Field(gt=0)


class ContinuousWorldSpec(TrialSpec):
    """``continuous-world``: kinematic differential drive among rectangular obstacles."""

    stimulusType: Literal["continuous-world"] = "continuous-world"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    fps: float = Field(default=60, gt=0, le=240)
    worldWidth: float = Field(gt=0)
    worldHeight: float = Field(gt=0)
    gridApproximation: int = Field(default=3, ge=1)
    humanAgent: ContinuousAgent | None = None
    autonomousAgent: ContinuousAgent | None = None
    obstacles: list[RectObstacle] = Field(default_factory=list)
    goalLocationX: float
    goalLocationY: float
    goalWidth: float = Field(default=100, gt=0)
    goalHeight: float = Field(default=100, gt=0)
    goalLocationAngle: float | None = None

    @model_validator(mode="after")
    def _inside(self) -> ContinuousWorldSpec:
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
    length: float | None = Field(default=None, gt=0)


class ArmGoal(SpecModel):
    """The reach target: position in ``unit`` (percent of the workspace or pixels), angle in rad."""

    x: float
    y: float
    theta: float = 0.0
    unit: Literal["percent", "pixels"] = "percent"

    @field_validator("unit", mode="before")
    @classmethod
    def _unit_spellings(cls, value: Any) -> Any:
        return "pixels" if value in ("pixel", "px") else value


class RobotArmSpec(TrialSpec):
    """``robot-arm``: RemoteHRI's planar N-link arm with joint mode and hand (Cartesian) mode."""

    stimulusType: Literal["robot-arm"] = "robot-arm"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    links: list[ArmLink] = Field(min_length=1, max_length=10)
    jointAngularVelocity: float = Field(default=0.03, gt=0)
    handVelocity: float = Field(default=5, gt=0)
    winPositionThreshold: float = Field(default=0.95, gt=0, le=1)
    wallWidth: float = 50
    linkHeight: float = Field(default=100, gt=0)
    linkWidth: float = Field(default=25, gt=0)
    linkRadius: float = Field(default=10, ge=0)
    constraintsVisible: bool = False
    robotA: float = 75
    handColor: str = "pink"
    goal: ArmGoal
