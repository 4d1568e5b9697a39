"""RemoteHRI's discrete grid worlds, simulated on the server under a continuous loop.

Three worlds, one per ``stimulusType``:

``GridWorld`` (``grid-world``)
    A human agent and/or an autonomous agent on a ``width`` x ``height`` grid of cells,
    static and moving obstacles, one goal cell.
``GridWorldModes`` (``grid-world-modes``)
    The human's moves are restricted to the current control mode of ``numModes`` modes.
``GridWorldSE2Modes`` (``grid-world-se2-modes``)
    The human's pose is a cell plus a heading in steps of ``heading_step_deg``; modes over
    x, y and rotation; the goal needs the goal angle too.

Coordinates are RemoteHRI's: cell ``(x, y)``, ``(0, 0)`` at the top left, ``x`` to the right,
``y`` down, so ``"up"`` is ``y - 1``. Headings are degrees in ``[0, 360)``, clockwise on the
screen (CSS ``rotate``, as RemoteHRI drew them): ``"rotate_cw"`` adds one step.

Time. The live loop calls ``step(command, dt)`` at its own rate. The human moves only on the
discrete actions of a command (``"up"``, ``"down"``, ``"left"``, ``"right"``, ``"rotate_cw"``,
``"rotate_ccw"``, ``"mode_next"``, ``"mode_prev"``, ``"mode:<k>"``), one cell per action,
never on held velocity (``control_axes`` is empty). Obstacles and the autonomous agent run
on their own clock: ``dt`` accumulates and each full ``tickTime`` (ms; ``DEFAULT_TICK_MS``,
RemoteHRI's 600 ms, when missing) is one world tick. Within a step the human's actions are
applied first (they answer the state the participant saw), then the ticks that fell due.

One world tick, in this order:

1. The autonomous agent (once started, see below) takes one step of an A* plan
   (``stimuli.worlds.planning``: 4-connected, Manhattan heuristic, RemoteHRI's planner),
   re-planned every tick against the current obstacles. The human's cell is avoided unless
   it is the goal (both may share the goal). Where the human walls the agent off, the agent
   plans as if the human were absent and walks up to them, waiting next to them (RemoteHRI
   waited where it stood). A goal under an obstacle is not entered (RemoteHRI cleared the
   goal cell in its planning grid, so its agent could walk into such an obstacle).
2. Moving obstacles advance, in the order of the trial's ``obstacles`` list, to
   ``((x + deltaX) mod width, (y + deltaY) mod height)``: any delta (large, negative,
   zero) wraps; RemoteHRI wrapped only a step of one and left the grid otherwise. An obstacle
   whose next cell holds a robot stays put, unless that robot is on the goal cell
   (RemoteHRI's rule). The check uses the agent's position after step 1 (RemoteHRI checked
   the position before the agent's move, so an obstacle could land on the agent).
   Obstacles may overlap each other. An obstacle whose delta is a multiple of the grid size
   never moves and is reported as static.

The autonomous agent starts on the first human action (RemoteHRI: the first key press);
``"pause"`` toggles its motion (RemoteHRI toggled on every key in agent-only trials, so a
second key stalled the trial; here only ``"pause"`` does). Obstacles move from time zero.

Blocked human moves change nothing and produce a ``"blocked"`` event whose ``reason`` is
``"wall"`` (off the grid), ``"obstacle"``, ``"agent"`` (the autonomous agent's cell, unless
that agent is on the goal: RemoteHRI let the human join it there) or ``"mode"`` (the move is
not in the current control mode). Blocked autonomous steps and obstacle moves produce
``"blocked"`` events too, with ``who`` set to ``"autonomous"`` or ``"obstacle"``.

Winning (RemoteHRI's rule): with only a human, the human on the goal; with only an autonomous
agent, the agent on the goal; with both, both on the goal at the same time. In the SE(2)
world "on the goal" also means the heading equals ``goalAngle`` (modulo 360). The first
winning state produces a ``"goal"`` event and ``done=True, success=True``; later steps do
nothing. There is no failure: time limits are the caller's.

Units. A cell is ``cell_size_m`` metres (``CELL_SIZE_M`` = 1 m by default: about a powered
wheelchair's footprint plus clearance), so ``summary()["path_length"]`` is in metres and
``path_length_cells`` in cells. Rotations do not add to the path length.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Any, ClassVar, Self

import numpy as np

from stimuli.interfaces.modes import (
    NoSuchModeError,
    direct_action,
    is_mode_action,
    mode_actions,
    mode_target,
)
from stimuli.specs.active import (
    GridCell,
    GridWorldModesSpec,
    GridWorldSE2ModesSpec,
    GridWorldSpec,
)
from stimuli.worlds.base import JSON, Command, StepResult, World
from stimuli.worlds.planning import GRID_MOVES, Budget, Cell, astar, manhattan

#: RemoteHRI's tick (ms) in every one of its grid experiment files; used when ``tickTime`` is missing.
DEFAULT_TICK_MS = 600.0
#: Metres per cell for ``path_length``.
CELL_SIZE_M = 1.0
#: At most this many world ticks per ``step``; a longer ``dt`` drops the rest (a stalled loop
#: must not replay minutes of motion in one call, and a tick's cost stays bounded). At the
#: shortest ``tickTime`` (100 ms) none is dropped from a step of up to a second (the live
#: loop's are at most 0.1 s).
MAX_TICKS_PER_STEP = 10
#: The most states one search of the autonomous agent expands (15-40 us each); a plan that
#: needs more counts as none for that tick (the agent waits). The largest real grid with an
#: agent (8 x 8) needs a few dozen.
MAX_AGENT_EXPANSIONS = 2000
#: The most states all searches of one ``step`` expand together (its world ticks may each
#: search twice); beyond it the agent waits until the next step.
MAX_STEP_EXPANSIONS = 4000
#: Two headings (degrees) closer than this are equal.
ANGLE_TOLERANCE_DEG = 1e-6
#: RemoteHRI's spec allows at most 10 modes; one ``"mode:<k>"`` action each.
MAX_MODES = 10

_EPS = 1e-9
_MOVES: dict[str, tuple[int, int]] = {name: (dx, dy) for name, dx, dy in GRID_MOVES}
_MOVE_AXIS: dict[str, str] = {"left": "x", "right": "x", "up": "y", "down": "y"}
_ROTATIONS: dict[str, int] = {"rotate_cw": 1, "rotate_ccw": -1}
_COLLISION_REASONS = ("wall", "obstacle", "agent")


@dataclass(frozen=True)
class GridPose:
    """A robot's cell and heading (degrees; only the SE(2) world uses it)."""

    x: int
    y: int
    angle: float = 0.0

    @property
    def cell(self) -> Cell:
        return (self.x, self.y)

    def to_json(self, with_angle: bool) -> JSON:
        out: JSON = {"x": self.x, "y": self.y}
        if with_angle:
            out["angle"] = self.angle
        return out


