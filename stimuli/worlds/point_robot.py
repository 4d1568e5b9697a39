"""The mode-switching point robot (x, y, theta) of chapters 4 and 6, in continuous SI units.

The robot is a pose ``(x, y, theta)`` that moves kinematically: during a tick of ``dt``
seconds each axis of the *active* control mode moves by ``v_k * vmax_k * dt`` with the
normalised command ``v_k`` saturated to [-1, 1]; axes outside the mode do not move whatever
the command says ("Motion was restricted only along those dimensions that belong to the
currently active control mode", Sec. 4.4.1). Mode switches are discrete actions
(``mode_next``/``mode_prev``, the modeNext/modePrev of Sec. 3.1.2, with wraparound, and
``mode:<k>`` for direct switching, Sec. 3.1.1), executed by
``stimuli.interfaces.modes.mode_target``.

The algorithms reason over a discretised state s = (q, m) (Sec. 3.1.2): ``pose_to_cell`` and
``cell_centre`` map between the continuous pose and a grid of ``nx x ny x ntheta`` cells
(10 x 10 x 8 by default, Sec. 6.7.1); the mode is already discrete. The simulation itself
never snaps to the grid (Sec. 6.7.1: "the robot positions, velocities, and goal positions were
all continuous valued").

Order inside one tick: motion under the mode active at the start of the tick (the mode the
participant saw when issuing the command), then clipping to the workspace, then the tick's
mode actions, then the waypoint and goal checks, then the time limit. A goal reached in the
tick that also exhausts the time limit counts as success.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np

from stimuli.geometry import wrap_pi
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV, mode_actions, mode_target
from stimuli.shared_control.task import TaskView
from stimuli.worlds.base import JSON, Command, StepResult, World

if TYPE_CHECKING:
    # Imported lazily at run time: the registry in ``stimuli.specs`` imports the worlds, so a
    # module-level import here would make ``import stimuli.worlds.point_robot`` circular.
    from stimuli.specs.point_robot import PointRobotModesSpec

#: The controllable dimensions K (Sec. 3.1.2), in ``Command.velocity`` order; the same tuple
#: as ``stimuli.specs.point_robot.AXES``.
AXES: tuple[str, str, str] = ("x", "y", "theta")

TWO_PI = 2.0 * math.pi
#: Tolerance when comparing the accumulated clock with the time limit (sums of ``dt`` drift).
TIME_EPS = 1e-9


def angle_error(a: float, b: float) -> float:
    """The unsigned angle between headings ``a`` and ``b``, in [0, pi]."""
    return abs(wrap_pi(a - b))


@dataclass(frozen=True)
class Grid:
    """The discretisation of the workspace ``[0, width] x [0, height]`` and of the heading.

    Position cells are half-open, ``[i * w, (i + 1) * w)``, except that the far edge
    (``x == width``) belongs to the last cell. Orientation bins are centred on
    ``k * 2 pi / ntheta`` (so 0, pi/2, pi, -pi/2 are bin centres, as the discrete headings
    {0, -pi/2, pi/2} of Sec. 4.3.1 are for ``ntheta = 4`` or ``8``); bin ``k`` covers
    ``[(k - 1/2) * 2 pi / ntheta, (k + 1/2) * 2 pi / ntheta)`` modulo 2 pi.
    """

    width: float
    height: float
    nx: int = 10
    ny: int = 10
    ntheta: int = 8

    @property
    def cell_width(self) -> float:
        return self.width / self.nx

    @property
    def cell_height(self) -> float:
        return self.height / self.ny

    @property
    def theta_bin(self) -> float:
        return TWO_PI / self.ntheta

    def to_json(self) -> JSON:
        return {
            "nx": self.nx,
            "ny": self.ny,
            "ntheta": self.ntheta,
            "cell_width": self.cell_width,
            "cell_height": self.cell_height,
            "theta_bin": self.theta_bin,
            "theta_centres": [cell_centre((0, 0, k), self)[2] for k in range(self.ntheta)],
        }


class Cell(NamedTuple):
    """Indices of a pose's cell: ``ix`` in [0, nx), ``iy`` in [0, ny), ``itheta`` in [0, ntheta)."""

    ix: int
    iy: int
    itheta: int


