"""``robot-arm-6dof``: a 6-DoF assistive arm in MuJoCo with control modes (the shared
fixed-step clock, contact checks and command checks are ``stimuli.worlds.arm_common``'s)."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

import numpy as np

from stimuli.geometry import quat_angle, quat_error
from stimuli.interfaces.modes import (
    NoSuchModeError,
    mode_actions,
    mode_target,
)
from stimuli.shared_control.task import TaskView
from stimuli.specs.arm6 import MAX_MODES, Arm6DofSpec
from stimuli.worlds.arm_common import (
    CONTACT_TOLERANCE,
    INTEGRATION_STEP,
    MAX_STEPS_PER_CALL,
    bisect,
    check_dt,
    checked_command,
    rounded,
    steps_due,
)
from stimuli.worlds.arm_kinematics import (
    ARM6_CHAIN,
    ARM6_EE_OFFSET,
    ARM6_HOME,
    ARM6_PEDESTAL,
    Matrix,
    Vector,
    resolve_rates,
)
from stimuli.worlds.arm_mjcf import KinematicChain, arm6_xml
from stimuli.worlds.base import JSON, Command, StepResult, World

#: Damped least squares for the 6-DoF arm: the angular rows of the Jacobian (and of the
#: command) are weighted by this length (m/rad), so a radian of hand rotation counts like
#: 0.2 m of hand travel; singular region and maximum damping in the weighted units (m).
#: Both are small (the weighted Jacobian's smallest singular value is 0.06 at home) so that
#: the hand keeps its straight path up to close to a singularity (crossing the wrist
#: singularity, joints 4 and 6 spin against each other); the joint-speed cap, one common
#: factor for all joints, then slows the hand down instead of bending its path. Larger
#: values (0.03) bent a 0.38 m reach through the wrist singularity by 12 mm.
ARM6_ANGULAR_WEIGHT = 0.2
ARM6_DLS_EPSILON = 0.01
ARM6_DLS_DAMPING = 0.01
#: Body indices (MuJoCo) whose frame origins must stay above the table, with their radii:
#: elbow, forearm roll, wrist; the fingertips are kept in by the workspace box.
_TABLE_BODIES = [3, 4, 5]
_TABLE_RADII = np.array([ARM6_CHAIN[2].radius, ARM6_CHAIN[3].radius, ARM6_CHAIN[4].radius])


class Arm6Dof(World):
    """``robot-arm-6dof``: end-effector velocity control of a 6-joint arm through modes.

    ``control_axes`` are K = (x, y, z, roll, pitch, yaw): the fingertip point's linear
    velocity and the hand's angular velocity about the world axes, each in [-1, 1] of
    ``maxLinearSpeed``/``maxAngularSpeed``. With ``restrictToMode`` (the default) the
    dimensions outside the active control mode are dropped (Sec. 4.4.1: motion "restricted
    only along those dimensions that belong to the currently active control mode"); the
    rest are resolved into joint rates by damped least squares (angular rows weighted by
    ``ARM6_ANGULAR_WEIGHT``), clamped at the joint limits and scaled to ``maxJointSpeed``.

    Mode actions: ``mode_next``/``mode_prev`` (cyclic, with wraparound) and ``mode:<k>``
    (direct, k from 0); a ``mode:<k>`` beyond the trial's modes is ignored with a
    ``mode_unavailable`` event (the keyboard offers digits for all six).

    Success: the fingertips within ``positionThreshold`` of a goal's position and the hand
    within ``orientationThreshold`` of its orientation (the angle of the relative rotation);
    the nearest such goal (or only ``targetGoal``) is reported in the ``goal`` event and the
    summary. Workspace: the fingertips stay in the ``workspace`` box, the elbow, forearm and
    wrist stay above the table (z = 0) by their radii.
    """

    control_axes: ClassVar[tuple[str, ...]] = ("x", "y", "z", "roll", "pitch", "yaw")
    actions: ClassVar[tuple[str, ...]] = mode_actions(MAX_MODES)

    def __init__(self, spec: Arm6DofSpec) -> None:
        super().__init__()
        self.spec = spec
        self.modes = spec.control_modes()
        self.mode_masks = [
            np.array([axis in mode.axes for axis in self.control_axes]) for mode in self.modes
        ]
        lin, ang = spec.maxLinearSpeed, spec.maxAngularSpeed
        self.speed_limits: Vector = np.array([lin, lin, lin, ang, ang, ang])
        self.chain = KinematicChain(arm6_xml(INTEGRATION_STEP))
        self.box_min: Vector = np.array(spec.workspace.min, dtype=float)
        self.box_max: Vector = np.array(spec.workspace.max, dtype=float)
        self.goal_positions: Matrix = np.array([g.position for g in spec.goals], dtype=float)
        self.goal_quats: Matrix = np.array([g.orientation for g in spec.goals], dtype=float)
        self.weights: Vector = np.array([1.0, 1.0, 1.0, *(3 * [ARM6_ANGULAR_WEIGHT])])
        self._memo: tuple[bytes, float] = (b"", 0.0)
        self.reset()

    @classmethod
    def from_spec(cls, spec: Arm6DofSpec | dict[str, Any]) -> Arm6Dof:
        """Build the world of a trial (a spec model or its JSON)."""
        if not isinstance(spec, Arm6DofSpec):
            spec = Arm6DofSpec.model_validate(spec)
        return cls(spec)

    # -- state -------------------------------------------------------------------------------

    @property
    def n_modes(self) -> int:
        return len(self.modes)

    @property
    def mode_actions(self) -> tuple[str, ...]:
        """The mode actions that switch modes in this trial."""
        return mode_actions(self.n_modes)

    def reset(self, seed: int | None = None) -> JSON:
        self.rng = np.random.default_rng(seed)
        spec = self.spec
        start = np.array(spec.initialJoints if spec.initialJoints is not None else ARM6_HOME)
        self.q = start
        if spec.startJitter > 0:
            for _ in range(100):
                jitter = self.rng.uniform(-spec.startJitter, spec.startJitter, size=start.size)
                candidate = np.clip(start + jitter, self.chain.lower, self.chain.upper)
                if self._violation(candidate) == 0.0:
                    self.q = candidate
                    break
        self.chain.set_q(self.q)
        if spec.initialMode is not None:
            self.mode = spec.initialMode
        else:
            self.mode = int(self.rng.integers(self.n_modes))
        self.time = 0.0
        self.steps = 0
        self.ticks = 0
        self.mode_switches = 0
        self.path_length = 0.0
        self.rotation = 0.0
        self.collisions = 0
        self.blocked_ticks = 0
        self.in_contact = False
        self.done = False
        self.success = False
        self.goal: int | None = None
        return self.snapshot()

    def hand_pose(self) -> tuple[Vector, Vector]:
        """The fingertip position (m) and the hand's orientation (quaternion w, x, y, z)."""
        return self.chain.site_position(), self.chain.site_quat()

    def control_mode(self) -> int:
        return self.mode

    def shared_control_view(self) -> Callable[[], TaskView]:
        return self.task_view

    def task_view(self) -> TaskView:
        """The hand and goals for shared control: (x, y, z) translational, (roll, pitch, yaw)
        rotational (angular velocities about the world axes), quaternions [w, x, y, z]."""
        position, quat = self.hand_pose()
        return TaskView(
            control_axes=self.control_axes,
            translational=(0, 1, 2),
            rotational=(3, 4, 5),
            speed_limits=self.speed_limits,
            position=position,
            orientation=quat,
            goal_positions=self.goal_positions,
            goal_orientations=self.goal_quats,
            mode_axes=tuple(int(k) for k in np.flatnonzero(self.mode_masks[self.mode])),
            mode=self.mode,
            modes=tuple(tuple(int(k) for k in np.flatnonzero(m)) for m in self.mode_masks),
            tolerances=np.array(
                [self.spec.positionThreshold / math.sqrt(3.0)] * 3
                + [self.spec.orientationThreshold / math.sqrt(3.0)] * 3
            ),
        )

    def goal_errors(self) -> list[tuple[float, float]]:
        """(position error m, orientation error rad) of the hand to each goal."""
        p, quat = self.hand_pose()
        return [
            (float(np.linalg.norm(p - gp)), quat_angle(gq, quat))
            for gp, gq in zip(self.goal_positions, self.goal_quats, strict=True)
        ]

    # -- geometry ----------------------------------------------------------------------------

    def _violation(self, q: Vector) -> float:
        """Sum of the depths (m) by which the arm at ``q`` leaves its workspace: fingertips
        out of the box, elbow/forearm/wrist into the table (leaves the chain at ``q``; the
        last value is remembered, as each step asks twice)."""
        key = q.tobytes()
        self.chain.set_q(q)
        if key == self._memo[0]:
            return self._memo[1]
        p = self.chain.data.site_xpos[self.chain.site_id]
        total = float(np.sum(np.maximum(self.box_min - p, 0.0) + np.maximum(p - self.box_max, 0.0)))
        heights = self.chain.data.xpos[_TABLE_BODIES, 2]
        total += float(np.sum(np.maximum(_TABLE_RADII - heights, 0.0)))
        self._memo = (key, total)
        return total

    def _goal_reached(self) -> int | None:
        spec = self.spec
        errors = self.goal_errors()
        candidates = range(len(errors)) if spec.targetGoal is None else (spec.targetGoal,)
        reached = [
            (errors[i][0], i)
            for i in candidates
            if errors[i][0] <= spec.positionThreshold and errors[i][1] <= spec.orientationThreshold
        ]
        return min(reached)[1] if reached else None

    # -- dynamics ----------------------------------------------------------------------------

    def step(self, command: Command, dt: float) -> StepResult:
        if self.done:
            check_dt(dt)
            return StepResult([], True, self.success)
        velocity = checked_command(command, dt, self.control_axes, self.actions)
        if self.spec.restrictToMode and not command.all_axes:
            velocity = np.where(self.mode_masks[self.mode], velocity, 0.0)
        xdot = velocity * self.speed_limits
        events: list[JSON] = []
        new_time = self.time + dt
        n_steps = steps_due(new_time, self.ticks)
        blocked = False
        limited: set[int] = set()
        if np.any(xdot != 0.0):
            for _ in range(min(n_steps, MAX_STEPS_PER_CALL)):
                b, at_limit = self._fixed_step(xdot)
                blocked = blocked or b
                limited.update(at_limit)
        self.chain.set_q(self.q)
        if blocked:
            events.append({"kind": "blocked", "by": "workspace"})
            self.blocked_ticks += 1
            if not self.in_contact:
                self.collisions += 1
        self.in_contact = blocked
        if limited:
            names = [ARM6_CHAIN[i].name for i in sorted(limited)]
            events.append({"kind": "joint_limit", "joints": sorted(limited), "names": names})

        for action in command.actions:
            try:
                target = mode_target(self.mode, action, self.n_modes)
            except NoSuchModeError:
                events.append({"kind": "mode_unavailable", "action": action})
                continue
            if target != self.mode:
                events.append(
                    {"kind": "mode_switch", "action": action, "from": self.mode, "to": target}
                )
                self.mode = target
                self.mode_switches += 1

        self.time = new_time
        self.ticks += n_steps
        self.steps += 1
        goal = self._goal_reached()
        if goal is not None:
            self.done, self.success, self.goal = True, True, goal
            position_error, orientation_error = self.goal_errors()[goal]
            events.append(
                {
                    "kind": "goal",
                    "goal": goal,
                    "name": self.spec.goals[goal].name,
                    "position_error": position_error,
                    "orientation_error": orientation_error,
                }
            )
        limit = self.spec.timeLimit
        if not self.done and limit is not None and self.time >= limit - 1e-9:
            self.done = True
            events.append({"kind": "timeout", "time_limit": limit})
        return StepResult(events, self.done, self.success)

    def _fixed_step(self, xdot: Vector) -> tuple[bool, tuple[int, ...]]:
        """One integration step under the Cartesian velocity ``xdot`` (m/s, rad/s)."""
        h = INTEGRATION_STEP
        self.chain.set_q(self.q)
        p, quat_before = self.chain.site_position(), self.chain.site_quat()
        # Stop at the box's faces (and push back out of a residual penetration).
        low = (self.box_min - p) / h
        high = (self.box_max - p) / h
        linear = np.minimum(np.maximum(xdot[:3], np.minimum(low, 0.0)), np.maximum(high, 0.0))
        linear = np.where(p < self.box_min, np.maximum(linear, low), linear)
        linear = np.where(p > self.box_max, np.minimum(linear, high), linear)
        clipped = bool(np.any(np.abs(linear - xdot[:3]) > 1e-9))
        task = np.concatenate((linear, xdot[3:]))
        solution = resolve_rates(
            self.weights[:, None] * self.chain.jacobian(),
            self.weights * task,
            self.q,
            self.chain.lower,
            self.chain.upper,
            h,
            self.spec.maxJointSpeed,
            ARM6_DLS_EPSILON,
            ARM6_DLS_DAMPING,
        )
        target = np.clip(self.q + solution.qdot * h, self.chain.lower, self.chain.upper)
        allowed = max(self._violation(self.q), CONTACT_TOLERANCE)
        blocked = clipped
        if self._violation(target) > allowed:
            delta = target - self.q
            target = self.q + bisect(self.q, delta, self._violation, allowed) * delta
            blocked = True
        self.q = target
        self.chain.set_q(self.q)
        self.path_length += float(np.linalg.norm(self.chain.site_position() - p))
        self.rotation += float(np.linalg.norm(quat_error(self.chain.site_quat(), quat_before)))
        return blocked, solution.at_limit

    # -- JSON --------------------------------------------------------------------------------

    def scene(self) -> JSON:
        spec = self.spec
        height, radius = ARM6_PEDESTAL
        return {
            "robot": "Kinova MICO-sized 6R arm with a spherical wrist",
            "units": "m, rad; quaternions [w, x, y, z]",
            "frame": "z up, x forward (towards the objects), y left; base on the table at the origin",
            "pedestal": {"height": height, "radius": radius},
            "links": [
                {
                    "name": joint.name,
                    "parent": ARM6_CHAIN[i - 1].name if i else None,
                    "offset": list(joint.offset),
                    "axis": list(joint.axis),
                    "limits": list(joint.limits),
                    "length": joint.length,
                    "radius": joint.radius,
                    "color": joint.color,
                }
                for i, joint in enumerate(ARM6_CHAIN)
            ],
            "ee_offset": list(ARM6_EE_OFFSET),
            "home": list(ARM6_HOME),
            "table": {"z": 0.0},
            "workspace": {"min": list(self.box_min), "max": list(self.box_max)},
            "goals": [
                {
                    "name": g.name,
                    "position": list(g.position),
                    "orientation": list(g.orientation),
                    "shape": g.shape,
                    "size": list(g.size),
                    "color": g.color,
                }
                for g in spec.goals
            ],
            "target_goal": spec.targetGoal,
            "position_threshold": spec.positionThreshold,
            "orientation_threshold": spec.orientationThreshold,
            "time_limit": spec.timeLimit,
            "control_axes": list(self.control_axes),
            "speed_limits": dict(
                zip(self.control_axes, map(float, self.speed_limits), strict=True)
            ),
            "max_joint_speed": spec.maxJointSpeed,
            "interface": spec.interface,
            "modes": [{"name": m.label, "axes": list(m.axes)} for m in self.modes],
            "mode_switching": spec.mode_switching(),
            "mode_actions": list(spec.mode_actions()),
            "restrict_to_mode": spec.restrictToMode,
        }

    def snapshot(self) -> JSON:
        p, quat = self.hand_pose()
        positions, quats = self.chain.body_positions(), self.chain.body_quats()
        return {
            "time": self.time,
            "steps": self.steps,
            "ticks": self.ticks,
            "q": [float(v) for v in self.q],
            "mode": self.mode,
            "mode_axes": list(self.modes[self.mode].axes),
            "hand": {"position": rounded(p), "orientation": rounded(quat)},
            "frames": [rounded((*positions[i], *quats[i])) for i in range(1, len(ARM6_CHAIN) + 1)],
            "goal_errors": [rounded(e) for e in self.goal_errors()],
            "mode_switches": self.mode_switches,
            "path_length": self.path_length,
            "rotation": self.rotation,
            "collisions": self.collisions,
            "blocked_ticks": self.blocked_ticks,
            "in_contact": self.in_contact,
            "done": self.done,
            "success": self.success,
            "goal": self.goal,
        }

    def restore(self, snapshot: JSON) -> None:
        """Put back a ``snapshot`` (``hand``, ``frames``, ``mode_axes`` and ``goal_errors``
        are derived from ``q`` and ``mode`` and not read)."""
        try:
            q = np.array([float(v) for v in snapshot["q"]])
            mode = int(snapshot["mode"])
            goal = snapshot.get("goal")
            state = {
                "time": float(snapshot["time"]),
                "steps": int(snapshot["steps"]),
                "ticks": int(snapshot["ticks"]),
                "mode_switches": int(snapshot["mode_switches"]),
                "path_length": float(snapshot["path_length"]),
                "rotation": float(snapshot["rotation"]),
                "collisions": int(snapshot["collisions"]),
                "blocked_ticks": int(snapshot["blocked_ticks"]),
                "in_contact": bool(snapshot["in_contact"]),
                "done": bool(snapshot["done"]),
                "success": bool(snapshot["success"]),
                "goal": None if goal is None else int(goal),
            }
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"not a robot-arm-6dof snapshot: {error}") from error
        if q.shape != (len(ARM6_CHAIN),) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must hold {len(ARM6_CHAIN)} finite joint angles")
        if not 0 <= mode < self.n_modes:
            raise ValueError(f"mode {mode} is not one of the {self.n_modes} modes")
        self.q = np.clip(q, self.chain.lower, self.chain.upper)
        self.chain.set_q(self.q)
        self.mode = mode
        for key, value in state.items():
            setattr(self, key, value)

    def summary(self) -> JSON:
        errors = self.goal_errors()
        nearest = (
            self.goal
            if self.goal is not None
            else min(range(len(errors)), key=lambda i: errors[i][0])
        )
        return {
            "success": self.success,
            "time_s": self.time,
            "path_length": self.path_length,
            "rotation": self.rotation,
            "mode_switches": self.mode_switches,
            "collisions": self.collisions,
            "goal": self.goal,
            "goal_name": None if self.goal is None else self.spec.goals[self.goal].name,
            "nearest_goal": nearest,
            "position_error": errors[nearest][0],
            "orientation_error": errors[nearest][1],
            "steps": self.steps,
            "blocked_ticks": self.blocked_ticks,
        }
