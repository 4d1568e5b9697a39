"""``robot-arm``: RemoteHRI's planar arm in MuJoCo (the shared fixed-step clock, contact
checks and command checks are ``stimuli.worlds.arm_common``'s)."""

from __future__ import annotations

import math
from typing import Any, ClassVar

import numpy as np

from stimuli.geometry import wrap_pi
from stimuli.interfaces.modes import (
    MODE_NEXT,
    MODE_PREV,
    direct_action,
    mode_actions,
    mode_target,
)
from stimuli.specs.active import RobotArmSpec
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
    Matrix,
    Vector,
    resolve_rates,
)
from stimuli.worlds.arm_mjcf import KinematicChain, planar_arm_xml
from stimuli.worlds.base import JSON, Command, StepResult, World

#: Metres per RemoteHRI pixel: RemoteHRI's 100-px links become 0.2 m and its (reference)
#: 750-px canvas 1.5 m, about the size of a person's reach. Only the ratio matters to the
#: task; the constant fixes the SI units in which speeds, paths and the scene are reported.
METRES_PER_PIXEL = 0.002
#: RemoteHRI sizes its square canvas to 80% of the smaller window side (``percentX(100)``),
#: so the canvas in pixels depends on the participant's window; the simulation fixes it at
#: 750 px (the size of RemoteHRI's continuous worlds; a window about 940 px tall). Goals in
#: ``percent`` are fractions of this side, goals in ``pixels`` are on this canvas.
CANVAS_PIXELS = 750.0
#: RemoteHRI's matter.js engine ticks at 60 Hz and its speeds are per tick:
#: ``jointAngularVelocity`` in rad/tick, ``handVelocity`` in px/tick.
REMOTEHRI_TICKS_PER_SECOND = 60.0
#: RemoteHRI's gap (px) between a link's end and its pin (``jointOffset``).
JOINT_OFFSET_PIXELS = 3.0
#: The chamfer radius (px) of RemoteHRI's hand square.
HAND_CHAMFER_PIXELS = 10.0
#: RemoteHRI's second win condition: the centres within 1.3% of the canvas side.
WIN_DISTANCE_PERCENT = 1.3
#: Joint limits (rad). RemoteHRI's matter.js arm has none; these keep links from folding
#: onto each other (RemoteHRI's links could collide), and the base joint from turning into
#: the floor: base +-90 degrees from upright, every other joint (and the wrist) +-150.
BASE_LIMIT = math.pi / 2
BEND_LIMIT = 5.0 * math.pi / 6.0
#: Damped least squares (adaptive damping, ``arm_kinematics``): singular region and maximum
#: damping (m; the planar Jacobian's rows are m/rad), and a joint-rate cap (rad/s).
PLANAR_DLS_EPSILON = 0.04
PLANAR_DLS_DAMPING = 0.04
PLANAR_MAX_JOINT_RATE = 2.0 * math.pi
#: Hand mode keeps the hand's angle (RemoteHRI sets it back every tick): the angle row of
#: the Jacobian is weighted by this length (m/rad) and drift is pulled back with this gain
#: (1/s). With fewer than three joints the hand angle is left free (not enough joints).
PLANAR_ANGLE_WEIGHT = 0.1
PLANAR_ANGLE_GAIN = 5.0


