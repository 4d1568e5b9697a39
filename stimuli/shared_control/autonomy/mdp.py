"""The interface-dependent goal-directed MDP of Sec. 6.4.1 and its epsilon-greedy human (eq. 6.1).

The tuple (S, A, T, R_g, gamma, rho_0, Delta) over a discrete grid:

- **States** S = Q x M. Q is a grid of any number of dimensions (``shape``: 15 x 30 for the
  grid world of Fig. 6.5, 10 x 10 x 8 = (x, y, theta) for the point robot of Sec. 6.7.1);
  M are the control modes of a 1-D interface, mode m moving the single grid axis
  ``mode_axes[m]`` (Horizontal, Vertical[, Rotational]). A state is ``(*q, m)``; its flat index
  is ``numpy.ravel_multi_index`` over ``(*shape, n_modes)`` (``index``/``state``), the same
  order as ``PointRobotModes.discrete_state()`` (ix, iy, itheta, mode). Psi_q(s) = q and
  Psi_m(s) = m are ``locations`` and ``modes``.
- **Actions** A = A_q x A_m: the task-level control actions movePos/moveNeg (one cell along
  the active mode's axis) and the mode-switch actions of the paradigm Delta
  (``stimuli.interfaces.modes.ModeSwitching``: modeNext/modePrev for the cyclic paradigms,
  ms_m for direct). Their names are ``stimuli.interfaces.mapping.task_actions``', so the true
  mapping f and the user models p(phi_i | a), p(phi_m | phi_i) apply to them unchanged.
  Under direct switching ms_m is unavailable in mode m itself (``available``).
- **Transitions** T = (T_q, T_m), deterministic and hybrid: ``next_state[s, a]`` (an integer
  table). A move off the grid leaves the state unchanged, except on ``periodic`` axes (the
  heading), where it wraps around; a mode switch changes only m (``mode_target``).
- **Reward** R_g(s, a, s') = -``step_cost`` for a control action (one cell of Manhattan
  distance travelled), -``mode_switch_cost`` for a mode switch, plus ``goal_reward`` on
  entering a goal state (Psi_q(s') = g). Goal states are absorbing with value 0. Fig. 6.5's
  reward "minimize[s] the distance travelled (according to Manhattan distance) as well as the
  number of mode switches".
- **Value iteration** runs for all goals at once on arrays of shape (n_g, |S|[, |A|]) until
  the largest change of V is at most ``tolerance`` or ``max_iterations`` sweeps. On these
  deterministic grids it stops exactly after about as many sweeps as the longest optimal path
  has actions (34 for the Fig. 6.5 goals of ``benchmarks/reproduce_ch6_disambiguation.py``,
  21-23 on the 10 x 10 x 8 x 3 point-robot grid).
- **pi_optim^g** is uniform over the actions whose Q-value is within ``tie_tolerance`` of the
  best (e.g. modeNext and modePrev when both reach the only other mode; in a goal state every
  action ties at 0). The human policy is eq. 6.1, p(a | s, g) = (1 - epsilon) pi_optim^g +
  epsilon pi_unif, with pi_unif uniform over the actions available in s.
  ``GridMDP.idle_at_goals`` is the same human who stops at their goal: in g's goal states
  only the epsilon pi_unif part acts (what turn taking's inference uses; its docstring says
  why).

Parameters: the dissertation only constrains gamma in [0, 1) and epsilon in (0, 1). The
defaults (``MDPParameters``) are this platform's: gamma = 0.95, a cost of 1 per move and per
mode switch (a switch costs one cell: it is one sip or puff, like a move), a goal reward of 10
and epsilon = 0.1. With equal costs the discounted return is monotone in the number of
actions to the goal, so the optimal policies take Manhattan-shortest paths with the fewest
mode switches, and discounting breaks the remaining ties by moving in the active mode before
switching (a cost paid later is discounted more): the straight lines of Fig. 6.3.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.mapping import CONTROL_ACTIONS, MOVE_POS
from stimuli.interfaces.modes import ModeSwitching, Paradigm, mode_target

if TYPE_CHECKING:
    from stimuli.worlds.point_robot import PointRobotModes

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
JSON = dict[str, Any]


@dataclass(frozen=True)
class MDPParameters:
    """The MDP's free parameters (module docstring); every default is this platform's choice.

    - ``discount``: gamma in [0, 1) (default 0.95).
    - ``step_cost``: the cost of one movePos/moveNeg, one cell of Manhattan distance (1.0).
    - ``mode_switch_cost``: the cost of one mode switch (1.0).
    - ``goal_reward``: the reward on entering a goal state (10.0).
    - ``epsilon``: epsilon of eq. 6.1 in [0, 1] (0.1; the dissertation asks for (0, 1)).
    - ``tolerance``: value iteration stops when max |V_{k+1} - V_k| <= tolerance (1e-9).
    - ``max_iterations``: the cap on value-iteration sweeps (10 000).
    - ``tie_tolerance``: Q-values this close to the best count as optimal (1e-9).
    """

    discount: float = 0.95
    step_cost: float = 1.0
    mode_switch_cost: float = 1.0
    goal_reward: float = 10.0
    epsilon: float = 0.1
    tolerance: float = 1e-9
    max_iterations: int = 10_000
    tie_tolerance: float = 1e-9

    def __post_init__(self) -> None:
        if not 0.0 <= self.discount < 1.0:
            raise ValueError(f"discount must be in [0, 1), not {self.discount}")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], not {self.epsilon}")
        for name in ("step_cost", "mode_switch_cost", "goal_reward", "tolerance", "tie_tolerance"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and non-negative, not {value}")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be at least 1, not {self.max_iterations}")

    def to_json(self) -> JSON:
        return {
            "discount": self.discount,
            "step_cost": self.step_cost,
            "mode_switch_cost": self.mode_switch_cost,
            "goal_reward": self.goal_reward,
            "epsilon": self.epsilon,
            "tolerance": self.tolerance,
            "max_iterations": self.max_iterations,
            "tie_tolerance": self.tie_tolerance,
        }

    @classmethod
    def from_json(cls, data: JSON) -> MDPParameters:
        return cls(**{k: data[k] for k in cls().to_json() if k in data})


@dataclass(frozen=True, eq=False)
class GoalPolicies:
    """Value iteration's result for goals g_0..g_{n-1} (rows in the order of ``goals``).

    ``values`` V_g (n_g, |S|); ``q_values`` Q_g (n_g, |S|, |A|), -inf for unavailable
    actions; ``optimal`` pi_optim^g and ``policy`` p(a | s, g) of eq. 6.1, both (n_g, |S|, |A|)
    with rows summing to 1; ``goals`` the goal locations (n_g, dim Q); ``iterations`` the sweeps
    run, ``residual`` the last max |V_{k+1} - V_k| and ``converged`` whether it reached the
    tolerance within the cap.
    """

    goals: IntArray
    values: FloatArray
    q_values: FloatArray
    optimal: FloatArray
    policy: FloatArray
    iterations: int
    residual: float
    converged: bool

    @property
    def n_goals(self) -> int:
        return int(self.goals.shape[0])

    def to_json(self) -> JSON:
        """The solve's summary (the arrays are recomputed from the MDP, not logged)."""
        return {
            "goals": self.goals.tolist(),
            "iterations": self.iterations,
            "residual": self.residual,
            "converged": self.converged,
        }


