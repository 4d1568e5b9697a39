"""Bounds on the physical parameters of live trials: far above any real study, and safe for the
simulations (every tick costs a bounded time and stays finite).

The bounds are a careful physicist's, in SI: a robot between 1 mm and 1 km, worlds up to 1 km
across, speeds up to 100 m/s, turn rates up to 100 rad/s (about 16 turns a second),
accelerations up to 10 000 m/s^2 (1000 g) and 10 000 rad/s^2, a trial of at most an hour,
ticked 10 to 240 times a second; grids up to 200 x 200 cells. Each spec states them in its own
units (RemoteHRI's pixels, degrees and per-frame rates, or SI), rounded to a round number
within the SI bound; the constants below are those numbers, and
``tests/stimuli/specs/test_limits.py`` checks them against the SI bounds through each world's
unit conversion.

A value outside a bound is refused when the file loads, at the field's JSON path. Keys the
worlds read that their spec models do not declare (``fps`` and ``timeLimit`` of any live trial,
``lv``, ``velocityX`` ...) are checked too (``extra_problems``), so that no number reaches a
world unchecked.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Self

from pydantic import model_validator

from stimuli.specs.base import Loc, Problem, TrialSpec, refuse

# -- SI ----------------------------------------------------------------------------------------

MIN_SIZE_M = 1e-3
MAX_SIZE_M = 1e3
MAX_EXTENT_M = 1e3
MAX_SPEED_M_S = 100.0
MAX_TURN_RAD_S = 100.0
MAX_ACCELERATION_M_S2 = 1e4
MAX_ANGULAR_ACCELERATION_RAD_S2 = 1e4
#: The longest trial (s); RemoteHRI's worlds without a limit stop after 600 s.
MAX_TIME_LIMIT_S = 3600.0
#: The tick rates a live trial may ask for (``fps``, Hz): no teleoperation runs slower than
#: 10 Hz, and a slower loop makes each tick's steps, and so its cost, longer.
MIN_TICK_HZ = 10.0
MAX_TICK_HZ = 240.0
#: Angles are wrapped by the worlds; beyond this their last digits are noise.
MAX_ANGLE_RAD = 1e3
MAX_ANGLE_DEG = 1e4

# -- RemoteHRI's continuous worlds: pixels of 1 cm, degrees, per-frame rates -------------------

#: Robot, obstacle and goal sizes (px): 1 mm to 1 km.
CONTINUOUS_MIN_SIZE_PX = 0.1
CONTINUOUS_MAX_SIZE_PX = 1e5
#: World sides and positions (px): up to 1 km.
CONTINUOUS_MAX_EXTENT_PX = 1e5
#: Speeds (px/s): 100 m/s.
CONTINUOUS_MAX_SPEED_PX_S = 1e4
#: Turn rates (deg/s; the dynamic world reads an initial ``angularVelocity`` in rad/frame,
#: which its cap then limits): 87 rad/s.
CONTINUOUS_MAX_TURN_DEG_S = 5000.0
#: ``linearAcceleration`` and ``linearMu`` (px/s per frame; times ``fps`` px/s^2): at 240 fps
#: 9600 m/s^2.
CONTINUOUS_MAX_LINEAR_RATE = 4000.0
#: ``angularAcceleration`` (deg/s per frame) and ``rotationMu`` (rad/s per frame): at 240 fps
#: 8400 and 9600 rad/s^2.
CONTINUOUS_MAX_ANGULAR_ACCELERATION = 2000.0
CONTINUOUS_MAX_ROTATION_MU = 40.0
#: Obstacles of one trial (each tick builds its physics space afresh from all of them), and
#: how many of them may move (each is checked against each robot at every sub-step).
CONTINUOUS_MAX_OBSTACLES = 200
CONTINUOUS_MAX_MOVING_OBSTACLES = 16
#: Cells of the autonomous robot's planning grid (RemoteHRI's maze: 250 x 250).
CONTINUOUS_MAX_PLAN_CELLS = 250_000

# -- RemoteHRI's grid worlds -------------------------------------------------------------------

MAX_GRID_SIDE = 200
MAX_GRID_OBSTACLES = 10_000
#: ``tickTime`` (ms between obstacle and agent moves; RemoteHRI's files use 600): ten moves
#: a second at most, so a step of the slowest loop (10 Hz) runs at most one world tick.
MIN_GRID_TICK_MS = 100.0
MAX_GRID_TICK_MS = 3_600_000.0
#: Obstacles that move (each is moved at every world tick).
MAX_GRID_MOVING_OBSTACLES = 1000

# -- RemoteHRI's planar arm: pixels of 2 mm on a 750 px (1.5 m) canvas, per-tick rates ---------

#: Link lengths and widths, the hand's size (px): 1 mm to 15 m (ten canvases).
ARM_MIN_SIZE_PX = 0.5
ARM_MAX_SIZE_PX = 7500.0
#: ``wallWidth`` (px): walls thicker than this leave no room inside the canvas.
ARM_MAX_WALL_PX = 500.0
#: ``jointAngularVelocity`` (rad per 60 Hz tick): 60 rad/s.
ARM_MAX_JOINT_RATE = 1.0
#: ``handVelocity`` (px per 60 Hz tick): 96 m/s.
ARM_MAX_HAND_RATE = 800.0
#: Goal coordinates (percent of the canvas or px).
ARM_MAX_GOAL = 1e5

# -- SI worlds (point robot, 6-DoF arm) --------------------------------------------------------

#: States of a turn-taking MDP (nx * ny * ntheta * modes): value iteration at the trial's
#: start costs about 15 us a state (the dissertation's 10 x 10 x 8 x 3 = 2400: 40 ms).
MAX_TURN_TAKING_STATES = 25_000


@dataclass(frozen=True)
class Bound:
    """An undeclared key a world reads: a finite number in ``[low, high]`` (``low`` excluded
    when ``open_low``)."""

    low: float
    high: float
    open_low: bool = False

    def problem(self, value: Any) -> str | None:
        """Why ``value`` does not fit, or None."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            return f"must be a number, not {value!r}"
        if not math.isfinite(value):
            return "must be a finite number"
        if value < self.low or (self.open_low and value == self.low):
            return f"must be {'above' if self.open_low else 'at least'} {self.low:g}"
        if value > self.high:
            return f"must be at most {self.high:g}"
        return None


