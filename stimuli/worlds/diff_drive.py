"""Differential-drive robots among rectangular obstacles (pymunk): RemoteHRI's
``continuous-world`` (kinematic) and ``continuous-world-dynamic`` (accelerations, friction).

Frame and units
---------------
Geometry stays in the spec's units, which is what ``scene()`` and ``snapshot()`` report:
pixels of the world canvas and degrees. RemoteHRI's simulation (``ContinuousWorld/index.js``,
``ContinuousWorldDynamic/index.js``) moves a robot at heading ``a`` by ``(cos a, -sin a)``
(it stores ``-a`` in radians) and its renderer (``components/TwoDWorld``) places everything
with CSS ``left: x; bottom: y`` and turns the robot image by CSS ``rotate(a deg)``. So on
screen **x points right and y points up**, rectangles (obstacles, goal) are given by their
minimum corner, drawn at the bottom left (RemoteHRI's comment says so: "specify goal from the
bottom left corner"; it is not the centre), and **a is clockwise** on screen. The A/left key
turns the robot left (counter-clockwise on screen, ``a`` decreases). Trials were designed in
this frame (``Experiment_ContDyn_awt.json``: from ``a = -90``, facing up, the "fwr" goal lies
forward right and "fwr_cw" asks to end at ``a = 90``, facing down, after a clockwise arc),
so a renderer must keep it: ``scene()["frame"]`` says so.

Inside, the physics runs in SI: ``METRES_PER_PX`` = 0.01 (1 px = 1 cm), heading
``theta = -radians(a)`` counter-clockwise, turn rate ``omega = dtheta/dt`` (positive = left).

Control
-------
``control_axes = ("linear", "angular")``, each in [-1, 1]; ``+linear`` drives forwards (W),
``+angular`` turns left (A). There are no discrete actions. The command moves the human
robot; the autonomous robot is driven by its own planner and controller.

- ``ContinuousWorld``: the command is a velocity, ``v = u_lin * velocity`` (px/s) and
  ``da/dt = -u_ang * angularVelocity`` (deg/s), as RemoteHRI's per-frame
  ``velocity / fps`` and ``angularVelocity / fps`` steps.
- ``ContinuousWorldDynamic``: the command is an acceleration request. RemoteHRI's
  ``updateLinearVelocity``/``updateAngularVelocity`` run once per frame at ``fps``::

      lv <- clamp(lv + u * linearAcceleration/fps - sign(.) * linearMu/fps, +-maxLinearVelocity/fps)
      tv <- clamp(tv + u * rad(angularAcceleration/fps) - sign(.) * rotationMu/fps, +-maxAngularVelocity/fps)

  with ``lv`` in px/frame and ``tv`` in rad/frame, then ``updateRobotPose`` moves along the
  exact arc. Per second that is an acceleration ``A = linearAcceleration * fps`` px/s^2,
  a friction deceleration ``M = linearMu * fps`` px/s^2, ``A_w = angularAcceleration * fps``
  deg/s^2 and ``M_w = rotationMu * fps`` rad/s^2 (RemoteHRI subtracts ``rotationMu`` from
  radians). Here, at every sub-step ``h``::

      v     <- clamp(F(v + u_lin * A * h, M * h), +-maxLinearVelocity)
      omega <- clamp(F(omega + u_ang * A_w * h, M_w * h), +-maxAngularVelocity)
      F(x, f) = sign(x) * max(|x| - f, 0)          (Coulomb friction, applied always)

  so the trial's ``fps`` keeps the feel it had in the browser. Two changes, both because
  RemoteHRI's code contradicts its own units: friction stops at zero instead of overshooting
  (RemoteHRI flips the sign and only snaps to zero below 0.0002 px/frame, so a released robot
  could jitter forever), and ``maxAngularVelocity`` caps deg/s (RemoteHRI compared it with
  rad/frame, an effective cap of ``maxAngularVelocity`` rad/s, i.e. none). A contact
  removes the velocity a wall stops (``v`` becomes the solver's velocity along the heading;
  RemoteHRI zeroed everything on a rejected move). Initial ``lv`` (px/frame) and
  ``angularVelocity`` (rad/frame) are RemoteHRI's per-frame state, read as such. Missing
  parameters default to full speed in 0.5 s and a stop from full speed in 1 s. Friction
  above acceleration holds the robot still: ``Experiment_ContDyn.json``'s second trial
  (``rotationMu`` 0.3: ``M_w`` = 1031 deg/s^2 > ``A_w`` = 600 deg/s^2) cannot turn (in
  RemoteHRI its robot shivered at +-17 deg/s with no net turn).

Physics
-------
Each robot is a box (``width`` along its heading, ``height`` across) on a pymunk body of
infinite moment whose velocity is set, every sub-step, by its ``velocity_func`` before the
contact solver runs, so walls stop it (and it slides along them with friction 0.5) but never
spin it. Obstacles are static boxes; the world's edges are thick boxes outside it. An obstacle
may move: ``velocityX``/``velocityY`` (px/s, extra keys; RemoteHRI's ``deltaX``/``deltaY``
are read the same way) make it a kinematic box that **bounces** off the world's edges
(RemoteHRI wrapped it round), passes through other obstacles, and pauses while its leading
face would push into a robot (RemoteHRI moved it back), so it never squeezes a robot through
a wall.

Time: ``step(command, dt)`` splits ``dt`` into ``n`` equal sub-steps of at most
``SUBSTEP_S`` (1/240 s), and more if needed so that no point of any robot moves more than
``MAX_STEP_FRACTION`` (1/4) of the thinnest obstacle or robot dimension per sub-step
(``reach = v_max + omega_max * r_circ`` plus the fastest obstacle). No tunnelling follows:
a contact is detected at most ``d = thickness/4`` deep, where the shortest way out is back
the way the robot came (``d < thickness/2``), and once detected the solver removes the
approaching velocity; so a robot never passes through a wall at any speed a trial sets.
A step never takes more than ``MAX_SUBSTEPS`` sub-steps, whatever ``dt`` and the trial's
parameters, so a tick's cost is bounded; a trial that would need more at its own ``fps``
(a robot so fast, or walls so thin, that the no-tunnelling bound asks for more) is refused
when its world is built, so at the trial's rate the cap never costs that guarantee.

A snapshot holds the whole state. Each ``step`` builds its pymunk space afresh from that
state (about 0.1 ms), so hidden solver state (warm-started impulses, bias velocities, the
broad phase's history) never outlives a tick and ``restore`` is bitwise exact.

Collisions: a robot touching a wall, an obstacle or the other robot counts one collision
per contact: a contact begins when pymunk reports the pair and ends once they have been
apart for ``CONTACT_RELEASE_S`` (0.1 s), so sliding along a wall or resting against it is
one collision. Events: ``{"kind": "collision", "agent", "with": "boundary" | "obstacle" |
"human" | "autonomous", "side" | "index", "t"}`` (a human-autonomous contact once).

Goal
----
The goal region is ``[goalLocationX, +goalWidth] x [goalLocationY, +goalHeight]``. A robot is
at the goal when its body overlaps the region (RemoteHRI's test, the default for both types,
which are RemoteHRI's: its files carry no criterion) and, when ``goalLocationAngle`` is given,
its heading is within ``goalAngleTolerance`` degrees (extra key, default 10) of it.
``goalCriterion``, an extra key, chooses another test: ``"inside"`` (all four corners of the
body inside the region: the robot must be parked in it; two robots cannot both lie inside
the goals RemoteHRI's files give) or ``"centre"`` (the body's centre inside the region); the
default is ``"overlap"`` (``DEFAULT_GOAL_CRITERION``). Reaching the goal is
latched: from then on the robot's input is ignored, as RemoteHRI cleared its keys (so it
stops; a dynamic robot coasts to rest, an autonomous one brakes), and the trial ends, with
success, when every robot present has reached the goal (RemoteHRI's ``winningState``).

Autonomous agent
----------------
A* over cells of ``gridApproximation`` px around obstacles inflated by the robot's
circumscribed radius plus one cell (and the human robot, a disc of both radii; moving
obstacles where they are), searched on blocks of cells first, shortened to straight
segments, followed by pure pursuit that turns in place at sharp corners
(``diff_drive_planning``; a plan costs 5-15 ms on Experiment.json's maze). It plans at ``reset``, replans (at most every
``REPLAN_INTERVAL_S``) when the human robot or a moving obstacle blocks the rest of its path,
when pushed off it, or when no path existed; it stops at the goal and turns to
``goalLocationAngle`` if one is set. As in RemoteHRI it starts moving with the participant's
first input (``autonomousStart: "immediately"``, an extra key, starts it at once; without a
human it always does).

``scene()``: ``kind``, ``units``, ``frame``, ``width``, ``height``, ``obstacles`` (``x``,
``y``, ``width``, ``height``, ``moving``), ``goal`` (``x``, ``y``, ``width``, ``height``,
``angle``, ``angle_tolerance``, ``criterion``), ``agents`` (per robot: ``width``, ``height``,
limits in px/s, deg/s, px/s^2, deg/s^2), ``grid_cell``, ``fps``, ``control_axes``,
``actions``, ``metres_per_px``, ``substep_s``.
``snapshot()``: ``t``, ``started``, ``done``, ``success``, ``collisions``, ``collisions_by``,
``contact``, per robot (``human``, ``autonomous``) ``x``, ``y``, ``angle``, ``v`` (px/s
along the heading), ``w`` (deg/s, ``da/dt``), ``vx``, ``vy`` (px/s), ``contact``,
``contacts`` (pair -> last touch time), ``at_goal``, ``goal_t``, ``path_length``,
``collisions``, and for the autonomous robot ``plan`` (waypoints, px), ``waypoint``,
``replan_at``; ``obstacles``: moving obstacles' ``index``, ``x``, ``y``, ``vx``, ``vy``.
``summary()``: ``success``, ``time_s``, ``path_length`` (px, of the human robot or else the
autonomous one), ``path_length_m``, ``mode_switches`` (0), ``collisions``,
``collisions_by``, ``goal_time_s``, ``agents`` (per robot ``at_goal``, ``goal_time_s``,
``path_length``, ``collisions``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any, ClassVar

import numpy as np
import pymunk

from stimuli.geometry import wrap_pi_floor
from stimuli.specs.active import ContinuousWorldDynamicSpec, ContinuousWorldSpec
from stimuli.specs.base import TrialSpec
from stimuli.worlds.base import JSON, Command, StepResult, World
from stimuli.worlds.diff_drive_geometry import (
    Point,
    Rect,
    box_corners,
    box_inside_rect,
    box_overlaps_rect,
    point_segment_distance,
    segment_rect_distance,
    wrap_degrees,
)
from stimuli.worlds.diff_drive_params import (
    DEFAULT_GOAL_TOLERANCE_DEG,
    METRES_PER_PX,
    DiffDriveParams,
    GoalParams,
    ObstacleParams,
    RobotParams,
)
from stimuli.worlds.diff_drive_planning import (
    FollowerParams,
    GridMap,
    follow_path,
    plan_path,
    turn_rate_towards,
)

__all__ = [
    "CONTACT_RELEASE_S",
    "DEFAULT_GOAL_TOLERANCE_DEG",
    "MAX_STEP_FRACTION",
    "MAX_SUBSTEPS",
    "METRES_PER_PX",
    "REPLAN_INTERVAL_S",
    "SUBSTEP_S",
    "ContinuousWorld",
    "ContinuousWorldDynamic",
    "DiffDriveParams",
    "GoalParams",
    "ObstacleParams",
    "RobotParams",
]

#: The longest physics sub-step (s).
SUBSTEP_S = 1.0 / 240.0
#: The most sub-steps of one ``step``: a bound on a tick's cost (each costs 0.1-1 ms with an
#: autonomous robot and moving obstacles). The slowest loop (10 Hz) needs 24 by time; only a
#: ``dt`` above 64/240 s gets sub-steps longer than ``SUBSTEP_S``.
MAX_SUBSTEPS = 64
#: The farthest any point of a robot moves in one sub-step, as a fraction of the thinnest
#: obstacle or robot dimension (the no-tunnelling bound, see the module docstring).
MAX_STEP_FRACTION = 0.25
#: How long two bodies must be apart before touching again counts as a new collision (s).
CONTACT_RELEASE_S = 0.1
#: The least time between two plans of the autonomous robot (s).
REPLAN_INTERVAL_S = 0.5
#: Penetration pymunk allows before pushing bodies apart (px).
SLOP_PX = 0.1
#: Coulomb friction between a robot and what it slides along (product of both shapes').
CONTACT_FRICTION = 0.5

_SIDES = ("x_min", "x_max", "y_min", "y_max")
_PX = METRES_PER_PX


# -- state -----------------------------------------------------------------------------------


@dataclass
class _Robot:
    """A robot's state between ticks, in snapshot units (px, spec degrees, px/s, deg/s)."""

    x: float
    y: float
    angle: float
    v: float = 0.0
    w: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    path_length: float = 0.0
    collisions: int = 0
    contacts: dict[str, float] = field(default_factory=dict)
    contact: bool = False
    at_goal: bool = False
    goal_t: float | None = None
    plan: list[Point] | None = None
    waypoint: int = 1
    replan_at: float = 0.0

    def to_json(self, autonomous: bool) -> JSON:
        out: JSON = {
            "x": self.x,
            "y": self.y,
            "angle": self.angle,
            "v": self.v,
            "w": self.w,
            "vx": self.vx,
            "vy": self.vy,
            "contact": self.contact,
            "contacts": dict(self.contacts),
            "at_goal": self.at_goal,
            "goal_t": self.goal_t,
            "path_length": self.path_length,
            "collisions": self.collisions,
        }
        if autonomous:
            out["plan"] = None if self.plan is None else [[x, y] for x, y in self.plan]
            out["waypoint"] = self.waypoint
            out["replan_at"] = self.replan_at
        return out

    @classmethod
    def from_json(cls, data: JSON, autonomous: bool) -> _Robot:
        robot = cls(
            x=float(data["x"]),
            y=float(data["y"]),
            angle=float(data["angle"]),
            v=float(data["v"]),
            w=float(data["w"]),
            vx=float(data["vx"]),
            vy=float(data["vy"]),
            path_length=float(data["path_length"]),
            collisions=int(data["collisions"]),
            contacts={str(k): float(t) for k, t in dict(data["contacts"]).items()},
            contact=bool(data["contact"]),
            at_goal=bool(data["at_goal"]),
            goal_t=None if data["goal_t"] is None else float(data["goal_t"]),
        )
        if autonomous:
            plan = data["plan"]
            robot.plan = None if plan is None else [(float(p[0]), float(p[1])) for p in plan]
            robot.waypoint = int(data["waypoint"])
            robot.replan_at = float(data["replan_at"])
        return robot


