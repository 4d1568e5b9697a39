"""What the robot-arm worlds in MuJoCo share: RemoteHRI's planar arm (``robot-arm``,
``stimuli.worlds.arm_planar``) and a 6-DoF assistive arm (``robot-arm-6dof``,
``stimuli.worlds.arm_6dof``).

Both arms are kinematic and velocity-controlled (``stimuli.worlds.arm_mjcf``): a command is a
normalised velocity, resolved into joint rates, integrated with a fixed step of
``INTEGRATION_STEP`` seconds. ``step(command, dt)`` runs as many fixed steps as fit into the
clock: after any sequence of calls the world has run ``floor(time / INTEGRATION_STEP)``
steps (``ticks`` in the snapshot), so the outcome does not depend on how the caller slices
time, and a restored snapshot continues bit for bit. One call integrates at most
``MAX_STEPS_PER_CALL`` of them (one second of motion; a tick's cost stays bounded whatever
``dt``): the clock still counts the rest, whose motion is dropped, as after a stall.

Order inside one tick (as in ``stimuli.worlds.point_robot``): motion under the mode active at
the start of the tick (the mode the participant saw when issuing the command), then the
tick's actions in order, then the goal check, then the time limit.

Hand (Cartesian) motion uses damped least squares with adaptive damping and a joint-limit
clamping loop (``stimuli.worlds.arm_kinematics.resolve_rates``). Workspace limits are kept
twice: the commanded end-effector velocity is clipped so that the hand stops at a wall or
workspace face (and slides along it), and every fixed step is checked: a step that would
push any part of the arm through a wall, the table or a workspace face deeper than
``CONTACT_TOLERANCE`` (or deeper than it already was) is shortened by bisection. Such a tick
reports a ``blocked`` event; the onsets of contact are counted as ``collisions``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from stimuli.worlds.arm_kinematics import (
    Vector,
)
from stimuli.worlds.base import Command

#: The fixed integration step (s): four steps per 60 Hz tick.
INTEGRATION_STEP = 1.0 / 240.0
#: How far (m) a fixed step may push a part of the arm into a wall, the table or a workspace
#: face before it is shortened. The velocity clipping works on the current pose, so the
#: linearisation error of one step (well below this) is corrected by the next.
CONTACT_TOLERANCE = 1e-4
#: The most fixed steps one ``step`` integrates (one second); a longer ``dt`` drops the rest.
MAX_STEPS_PER_CALL = 240
#: Tolerance on tick counting (fractions of a step), for sums of ``dt`` that drift.
_TICK_EPS = 1e-6
_BISECTIONS = 8


def checked_command(
    command: Command, dt: float, axes: tuple[str, ...], actions: tuple[str, ...]
) -> Vector:
    """The command's velocity, after checking ``dt``, the velocity and every action."""
    check_dt(dt)
    velocity = finite_velocity(command, axes)
    for action in command.actions:
        if action not in actions:
            raise ValueError(f"unknown action {action!r}; expected one of {', '.join(actions)}")
    return velocity


def finite_velocity(command: Command, axes: Sequence[str]) -> Vector:
    if not command.velocity:
        return np.zeros(len(axes))
    if len(command.velocity) != len(axes):
        raise ValueError(
            f"velocity has {len(command.velocity)} components; expected {len(axes)} "
            f"({', '.join(axes)}) or none"
        )
    velocity = np.array([float(v) for v in command.velocity])
    if not np.all(np.isfinite(velocity)):
        raise ValueError(f"velocity {command.velocity!r} is not finite")
    clipped: Vector = np.clip(velocity, -1.0, 1.0)
    return clipped


def check_dt(dt: float) -> None:
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, not {dt!r}")


def steps_due(new_time: float, ticks: int) -> int:
    """The fixed steps that fall due by ``new_time`` after ``ticks`` of them (at least 0)."""
    due = new_time / INTEGRATION_STEP + _TICK_EPS
    if not math.isfinite(due):
        raise ValueError(f"the clock of {new_time!r} s is beyond any trial")
    return max(math.floor(due) - ticks, 0)


def bisect(q: Vector, delta: Vector, violation: Callable[[Vector], float], allowed: float) -> float:
    """The largest fraction ``s`` in [0, 1] (to 2^-8) with ``violation(q + s delta) <=
    allowed``; ``violation(q)`` itself is within ``allowed``."""
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if violation(q + mid * delta) <= allowed:
            lo = mid
        else:
            hi = mid
    return lo


def rounded(values: Any, digits: int = 6) -> list[Any]:
    """Rounded copies for drawing (never read back by ``restore``)."""
    return [round(float(v), digits) for v in values]
