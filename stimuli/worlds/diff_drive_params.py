"""Parameters of the differential-drive worlds, read from their RemoteHRI trial specs.

Geometry (world, obstacles, goal, robot boxes, start poses) stays in the spec's pixels and
degrees; limits and dynamics are SI (m/s, rad/s, m/s^2, rad/s^2, with ``METRES_PER_PX``). How
RemoteHRI's keys and per-frame units map onto these is in ``stimuli.worlds.diff_drive``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

from stimuli.specs.active import ContinuousAgent, ContinuousWorldSpec
from stimuli.worlds.diff_drive_geometry import Point, Rect

#: Metres per pixel of the world canvas: 1 px = 1 cm.
METRES_PER_PX = 0.01
#: Heading tolerance at an oriented goal when the trial sets none (degrees).
DEFAULT_GOAL_TOLERANCE_DEG = 10.0
#: Limits when an agent gives none (RemoteHRI's example files use these).
DEFAULT_SPEED_PX = 250.0
DEFAULT_TURN_DEG = 120.0
#: Dynamic defaults: time to full speed from rest, and to rest from full speed by friction.
DEFAULT_RISE_S = 0.5
DEFAULT_COAST_S = 1.0

GoalCriterion = Literal["inside", "centre", "overlap"]
#: When the robot is at the goal if the trial has no ``goalCriterion``: RemoteHRI's test, any
#: overlap of the robot's body with the goal region (both continuous-world types are
#: RemoteHRI's and its files carry no such key). ``"inside"`` (the whole body) and
#: ``"centre"`` are options.
DEFAULT_GOAL_CRITERION: GoalCriterion = "overlap"
_PX = METRES_PER_PX


@dataclass(frozen=True)
class RobotParams:
    """One robot: its box and start pose in spec units (px, degrees of the spec frame), its
    limits and dynamics in SI (m/s, rad/s, m/s^2, rad/s^2).

    ``length`` is the box's extent along the heading (the spec's ``width``), ``breadth``
    across it (``height``). ``speed``/``turn`` are the initial velocity (dynamic world).
    """

    length_px: float
    breadth_px: float
    x: float
    y: float
    angle: float
    max_speed: float
    max_turn: float
    acceleration: float = 0.0
    turn_acceleration: float = 0.0
    friction: float = 0.0
    turn_friction: float = 0.0
    speed: float = 0.0
    turn: float = 0.0

    @property
    def radius_px(self) -> float:
        """Circumscribed radius (px)."""
        return 0.5 * math.hypot(self.length_px, self.breadth_px)


@dataclass(frozen=True)
class ObstacleParams:
    """A rectangular obstacle in px at t = 0 (minimum corner, size) and its velocity (px/s)."""

    rect: Rect
    velocity: Point = (0.0, 0.0)

    @property
    def moving(self) -> bool:
        return self.velocity != (0.0, 0.0)


@dataclass(frozen=True)
class GoalParams:
    """The goal region (px), its heading (spec degrees, or None) and tolerance (degrees)."""

    rect: Rect
    angle: float | None = None
    tolerance: float = DEFAULT_GOAL_TOLERANCE_DEG
    criterion: GoalCriterion = DEFAULT_GOAL_CRITERION


@dataclass(frozen=True)
class DiffDriveParams:
    """A trial of a differential-drive world: sizes in px, rates in SI (see ``RobotParams``)."""

    width: float
    height: float
    goal: GoalParams
    obstacles: tuple[ObstacleParams, ...] = ()
    human: RobotParams | None = None
    autonomous: RobotParams | None = None
    grid_cell: float = 3.0
    fps: float = 60.0
    start_on_input: bool = True

    def robots(self) -> dict[str, RobotParams]:
        out: dict[str, RobotParams] = {}
        if self.human is not None:
            out["human"] = self.human
        if self.autonomous is not None:
            out["autonomous"] = self.autonomous
        return out

    @classmethod
    def from_spec(cls, spec: ContinuousWorldSpec, *, dynamic: bool) -> DiffDriveParams:
        """Read a ``continuous-world`` (``dynamic=False``) or ``continuous-world-dynamic``
        trial; see the module docstring for the extra keys and RemoteHRI's units."""
        extra = spec.model_extra or {}
        fps = float(spec.fps)

        def robot(agent: ContinuousAgent | None, where: str) -> RobotParams | None:
            if agent is None:
                return None
            return _robot_params(agent, dynamic=dynamic, fps=fps, where=where)

        obstacles = []
        for i, o in enumerate(spec.obstacles):
            o_extra = o.model_extra or {}
            vx = _number(o_extra, "velocityX", f"obstacles[{i}]")
            vy = _number(o_extra, "velocityY", f"obstacles[{i}]")
            if vx is None:
                vx = _number(o_extra, "deltaX", f"obstacles[{i}]")
            if vy is None:
                vy = _number(o_extra, "deltaY", f"obstacles[{i}]")
            obstacles.append(
                ObstacleParams(
                    Rect(float(o.locationX), float(o.locationY), float(o.width), float(o.height)),
                    (float(vx or 0.0), float(vy or 0.0)),
                )
            )
        human = robot(spec.humanAgent, "humanAgent")
        autonomous = robot(spec.autonomousAgent, "autonomousAgent")
        tolerance = _number(extra, "goalAngleTolerance", "trial")
        if tolerance is not None and not tolerance > 0:
            raise ValueError(f"goalAngleTolerance must be positive, not {tolerance!r}")
        given = extra.get("goalCriterion")
        criterion: GoalCriterion
        if given is None:
            criterion = DEFAULT_GOAL_CRITERION
        elif given in ("inside", "centre", "overlap"):
            criterion = given
        else:
            raise ValueError(
                f"goalCriterion must be 'inside', 'centre' or 'overlap', not {given!r}"
            )
        start = extra.get("autonomousStart", "input")
        if start not in ("input", "immediately"):
            raise ValueError(f"autonomousStart must be 'input' or 'immediately', not {start!r}")
        goal = GoalParams(
            Rect(
                float(spec.goalLocationX),
                float(spec.goalLocationY),
                float(spec.goalWidth),
                float(spec.goalHeight),
            ),
            None if spec.goalLocationAngle is None else float(spec.goalLocationAngle),
            DEFAULT_GOAL_TOLERANCE_DEG if tolerance is None else tolerance,
            criterion,
        )
        return cls(
            width=float(spec.worldWidth),
            height=float(spec.worldHeight),
            goal=goal,
            obstacles=tuple(obstacles),
            human=human,
            autonomous=autonomous,
            grid_cell=float(spec.gridApproximation),
            fps=fps,
            start_on_input=start == "input" and human is not None,
        )