@dataclass(frozen=True)
class Obstacle:
    """An obstacle's starting cell and its displacement per world tick (cells)."""

    x: int
    y: int
    dx: int = 0
    dy: int = 0


def normalize_angle(angle: float) -> float:
    """``angle`` in degrees mapped to ``[0, 360)``, rounded to 1e-9 so lattice headings hash."""
    return round(float(angle) % 360.0, 9) % 360.0


def angle_distance(a: float, b: float) -> float:
    """The smallest rotation (degrees, in ``[0, 180]``) between headings ``a`` and ``b``."""
    return abs((a - b + 180.0) % 360.0 - 180.0)


def partition_modes(dims: Sequence[str], num_modes: int) -> tuple[tuple[str, ...], ...]:
    """The control dimensions each mode (1-based, in order) moves.

    With ``num_modes`` at most the number of dimensions, the dimensions are split in order
    into contiguous groups, the first groups one larger when it does not divide: for
    ``(x, y)`` 1 mode moves both and 2 modes are RemoteHRI's x / y; for ``(x, y, theta)``
    1 mode moves all, 2 modes are translation / rotation, 3 are RemoteHRI's x / y / theta.
    Further modes repeat the dimensions cyclically, one each (mode ``k`` moves
    ``dims[(k - 1) % len(dims)]``), so every mode moves something.
    """
    if num_modes < 1:
        raise ValueError(f"num_modes must be at least 1, not {num_modes}")
    n = len(dims)
    if num_modes > n:
        return tuple((dims[k % n],) for k in range(num_modes))
    size, extra = divmod(n, num_modes)
    groups: list[tuple[str, ...]] = []
    start = 0
    for k in range(num_modes):
        stop = start + size + (1 if k < extra else 0)
        groups.append(tuple(dims[start:stop]))
        start = stop
    return tuple(groups)


def _pose(cell: GridCell | None) -> GridPose | None:
    if cell is None:
        return None
    return GridPose(cell.x, cell.y, 0.0 if cell.angle is None else float(cell.angle))


@dataclass(frozen=True)
class _PlanState:
    """A node of the human's planning graph: pose and control mode."""

    x: int
    y: int
    angle: float
    mode: int