class DiscreteState(NamedTuple):
    """The discretised state s = (q, m) (Sec. 3.1.2): the pose's cell and the mode index."""

    ix: int
    iy: int
    itheta: int
    mode: int


def _index(value: float, size: float, n: int) -> int:
    return min(max(math.floor(value / size * n), 0), n - 1)


def pose_to_cell(pose: tuple[float, float, float], grid: Grid) -> Cell:
    """The cell of a continuous pose ``(x, y, theta)``; positions outside are clamped."""
    x, y, theta = pose
    # floor(theta / bin + 1/2) rounds to the nearest bin centre; ties go to the upper bin.
    itheta = math.floor(theta / grid.theta_bin + 0.5) % grid.ntheta
    return Cell(_index(x, grid.width, grid.nx), _index(y, grid.height, grid.ny), itheta)


def cell_centre(cell: tuple[int, int, int], grid: Grid) -> tuple[float, float, float]:
    """The pose at the centre of ``cell``, heading wrapped to (-pi, pi]."""
    ix, iy, itheta = cell
    if not (0 <= ix < grid.nx and 0 <= iy < grid.ny and 0 <= itheta < grid.ntheta):
        raise ValueError(
            f"cell {tuple(cell)} lies outside the {grid.nx}x{grid.ny}x{grid.ntheta} grid"
        )
    return (
        (ix + 0.5) * grid.cell_width,
        (iy + 0.5) * grid.cell_height,
        wrap_pi(itheta * grid.theta_bin),
    )