@dataclass
class _Mover:
    """A moving obstacle's state: minimum corner (px) and velocity (px/s)."""

    x: float
    y: float
    vx: float
    vy: float


@dataclass
class _Live:
    """The pymunk objects of one ``step`` and the robots' velocity targets."""

    space: pymunk.Space
    bodies: dict[str, pymunk.Body]
    keys: dict[pymunk.Shape, str]
    movers: dict[int, pymunk.Body]
    targets: dict[str, list[float]]
    speed: dict[str, float]
    turn: dict[str, float]
    plan_m: list[Point] | None = None


def _velocity_func(
    target: list[float],
) -> Callable[[pymunk.Body, pymunk.Vec2d, float, float], None]:
    """Set the body's velocity to ``target`` (vx, vy, omega) before the contact solver runs."""

    def update(body: pymunk.Body, gravity: pymunk.Vec2d, damping: float, dt: float) -> None:
        body.velocity = (target[0], target[1])
        body.angular_velocity = target[2]

    return update


def _coulomb(value: float, friction: float) -> float:
    """``value`` moved towards 0 by ``friction``, stopping at 0."""
    if value > friction:
        return value - friction
    if value < -friction:
        return value + friction
    return 0.0


def _clamp(value: float, limit: float) -> float:
    return max(-limit, min(limit, value))