class GridMDP:
    """S = Q x M over a grid Q of ``shape`` with 1-D modes, A and T as integer tables.

    - ``shape``: the sizes of Q's axes (e.g. ``(15, 30)`` or ``(10, 10, 8)``).
    - ``mode_axes``: for each mode m the axis of Q it moves (default: one mode per axis, in
      axis order, the 1-D interface of Sec. 6.6 and Sec. 6.7.1).
    - ``paradigm``: Delta (default ``"bidirectional-cyclic"``, the sip-and-puff's, Fig. 6.2).
    - ``periodic``: per axis, whether moves wrap around (default: none; ``from_point_robot``
      makes the heading periodic).
    - ``parameters``: ``MDPParameters`` (default: its defaults).
    - ``axis_names``/``mode_names``: labels for JSON and tables (default ``q0``.., ``m0``..).
    """

    def __init__(
        self,
        shape: Sequence[int],
        mode_axes: Sequence[int] | None = None,
        paradigm: Paradigm = "bidirectional-cyclic",
        periodic: Sequence[bool] | None = None,
        parameters: MDPParameters | None = None,
        axis_names: Sequence[str] | None = None,
        mode_names: Sequence[str] | None = None,
    ) -> None:
        self.shape: tuple[int, ...] = tuple(int(n) for n in shape)
        if not self.shape or any(n < 1 for n in self.shape):
            raise ValueError(f"Q needs at least one axis of positive size, not {self.shape}")
        axes = tuple(range(len(self.shape))) if mode_axes is None else tuple(mode_axes)
        if not axes or any(not 0 <= k < len(self.shape) for k in axes):
            raise ValueError(f"mode_axes {axes} must name axes of Q (0..{len(self.shape) - 1})")
        self.mode_axes: tuple[int, ...] = tuple(int(k) for k in axes)
        self.periodic: tuple[bool, ...] = (
            (False,) * len(self.shape) if periodic is None else tuple(bool(p) for p in periodic)
        )
        if len(self.periodic) != len(self.shape):
            raise ValueError(f"periodic has {len(self.periodic)} entries for {self.ndim} axes")
        self.parameters = MDPParameters() if parameters is None else parameters
        self.switching = ModeSwitching(len(self.mode_axes), paradigm)
        self.axis_names: tuple[str, ...] = (
            tuple(f"q{k}" for k in range(self.ndim)) if axis_names is None else tuple(axis_names)
        )
        self.mode_names: tuple[str, ...] = (
            tuple(f"m{k}" for k in range(self.n_modes)) if mode_names is None else tuple(mode_names)
        )
        if len(self.axis_names) != self.ndim or len(self.mode_names) != self.n_modes:
            raise ValueError("axis_names and mode_names need one entry per axis and per mode")
        #: A in table order: movePos, moveNeg, then the paradigm's mode switches.
        self.actions: tuple[str, ...] = (*CONTROL_ACTIONS, *self.switching.actions)
        self.state_shape: tuple[int, ...] = (*self.shape, self.n_modes)
        self.n_states = int(np.prod(self.state_shape))
        grid = np.indices(self.state_shape).reshape(self.ndim + 1, -1).T
        #: Psi_q(s) for every state (|S|, dim Q) and Psi_m(s) (|S|,).
        self.locations: IntArray = np.ascontiguousarray(grid[:, :-1], dtype=np.int64)
        self.modes: IntArray = np.ascontiguousarray(grid[:, -1], dtype=np.int64)
        self.location_index: IntArray = np.ravel_multi_index(
            tuple(self.locations.T), self.shape
        ).astype(np.int64)
        #: available[m, a]: whether a is offered in mode m (ms_m in m is not, under direct).
        self.available_in_mode: BoolArray = np.array(
            [
                [
                    a in CONTROL_ACTIONS or a in self.switching.available_actions(m)
                    for a in self.actions
                ]
                for m in range(self.n_modes)
            ]
        )
        self.available: BoolArray = self.available_in_mode[self.modes]
        self.next_state: IntArray = self._transitions()
        self.is_switch: BoolArray = np.array([a not in CONTROL_ACTIONS for a in self.actions])
        self.action_costs: FloatArray = np.where(
            self.is_switch, self.parameters.mode_switch_cost, self.parameters.step_cost
        ).astype(np.float64)
        self._location_strides: IntArray = np.array(
            [int(np.prod(self.shape[k + 1 :])) for k in range(self.ndim)], dtype=np.int64
        )
        self._offsets: dict[tuple[int, ...], IntArray] = {}
        self._size: IntArray = np.array(self.shape, dtype=np.int64)
        self._wrap: BoolArray = np.array(self.periodic, dtype=np.bool_)
        self.mode_distance: IntArray = np.array(
            [
                [self.switching.distance(i, j) for j in range(self.n_modes)]
                for i in range(self.n_modes)
            ],
            dtype=np.int64,
        )

    @classmethod
    def from_point_robot(
        cls, world: PointRobotModes, parameters: MDPParameters | None = None
    ) -> GridMDP:
        """The MDP over ``world.discretisation``'s nx x ny x ntheta x modes grid (Sec. 6.7.1),
        heading periodic, the spec's paradigm; every mode must move exactly one axis."""
        axes: list[int] = []
        for i, mode in enumerate(world.mode_axes):
            if len(mode) != 1:
                raise ValueError(f"mode {i} moves {sorted(mode)}: the MDP needs 1-D modes")
            axes.append(next(iter(mode)))
        grid = world.grid
        return cls(
            (grid.nx, grid.ny, grid.ntheta),
            axes,
            world.spec.modeSwitching,
            (False, False, True),
            parameters,
            ("x", "y", "theta"),
            tuple(mode.label for mode in world.spec.modes),
        )

    # -- indexing -----------------------------------------------------------------------------

    @property
    def ndim(self) -> int:
        """dim Q, the number of grid axes."""
        return len(self.shape)

    @property
    def n_modes(self) -> int:
        return len(self.mode_axes)

    @property
    def n_actions(self) -> int:
        return len(self.actions)

    def index(self, state: Sequence[int]) -> int:
        """The flat index of ``(*q, m)`` (e.g. ``PointRobotModes.discrete_state()``)."""
        if len(state) != self.ndim + 1:
            raise ValueError(f"a state has {self.ndim + 1} indices (*q, m), not {len(state)}")
        return int(np.ravel_multi_index(tuple(int(i) for i in state), self.state_shape))

    def state(self, index: int) -> tuple[int, ...]:
        """``(*q, m)`` of a flat index."""
        return tuple(int(i) for i in np.unravel_index(int(index), self.state_shape))

    def goal_mask(self, goals: npt.ArrayLike) -> BoolArray:
        """is_goal[g, s]: Psi_q(s) = g_g (every mode of a goal location is a goal state)."""
        cells = self._goals(goals)
        flat = np.ravel_multi_index(tuple(cells.T), self.shape)
        mask: BoolArray = self.location_index[None, :] == flat[:, None]
        return mask

    def _goals(self, goals: npt.ArrayLike) -> IntArray:
        cells = np.asarray(goals, dtype=np.int64)
        if cells.ndim == 1:
            cells = cells[None, :]
        if cells.ndim != 2 or cells.shape[1] != self.ndim or cells.shape[0] < 1:
            raise ValueError(f"goals must have shape (n_g, {self.ndim}), not {cells.shape}")
        if np.any(cells < 0) or np.any(cells >= np.array(self.shape)):
            raise ValueError(f"a goal lies outside the {self.shape} grid: {cells.tolist()}")
        return cells

    def _transitions(self) -> IntArray:
        table = np.empty((self.n_states, self.n_actions), dtype=np.int64)
        for a, action in enumerate(self.actions):
            if action in CONTROL_ACTIONS:
                step = 1 if action == MOVE_POS else -1
                target = self.locations.copy()
                axis = np.array(self.mode_axes)[self.modes]
                rows = np.arange(self.n_states)
                moved = target[rows, axis] + step
                size = np.array(self.shape)[axis]
                wrap = np.array(self.periodic)[axis]
                inside = (moved >= 0) & (moved < size)
                target[rows, axis] = np.where(
                    wrap, moved % size, np.where(inside, moved, target[rows, axis])
                )
                table[:, a] = np.ravel_multi_index((*target.T, self.modes), self.state_shape)
            else:
                after = np.array(
                    [
                        mode_target(m, action, self.n_modes) if self.available_in_mode[m, a] else m
                        for m in range(self.n_modes)
                    ]
                )
                table[:, a] = np.ravel_multi_index(
                    (*self.locations.T, after[self.modes]), self.state_shape
                )
        return table

    # -- solving ------------------------------------------------------------------------------

    def rewards(self, goals: npt.ArrayLike) -> FloatArray:
        """R_g(s, a, T(s, a)) for every goal, state and action: (n_g, |S|, |A|)."""
        is_goal = self.goal_mask(goals)
        entering = is_goal[:, self.next_state] & ~is_goal[:, :, None]
        rewards: FloatArray = (
            -self.action_costs[None, None, :] + self.parameters.goal_reward * entering
        )
        return rewards

    def solve(self, goals: npt.ArrayLike) -> GoalPolicies:
        """Value iteration for every goal at once, then pi_optim^g and eq. 6.1.

        ``goals``: goal locations g in Q, shape (n_g, dim Q) (or one goal, (dim Q,)).
        """
        cells = self._goals(goals)
        p = self.parameters
        is_goal = self.goal_mask(cells)
        rewards = self.rewards(cells)
        n_goals = cells.shape[0]
        # Goal states are absorbing with value 0 and unavailable actions are never chosen;
        # both are folded into the constant part once. The sweep runs in the layout
        # (n_g, |A|, |S|) with one flat gather, which keeps the max over A elementwise.
        base = np.where(is_goal[:, :, None], 0.0, rewards)
        base = np.where(self.available[None, :, :], base, -np.inf)
        base_t = np.ascontiguousarray(base.transpose(0, 2, 1))
        carry = p.discount * (~is_goal)[:, None, :]
        gather = (
            self.next_state.T[None, :, :] + self.n_states * np.arange(n_goals)[:, None, None]
        ).ravel()
        values = np.zeros((n_goals, self.n_states))
        residual = math.inf
        iterations = 0
        q_t = base_t
        while iterations < p.max_iterations:
            q_t = values.ravel().take(gather).reshape(base_t.shape)
            q_t *= carry
            q_t += base_t
            updated = q_t.max(axis=1)
            residual = float(np.max(np.abs(updated - values)))
            values = updated
            iterations += 1
            if residual <= p.tolerance:
                break
        q = np.ascontiguousarray(q_t.transpose(0, 2, 1))
        optimal = self.optimal_policy(q)
        return GoalPolicies(
            goals=cells,
            values=values,
            q_values=q,
            optimal=optimal,
            policy=self.epsilon_greedy(optimal),
            iterations=iterations,
            residual=residual,
            converged=residual <= p.tolerance,
        )

    def idle_at_goals(self, policies: GoalPolicies, epsilon: float | None = None) -> FloatArray:
        """p(a | s, g) of eq. 6.1 for a human who stops at their goal: ``policies.policy``
        except in g's own goal states, where it is epsilon pi_unif (rows summing to epsilon;
        default epsilon: the parameters').

        In a goal state every action ties (the goal is absorbing), so ``policy`` is uniform
        there: eq. 6.1's goal-directed part then says a human at g acts at random, and any
        action measured at g is as likely under g as the noise term allows under no other
        goal. But a person who has reached their goal has nothing left to do and stops (the
        hand-over is "not issuing any commands", Sec. 6.7.1): the goal-directed part of eq.
        6.1 issues no action there, and only the epsilon uniform part acts. The missing
        1 - epsilon is the probability of issuing no action, which is never evidence (the
        belief updates on measured actions only). Given that an action is issued, the
        conditional p(a | s, g, acting) is still uniform, which is ``policy``'s row: the
        disambiguation metric, which scores the next action the user issues, keeps ``policy``.
        """
        eps = self.parameters.epsilon if epsilon is None else epsilon
        if not 0.0 <= eps <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], not {eps}")
        is_goal = self.goal_mask(policies.goals)
        uniform = self.available / self.available.sum(axis=1, keepdims=True)
        out: FloatArray = policies.policy.copy()
        out[is_goal] = eps * uniform[np.nonzero(is_goal)[1]]
        return out

    def optimal_policy(self, q_values: FloatArray) -> FloatArray:
        """pi_optim^g: uniform over the actions within ``tie_tolerance`` of max_a Q_g(s, a)."""
        best = q_values.max(axis=-1, keepdims=True)
        tied = q_values >= best - self.parameters.tie_tolerance
        policy: FloatArray = tied / tied.sum(axis=-1, keepdims=True)
        return policy

    def epsilon_greedy(self, optimal: FloatArray, epsilon: float | None = None) -> FloatArray:
        """Eq. 6.1: (1 - epsilon) pi_optim^g + epsilon pi_unif (default epsilon: the
        parameters'), pi_unif uniform over the actions available in each state."""
        eps = self.parameters.epsilon if epsilon is None else epsilon
        if not 0.0 <= eps <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], not {eps}")
        uniform = self.available / self.available.sum(axis=1, keepdims=True)
        policy: FloatArray = (1.0 - eps) * optimal + eps * uniform[None, :, :]
        return policy

    def rollout(
        self, policies: GoalPolicies, goal: int, start: int, max_steps: int | None = None
    ) -> list[tuple[int, str]]:
        """The greedy path of pi_optim^{g_goal} from state ``start``: ``(state, action)`` pairs
        until a goal state (the first tied action in A's order; at most ``max_steps``, default
        |S|). The last pair's action is ``""`` (the goal state, or where the cap stopped)."""
        limit = self.n_states if max_steps is None else max_steps
        is_goal = self.goal_mask(policies.goals[goal])[0]
        path: list[tuple[int, str]] = []
        s = int(start)
        for _ in range(limit):
            if is_goal[s]:
                break
            a = int(np.argmax(policies.optimal[goal, s]))
            path.append((s, self.actions[a]))
            s = int(self.next_state[s, a])
        path.append((s, ""))
        return path

    def step_distance(self, source: int, targets: IntArray) -> IntArray:
        """The fewest actions from ``source`` to each of ``targets`` ignoring obstacles: the
        (wrapped) Manhattan distance in Q plus the paradigm's mode-switch distance."""
        delta = np.abs(self.locations[targets] - self.locations[source][None, :])
        delta = np.where(self._wrap, np.minimum(delta, self._size - delta), delta)
        result: IntArray = (
            delta.sum(axis=1) + self.mode_distance[self.modes[source], self.modes[targets]]
        )
        return result

    def neighbourhood(
        self, state: int, radius: int | Sequence[int] = (1, 1), all_modes: bool = True
    ) -> IntArray:
        """The states within ``radius`` cells of ``state`` per axis of Q (an int: every axis;
        a shorter sequence: 0, i.e. held, on the remaining axes), in every mode (or only the
        current one), in flat-index order. Off-grid cells are dropped (wrapped on periodic
        axes). The default is Sec. 6.7.3's 3 x 3 domain over the first two axes."""
        radii = self.radii(radius)
        offsets = self._offsets.get(radii)
        if offsets is None:
            grids = np.meshgrid(*(np.arange(-r, r + 1) for r in radii), indexing="ij")
            offsets = np.stack([g.ravel() for g in grids], axis=1).astype(np.int64)
            self._offsets[radii] = offsets
        size = self._size
        cells = self.locations[int(state)][None, :] + offsets
        cells = np.where(self._wrap, cells % size, cells)
        cells = cells[((cells >= 0) & (cells < size)).all(axis=1)]
        modes = np.arange(self.n_modes) if all_modes else self.modes[int(state) : int(state) + 1]
        flat = ((cells @ self._location_strides)[:, None] * self.n_modes + modes[None, :]).ravel()
        # A periodic axis shorter than the window visits a cell twice.
        wraps = any(
            p and 2 * r + 1 > n for p, r, n in zip(self.periodic, radii, self.shape, strict=True)
        )
        result: IntArray = (np.unique(flat) if wraps else np.sort(flat)).astype(np.int64)
        return result

    def radii(self, radius: int | Sequence[int]) -> tuple[int, ...]:
        """Per-axis radii of ``neighbourhood``: an int for every axis, or a sequence padded
        with 0 (the axis held)."""
        if isinstance(radius, int):
            radii = (radius,) * self.ndim
        else:
            radii = tuple(int(r) for r in radius)
            if len(radii) > self.ndim:
                raise ValueError(f"{len(radii)} radii for {self.ndim} axes")
            radii = (*radii, *(0,) * (self.ndim - len(radii)))
        if any(r < 0 for r in radii):
            raise ValueError(f"radii must be non-negative, not {radii}")
        return radii

    def to_json(self) -> JSON:
        return {
            "shape": list(self.shape),
            "axis_names": list(self.axis_names),
            "mode_axes": list(self.mode_axes),
            "mode_names": list(self.mode_names),
            "periodic": list(self.periodic),
            "paradigm": self.switching.paradigm,
            "actions": list(self.actions),
            "n_states": self.n_states,
            "parameters": self.parameters.to_json(),
        }


def goal_cells(world: PointRobotModes) -> IntArray:
    """The goals of a point-robot trial as cells (ix, iy, itheta) of its grid, (n_g, 3)."""
    from stimuli.worlds.point_robot import pose_to_cell

    return np.array(
        [pose_to_cell((g.x, g.y, g.theta), world.grid) for g in world.spec.goals], dtype=np.int64
    )