class PlanarArm(World):
    """``robot-arm``: RemoteHRI's planar N-link arm with a square hand, in SI units.

    Geometry (RemoteHRI's, scaled by ``METRES_PER_PIXEL``): a square canvas of
    ``CANVAS_PIXELS`` with walls of ``wallWidth`` centred on its four edges; the arm's base
    pin sits ``jointOffset`` above the floor at the middle; link ``i`` (``links[i].length``
    or ``linkHeight`` long, ``linkWidth`` wide) spans ``length + 2 jointOffset`` from pin
    ``i`` to pin ``i + 1``; a wrist pin turns the ``robotA``-sized square hand, whose centre
    is ``robotA / 2 + jointOffset`` beyond it. The world frame has ``x`` to the right and
    ``y`` up from the canvas's bottom-left corner; angles are counter-clockwise, 0 upright.
    Joint ``N`` (= ``len(links)``) is the wrist: RemoteHRI's hand is its last "node".

    Control (``control_axes = ("x", "y", "joint")``, each in [-1, 1]):

    - mode 0 ``joint`` (RemoteHRI's "Rotate joints", the initial mode): ``joint`` turns the
      selected joint at up to ``jointAngularVelocity`` x 60 rad/s, counter-clockwise for
      positive values (RemoteHRI's ``a`` key; ``d`` turns clockwise); ``joint_next`` /
      ``joint_prev`` select the next joint towards the hand / the base (RemoteHRI's
      ``w``/``s``). ``x`` and ``y`` do nothing.
    - mode 1 ``hand`` (RemoteHRI's "Move hand"): ``x``/``y`` move the hand centre at up to
      ``handVelocity`` x 60 px/s per axis, through the Jacobian (damped least squares) of
      all joints, keeping the hand's angle as RemoteHRI does; ``joint`` does nothing. With
      ``hand_frame`` the axes are the hand's own (RemoteHRI moved the hand along its own
      axes, frozen when the mode was entered); by default they are the world's.

    Mode actions: ``mode:0``/``mode:1`` (RemoteHRI's two buttons), ``mode_next``/
    ``mode_prev`` (the same two modes, cyclic).

    Success is RemoteHRI's test of hand against goal square: the separating-axis overlap
    depth of the two squares divided by ``robotA`` (the ``closeness``: 1 for aligned squares
    on one centre, 1 - offset / ``robotA`` for aligned squares offset along an edge, more
    than 1 for squares turned against each other) at least ``winPositionThreshold``, and
    the centres within ``WIN_DISTANCE_PERCENT`` of the canvas side. RemoteHRI took the depth
    from matter.js's collision of its chamfered squares; here the squares have sharp corners,
    which changes the score a little only when they are turned against each other.
    The hand's angle does not count (RemoteHRI's goal ``theta`` only turns the drawn goal)
    unless ``angle_threshold`` (extra key ``winAngleThreshold``, rad, as in RemoteHRI's
    ``RobotArm2``) is set; the squares' 90-degree symmetry is respected.

    Workspace: every link (a capsule of ``linkWidth`` round its pins) and the hand (a square
    with RemoteHRI's rounded corners) stay inside the walls; the base link's foot, pinned to
    the floor, is exempt. Links do not collide with each other (RemoteHRI's could); the bend
    limits of +-150 degrees keep them from folding back.
    """

    control_axes: ClassVar[tuple[str, ...]] = ("x", "y", "joint")
    MODES: ClassVar[tuple[str, ...]] = ("joint", "hand")
    actions: ClassVar[tuple[str, ...]] = (*mode_actions(len(MODES)), "joint_next", "joint_prev")

    def __init__(
        self,
        spec: RobotArmSpec,
        *,
        hand_frame: bool = False,
        hold_hand_angle: bool = True,
        angle_threshold: float | None = None,
        time_limit: float | None = None,
    ) -> None:
        super().__init__()
        self.spec = spec
        self.hand_frame = hand_frame
        self.angle_threshold = angle_threshold
        self.time_limit = time_limit
        mpp = METRES_PER_PIXEL
        if spec.robotA <= 0:
            raise ValueError(f"robotA (the hand's size) must be positive, not {spec.robotA:g}")
        self.side = CANVAS_PIXELS * mpp
        self.wall = max(spec.wallWidth, 0.0) * mpp
        self.free = (
            self.wall / 2,
            self.wall / 2,
            self.side - self.wall / 2,
            self.side - self.wall / 2,
        )
        self.offset = JOINT_OFFSET_PIXELS * mpp
        self.lengths = [(link.length or spec.linkHeight) * mpp for link in spec.links]
        self.spacings = [length + 2 * self.offset for length in self.lengths]
        self.hand_size = spec.robotA * mpp
        self.hand_offset = (spec.robotA / 2 + JOINT_OFFSET_PIXELS) * mpp
        self.hand_chamfer = min(HAND_CHAMFER_PIXELS * mpp, self.hand_size / 2)
        self.link_radius = spec.linkWidth * mpp / 2
        self.base = (self.side / 2, self.wall / 2 + self.offset)
        self.n = len(self.spacings) + 1
        limits = [(-BASE_LIMIT, BASE_LIMIT)] + [(-BEND_LIMIT, BEND_LIMIT)] * (self.n - 1)
        self.chain = KinematicChain(
            planar_arm_xml(
                self.base,
                self.spacings,
                self.hand_offset,
                self.hand_size,
                spec.linkWidth * mpp,
                limits,
                INTEGRATION_STEP,
            )
        )
        self.hold_hand_angle = hold_hand_angle and self.n >= 3
        self._free_min: Vector = np.array(self.free[:2])
        self._free_max: Vector = np.array(self.free[2:])
        inset = self.hand_size / 2 - self.hand_chamfer
        self._corner_offsets = (
            np.array([inset, inset, -inset, -inset]),
            np.array([inset, -inset, inset, -inset]),
        )
        self._memo: tuple[bytes, float] = (b"", 0.0)
        self.joint_speed = spec.jointAngularVelocity * REMOTEHRI_TICKS_PER_SECOND
        self.hand_speed = spec.handVelocity * REMOTEHRI_TICKS_PER_SECOND * mpp
        goal = spec.goal
        if goal.unit == "percent":
            gx, gy = goal.x / 100 * self.side, self.side - goal.y / 100 * self.side
        else:
            gx, gy = goal.x * mpp, self.side - goal.y * mpp
        # matter.js angles turn clockwise on the y-down screen: counter-clockwise is -theta.
        self.goal = (gx, gy, wrap_pi(-goal.theta))
        self.win_distance = WIN_DISTANCE_PERCENT / 100 * self.side
        self.reset()

    @classmethod
    def from_spec(cls, spec: RobotArmSpec | dict[str, Any]) -> PlanarArm:
        """Build the world of a trial (a spec model or its JSON). Extra keys read:
        ``handFrame`` (bool), ``holdHandAngle`` (bool), ``winAngleThreshold`` (rad) and
        ``timeLimit`` (s)."""
        if not isinstance(spec, RobotArmSpec):
            spec = RobotArmSpec.model_validate(spec)
        extra = spec.model_extra or {}

        def number(key: str) -> float | None:
            value = extra.get(key)
            if value is None:
                return None
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ValueError(f"{key} must be a number, not {value!r}")
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{key} must be positive, not {value!r}")
            return float(value)

        def flag(key: str, default: bool) -> bool:
            value = extra.get(key, default)
            if not isinstance(value, bool):
                raise ValueError(f"{key} must be true or false, not {value!r}")
            return value

        return cls(
            spec,
            hand_frame=flag("handFrame", False),
            hold_hand_angle=flag("holdHandAngle", True),
            angle_threshold=number("winAngleThreshold"),
            time_limit=number("timeLimit"),
        )

    # -- state -------------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> JSON:
        self.rng = np.random.default_rng(seed)  # RemoteHRI's arm trial has no randomness
        self.q: Vector = np.zeros(self.n)
        self.chain.set_q(self.q)
        self.mode = 0
        self.joint = 0
        self.held_angle = 0.0
        self.time = 0.0
        self.steps = 0
        self.ticks = 0
        self.mode_switches = 0
        self.joint_selections = 0
        self.path_length = 0.0
        self.collisions = 0
        self.blocked_ticks = 0
        self.in_contact = False
        self.done = False
        self.success = False
        return self.snapshot()

    @property
    def hand_pose(self) -> tuple[float, float, float]:
        """The hand centre (m) and angle (rad, counter-clockwise from upright)."""
        p = self.chain.site_position()
        return float(p[0]), float(p[1]), wrap_pi(float(np.sum(self.chain.q)))

    def pins(self) -> Matrix:
        """Pin positions (m): the base, the pins between links, the wrist."""
        out: Matrix = self.chain.body_positions()[1 : self.n + 1, :2]
        return out

    # -- geometry ----------------------------------------------------------------------------

    def _discs(self) -> Matrix:
        """Discs (rows x, y, r) whose hull contains the parts of the arm that must stay
        inside the walls, at the chain's current configuration: the distal end of every
        link, then the four rounded corners of the hand."""
        pins = self.chain.data.xpos[2 : self.n + 1, :2]
        hx, hy, phi = self.hand_pose
        c, s = math.cos(phi), math.sin(phi)
        u, v = self._corner_offsets
        corners = np.column_stack((hx + c * u - s * v, hy + s * u + c * v))
        discs = np.empty((pins.shape[0] + 4, 3))
        discs[:-4, :2] = pins
        discs[-4:, :2] = corners
        discs[:-4, 2] = self.link_radius
        discs[-4:, 2] = self.hand_chamfer
        return discs

    def _violation(self, q: Vector) -> float:
        """Sum of the depths (m) by which the arm at ``q`` reaches into the walls (leaves
        the chain at ``q``; the last value is remembered, as each step asks twice)."""
        key = q.tobytes()
        if key == self._memo[0]:
            self.chain.set_q(q)
            return self._memo[1]
        self.chain.set_q(q)
        discs = self._discs()
        xy, r = discs[:, :2], discs[:, 2:]
        depth = np.maximum(self._free_min + r - xy, 0.0) + np.maximum(xy + r - self._free_max, 0.0)
        value = float(depth.sum())
        self._memo = (key, value)
        return value

    def _hand_clearance(self) -> tuple[float, float, float, float]:
        """How far (m) the hand may move left, down, right and up before touching a wall."""
        corners = self._discs()[-4:]
        low = corners[:, :2] - corners[:, 2:] - self._free_min
        high = self._free_max - corners[:, :2] - corners[:, 2:]
        return (
            float(low[:, 0].min()),
            float(low[:, 1].min()),
            float(high[:, 0].min()),
            float(high[:, 1].min()),
        )

    def closeness(self) -> tuple[float, float]:
        """``(closeness, distance)`` of hand and goal: the separating-axis overlap depth of
        the two ``robotA`` squares over ``robotA`` (RemoteHRI's
        ``collision.depth / robotA``; 0 when apart), and the centres' distance (m)."""
        hx, hy, phi = self.hand_pose
        gx, gy, gphi = self.goal
        dx, dy = gx - hx, gy - hy
        half = self.hand_size / 2
        depth = math.inf
        for axis in (phi, phi + math.pi / 2, gphi, gphi + math.pi / 2):
            nx, ny = math.cos(axis), math.sin(axis)
            extent_a = half * (abs(math.cos(phi - axis)) + abs(math.sin(phi - axis)))
            extent_b = half * (abs(math.cos(gphi - axis)) + abs(math.sin(gphi - axis)))
            depth = min(depth, extent_a + extent_b - abs(dx * nx + dy * ny))
        return max(depth, 0.0) / self.hand_size, math.hypot(dx, dy)

    def _angle_error(self) -> float:
        """The hand's angle to the goal square's, modulo the squares' quarter turn."""
        diff = wrap_pi(self.hand_pose[2] - self.goal[2])
        quarter = math.pi / 2
        return abs(math.remainder(diff, quarter))

    def _reached(self) -> bool:
        score, distance = self.closeness()
        if score < self.spec.winPositionThreshold or distance > self.win_distance:
            return False
        return self.angle_threshold is None or self._angle_error() <= self.angle_threshold

    # -- dynamics ----------------------------------------------------------------------------

    def step(self, command: Command, dt: float) -> StepResult:
        if self.done:
            check_dt(dt)
            return StepResult([], True, self.success)
        velocity = checked_command(command, dt, self.control_axes, self.actions)
        events: list[JSON] = []
        new_time = self.time + dt
        n_steps = steps_due(new_time, self.ticks)
        blocked = limited = False
        for _ in range(min(n_steps, MAX_STEPS_PER_CALL)):
            b, lim = self._fixed_step(velocity)
            blocked, limited = blocked or b, limited or lim
        self.chain.set_q(self.q)
        if blocked:
            events.append({"kind": "blocked", "by": "wall"})
            self.blocked_ticks += 1
            if not self.in_contact:
                self.collisions += 1
        self.in_contact = blocked
        if limited:
            events.append({"kind": "joint_limit"})

        for action in command.actions:
            if action in ("joint_next", "joint_prev"):
                # RemoteHRI selects joints with w/s only while rotating joints.
                target = self.joint + (1 if action == "joint_next" else -1)
                if self.mode == 0 and 0 <= target < self.n:
                    events.append({"kind": "joint_select", "from": self.joint, "to": target})
                    self.joint = target
                    self.joint_selections += 1
                continue
            target = mode_target(self.mode, action, len(self.MODES))
            if target != self.mode:
                events.append(
                    {"kind": "mode_switch", "action": action, "from": self.mode, "to": target}
                )
                self.mode = target
                self.mode_switches += 1
                # RemoteHRI freezes the hand's angle when the mode changes.
                self.held_angle = self.hand_pose[2]

        self.time = new_time
        self.ticks += n_steps
        self.steps += 1
        if self._reached():
            score, distance = self.closeness()
            self.done = self.success = True
            events.append({"kind": "goal", "closeness": score, "distance": distance})
        elif self.time_limit is not None and self.time >= self.time_limit - 1e-9:
            self.done = True
            events.append({"kind": "timeout", "time_limit": self.time_limit})
        return StepResult(events, self.done, self.success)

    def _fixed_step(self, velocity: Vector) -> tuple[bool, bool]:
        """One integration step; returns (blocked by a wall, stopped at a joint limit)."""
        h = INTEGRATION_STEP
        self.chain.set_q(self.q)
        limited = False
        wall_clipped = False
        if self.mode == 0:
            rate = float(velocity[2]) * self.joint_speed
            if rate == 0.0:
                return False, False
            target = self.q.copy()
            i = self.joint
            target[i] = self.q[i] + rate * h
            clipped = min(max(target[i], self.chain.lower[i]), self.chain.upper[i])
            limited = clipped != target[i]
            target[i] = clipped
        else:
            vx, vy = float(velocity[0]) * self.hand_speed, float(velocity[1]) * self.hand_speed
            if vx == 0.0 and vy == 0.0:
                return False, False
            if self.hand_frame:
                c, s = math.cos(self.held_angle), math.sin(self.held_angle)
                vx, vy = c * vx - s * vy, s * vx + c * vy
            left, down, right, up = self._hand_clearance()
            cx = min(max(vx, -max(left, 0.0) / h), max(right, 0.0) / h)
            cy = min(max(vy, -max(down, 0.0) / h), max(up, 0.0) / h)
            # Correct a residual penetration (a negative clearance) on the next step.
            if left < 0:
                cx = max(cx, -left / h)
            if right < 0:
                cx = min(cx, right / h)
            if down < 0:
                cy = max(cy, -down / h)
            if up < 0:
                cy = min(cy, up / h)
            wall_clipped = abs(cx - vx) > 1e-9 or abs(cy - vy) > 1e-9
            jac = self.chain.jacobian()
            if self.hold_hand_angle:
                phi = float(np.sum(self.q))
                jacobian = np.vstack((jac[0:2], PLANAR_ANGLE_WEIGHT * jac[5:6]))
                turn = PLANAR_ANGLE_GAIN * wrap_pi(self.held_angle - phi)
                xdot = np.array([cx, cy, PLANAR_ANGLE_WEIGHT * turn])
            else:
                jacobian, xdot = jac[0:2], np.array([cx, cy])
            solution = resolve_rates(
                jacobian,
                xdot,
                self.q,
                self.chain.lower,
                self.chain.upper,
                h,
                PLANAR_MAX_JOINT_RATE,
                PLANAR_DLS_EPSILON,
                PLANAR_DLS_DAMPING,
            )
            limited = bool(solution.at_limit)
            target = np.clip(self.q + solution.qdot * h, self.chain.lower, self.chain.upper)
        # Never deeper than the tolerance (nor deeper than a start that already was).
        allowed = max(self._violation(self.q), CONTACT_TOLERANCE)
        start = self.chain.site_position()
        delta = target - self.q
        blocked = wall_clipped
        if self._violation(target) > allowed:
            target = self.q + bisect(self.q, delta, self._violation, allowed) * delta
            blocked = True
        self.q = target
        self.chain.set_q(self.q)
        self.path_length += float(np.linalg.norm(self.chain.site_position() - start))
        return blocked, limited

    # -- JSON --------------------------------------------------------------------------------

    def scene(self) -> JSON:
        spec = self.spec
        side, wall = self.side, self.wall
        xmin, ymin, xmax, ymax = self.free
        return {
            "units": "m, rad",
            "frame": "x right, y up, origin at the canvas's bottom-left corner; angles "
            "counter-clockwise, 0 = upright",
            "metres_per_pixel": METRES_PER_PIXEL,
            "canvas": {"width": side, "height": side, "pixels": CANVAS_PIXELS},
            "walls": [
                {"x": 0.0, "y": side - wall / 2, "width": side, "height": wall},
                {"x": 0.0, "y": -wall / 2, "width": side, "height": wall},
                {"x": side - wall / 2, "y": 0.0, "width": wall, "height": side},
                {"x": -wall / 2, "y": 0.0, "width": wall, "height": side},
            ],
            "free_area": {"xmin": xmin, "ymin": ymin, "xmax": xmax, "ymax": ymax},
            "base": list(self.base),
            "joint_offset": self.offset,
            "links": [
                {
                    "color": link.color,
                    "length": length,
                    "spacing": spacing,
                    "width": spec.linkWidth * METRES_PER_PIXEL,
                    "radius": spec.linkRadius * METRES_PER_PIXEL,
                }
                for link, length, spacing in zip(
                    spec.links, self.lengths, self.spacings, strict=True
                )
            ],
            "hand": {
                "size": self.hand_size,
                "color": spec.handColor,
                "chamfer": self.hand_chamfer,
                "offset": self.hand_offset,
            },
            "goal": {
                "x": self.goal[0],
                "y": self.goal[1],
                "theta": self.goal[2],
                "size": self.hand_size,
            },
            "joint_limits": [
                [float(lo), float(hi)]
                for lo, hi in zip(self.chain.lower, self.chain.upper, strict=True)
            ],
            "control_axes": list(self.control_axes),
            "speed_limits": {"x": self.hand_speed, "y": self.hand_speed, "joint": self.joint_speed},
            "modes": [
                {"name": "joint", "axes": ["joint"]},
                {"name": "hand", "axes": ["x", "y"]},
            ],
            "mode_actions": [
                *(direct_action(k) for k in range(len(self.MODES))),
                MODE_NEXT,
                MODE_PREV,
            ],
            "hand_frame": self.hand_frame,
            "hold_hand_angle": self.hold_hand_angle,
            "win_position_threshold": spec.winPositionThreshold,
            "win_distance": self.win_distance,
            "win_angle_threshold": self.angle_threshold,
            "time_limit": self.time_limit,
            "constraints_visible": spec.constraintsVisible,
        }

    def snapshot(self) -> JSON:
        hx, hy, phi = self.hand_pose
        score, distance = self.closeness()
        return {
            "time": self.time,
            "steps": self.steps,
            "ticks": self.ticks,
            "q": [float(v) for v in self.q],
            "mode": self.mode,
            "mode_name": self.MODES[self.mode],
            "joint": self.joint,
            "held_angle": self.held_angle,
            "hand": {"x": hx, "y": hy, "theta": phi},
            "pins": [rounded(p) for p in self.pins()],
            "closeness": score,
            "goal_distance": distance,
            "mode_switches": self.mode_switches,
            "joint_selections": self.joint_selections,
            "path_length": self.path_length,
            "collisions": self.collisions,
            "blocked_ticks": self.blocked_ticks,
            "in_contact": self.in_contact,
            "done": self.done,
            "success": self.success,
        }

    def restore(self, snapshot: JSON) -> None:
        """Put back a ``snapshot`` (``hand``, ``pins``, ``closeness`` and ``goal_distance``
        are derived from ``q`` and not read)."""
        try:
            q = np.array([float(v) for v in snapshot["q"]])
            mode, joint = int(snapshot["mode"]), int(snapshot["joint"])
            state = {
                "time": float(snapshot["time"]),
                "steps": int(snapshot["steps"]),
                "ticks": int(snapshot["ticks"]),
                "held_angle": float(snapshot["held_angle"]),
                "mode_switches": int(snapshot["mode_switches"]),
                "joint_selections": int(snapshot["joint_selections"]),
                "path_length": float(snapshot["path_length"]),
                "collisions": int(snapshot["collisions"]),
                "blocked_ticks": int(snapshot["blocked_ticks"]),
                "in_contact": bool(snapshot["in_contact"]),
                "done": bool(snapshot["done"]),
                "success": bool(snapshot["success"]),
            }
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"not a robot-arm snapshot: {error}") from error
        if q.shape != (self.n,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q must hold {self.n} finite joint angles")
        if not (0 <= mode < len(self.MODES) and 0 <= joint < self.n):
            raise ValueError(f"mode {mode} or joint {joint} out of range")
        self.q = np.clip(q, self.chain.lower, self.chain.upper)
        self.chain.set_q(self.q)
        self.mode, self.joint = mode, joint
        for key, value in state.items():
            setattr(self, key, value)

    def summary(self) -> JSON:
        score, distance = self.closeness()
        return {
            "success": self.success,
            "time_s": self.time,
            "path_length": self.path_length,
            "mode_switches": self.mode_switches,
            "collisions": self.collisions,
            "joint_selections": self.joint_selections,
            "closeness": score,
            "goal_distance": distance,
            "steps": self.steps,
            "blocked_ticks": self.blocked_ticks,
        }