def _box(rect: Rect) -> list[Point]:
    """Vertices (m) of a px rectangle."""
    x0, y0, x1, y1 = rect.x * _PX, rect.y * _PX, rect.x_max * _PX, rect.y_max * _PX
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


# -- worlds ----------------------------------------------------------------------------------


class ContinuousWorld(World):
    """``continuous-world``: a kinematic differential drive (see the module docstring)."""

    kind: ClassVar[str] = "continuous-world"
    dynamic: ClassVar[bool] = False
    control_axes: ClassVar[tuple[str, ...]] = ("linear", "angular")
    actions: ClassVar[tuple[str, ...]] = ()

    def __init__(self, params: DiffDriveParams) -> None:
        super().__init__()
        self.params = params
        self.robot_params = params.robots()
        if not self.robot_params:
            raise ValueError("a differential-drive world needs a human or an autonomous agent")
        self._goal_m = Rect(
            params.goal.rect.x * _PX,
            params.goal.rect.y * _PX,
            params.goal.rect.width * _PX,
            params.goal.rect.height * _PX,
        )
        self._goal_theta = None if params.goal.angle is None else -math.radians(params.goal.angle)
        self._goal_tolerance = math.radians(params.goal.tolerance)
        thinnest = min(
            [min(o.rect.width, o.rect.height) for o in params.obstacles]
            + [min(r.length_px, r.breadth_px) for r in self.robot_params.values()]
        )
        #: The no-tunnelling bound: the farthest a robot point moves per sub-step (px).
        self.max_step_px = MAX_STEP_FRACTION * thinnest
        self._reach_px = max(
            r.max_speed / _PX + r.max_turn * r.radius_px for r in self.robot_params.values()
        ) + max([math.hypot(*o.velocity) for o in params.obstacles] or [0.0])
        needed = self._reach_px / params.fps / self.max_step_px
        if not needed <= MAX_SUBSTEPS:
            raise ValueError(
                f"at {params.fps:g} fps a robot point moves up to {self._reach_px / params.fps:.4g} "
                f"px per tick: {needed:.4g} sub-steps of at most {self.max_step_px:.4g} px (a "
                f"quarter of the thinnest robot or obstacle side), more than the {MAX_SUBSTEPS} a "
                "tick may take; make the robots or obstacles slower, or the thinnest ones thicker"
            )
        thick = max(params.width, params.height)
        walls = {
            "x_min": Rect(-thick, -thick, thick, params.height + 2 * thick),
            "x_max": Rect(params.width, -thick, thick, params.height + 2 * thick),
            "y_min": Rect(-thick, -thick, params.width + 2 * thick, thick),
            "y_max": Rect(-thick, params.height, params.width + 2 * thick, thick),
        }
        #: Static boxes (pair key, vertices in m), in the order they enter each tick's space.
        self._static_boxes = [(f"boundary:{side}", _box(walls[side])) for side in _SIDES] + [
            (f"obstacle:{i}", _box(o.rect)) for i, o in enumerate(params.obstacles) if not o.moving
        ]
        self._grid: GridMap | None = None
        aa = params.autonomous
        if aa is not None:
            self._grid = GridMap(
                params.width * _PX,
                params.height * _PX,
                params.grid_cell * _PX,
                [
                    Rect(o.rect.x * _PX, o.rect.y * _PX, o.rect.width * _PX, o.rect.height * _PX)
                    for o in params.obstacles
                    if not o.moving
                ],
                aa.radius_px * _PX,
            )
            self._follower = FollowerParams(
                max_speed=aa.max_speed,
                max_turn=aa.max_turn,
                deceleration=aa.acceleration if self.dynamic else math.inf,
                turn_deceleration=aa.turn_acceleration if self.dynamic else math.inf,
            )
        self.reset()

    @classmethod
    def from_spec(cls, spec: TrialSpec | Mapping[str, Any]) -> ContinuousWorld:
        """Build the world of a trial: its spec model (``ContinuousWorldSpec`` or the dynamic
        one) or its JSON."""
        if isinstance(spec, TrialSpec):
            if not isinstance(spec, ContinuousWorldSpec):
                raise TypeError(f"{cls.__name__} needs a continuous-world spec, not {spec!r}")
            model = spec
        else:
            kind = ContinuousWorldDynamicSpec if cls.dynamic else ContinuousWorldSpec
            model = kind.model_validate(spec)
        return cls(DiffDriveParams.from_spec(model, dynamic=cls.dynamic))

    # -- contract ----------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> JSON:
        self.rng = np.random.default_rng(seed)
        self.time = 0.0
        self.started = not self.params.start_on_input
        self.done = False
        self.collisions = 0
        self.collisions_by = {"boundary": 0, "obstacle": 0, "agent": 0}
        self.robots: dict[str, _Robot] = {}
        for name, p in self.robot_params.items():
            self.robots[name] = _Robot(
                x=p.x,
                y=p.y,
                angle=wrap_degrees(p.angle),
                v=p.speed / _PX,
                w=-math.degrees(p.turn),
            )
        self.movers = {
            i: _Mover(o.rect.x, o.rect.y, o.velocity[0], o.velocity[1])
            for i, o in enumerate(self.params.obstacles)
            if o.moving
        }
        self._pending: list[JSON] = []
        if "autonomous" in self.robots:
            self._plan(self._pending)
        return self.snapshot()

    def step(self, command: Command, dt: float) -> StepResult:
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, not {dt!r}")
        events, self._pending = self._pending, []
        if self.done:
            return StepResult(events, True, True)
        u = self._command(command)
        if u != (0.0, 0.0) or command.actions:
            self.started = True
        if "autonomous" in self.robots:
            self._maybe_replan(events)
        n = self.substeps(dt)
        h = dt / n
        live = self._build()
        for _ in range(n):
            self._substep(live, u, h, events)
            if self.done:
                break
        self._read_back(live)
        return StepResult(events, self.done, self.done)

    def substeps(self, dt: float) -> int:
        """The sub-steps of a ``step`` of ``dt`` seconds: each at most ``SUBSTEP_S`` long and
        moving no robot point more than ``max_step_px``, but never more than ``MAX_SUBSTEPS``."""
        # Both counts are compared as floats: one too large for an int counts as the cap.
        needed = max(dt / SUBSTEP_S - 1e-9, self._reach_px * dt / self.max_step_px)
        if not needed <= MAX_SUBSTEPS:
            return MAX_SUBSTEPS
        return max(1, math.ceil(needed))

    def scene(self) -> JSON:
        p = self.params
        agents: JSON = {}
        for name, r in self.robot_params.items():
            # Rates back in spec units, rounded: only for display (the SI values are used).
            agent: JSON = {
                "width": r.length_px,
                "height": r.breadth_px,
                "max_speed": round(r.max_speed / _PX, 9),
                "max_turn": round(math.degrees(r.max_turn), 9),
            }
            if self.dynamic:
                agent |= {
                    "acceleration": round(r.acceleration / _PX, 9),
                    "turn_acceleration": round(math.degrees(r.turn_acceleration), 9),
                    "friction": round(r.friction / _PX, 9),
                    "turn_friction": round(math.degrees(r.turn_friction), 9),
                }
            agents[name] = agent
        return {
            "kind": self.kind,
            "units": {"length": "px", "angle": "deg", "time": "s"},
            "metres_per_px": METRES_PER_PX,
            "frame": {
                "x_axis": "right",
                "y_axis": "up",
                "rect_origin": "minimum corner (bottom left on screen)",
                "angle": "clockwise on screen from +x; forward is (cos a, -sin a)",
            },
            "width": p.width,
            "height": p.height,
            "obstacles": [
                {
                    "x": o.rect.x,
                    "y": o.rect.y,
                    "width": o.rect.width,
                    "height": o.rect.height,
                    "moving": o.moving,
                }
                for o in p.obstacles
            ],
            "goal": {
                "x": p.goal.rect.x,
                "y": p.goal.rect.y,
                "width": p.goal.rect.width,
                "height": p.goal.rect.height,
                "angle": p.goal.angle,
                "angle_tolerance": p.goal.tolerance,
                "criterion": p.goal.criterion,
            },
            "agents": agents,
            "grid_cell": p.grid_cell,
            "fps": p.fps,
            "control_axes": list(self.control_axes),
            "actions": list(self.actions),
            "substep_s": SUBSTEP_S,
        }

    def snapshot(self) -> JSON:
        return {
            "t": self.time,
            "started": self.started,
            "done": self.done,
            "success": self.done,
            "collisions": self.collisions,
            "collisions_by": dict(self.collisions_by),
            "contact": any(r.contact for r in self.robots.values()),
            **{name: robot.to_json(name == "autonomous") for name, robot in self.robots.items()},
            "obstacles": [
                {"index": i, "x": m.x, "y": m.y, "vx": m.vx, "vy": m.vy}
                for i, m in self.movers.items()
            ],
        }

    def restore(self, snapshot: JSON) -> None:
        missing = [name for name in self.robot_params if name not in snapshot]
        if missing:
            raise ValueError(f"snapshot lacks the robot(s) {', '.join(missing)}")
        self.time = float(snapshot["t"])
        self.started = bool(snapshot["started"])
        self.done = bool(snapshot["done"])
        self.collisions = int(snapshot["collisions"])
        self.collisions_by = {k: int(v) for k, v in dict(snapshot["collisions_by"]).items()}
        self.robots = {
            name: _Robot.from_json(snapshot[name], name == "autonomous")
            for name in self.robot_params
        }
        movers = {int(m["index"]): m for m in snapshot["obstacles"]}
        if set(movers) != set(self.movers):
            raise ValueError("snapshot's moving obstacles differ from the trial's")
        self.movers = {
            i: _Mover(float(m["x"]), float(m["y"]), float(m["vx"]), float(m["vy"]))
            for i, m in sorted(movers.items())
        }
        self._pending = []

    def summary(self) -> JSON:
        main = self.robots.get("human") or self.robots["autonomous"]
        goal_times = [r.goal_t for r in self.robots.values()]
        return {
            "success": self.done,
            "time_s": self.time,
            "path_length": main.path_length,
            "path_length_m": main.path_length * _PX,
            "mode_switches": 0,
            "collisions": self.collisions,
            "collisions_by": dict(self.collisions_by),
            "goal_time_s": max(t for t in goal_times if t is not None) if self.done else None,
            "agents": {
                name: {
                    "at_goal": r.at_goal,
                    "goal_time_s": r.goal_t,
                    "path_length": r.path_length,
                    "collisions": r.collisions,
                }
                for name, r in self.robots.items()
            },
        }

    # -- helpers -----------------------------------------------------------------------------

    def _command(self, command: Command) -> tuple[float, float]:
        for action in command.actions:
            raise ValueError(f"unknown action {action!r}: this world has no actions")
        velocity = command.velocity
        if not velocity:
            return (0.0, 0.0)
        if len(velocity) != len(self.control_axes):
            raise ValueError(
                f"velocity has {len(velocity)} components; expected "
                f"{len(self.control_axes)} (linear, angular) or none"
            )
        values = [float(v) for v in velocity]
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"velocity {velocity!r} is not finite")
        return (max(-1.0, min(1.0, values[0])), max(-1.0, min(1.0, values[1])))

    def _build(self) -> _Live:
        """A pymunk space holding the current state (see "Physics" in the module docstring)."""
        p = self.params
        space = pymunk.Space()
        space.collision_slop = SLOP_PX * _PX
        keys: dict[pymunk.Shape, str] = {}
        static = space.static_body
        shapes: list[pymunk.Shape] = []
        for key, vertices in self._static_boxes:
            wall = pymunk.Poly(static, vertices)
            wall.friction = CONTACT_FRICTION
            keys[wall] = key
            shapes.append(wall)
        movers: dict[int, pymunk.Body] = {}
        bodies_to_add: list[pymunk.Body] = []
        for i, m in self.movers.items():
            rect = p.obstacles[i].rect
            mover = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
            mover.position = ((m.x + 0.5 * rect.width) * _PX, (m.y + 0.5 * rect.height) * _PX)
            box = pymunk.Poly.create_box(mover, (rect.width * _PX, rect.height * _PX))
            box.friction = CONTACT_FRICTION
            keys[box] = f"obstacle:{i}"
            shapes.append(box)
            movers[i] = mover
            bodies_to_add.append(mover)
        bodies: dict[str, pymunk.Body] = {}
        targets: dict[str, list[float]] = {}
        speed: dict[str, float] = {}
        turn: dict[str, float] = {}
        for name, r in self.robot_params.items():
            s = self.robots[name]
            body = pymunk.Body(1.0, math.inf)
            body.position = (s.x * _PX, s.y * _PX)
            body.angle = -math.radians(s.angle)
            body.velocity = (s.vx * _PX, s.vy * _PX)
            body.angular_velocity = -math.radians(s.w)
            target = [s.vx * _PX, s.vy * _PX, -math.radians(s.w)]
            body.velocity_func = _velocity_func(target)
            robot = pymunk.Poly.create_box(body, (r.length_px * _PX, r.breadth_px * _PX))
            robot.friction = 1.0
            keys[robot] = f"agent:{name}"
            shapes.append(robot)
            bodies[name] = body
            bodies_to_add.append(body)
            targets[name] = target
            speed[name] = s.v * _PX
            turn[name] = -math.radians(s.w)
        space.add(*bodies_to_add, *shapes)
        plan_m = None
        aa = self.robots.get("autonomous")
        if aa is not None and aa.plan is not None:
            plan_m = [(x * _PX, y * _PX) for x, y in aa.plan]
        return _Live(space, bodies, keys, movers, targets, speed, turn, plan_m)

    def _substep(self, live: _Live, u: tuple[float, float], h: float, events: list[JSON]) -> None:
        for name, r in self.robot_params.items():
            body = live.bodies[name]
            state = self.robots[name]
            if name == "human":
                u_lin, u_ang = (0.0, 0.0) if state.at_goal else u
            else:
                u_lin, u_ang = self._autonomy(live, h)
            if self.dynamic:
                v = _clamp(
                    _coulomb(live.speed[name] + u_lin * r.acceleration * h, r.friction * h),
                    r.max_speed,
                )
                w = _clamp(
                    _coulomb(
                        live.turn[name] + u_ang * r.turn_acceleration * h, r.turn_friction * h
                    ),
                    r.max_turn,
                )
            else:
                v, w = u_lin * r.max_speed, u_ang * r.max_turn
            live.speed[name], live.turn[name] = v, w
            theta = body.angle
            target = live.targets[name]
            target[0], target[1], target[2] = v * math.cos(theta), v * math.sin(theta), w
        self._hold_movers(live, h)
        before = {name: body.position for name, body in live.bodies.items()}
        live.space.step(h)
        self.time += h
        self._bounce_movers(live)
        for name, body in live.bodies.items():
            state = self.robots[name]
            state.path_length += (body.position - before[name]).length / _PX
            touching = self._touching(live, body)
            if self.dynamic and touching:
                along = body.velocity.dot(pymunk.Vec2d(math.cos(body.angle), math.sin(body.angle)))
                v = live.speed[name]
                live.speed[name] = (
                    0.0 if along * v <= 0 else math.copysign(min(abs(along), abs(v)), v)
                )
            self._count_contacts(name, state, touching, events)
        for name, body in live.bodies.items():
            state = self.robots[name]
            if not state.at_goal and self._at_goal(body, self.robot_params[name]):
                state.at_goal, state.goal_t = True, self.time
                events.append({"kind": "goal", "agent": name, "t": self.time})
        if all(r.at_goal for r in self.robots.values()):
            self.done = True

    def _touching(self, live: _Live, body: pymunk.Body) -> set[str]:
        found: set[str] = set()

        def visit(arbiter: pymunk.Arbiter) -> None:
            a, b = arbiter.shapes
            other = b if a.body is body else a
            key = live.keys.get(other)
            if key is not None:
                found.add(key)

        body.each_arbiter(visit)
        return found

    def _count_contacts(
        self, name: str, state: _Robot, touching: set[str], events: list[JSON]
    ) -> None:
        now = self.time
        for key in sorted(touching):
            if key not in state.contacts:
                state.collisions += 1
                kind, _, what = key.partition(":")
                event: JSON = {"kind": "collision", "agent": name, "t": now}
                if kind == "boundary":
                    event |= {"with": "boundary", "side": what}
                elif kind == "obstacle":
                    event |= {"with": "obstacle", "index": int(what)}
                else:
                    event |= {"with": what}
                # The human-autonomous contact is one collision, reported by the human side.
                if kind != "agent" or name == "human" or "human" not in self.robots:
                    self.collisions += 1
                    self.collisions_by["agent" if kind == "agent" else kind] += 1
                    events.append(event)
            state.contacts[key] = now
        for key in [k for k, t in state.contacts.items() if k not in touching]:
            if now - state.contacts[key] >= CONTACT_RELEASE_S:
                del state.contacts[key]
        state.contact = bool(touching)

    def _at_goal(self, body: pymunk.Body, r: RobotParams) -> bool:
        x, y = body.position
        goal = self._goal_m
        criterion = self.params.goal.criterion
        if criterion == "centre":
            inside = goal.contains((x, y))
        else:
            corners = box_corners(x, y, body.angle, r.length_px * _PX, r.breadth_px * _PX)
            inside = (
                box_inside_rect(corners, goal)
                if criterion == "inside"
                else box_overlaps_rect(corners, goal)
            )
        if not inside or self._goal_theta is None:
            return inside
        return abs(wrap_pi_floor(body.angle - self._goal_theta)) <= self._goal_tolerance

    # -- moving obstacles --------------------------------------------------------------------

    def _hold_movers(self, live: _Live, h: float) -> None:
        """Give each moving obstacle its velocity, or none while its leading faces would push
        into a robot during the next sub-step."""
        for i, body in live.movers.items():
            m = self.movers[i]
            rect = self.params.obstacles[i].rect
            cx, cy = body.position
            x0, y0 = cx - 0.5 * rect.width * _PX, cy - 0.5 * rect.height * _PX
            w, hh = rect.width * _PX, rect.height * _PX
            reach_x, reach_y = (
                abs(m.vx) * _PX * h + SLOP_PX * _PX,
                abs(m.vy) * _PX * h + SLOP_PX * _PX,
            )
            slabs = []
            if m.vx > 0:
                slabs.append(Rect(x0 + w, y0, reach_x, hh))
            elif m.vx < 0:
                slabs.append(Rect(x0 - reach_x, y0, reach_x, hh))
            if m.vy > 0:
                slabs.append(Rect(x0, y0 + hh, w, reach_y))
            elif m.vy < 0:
                slabs.append(Rect(x0, y0 - reach_y, w, reach_y))
            blocked = False
            for name, robot in live.bodies.items():
                r = self.robot_params[name]
                corners = box_corners(
                    robot.position.x,
                    robot.position.y,
                    robot.angle,
                    r.length_px * _PX,
                    r.breadth_px * _PX,
                )
                if any(box_overlaps_rect(corners, slab) for slab in slabs):
                    blocked = True
                    break
            body.velocity = (0.0, 0.0) if blocked else (m.vx * _PX, m.vy * _PX)

    def _bounce_movers(self, live: _Live) -> None:
        """Reflect a moving obstacle that left the world back into it."""
        width, height = self.params.width * _PX, self.params.height * _PX
        for i, body in live.movers.items():
            m = self.movers[i]
            rect = self.params.obstacles[i].rect
            w, hh = rect.width * _PX, rect.height * _PX
            x0, y0 = body.position.x - 0.5 * w, body.position.y - 0.5 * hh
            if x0 < 0.0 and m.vx < 0:
                x0, m.vx = -x0, -m.vx
            elif x0 + w > width and m.vx > 0:
                x0, m.vx = 2.0 * (width - w) - x0, -m.vx
            if y0 < 0.0 and m.vy < 0:
                y0, m.vy = -y0, -m.vy
            elif y0 + hh > height and m.vy > 0:
                y0, m.vy = 2.0 * (height - hh) - y0, -m.vy
            body.position = (x0 + 0.5 * w, y0 + 0.5 * hh)

    def _read_back(self, live: _Live) -> None:
        """Store the tick's end state in snapshot units."""
        for name, body in live.bodies.items():
            s = self.robots[name]
            s.x, s.y = body.position.x / _PX, body.position.y / _PX
            s.angle = wrap_degrees(-math.degrees(body.angle))
            s.vx, s.vy = body.velocity.x / _PX, body.velocity.y / _PX
            # The last speed and turn rate set (the dynamic robot's state; the body cannot
            # be spun by contacts, so its angular velocity is the same).
            s.v = live.speed[name] / _PX
            s.w = -math.degrees(live.turn[name])
        for i, body in live.movers.items():
            m = self.movers[i]
            rect = self.params.obstacles[i].rect
            m.x = body.position.x / _PX - 0.5 * rect.width
            m.y = body.position.y / _PX - 0.5 * rect.height

    # -- autonomous agent --------------------------------------------------------------------

    def _autonomy(self, live: _Live, h: float) -> tuple[float, float]:
        """The autonomous robot's command for one sub-step (normalised, like the human's)."""
        state = self.robots["autonomous"]
        r = self.robot_params["autonomous"]
        body = live.bodies["autonomous"]
        v_des = w_des = 0.0
        if self.started and not state.at_goal and live.plan_m is not None:
            pose = (body.position.x, body.position.y, body.angle)
            v_des, w_des, state.waypoint, arrived = follow_path(
                pose, live.plan_m, state.waypoint, self._follower
            )
            if arrived and self._goal_theta is not None:
                w_des = turn_rate_towards(
                    wrap_pi_floor(self._goal_theta - body.angle), self._follower
                )
        if not self.dynamic:
            u_lin = v_des / r.max_speed if r.max_speed > 0 else 0.0
            u_ang = w_des / r.max_turn if r.max_turn > 0 else 0.0
            return (max(-1.0, min(1.0, u_lin)), max(-1.0, min(1.0, u_ang)))

        def request(desired: float, current: float, accel: float, friction: float) -> float:
            # The acceleration request that reaches ``desired`` after friction, saturated.
            if accel <= 0:
                return 0.0
            need = desired - current + (math.copysign(friction * h, desired) if desired else 0.0)
            return max(-1.0, min(1.0, need / (accel * h)))

        return (
            request(v_des, live.speed["autonomous"], r.acceleration, r.friction),
            request(w_des, live.turn["autonomous"], r.turn_acceleration, r.turn_friction),
        )

    def _obstacle_rects_m(self) -> list[Rect]:
        out = []
        for i, m in self.movers.items():
            rect = self.params.obstacles[i].rect
            out.append(Rect(m.x * _PX, m.y * _PX, rect.width * _PX, rect.height * _PX))
        return out

    def _plan(self, events: list[JSON]) -> None:
        """Plan the autonomous robot's path from where it is (see the module docstring)."""
        assert self._grid is not None
        state = self.robots["autonomous"]
        r = self.robot_params["autonomous"]
        discs: list[tuple[Point, float]] = []
        human = self.robots.get("human")
        if human is not None:
            hr = self.robot_params["human"]
            discs.append(((human.x * _PX, human.y * _PX), (hr.radius_px + r.radius_px) * _PX))
        blocked = self._grid.blocked_with(discs, self._obstacle_rects_m())
        path = plan_path(self._grid, blocked, (state.x * _PX, state.y * _PX), self._goal_m.centre)
        state.plan = None if path is None else [(x / _PX, y / _PX) for x, y in path]
        state.waypoint = 1
        state.replan_at = self.time + REPLAN_INTERVAL_S
        events.append(
            {
                "kind": "plan",
                "agent": "autonomous",
                "ok": path is not None,
                "waypoints": 0 if path is None else len(path),
                "t": self.time,
            }
        )

    def _maybe_replan(self, events: list[JSON]) -> None:
        state = self.robots["autonomous"]
        if not self.started or state.at_goal or self.time < state.replan_at:
            return
        if state.plan is None or self._plan_blocked(state) or self._off_plan(state):
            self._plan(events)

    def _remaining(self, state: _Robot) -> list[Point]:
        assert state.plan is not None
        return [(state.x, state.y), *state.plan[min(state.waypoint, len(state.plan) - 1) :]]

    def _plan_blocked(self, state: _Robot) -> bool:
        rest = self._remaining(state)
        segments = list(itertools.pairwise(rest))
        r = self.robot_params["autonomous"]
        human = self.robots.get("human")
        if human is not None:
            reach = self.robot_params["human"].radius_px + r.radius_px
            if any(point_segment_distance((human.x, human.y), a, b) < reach for a, b in segments):
                return True
        for i, m in self.movers.items():
            rect = replace(self.params.obstacles[i].rect, x=m.x, y=m.y)
            if any(segment_rect_distance(a, b, rect) < r.radius_px for a, b in segments):
                return True
        return False

    def _off_plan(self, state: _Robot) -> bool:
        assert state.plan is not None
        k = min(max(state.waypoint, 1), len(state.plan) - 1)
        a, b = state.plan[k - 1], state.plan[k]
        limit = 0.5 * self.robot_params["autonomous"].radius_px
        return point_segment_distance((state.x, state.y), a, b) > limit


class ContinuousWorldDynamic(ContinuousWorld):
    """``continuous-world-dynamic``: accelerations, Coulomb friction and velocity limits (see
    the module docstring for the model and RemoteHRI's formulas)."""

    kind: ClassVar[str] = "continuous-world-dynamic"
    dynamic: ClassVar[bool] = True

    @classmethod
    def from_spec(cls, spec: TrialSpec | Mapping[str, Any]) -> ContinuousWorldDynamic:
        world = super().from_spec(spec)
        assert isinstance(world, ContinuousWorldDynamic)
        return world