def _number(data: dict[str, Any], key: str, where: str) -> float | None:
    value = data.get(key)
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{where}.{key} must be a finite number, not {value!r}")
    return float(value)


def _first(*values: float | None, default: float) -> float:
    for value in values:
        if value is not None:
            return float(value)
    return default


def _robot_params(agent: ContinuousAgent, *, dynamic: bool, fps: float, where: str) -> RobotParams:
    extra = agent.model_extra or {}
    base = {
        "length_px": float(agent.width),
        "breadth_px": float(agent.height),
        "x": float(agent.x),
        "y": float(agent.y),
        "angle": float(agent.angle),
    }
    if not dynamic:
        speed = _first(agent.velocity, agent.maxLinearVelocity, default=DEFAULT_SPEED_PX)
        turn = abs(
            _first(agent.angularVelocity, agent.maxAngularVelocity, default=DEFAULT_TURN_DEG)
        )
        return RobotParams(**base, max_speed=speed * _PX, max_turn=math.radians(turn))
    speed = _first(agent.maxLinearVelocity, agent.velocity, default=DEFAULT_SPEED_PX) * _PX
    turn = math.radians(_first(agent.maxAngularVelocity, default=DEFAULT_TURN_DEG))

    def per_frame(value: float | None, scale: float, fallback: float) -> float:
        return fallback if value is None else value * fps * scale

    lv = _number(extra, "lv", where) or 0.0  # px/frame, RemoteHRI's state
    tv = float(agent.angularVelocity or 0.0)  # rad/frame, RemoteHRI's ``tv``
    return RobotParams(
        **base,
        max_speed=speed,
        max_turn=turn,
        acceleration=per_frame(agent.linearAcceleration, _PX, speed / DEFAULT_RISE_S),
        turn_acceleration=per_frame(
            agent.angularAcceleration, math.pi / 180.0, turn / DEFAULT_RISE_S
        ),
        friction=per_frame(agent.linearMu, _PX, speed / DEFAULT_COAST_S),
        turn_friction=per_frame(agent.rotationMu, 1.0, turn / DEFAULT_COAST_S),
        speed=max(-speed, min(speed, lv * fps * _PX)),
        turn=max(-turn, min(turn, tv * fps)),
    )