#: ``fps`` and ``timeLimit`` of any live trial, read by the live loop.
FPS = Bound(MIN_TICK_HZ, MAX_TICK_HZ)
TIME_LIMIT = Bound(0.0, MAX_TIME_LIMIT_S, open_low=True)
LIVE_EXTRAS: dict[str, Bound] = {"fps": FPS, "timeLimit": TIME_LIMIT}


def extra_problems(
    extra: Mapping[str, Any] | None, bounds: Mapping[str, Bound], loc: Loc = ()
) -> list[Problem]:
    """Problems of the undeclared keys in ``extra`` that ``bounds`` names (null is absent)."""
    problems: list[Problem] = []
    for key, bound in bounds.items():
        value = (extra or {}).get(key)
        if value is None:
            continue
        message = bound.problem(value)
        if message is not None:
            problems.append(((*loc, key), message))
    return problems


class LiveSpec(TrialSpec):
    """Base of every live trial's spec: the loop's ``fps`` and ``timeLimit`` are bounded even
    where the spec does not declare them."""

    @model_validator(mode="after")
    def _live_extras(self) -> Self:
        refuse(extra_problems(self.model_extra, LIVE_EXTRAS), self.model_extra)
        return self


#: The tick rate of a live trial without ``fps`` (Hz).
DEFAULT_TICK_HZ = 60.0
#: RemoteHRI's worlds have no time limit; a trial nobody can finish (a goal out of reach) must
#: still end. A trial's own ``timeLimit`` (seconds) replaces this.
DEFAULT_TIME_LIMIT_S = 600.0


def tick_rate(spec: TrialSpec) -> float:
    """The live loop's tick rate for ``spec`` (Hz): its ``fps``, within ``FPS``'s bounds
    (a file validated before the bounds existed is clamped, not trusted)."""
    fps = getattr(spec, "fps", None)
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not math.isfinite(fps):
        return DEFAULT_TICK_HZ
    return min(max(float(fps), MIN_TICK_HZ), MAX_TICK_HZ)


def time_limit(spec: TrialSpec) -> float:
    """When the live loop ends ``spec``'s trial (s of trial time): its ``timeLimit``, at most
    ``MAX_TIME_LIMIT_S``, or ``DEFAULT_TIME_LIMIT_S``."""
    limit = getattr(spec, "timeLimit", None)
    if isinstance(limit, bool) or not isinstance(limit, int | float) or not limit > 0:
        return DEFAULT_TIME_LIMIT_S
    return min(float(limit), MAX_TIME_LIMIT_S)