class GridWorld(World):
    """RemoteHRI's ``grid-world``: discrete moves, moving obstacles, an A* autonomous agent.

    The rules are in the module docstring. ``scene()`` keys: ``stimulus_type``, ``width``,
    ``height``, ``goal`` (``{x, y}``, plus ``angle`` in SE(2)), ``obstacles`` (static cells
    ``[x, y]``), ``moving_obstacles`` (``{dx, dy}`` per moving obstacle, in the order of the
    snapshot's cells), ``gridlines``, ``tick_s``, ``cell_size_m``, ``has_human``,
    ``has_agent``; the mode worlds add ``num_modes`` and ``modes`` (the dimensions each mode
    moves), the SE(2) world ``heading_step_deg``.

    ``snapshot()`` keys: ``time``, ``clock`` (seconds into the current tick), ``ticks``,
    ``human`` and ``agent`` (``{x, y}`` plus ``angle`` in SE(2), or ``None``),
    ``moving_obstacles`` (cells), ``moves`` (the human's successful moves and turns),
    ``path_length_cells``, ``agent_moves``, ``blocked`` (the human's blocked moves by
    reason), ``agent_waits``, ``started``, ``paused``, ``done``, ``success``, ``done_time``;
    the mode worlds add ``mode`` and ``mode_switches``, the SE(2) world ``rotations``.
    """

    stimulus_type: ClassVar[str] = "grid-world"
    control_axes: ClassVar[tuple[str, ...]] = ()
    actions: ClassVar[tuple[str, ...]] = ("up", "down", "left", "right", "pause")
    #: The control dimensions of the human's pose.
    dims: ClassVar[tuple[str, ...]] = ("x", "y")

    # Overridden per instance by the subclasses before ``GridWorld.__init__`` runs.
    num_modes: int = 1
    initial_mode: int = 1
    goal_angle: float | None = None
    heading_step_deg: float | None = None

    def __init__(
        self,
        width: int,
        height: int,
        goal: Cell,
        *,
        obstacles: Iterable[Obstacle] = (),
        human: GridPose | None = None,
        agent: GridPose | None = None,
        tick_ms: float | None = None,
        gridlines: bool = True,
        cell_size_m: float = CELL_SIZE_M,
    ) -> None:
        super().__init__()
        if width < 1 or height < 1:
            raise ValueError(f"the grid must be at least 1 x 1, not {width} x {height}")
        if human is None and agent is None:
            raise ValueError("a grid world needs a human agent, an autonomous agent or both")
        if tick_ms is not None and not (math.isfinite(tick_ms) and tick_ms > 0):
            raise ValueError(f"tick_ms must be a positive number of milliseconds, not {tick_ms}")
        if not (math.isfinite(cell_size_m) and cell_size_m > 0):
            raise ValueError(f"cell_size_m must be positive, not {cell_size_m}")
        self.width = int(width)
        self.height = int(height)
        self.goal: Cell = (int(goal[0]), int(goal[1]))
        self._check_inside("the goal", self.goal)
        # Obstacles outside the grid are wrapped onto it, like their motion.
        self.obstacles: tuple[Obstacle, ...] = tuple(
            Obstacle(o.x % self.width, o.y % self.height, int(o.dx), int(o.dy)) for o in obstacles
        )
        self.human_start = self._start_pose("the human agent", human)
        self.agent_start = self._start_pose("the autonomous agent", agent)
        self.tick_ms = DEFAULT_TICK_MS if tick_ms is None else float(tick_ms)
        self.tick_s = self.tick_ms / 1000.0
        self.gridlines = bool(gridlines)
        self.cell_size_m = float(cell_size_m)
        self.modes = partition_modes(self.dims, self.num_modes)
        self._moving: tuple[int, ...] = tuple(
            i
            for i, o in enumerate(self.obstacles)
            if (o.dx % self.width, o.dy % self.height) != (0, 0)
        )
        self._static_cells: tuple[Cell, ...] = tuple(
            (o.x, o.y) for i, o in enumerate(self.obstacles) if i not in self._moving
        )
        self._shortest = self._initial_shortest_path()
        self.reset()

    # -- construction --------------------------------------------------------------------

    @classmethod
    def from_spec(cls, spec: GridWorldSpec) -> Self:
        """The world of a validated trial spec (RemoteHRI's keys; see ``stimuli.specs.active``)."""
        return cls(**cls._spec_kwargs(spec))

    @classmethod
    def _spec_kwargs(cls, spec: GridWorldSpec) -> dict[str, Any]:
        return {
            "width": spec.width,
            "height": spec.height,
            "goal": (spec.goalLocationX, spec.goalLocationY),
            "obstacles": [
                Obstacle(o.locationX, o.locationY, o.deltaX, o.deltaY) for o in spec.obstacles
            ],
            "human": _pose(spec.humanAgent),
            "agent": _pose(spec.autonomousAgent),
            "tick_ms": spec.tickTime,
            "gridlines": spec.visualizeGridLines,
        }

    def _check_inside(self, name: str, cell: Cell) -> None:
        if not self._inside(cell):
            raise ValueError(f"{name} {cell} lies outside the {self.width} x {self.height} grid")

    def _start_pose(self, name: str, pose: GridPose | None) -> GridPose | None:
        if pose is None:
            return None
        self._check_inside(name, pose.cell)
        angle = normalize_angle(pose.angle) if self.is_se2 else 0.0
        return GridPose(int(pose.x), int(pose.y), angle)

    # -- properties ----------------------------------------------------------------------

    @property
    def is_se2(self) -> bool:
        """Whether poses carry a heading that the goal checks."""
        return self.goal_angle is not None

    @property
    def has_modes(self) -> bool:
        return False

    @property
    def human(self) -> GridPose | None:
        return self._human

    @property
    def agent(self) -> GridPose | None:
        return self._agent

    @property
    def mode(self) -> int:
        return self._mode

    def control_mode(self) -> int:
        return self._mode

    @property
    def done(self) -> bool:
        return self._done

    @property
    def static_cells(self) -> tuple[Cell, ...]:
        """The cells of the obstacles that never move (a delta that is a multiple of the grid
        size counts as none)."""
        return self._static_cells

    def obstacle_cells(self) -> list[Cell]:
        """Where every obstacle is now, in the trial's order."""
        return list(self._cells)

    # -- World ---------------------------------------------------------------------------

    def reset(self, seed: int | None = None) -> JSON:
        """Back to the trial's start. The grid worlds draw no random numbers; the seed is kept
        for the contract (``self.rng``)."""
        self.rng = np.random.default_rng(seed)
        self.time = 0.0
        self._clock = 0.0
        self._ticks = 0
        self._human: GridPose | None = self.human_start
        self._agent: GridPose | None = self.agent_start
        self._cells: list[Cell] = [(o.x, o.y) for o in self.obstacles]
        self._mode = min(max(int(self.initial_mode), 1), self.num_modes)
        self._moves = 0
        self._path_cells = 0
        self._rotations = 0
        self._agent_moves = 0
        self._agent_waits = 0
        self._mode_switches = 0
        self._blocked: dict[str, int] = {}
        self._started = False
        self._paused = False
        self._done = False
        self._success = False
        self._done_time: float | None = None
        # The last failed search of each kind (avoiding the human or not), by what it saw.
        self._failed_plans: dict[bool, tuple[object, ...]] = {}
        # The expansions left to the searches of the current step (None outside a step).
        self._budget: Budget | None = None
        return self.snapshot()

    def step(self, command: Command, dt: float) -> StepResult:
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"dt must be a finite number of seconds >= 0, not {dt}")
        if self._done:
            return StepResult(done=True, success=self._success)
        self._budget = Budget(MAX_STEP_EXPANSIONS)
        try:
            return self._advance(command, dt)
        finally:
            self._budget = None

    def _advance(self, command: Command, dt: float) -> StepResult:
        """``step`` once ``dt`` is checked: the human's actions, then the ticks that fell due."""
        events: list[JSON] = []
        self.time += dt
        if self._check_goal(events):  # a trial that starts won ends on its first step
            return StepResult(events, True, True)
        for action in command.actions:
            self._human_action(action, events)
            if self._check_goal(events):
                return StepResult(events, True, True)
        self._clock += dt
        due = int((self._clock + _EPS) // self.tick_s)
        if due:
            self._clock = max(0.0, self._clock - due * self.tick_s)
            for _ in range(min(due, MAX_TICKS_PER_STEP)):
                self._tick(events)
                if self._check_goal(events):
                    break
        return StepResult(events, self._done, self._success)

    def scene(self) -> JSON:
        goal: JSON = {"x": self.goal[0], "y": self.goal[1]}
        if self.goal_angle is not None:
            goal["angle"] = self.goal_angle
        out: JSON = {
            "stimulus_type": self.stimulus_type,
            "width": self.width,
            "height": self.height,
            "goal": goal,
            "obstacles": [list(c) for c in self._static_cells],
            "moving_obstacles": [
                {"dx": self.obstacles[i].dx, "dy": self.obstacles[i].dy} for i in self._moving
            ],
            "gridlines": self.gridlines,
            "tick_s": self.tick_s,
            "cell_size_m": self.cell_size_m,
            "has_human": self.human_start is not None,
            "has_agent": self.agent_start is not None,
        }
        if self.has_modes:
            out["num_modes"] = self.num_modes
            out["modes"] = [list(m) for m in self.modes]
        if self.heading_step_deg is not None:
            out["heading_step_deg"] = self.heading_step_deg
        return out

    def snapshot(self) -> JSON:
        se2 = self.is_se2
        out: JSON = {
            "time": self.time,
            "clock": self._clock,
            "ticks": self._ticks,
            "human": None if self._human is None else self._human.to_json(se2),
            "agent": None if self._agent is None else self._agent.to_json(se2),
            "moving_obstacles": [list(self._cells[i]) for i in self._moving],
            "moves": self._moves,
            "path_length_cells": self._path_cells,
            "agent_moves": self._agent_moves,
            "blocked": dict(self._blocked),
            "agent_waits": self._agent_waits,
            "started": self._started,
            "paused": self._paused,
            "done": self._done,
            "success": self._success,
            "done_time": self._done_time,
        }
        if self.has_modes:
            out["mode"] = self._mode
            out["mode_switches"] = self._mode_switches
        if se2:
            out["rotations"] = self._rotations
        return out

    def restore(self, snapshot: JSON) -> None:
        """The state ``snapshot`` describes (exactly: ``restore(snapshot())`` changes nothing)."""

        def pose(data: Any) -> GridPose | None:
            if data is None:
                return None
            return GridPose(int(data["x"]), int(data["y"]), float(data.get("angle", 0.0)))

        moving = snapshot["moving_obstacles"]
        if len(moving) != len(self._moving):
            raise ValueError(
                f"the snapshot has {len(moving)} moving obstacles, this world {len(self._moving)}"
            )
        self.time = float(snapshot["time"])
        self._clock = float(snapshot["clock"])
        self._ticks = int(snapshot["ticks"])
        self._human = pose(snapshot["human"])
        self._agent = pose(snapshot["agent"])
        self._cells = [(o.x, o.y) for o in self.obstacles]
        for i, cell in zip(self._moving, moving, strict=True):
            self._cells[i] = (int(cell[0]), int(cell[1]))
        self._moves = int(snapshot["moves"])
        self._path_cells = int(snapshot["path_length_cells"])
        self._agent_moves = int(snapshot["agent_moves"])
        self._blocked = {str(k): int(v) for k, v in snapshot["blocked"].items()}
        self._agent_waits = int(snapshot["agent_waits"])
        self._started = bool(snapshot["started"])
        self._paused = bool(snapshot["paused"])
        self._done = bool(snapshot["done"])
        self._success = bool(snapshot["success"])
        done_time = snapshot["done_time"]
        self._done_time = None if done_time is None else float(done_time)
        self._mode = int(snapshot.get("mode", self._mode))
        self._mode_switches = int(snapshot.get("mode_switches", 0))
        self._rotations = int(snapshot.get("rotations", 0))

    def summary(self) -> JSON:
        """``success``, ``done``, ``time_s`` (at the goal, or now), ``path_length`` (m) and
        ``path_length_cells`` of the human, ``moves``, ``rotations``, ``mode_switches``,
        ``collisions`` (blocked by wall, obstacle or agent), ``blocked`` (by reason),
        ``agent_path_length`` (m), ``agent_path_length_cells``, ``agent_waits``, ``ticks``,
        ``human_at_goal``, ``agent_at_goal``, ``shortest_path_cells`` (the human's A* path
        among the starting obstacles, ignoring the agent; ``None`` if none) and
        ``cell_size_m``."""
        return {
            "success": self._success,
            "done": self._done,
            "time_s": self.time if self._done_time is None else self._done_time,
            "path_length": self._path_cells * self.cell_size_m,
            "path_length_cells": self._path_cells,
            "moves": self._moves,
            "rotations": self._rotations,
            "mode_switches": self._mode_switches,
            "collisions": sum(self._blocked.get(r, 0) for r in _COLLISION_REASONS),
            "blocked": dict(self._blocked),
            "agent_path_length": self._agent_moves * self.cell_size_m,
            "agent_path_length_cells": self._agent_moves,
            "agent_waits": self._agent_waits,
            "ticks": self._ticks,
            "human_at_goal": self._at_goal(self._human),
            "agent_at_goal": self._at_goal(self._agent),
            "shortest_path_cells": self._shortest,
            "cell_size_m": self.cell_size_m,
        }

    # -- rules ---------------------------------------------------------------------------

    def _inside(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.width and 0 <= cell[1] < self.height

    def _at_goal(self, pose: GridPose | None) -> bool:
        if pose is None or pose.cell != self.goal:
            return False
        return self.goal_angle is None or (
            angle_distance(pose.angle, self.goal_angle) <= ANGLE_TOLERANCE_DEG
        )

    def _blocks(self, pose: GridPose | None, cell: Cell) -> bool:
        """Whether robot ``pose`` keeps others out of ``cell``: it is there, off the goal cell."""
        return pose is not None and pose.cell == cell and cell != self.goal

    def _check_goal(self, events: list[JSON]) -> bool:
        """Whether the trial is won now (RemoteHRI's rule); the first time, a ``goal`` event."""
        human_at = self._at_goal(self._human)
        agent_at = self._at_goal(self._agent)
        if self._human is not None and self._agent is not None:
            won = human_at and agent_at
        elif self._human is not None:
            won = human_at
        else:
            won = agent_at
        if won and not self._done:
            self._done = True
            self._success = True
            self._done_time = self.time
            who = [name for name, at in (("human", human_at), ("autonomous", agent_at)) if at]
            events.append({"kind": "goal", "who": who, "time": self.time})
        return won

    def _human_action(self, action: str, events: list[JSON]) -> None:
        if action == "pause":
            if self._agent is None:
                events.append(_ignored(action, "no_agent"))
            else:
                self._paused = not self._paused
                events.append({"kind": "pause", "paused": self._paused})
            return
        self._started = True  # RemoteHRI: the autonomous agent starts on the first key
        if action in _MOVES:
            self._human_move(action, events)
        elif action in _ROTATIONS and self.is_se2:
            self._human_rotate(action, _ROTATIONS[action], events)
        elif self.has_modes and is_mode_action(action):
            self._switch_mode(action, events)
        else:
            events.append(_ignored(action, "unknown_action"))

    def _block(self, action: str, reason: str, target: Cell | None, events: list[JSON]) -> None:
        assert self._human is not None
        self._blocked[reason] = self._blocked.get(reason, 0) + 1
        event: JSON = {
            "kind": "blocked",
            "who": "human",
            "action": action,
            "reason": reason,
            "cell": list(self._human.cell),
        }
        if target is not None:
            event["target"] = list(target)
        if reason == "mode":
            event["mode"] = self._mode
        events.append(event)

    def _human_move(self, action: str, events: list[JSON]) -> None:
        human = self._human
        if human is None:
            events.append(_ignored(action, "no_human"))
            return
        allowed = self.modes[self._mode - 1]
        if _MOVE_AXIS[action] not in allowed:
            if "theta" in allowed and action in ("left", "right"):
                # RemoteHRI's SE(2) world: left/right turn the robot in the rotation mode.
                self._human_rotate(action, -1 if action == "left" else 1, events)
            else:
                self._block(action, "mode", None, events)
            return
        dx, dy = _MOVES[action]
        target = (human.x + dx, human.y + dy)
        if not self._inside(target):
            self._block(action, "wall", target, events)
        elif target in self._cells:
            self._block(action, "obstacle", target, events)
        elif self._blocks(self._agent, target):
            self._block(action, "agent", target, events)
        else:
            self._human = GridPose(target[0], target[1], human.angle)
            self._moves += 1
            self._path_cells += 1
            events.append(
                {"kind": "move", "who": "human", "from": list(human.cell), "to": list(target)}
            )

    def _human_rotate(self, action: str, sign: int, events: list[JSON]) -> None:
        human = self._human
        if human is None:
            events.append(_ignored(action, "no_human"))
            return
        if "theta" not in self.modes[self._mode - 1]:
            self._block(action, "mode", None, events)
            return
        assert self.heading_step_deg is not None
        angle = normalize_angle(human.angle + sign * self.heading_step_deg)
        self._human = GridPose(human.x, human.y, angle)
        self._moves += 1
        self._rotations += 1
        events.append({"kind": "rotate", "who": "human", "from": human.angle, "to": angle})

    def _switch_mode(self, action: str, events: list[JSON]) -> None:
        if self._human is None:
            events.append(_ignored(action, "no_human"))
            return
        try:
            new = mode_target(self._mode, action, self.num_modes, first=1)
        except NoSuchModeError:
            events.append(_ignored(action, "no_such_mode"))
            return
        if new == self._mode:
            events.append(_ignored(action, "same_mode"))
            return
        events.append({"kind": "mode_switch", "who": "human", "from": self._mode, "to": new})
        self._mode = new
        self._mode_switches += 1

    def _tick(self, events: list[JSON]) -> None:
        self._ticks += 1
        if self._agent is not None and self._started and not self._paused:
            self._agent_step(events)
        for i in self._moving:
            self._obstacle_step(i, events)

    def _agent_step(self, events: list[JSON]) -> None:
        agent = self._agent
        assert agent is not None
        if self._at_goal(agent):
            return
        path = self.plan_agent(avoid_human=True) or self.plan_agent(avoid_human=False)
        if path is None or len(path) < 2:
            self._agent_waits += 1
            events.append(
                {
                    "kind": "blocked",
                    "who": "autonomous",
                    "reason": "no_path",
                    "cell": list(agent.cell),
                }
            )
            return
        nxt = path[1]
        if self._blocks(self._human, nxt.cell):
            self._agent_waits += 1
            events.append(
                {
                    "kind": "blocked",
                    "who": "autonomous",
                    "reason": "human",
                    "cell": list(agent.cell),
                    "target": list(nxt.cell),
                }
            )
            return
        self._agent = nxt
        if nxt.cell != agent.cell:
            self._agent_moves += 1
            events.append(
                {
                    "kind": "move",
                    "who": "autonomous",
                    "from": list(agent.cell),
                    "to": list(nxt.cell),
                }
            )
        else:
            events.append(
                {"kind": "rotate", "who": "autonomous", "from": agent.angle, "to": nxt.angle}
            )

    def _obstacle_step(self, i: int, events: list[JSON]) -> None:
        x, y = self._cells[i]
        o = self.obstacles[i]
        target = ((x + o.dx) % self.width, (y + o.dy) % self.height)
        for who, pose in (("human", self._human), ("autonomous", self._agent)):
            if self._blocks(pose, target):
                events.append(
                    {
                        "kind": "blocked",
                        "who": "obstacle",
                        "index": i,
                        "reason": who,
                        "cell": [x, y],
                        "target": list(target),
                    }
                )
                return
        self._cells[i] = target

    # -- planning ------------------------------------------------------------------------

    def _rotation_steps(self, angle: float) -> int:
        """A lower bound on the turns from ``angle`` to the goal angle (0 off SE(2))."""
        if self.goal_angle is None or self.heading_step_deg is None:
            return 0
        turns = angle_distance(angle, self.goal_angle) / self.heading_step_deg
        return max(0, math.ceil(turns - 1e-6))

    def _turns(self, angle: float) -> list[tuple[int, float]]:
        if self.heading_step_deg is None:
            return []
        return [(s, normalize_angle(angle + s * self.heading_step_deg)) for s in (1, -1)]

    def plan_agent(self, avoid_human: bool = True) -> list[GridPose] | None:
        """The autonomous agent's A* path of poses (its current pose first), or ``None``.

        It avoids every obstacle where it is now and, with ``avoid_human``, the human's cell
        unless that is the goal; in SE(2) a turn is a step of cost 1 like a move. A search
        that expands more than ``MAX_AGENT_EXPANSIONS`` states gives up (``None``): it runs
        inside a tick, whose cost must stay bounded on any grid.
        """
        agent = self._agent
        if agent is None:
            return None
        key = self._plan_key()
        if self._failed_plans.get(avoid_human) == key:
            return None  # nothing it depends on moved since it failed
        blocked = set(self._cells)
        if avoid_human and self._human is not None and self._human.cell != self.goal:
            blocked.add(self._human.cell)
        width, height, goal = self.width, self.height, self.goal
        # States are (x, y, angle) tuples, not GridPose: hashing them is several times cheaper.
        State = tuple[int, int, float]

        def neighbors(p: State) -> Iterable[tuple[State, float]]:
            x, y, angle = p
            for _, dx, dy in GRID_MOVES:
                nx, ny = x + dx, y + dy
                if 0 <= nx < width and 0 <= ny < height and (nx, ny) not in blocked:
                    yield (nx, ny, angle), 1.0
            for _, turned in self._turns(angle):
                yield (x, y, turned), 1.0

        def at_goal(p: State) -> bool:
            return self._at_goal(GridPose(*p))

        def heuristic(p: State) -> float:
            return abs(p[0] - goal[0]) + abs(p[1] - goal[1]) + self._rotation_steps(p[2])

        budget = self._budget
        # Only a search that had its whole allowance fails for good (until something moves).
        whole = budget is None or budget.left >= MAX_AGENT_EXPANSIONS
        path = astar(
            (agent.x, agent.y, agent.angle),
            at_goal,
            neighbors,
            heuristic,
            max_expansions=MAX_AGENT_EXPANSIONS,
            budget=budget,
        )
        if path is None:
            if whole:
                self._failed_plans[avoid_human] = key
            return None
        return [GridPose(*p) for p in path]

    def _plan_key(self) -> tuple[object, ...]:
        """What a plan of the agent depends on: its pose, the human's cell and the moving
        obstacles' cells (the static ones never move)."""
        human = None if self._human is None else self._human.cell
        return (self._agent, human, tuple(self._cells[i] for i in self._moving))

    def plan_human(self) -> list[str] | None:
        """The shortest sequence of human actions to the goal, modes included, or ``None``.

        A* over (cell, heading, mode) with unit cost per move, turn and mode switch, among the
        obstacles where they are now and around the autonomous agent (unless it is on the
        goal). Replan every step when obstacles move. ``[]`` when the human is on the goal.
        A scripted participant, and a reference for path efficiency.
        """
        human = self._human
        if human is None:
            return None
        blocked = set(self._cells)
        if self._agent is not None and self._agent.cell != self.goal:
            blocked.add(self._agent.cell)
        modes = self.modes

        def neighbors(s: _PlanState) -> Iterable[tuple[_PlanState, float]]:
            allowed = modes[s.mode - 1]
            for name, dx, dy in GRID_MOVES:
                cell = (s.x + dx, s.y + dy)
                if _MOVE_AXIS[name] in allowed and self._inside(cell) and cell not in blocked:
                    yield _PlanState(cell[0], cell[1], s.angle, s.mode), 1.0
            if "theta" in allowed:
                for _, angle in self._turns(s.angle):
                    yield _PlanState(s.x, s.y, angle, s.mode), 1.0
            for k in range(1, len(modes) + 1):
                if k != s.mode:
                    yield _PlanState(s.x, s.y, s.angle, k), 1.0

        def is_goal(s: _PlanState) -> bool:
            return self._at_goal(GridPose(s.x, s.y, s.angle))

        path = astar(
            _PlanState(human.x, human.y, human.angle, self._mode),
            is_goal,
            neighbors,
            lambda s: manhattan((s.x, s.y), self.goal) + self._rotation_steps(s.angle),
        )
        if path is None:
            return None
        return [self._action_between(a, b) for a, b in pairwise(path)]

    def _action_between(self, a: _PlanState, b: _PlanState) -> str:
        if a.mode != b.mode:
            return direct_action(b.mode)
        if (a.x, a.y) != (b.x, b.y):
            return next(name for name, dx, dy in GRID_MOVES if (a.x + dx, a.y + dy) == (b.x, b.y))
        return next(
            name for name, sign in _ROTATIONS.items() if dict(self._turns(a.angle))[sign] == b.angle
        )

    def planned_action(self) -> str | None:
        """The first action of ``plan_human()`` (``None`` on the goal or without a path)."""
        plan = self.plan_human()
        return plan[0] if plan else None

    def _initial_shortest_path(self) -> int | None:
        """Moves on the human's shortest path at the start, among the starting obstacles
        (breadth first: every move costs one, so this is A*'s length at a bounded cost)."""
        if self.human_start is None:
            return None
        blocked = {(o.x, o.y) for o in self.obstacles}
        start = self.human_start.cell
        distance = {start: 0}
        frontier = deque([start])
        while frontier:
            cell = frontier.popleft()
            if cell == self.goal:
                return distance[cell]
            for _, dx, dy in GRID_MOVES:
                nxt = (cell[0] + dx, cell[1] + dy)
                if nxt not in distance and self._inside(nxt) and nxt not in blocked:
                    distance[nxt] = distance[cell] + 1
                    frontier.append(nxt)
        return None


class GridWorldModes(GridWorld):
    """RemoteHRI's ``grid-world-modes``: moves restricted to the current control mode.

    Modes are 1-based, as in RemoteHRI (keys ``1``/``2`` chose mode 1, which moves along x,
    or mode 2, which moves along y); ``partition_modes`` says what other ``numModes`` mean.
    ``"mode:<k>"`` selects mode ``k``; ``"mode_next"``/``"mode_prev"`` cycle (wrapping), as
    ``stimuli.interfaces.modes.mode_target`` with ``first=1`` computes them.
    A ``currentMode`` outside ``1..numModes`` is clamped into it (0 becomes 1). A switch to
    the current mode or to a missing one changes nothing and is reported as ``"ignored"``.
    RemoteHRI's mode worlds had neither moving obstacles nor an autonomous agent; here they
    follow ``GridWorld``'s rules, and the autonomous agent is not bound by the human's modes.
    """

    stimulus_type: ClassVar[str] = "grid-world-modes"
    actions: ClassVar[tuple[str, ...]] = (
        *GridWorld.actions,
        *mode_actions(MAX_MODES, first=1),
    )

    def __init__(
        self,
        width: int,
        height: int,
        goal: Cell,
        *,
        num_modes: int = 2,
        mode: int = 1,
        **kwargs: Any,
    ) -> None:
        if not 1 <= num_modes <= MAX_MODES:
            raise ValueError(f"num_modes must be in 1..{MAX_MODES}, not {num_modes}")
        self.num_modes = int(num_modes)
        self.initial_mode = int(mode)
        super().__init__(width, height, goal, **kwargs)

    @property
    def has_modes(self) -> bool:
        return True

    @classmethod
    def _spec_kwargs(cls, spec: GridWorldSpec) -> dict[str, Any]:
        kwargs = super()._spec_kwargs(spec)
        if isinstance(spec, GridWorldModesSpec):
            kwargs["num_modes"] = spec.numModes
            kwargs["mode"] = spec.currentMode
        return kwargs


class GridWorldSE2Modes(GridWorldModes):
    """RemoteHRI's ``grid-world-se2-modes``: cell plus heading; modes over x, y and rotation.

    The heading turns by ``heading_step_deg`` (90 by default; RemoteHRI turned by 45) with
    ``"rotate_cw"``/``"rotate_ccw"``, or with ``"left"``/``"right"`` in a mode that turns but
    does not move along x (RemoteHRI's keys). The goal needs the cell and ``goalAngle``
    (compared modulo 360; RemoteHRI compared raw degrees, so -90 never matched 270). A goal
    angle off the heading lattice of the start (e.g. 45 with 90-degree steps from 0) cannot
    be reached; ``summary()`` then never reports success. The autonomous agent, if any, also
    needs the goal heading and turns as part of its A* plan.
    """

    stimulus_type: ClassVar[str] = "grid-world-se2-modes"
    actions: ClassVar[tuple[str, ...]] = (*GridWorldModes.actions, "rotate_cw", "rotate_ccw")
    dims: ClassVar[tuple[str, ...]] = ("x", "y", "theta")

    def __init__(
        self,
        width: int,
        height: int,
        goal: Cell,
        *,
        goal_angle: float = 0.0,
        heading_step_deg: float = 90.0,
        num_modes: int = 3,
        **kwargs: Any,
    ) -> None:
        if not (math.isfinite(heading_step_deg) and 0 < heading_step_deg <= 180):
            raise ValueError(f"heading_step_deg must be in (0, 180], not {heading_step_deg}")
        if not math.isfinite(goal_angle):
            raise ValueError(f"goal_angle must be finite, not {goal_angle}")
        self.goal_angle = normalize_angle(goal_angle)
        self.heading_step_deg = float(heading_step_deg)
        super().__init__(width, height, goal, num_modes=num_modes, **kwargs)

    @classmethod
    def _spec_kwargs(cls, spec: GridWorldSpec) -> dict[str, Any]:
        kwargs = super()._spec_kwargs(spec)
        if isinstance(spec, GridWorldSE2ModesSpec):
            kwargs["goal_angle"] = spec.goalAngle
        return kwargs


def _ignored(action: str, reason: str) -> JSON:
    return {"kind": "ignored", "action": action, "reason": reason}


#: The world class of each grid ``stimulusType``.
GRID_WORLDS: dict[str, type[GridWorld]] = {
    GridWorld.stimulus_type: GridWorld,
    GridWorldModes.stimulus_type: GridWorldModes,
    GridWorldSE2Modes.stimulus_type: GridWorldSE2Modes,
}