class PointRobotModes(World):
    """``point-robot-modes``: a 3-DoF point robot teleoperated through control modes.

    ``Command.velocity`` is ``(vx, vy, vtheta)`` normalised to the speed limits
    (``maxLinearSpeed`` for x and y, ``maxAngularSpeed`` for theta; each saturated to [-1, 1]
    separately) or empty for "stop". Actions: ``mode_next``, ``mode_prev`` (wrapping around the
    ordered modes) and ``mode:<k>``; a switch to the mode already active is no transition and
    is neither reported nor counted. Events: ``mode_switch``, ``boundary`` (every tick the
    pose was clipped to the workspace; ``collisions`` counts the contacts, i.e. ticks of
    contact that follow a free tick), ``waypoint``, ``goal`` and ``timeout``.

    Success: the position error to a goal is at most ``positionThreshold`` and the heading
    error at most ``angleThreshold`` (the nearest such goal is reported; with ``targetGoal``
    only that goal counts), after every turn location has been visited in the given order. A
    turn location is visited when the robot is within the position threshold of it (and the
    angle threshold of its ``theta``, if any) while every earlier one has been; reaching one
    out of order does nothing. The trial ends on success or when the time limit is reached
    (success false).
    """

    control_axes: ClassVar[tuple[str, ...]] = AXES
    #: The cyclic mode switches; ``mode:<k>`` (k in ``range(len(modes))``) is accepted too and
    #: listed per world by ``mode_actions``.
    actions: ClassVar[tuple[str, ...]] = (MODE_NEXT, MODE_PREV)

    def __init__(self, spec: PointRobotModesSpec) -> None:
        super().__init__()
        self.spec = spec
        self.grid = Grid(
            spec.workspaceWidth,
            spec.workspaceHeight,
            spec.discretisation.nx,
            spec.discretisation.ny,
            spec.discretisation.ntheta,
        )
        self.mode_axes: tuple[frozenset[int], ...] = tuple(
            frozenset(AXES.index(axis) for axis in mode.axes) for mode in spec.modes
        )
        #: Speed limits of (x, y, theta): m/s, m/s, rad/s.
        self.speed_limits: tuple[float, float, float] = (
            spec.maxLinearSpeed,
            spec.maxLinearSpeed,
            spec.maxAngularSpeed,
        )
        self.reset()

    @classmethod
    def from_spec(cls, spec: PointRobotModesSpec | dict[str, Any]) -> PointRobotModes:
        """Build the world of a trial (a spec model or its JSON)."""
        from stimuli.specs.point_robot import PointRobotModesSpec

        if not isinstance(spec, PointRobotModesSpec):
            spec = PointRobotModesSpec.model_validate(spec)
        return cls(spec)

    # -- state -------------------------------------------------------------------------------

    @property
    def n_modes(self) -> int:
        return len(self.spec.modes)

    @property
    def mode_actions(self) -> tuple[str, ...]:
        """Every mode action this world accepts (whatever the paradigm hint offers)."""
        return mode_actions(self.n_modes)

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)

    def control_mode(self) -> int:
        return self.mode

    def shared_control_view(self) -> Callable[[], TaskView]:
        return self.task_view

    def task_view(self) -> TaskView:
        """The robot and goals for shared control: (x, y) translational, theta rotational."""
        goals = self.spec.goals
        position = self.spec.positionThreshold
        return TaskView(
            control_axes=AXES,
            translational=(0, 1),
            rotational=(2,),
            speed_limits=np.array(self.speed_limits),
            position=np.array([self.x, self.y]),
            orientation=np.array([self.theta]),
            goal_positions=np.array([[g.x, g.y] for g in goals]),
            goal_orientations=np.array([[g.theta] for g in goals]),
            mode_axes=tuple(sorted(self.mode_axes[self.mode])),
            mode=self.mode,
            modes=tuple(tuple(sorted(axes)) for axes in self.mode_axes),
            tolerances=np.array([position / math.sqrt(2.0)] * 2 + [self.spec.angleThreshold]),
            waypoint=self._next_turn(),
        )

    def _next_turn(self) -> tuple[np.ndarray, np.ndarray] | None:
        turns = self.spec.turnLocations
        if self.waypoints_visited >= len(turns):
            return None
        turn = turns[self.waypoints_visited]
        theta = self.theta if turn.theta is None else turn.theta
        return np.array([turn.x, turn.y]), np.array([theta])

    @property
    def discretisation(self) -> JSON:
        """Metadata of ``discrete_state``: grid sizes, cell sizes and provenance."""
        return {
            **self.grid.to_json(),
            "n_modes": self.n_modes,
            "shape": [self.grid.nx, self.grid.ny, self.grid.ntheta, self.n_modes],
            "order": ["ix", "iy", "itheta", "mode"],
            "source": "default 10 x 10 x 8 (x, y, theta) x modes: dissertation Sec. 6.7.1",
        }

    def discrete_state(self) -> DiscreteState:
        """The current state's indices (ix, iy, itheta, mode) in ``discretisation``'s grid."""
        return DiscreteState(*pose_to_cell(self.pose, self.grid), self.mode)

    def reset(self, seed: int | None = None) -> JSON:
        self.rng = np.random.default_rng(seed)
        spec = self.spec
        if spec.start is not None:
            self.x, self.y, self.theta = spec.start.x, spec.start.y, wrap_pi(spec.start.theta)
        else:
            self.x, self.y, self.theta = self._random_start()
        if spec.initialMode is not None:
            self.mode = spec.initialMode
        else:
            self.mode = int(self.rng.integers(self.n_modes))
        self.time = 0.0
        self.steps = 0
        self.mode_switches = 0
        self.waypoints_visited = 0
        self.path_length = 0.0
        self.rotation = 0.0
        self.collisions = 0
        self.boundary_ticks = 0
        self.in_contact = False
        self.done = False
        self.success = False
        self.goal: int | None = None
        return self.snapshot()

    def _random_start(self) -> tuple[float, float, float]:
        """A uniform pose outside every goal's position threshold (rejection sampling)."""
        spec = self.spec
        for _ in range(1000):
            x = float(self.rng.uniform(0.0, spec.workspaceWidth))
            y = float(self.rng.uniform(0.0, spec.workspaceHeight))
            if all(math.hypot(x - g.x, y - g.y) > spec.positionThreshold for g in spec.goals):
                return x, y, wrap_pi(float(self.rng.uniform(-math.pi, math.pi)))
        raise ValueError("the goals' thresholds leave no room for a random start pose")

    # -- dynamics ----------------------------------------------------------------------------

    def step(self, command: Command, dt: float) -> StepResult:
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, not {dt!r}")
        if self.done:
            return StepResult([], True, self.success)
        # Validate the whole command before changing anything.
        velocity = self._velocity(command)
        switches = self._mode_switches(command.actions)
        events: list[JSON] = []

        # Motion: only the axes of the active mode (Sec. 4.4.1), saturated to the limits.
        delta = [0.0, 0.0, 0.0]
        for k in range(len(AXES)) if command.all_axes else self.mode_axes[self.mode]:
            delta[k] = min(max(velocity[k], -1.0), 1.0) * self.speed_limits[k] * dt
        x, y = self.x + delta[0], self.y + delta[1]
        cx = min(max(x, 0.0), self.spec.workspaceWidth)
        cy = min(max(y, 0.0), self.spec.workspaceHeight)
        self.path_length += math.hypot(cx - self.x, cy - self.y)
        self.rotation += abs(delta[2])
        self.x, self.y = cx, cy
        self.theta = wrap_pi(self.theta + delta[2])
        clipped = [axis for axis, a, b in (("x", x, cx), ("y", y, cy)) if a != b]
        if clipped:
            events.append({"kind": "boundary", "axes": clipped, "x": cx, "y": cy})
            self.boundary_ticks += 1
            if not self.in_contact:
                self.collisions += 1
        self.in_contact = bool(clipped)

        for action, before, after in switches:
            events.append({"kind": "mode_switch", "action": action, "from": before, "to": after})
            self.mode = after
            self.mode_switches += 1

        self.time += dt
        self.steps += 1
        turns = self.spec.turnLocations
        while self.waypoints_visited < len(turns):
            turn = turns[self.waypoints_visited]
            if not self._at(turn.x, turn.y, turn.theta):
                break
            events.append({"kind": "waypoint", "index": self.waypoints_visited, "name": turn.name})
            self.waypoints_visited += 1
        if self.waypoints_visited == len(turns):
            goal = self._goal_reached()
            if goal is not None:
                self.done, self.success, self.goal = True, True, goal
                events.append({"kind": "goal", "goal": goal, "name": self.spec.goals[goal].name})
        limit = self.spec.timeLimit
        if not self.done and limit is not None and self.time >= limit - TIME_EPS:
            self.done = True
            events.append({"kind": "timeout", "time_limit": limit})
        return StepResult(events, self.done, self.success)

    def _velocity(self, command: Command) -> tuple[float, ...]:
        if not command.velocity:
            return (0.0, 0.0, 0.0)
        if len(command.velocity) != len(AXES):
            raise ValueError(
                f"velocity has {len(command.velocity)} components; expected {len(AXES)} "
                f"({', '.join(AXES)}) or none"
            )
        if not all(math.isfinite(v) for v in command.velocity):
            raise ValueError(f"velocity {command.velocity!r} is not finite")
        return tuple(float(v) for v in command.velocity)

    def _mode_switches(self, actions: tuple[str, ...]) -> list[tuple[str, int, int]]:
        """The transitions ``(action, from, to)`` of a tick's actions, applied in order;
        an action that leaves the mode unchanged is no transition."""
        switches: list[tuple[str, int, int]] = []
        mode = self.mode
        for action in actions:
            try:
                target = mode_target(mode, action, self.n_modes)
            except ValueError:
                expected = ", ".join(self.mode_actions)
                raise ValueError(f"unknown action {action!r}; expected one of {expected}") from None
            if target != mode:
                switches.append((action, mode, target))
                mode = target
        return switches

    def _at(self, x: float, y: float, theta: float | None) -> bool:
        if math.hypot(self.x - x, self.y - y) > self.spec.positionThreshold:
            return False
        return theta is None or angle_error(self.theta, theta) <= self.spec.angleThreshold

    def _goal_reached(self) -> int | None:
        """The nearest goal within both thresholds (only ``targetGoal`` if set), or None."""
        spec = self.spec
        candidates = range(len(spec.goals)) if spec.targetGoal is None else (spec.targetGoal,)
        reached = [
            (math.hypot(self.x - spec.goals[i].x, self.y - spec.goals[i].y), i)
            for i in candidates
            if self._at(spec.goals[i].x, spec.goals[i].y, spec.goals[i].theta)
        ]
        return min(reached)[1] if reached else None

    # -- JSON --------------------------------------------------------------------------------

    def scene(self) -> JSON:
        spec = self.spec
        return {
            "workspace": {"width": spec.workspaceWidth, "height": spec.workspaceHeight},
            "goals": [
                {"x": g.x, "y": g.y, "theta": wrap_pi(g.theta), "name": g.name} for g in spec.goals
            ],
            "target_goal": spec.targetGoal,
            "position_threshold": spec.positionThreshold,
            "angle_threshold": spec.angleThreshold,
            "time_limit": spec.timeLimit,
            "control_axes": list(self.control_axes),
            "speed_limits": {
                "x": spec.maxLinearSpeed,
                "y": spec.maxLinearSpeed,
                "theta": spec.maxAngularSpeed,
            },
            "modes": [{"name": m.label, "axes": list(m.axes)} for m in spec.modes],
            "mode_switching": spec.modeSwitching,
            "mode_actions": list(spec.mode_actions()),
            "turn_locations": [
                {
                    "x": t.x,
                    "y": t.y,
                    "theta": None if t.theta is None else wrap_pi(t.theta),
                    "name": t.name,
                }
                for t in spec.turnLocations
            ],
            "discretisation": self.discretisation,
        }

    def snapshot(self) -> JSON:
        return {
            "time": self.time,
            "steps": self.steps,
            "pose": {"x": self.x, "y": self.y, "theta": self.theta},
            "mode": self.mode,
            "mode_switches": self.mode_switches,
            "waypoints_visited": self.waypoints_visited,
            "discrete": list(self.discrete_state()),
            "path_length": self.path_length,
            "rotation": self.rotation,
            "collisions": self.collisions,
            "boundary_ticks": self.boundary_ticks,
            "in_contact": self.in_contact,
            "done": self.done,
            "success": self.success,
            "goal": self.goal,
        }

    def restore(self, snapshot: JSON) -> None:
        """Put back a ``snapshot`` (``discrete`` is derived from the pose and not read)."""
        try:
            pose = snapshot["pose"]
            x, y, theta = float(pose["x"]), float(pose["y"]), float(pose["theta"])
            time, steps = float(snapshot["time"]), int(snapshot["steps"])
            mode, switches = int(snapshot["mode"]), int(snapshot["mode_switches"])
            waypoints = int(snapshot["waypoints_visited"])
            path_length, rotation = float(snapshot["path_length"]), float(snapshot["rotation"])
            collisions, boundary_ticks = (
                int(snapshot["collisions"]),
                int(snapshot["boundary_ticks"]),
            )
            in_contact, done = bool(snapshot["in_contact"]), bool(snapshot["done"])
            success, goal = bool(snapshot["success"]), snapshot["goal"]
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"not a point-robot-modes snapshot: {error!r}") from error
        if not all(map(math.isfinite, (x, y, theta, time, path_length, rotation))):
            raise ValueError("snapshot holds a non-finite number")
        if not (0 <= mode < self.n_modes):
            raise ValueError(f"snapshot mode {mode} does not name one of the {self.n_modes} modes")
        if not (0 <= waypoints <= len(self.spec.turnLocations)):
            raise ValueError(f"snapshot has {waypoints} turn locations visited")
        if goal is not None and not (isinstance(goal, int) and 0 <= goal < len(self.spec.goals)):
            raise ValueError(f"snapshot goal {goal!r} does not name a goal")
        self.x, self.y, self.theta = x, y, theta
        self.time, self.steps = time, steps
        self.mode, self.mode_switches, self.waypoints_visited = mode, switches, waypoints
        self.path_length, self.rotation = path_length, rotation
        self.collisions, self.boundary_ticks, self.in_contact = (
            collisions,
            boundary_ticks,
            in_contact,
        )
        self.done, self.success, self.goal = done, success, goal

    def summary(self) -> JSON:
        goal = self.goal
        return {
            "success": self.success,
            "time_s": self.time,
            "path_length": self.path_length,
            "rotation": self.rotation,
            "mode_switches": self.mode_switches,
            "collisions": self.collisions,
            "boundary_ticks": self.boundary_ticks,
            "goal": goal,
            "goal_name": None if goal is None else self.spec.goals[goal].name,
            "waypoints_visited": self.waypoints_visited,
            "timed_out": self.done and not self.success,
            "final_pose": {"x": self.x, "y": self.y, "theta": self.theta},
            "steps": self.steps,
        }
