"""Algorithm 4 (Sec. 6.5): turn taking between the human and the autonomy, with contextual nudges.

``TurnTaking`` is a deterministic state machine that a live loop drives once per tick, before
``world.step``. It has no clock of its own: every call receives the tick's time ``now`` (s)
and length ``dt`` (s), so a fake clock drives it in tests exactly as the loop's clock does.
It reads the world (a ``PointRobotModes``, Sec. 6.7.1) and returns the command to apply to
it and a JSON record of the tick.

**States** (``Turn``):

- ``"human"``, Lines 1-10 of Algorithm 4. The human's command u_h = Upsilon(phi_m^t) (Line 5)
  passes, restricted to the active mode's axes. The belief b_g^t is updated from the measured
  interface-level action phi_m^t in the discrete state s^t by eq. 6.7 (Line 6,
  ``InterfaceBayes``). u_a^t = Xi(g'), g' = argmax_g b_g^t (Line 7), and
  u_f^t = alpha u_a^t + (1 - alpha) u_h^t (Line 8), with alpha Sec. 6.5's piecewise linear
  function of p(g') (``Rho.chapter6(n_g)``: rho1 = 1.1/n_g, rho2 = 1.2/n_g, rho3 = 0.8). In
  both conditions "During the subject's turn, a linear control blending based assistance was
  present" (Sec. 6.7.1). As in ``stimuli.shared_control.pipeline``, there is no blending
  without motion input: u_f = 0 and the logged alpha is 0.
- ``"countdown"``: the human has been idle for ``idle_s`` (Sec. 6.7.1: hand-over "was
  triggered by not issuing any commands for ~1.5-2 s"). For ``countdown_s`` (the boundary's
  "blue to red over a fixed time period (~3-4 s)") the record carries the time left, for the
  client's boundary colour; the robot stands still and any human action gives the turn back to
  ``"human"`` in the same tick (the action takes effect). No action means no evidence: the
  belief does not change.
- ``"autonomy"``, Lines 11-16. Planned once, on entering the turn (the only costly tick):
  if H(b_g^t) > kappa (Line 12, entropy in bits) the autonomy computes s* by eq. 6.16
  (``Disambiguation.best_state`` over the local 3 x 3 neighbourhood of s^t at the start of
  the turn, Sec. 6.7.3; Line 13) and drives the robot there: to the pose of s*'s cell and into
  its mode (Line 14). Otherwise it moves a fraction beta of the way from Psi_q(s^t) to g'
  with the mode unchanged (Line 16). The belief is frozen (human input during the turn is
  ignored: the autonomy acts "without any contribution from the human", Sec. 6.3). When the
  robot has arrived, "the turn is handed back to the human" (Sec. 6.5), in the same tick.

**Conditions** (Sec. 6.7.3), ``condition``:

- ``"disambiguation"``: Lines 12-16 as above, lambda = 1.0 in D(s) (eq. 6.15).
- ``"control"``: "the robot was nudged towards the goal with the highest probability ... If
  multiple goals were tied for highest probability, then the mean of all those tied goals was
  the target of the nudge. The distance nudged was sampled randomly from within the fixed size
  local neighborhood used in the Disambiguation condition." No entropy test and no s*: the
  direction is from the robot to that target over the neighbourhood's axes (x and y for the
  default 3 x 3; the heading is held, as it is in the Disambiguation domain); the distance is
  uniform on [0, d_max), d_max the distance along that direction to the edge of the 3 x 3
  block of cells around the robot's cell, at most the distance to the target itself; the
  mode is unchanged. Draws come from ``numpy.random.default_rng(seed)``.

**Pose and cells.** The MDP state s = (ix, iy, itheta, m) is ``world.discrete_state()``, in
``world.discretisation``'s grid (``pose_to_cell``: half-open position cells, heading bins
centred on k 2 pi / ntheta), as a flat index of ``GridMDP.from_point_robot``. s*'s pose is
``cell_centre`` of its cell; with ``centre="changed"`` (default) only the axes whose cell
index differs from s^t's are driven to the centre, the others keep their continuous value
(the robot is already in that cell, and D(s) is a function of the cell: the smallest move
that reaches s*); ``centre="all"`` drives every axis to the centre. Line 16's g' and the
Control target are continuous goal poses (Sec. 6.7.1: the discretisation "was for the
computation of D(s) only"); Psi_q is the whole pose (x, y, theta), since success needs "both
position and orientation" (Sec. 6.7.3), the heading interpolated the short way round.

**The autonomy's controller** (Xi in the human's turn, and the drive of its own turn): the
linear dynamical system x_dot = ``gain`` (x* - x) over all three axes at once (the simplest
stable system of the class of Huber et al. [77], whose policy "operated in the full 3D space",
Sec. 6.7.1; ``Command.all_axes``: the autonomy is not restricted to the active mode). The
velocity is divided by the world's speed limits and, if any axis exceeds 1, scaled down as a
whole, so the robot moves on the straight line to x* (in x, y, theta) and all axes arrive
together. The effective gain is min(``gain``, 1/dt), so one tick never overshoots. Arrival: the
error on every axis is at most ``arrival_tolerance`` of a cell (width, height, heading bin)
and the mode is the target's. Mode switches go on the turn's first tick, as the paradigm's
shortest path of mode actions (what a human would press), so the mode display shows the nudge
while the robot moves.

**Choices where the text is silent** (all constructor parameters, ``TurnTakingParameters``):

- kappa: not given. Default half the maximum entropy, 0.5 log2 n_g bits (0.79 bits for three
  goals, 1 bit for four): confident once the belief is no more uncertain than about sqrt(n_g)
  equally likely goals. The same rule as chapter 4's default epsilon (half the maximum entropy
  of the sip-and-puff's four actions, ``interface_aware.DEFAULT_EPSILON_BITS``).
- beta: not given. Default 0.25: a quarter of the remaining way per turn, about two cells from
  a start diametrically opposite the goal in the default 1 m workspace, the order of the 3 x 3
  neighbourhood's reach.
- ``require_action`` (default true): "At the beginning of the subject's turn they were allowed
  to wait hence providing time for planning, or simply rest" (Sec. 6.7.1), so the idle
  hand-over counts only after the human's first action of the turn. A human who never acts
  keeps the turn.
- ``end_in_human_turn`` (default true): "A trial always started and ended with the subject's
  turn" (Sec. 6.7.3). Every autonomy target is moved back along its straight path so the
  robot stops at (1 - ``goal_margin``) of the way to where the path would first enter the
  success region (both thresholds) of a goal that can end the trial. The path is followed
  exactly (the controller never overshoots), so the autonomy cannot complete the trial. Not
  applied while turn locations are pending (goals cannot end the trial then).
- ``evidence`` (default ``"per-action"``): the MDP's task-level actions are one cell long, so a
  held soft puff/sip is one action per cell: the belief is updated on the onset of each
  measured action and again whenever s^t changes while it is held; ``"per-tick"`` updates on
  every tick with an action (60 likelihood factors per second at 60 Hz).
- phi_m: from the interface layer (``InterfaceAssist.measure``, chapter 4) when there is one;
  otherwise from the command: its task-level action a (its first mode action, else the sign
  of the active axis' velocity) and phi_m = f(a), the sip-and-puff's true mapping.
- Ties in g': Line 16 aims at the mean of the tied goals (the Control condition's rule; with
  the default kappa a tie can pass Line 12 only as (1/2, 1/2, 0, 0) among four goals), while
  Xi in the human's turn takes ``numpy.argmax``'s first tied goal, as
  ``stimuli.shared_control.pipeline`` does.
- ``goal_evidence`` (default ``"idle"``): the inference's human at their own goal. In a goal
  state every MDP action ties (the goal is absorbing), so eq. 6.1's p(a | s, g) is uniform
  there, and an action measured at g' is then at least as likely under g' as under any goal
  for which it is not optimal: a person who keeps steering at a wrongly inferred goal g'
  confirms it (mode switches made to get away are suboptimal for every other goal), alpha
  stays at rho3 = 0.8 and u_f = 0.8 u_a + 0.2 u_h holds the robot about 7 mm from g' (where
  the saturated pull is a quarter of the full command), so the trial cannot be finished (the
  "blending trap": two of the 48 trials of ``experiments/ch6-turn-taking`` with a bot that
  steers straight at the true goal, ``benchmarks/ch6_person_bot.py``). With ``"idle"`` the
  human who reached their goal stops, as the study's participants did ("handover ... was
  triggered by not issuing any commands", Sec. 6.7.1): only eq. 6.1's epsilon-uniform part
  acts in g's own states (``GridMDP.idle_at_goals``), so acting at g' is evidence against
  it, the belief moves to the goal the actions are optimal for and alpha yields. Algorithm 4,
  eq. 6.7 and the blending of Line 8 are unchanged; D(s) keeps the conditional given an
  action, which is uniform there as before. ``"uniform"`` is the earlier model.
- ``max_autonomy_s`` (default 10 s) ends an autonomy turn that has not arrived (it cannot
  happen for targets inside the workspace; a guard against a stuck turn).
- A human action is a measured phi_m other than ``"none"``, a non-zero velocity or a mode
  action. Human input during the autonomy's turn is ignored and does not end it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, get_args

import numpy as np
import numpy.typing as npt

from stimuli.geometry import wrap_pi
from stimuli.interfaces.devices import default_mapping
from stimuli.interfaces.mapping import CONTROL_ACTIONS, NONE, ControlMapping
from stimuli.interfaces.user_models import UserModel
from stimuli.shared_control.arbitration.blending import Rho
from stimuli.shared_control.autonomy.mdp import GridMDP, MDPParameters, goal_cells
from stimuli.shared_control.disambiguation.information import (
    DEFAULT_LAMBDA,
    Disambiguation,
    DisambiguationChoice,
    Domain,
    Nudge,
)
from stimuli.shared_control.inference.interface_aware import entropy
from stimuli.shared_control.inference.interface_bayes import InterfaceBayes, interface_likelihoods
from stimuli.worlds.base import Command
from stimuli.worlds.point_robot import PointRobotModes, cell_centre, pose_to_cell

if TYPE_CHECKING:
    from stimuli.shared_control.interface_layer import InterfaceAssist

FloatArray = npt.NDArray[np.float64]
JSON = dict[str, Any]
Pose = tuple[float, float, float]
Turn = Literal["human", "countdown", "autonomy"]
Condition = Literal["disambiguation", "control"]
#: What the autonomy does in its turn: s* (Lines 13-14), beta toward g' (Line 16), or the
#: Control condition's random nudge (Sec. 6.7.3).
Strategy = Literal["disambiguate", "goal", "control"]
Evidence = Literal["per-action", "per-tick"]
Centre = Literal["changed", "all"]
#: The human's policy at their own goal in the inference: stops (``GridMDP.idle_at_goals``) or
#: acts uniformly at random (``GoalPolicies.policy``, every action tying in a goal state).
GoalEvidence = Literal["idle", "uniform"]
CONDITIONS: tuple[Condition, ...] = get_args(Condition)
DIGITS = 6
#: Slack when comparing the caller's clock with a deadline (sums of dt drift).
TIME_EPS = 1e-9
#: Belief values this close to the maximum count as tied (the Control condition's mean).
TIE_TOLERANCE = 1e-9


def _r(value: float) -> float:
    return round(float(value), DIGITS)


def _pose_json(pose: Pose) -> JSON:
    return {"x": _r(pose[0]), "y": _r(pose[1]), "theta": _r(pose[2])}


@dataclass(frozen=True)
class TurnTakingParameters:
    """Algorithm 4's free parameters and the protocol's timing (module docstring).

    - ``condition``: ``"disambiguation"`` (default) or ``"control"`` (Sec. 6.7.3).
    - ``idle_s``: the idle time that starts the hand-over, s (default 1.5; Sec. 6.7.1 ~1.5-2).
    - ``countdown_s``: the boundary's countdown, s (default 3.5; Sec. 6.7.1 ~3-4; 0 hands over
      at once).
    - ``require_action``: the idle hand-over needs a human action in the turn (default true).
    - ``kappa``: the entropy threshold of Line 12, bits (default ``None``: 0.5 log2 n_g).
    - ``beta``: Line 16's fraction of the way to g', in (0, 1] (default 0.25).
    - ``domain``: s*'s optimisation domain, ``"local"`` (default, the 3 x 3 of Sec. 6.7.3) or
      ``"global"`` (Sec. 6.9).
    - ``gain``: the controller's gain, 1/s (default 5: saturated until 0.04 m from x* at
      0.2 m/s).
    - ``arrival_tolerance``: arrival, as a fraction of a cell per axis (default 0.05: 5 mm and
      2.25 degrees on the default grid).
    - ``max_autonomy_s``: the longest autonomy turn, s (default 10).
    - ``centre``: which axes go to the centre of s*'s cell, ``"changed"`` (default) or ``"all"``.
    - ``end_in_human_turn``: autonomy targets stop short of the goals' success regions
      (default true); ``goal_margin``: by this fraction of the way to the region (0.25).
    - ``blend``: blending in the human's turn (default true, Sec. 6.7.1; false: u_f = u_h).
    - ``evidence``: ``"per-action"`` (default) or ``"per-tick"`` belief updates.
    - ``goal_evidence``: the inference's human at their own goal, ``"idle"`` (default: only
      eq. 6.1's epsilon part acts there) or ``"uniform"`` (every action as likely).
    - ``seed``: of the Control condition's distance draws (default 0).
    """

    condition: Condition = "disambiguation"
    idle_s: float = 1.5
    countdown_s: float = 3.5
    require_action: bool = True
    kappa: float | None = None
    beta: float = 0.25
    domain: Domain = "local"
    gain: float = 5.0
    arrival_tolerance: float = 0.05
    max_autonomy_s: float = 10.0
    centre: Centre = "changed"
    end_in_human_turn: bool = True
    goal_margin: float = 0.25
    blend: bool = True
    evidence: Evidence = "per-action"
    goal_evidence: GoalEvidence = "idle"
    seed: int = 0

    def __post_init__(self) -> None:
        if self.condition not in CONDITIONS:
            raise ValueError(f"condition must be one of {CONDITIONS}, not {self.condition!r}")
        if self.domain not in ("local", "global"):
            raise ValueError(f"domain must be 'local' or 'global', not {self.domain!r}")
        if self.centre not in ("changed", "all"):
            raise ValueError(f"centre must be 'changed' or 'all', not {self.centre!r}")
        if self.evidence not in ("per-action", "per-tick"):
            raise ValueError(f"evidence must be 'per-action' or 'per-tick', not {self.evidence!r}")
        if self.goal_evidence not in ("idle", "uniform"):
            raise ValueError(
                f"goal_evidence must be 'idle' or 'uniform', not {self.goal_evidence!r}"
            )
        positive = ("idle_s", "gain", "arrival_tolerance", "max_autonomy_s")
        for name in positive:
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive number, not {value!r}")
        if not (math.isfinite(self.countdown_s) and self.countdown_s >= 0.0):
            raise ValueError(f"countdown_s must be non-negative, not {self.countdown_s!r}")
        if self.kappa is not None and not (math.isfinite(self.kappa) and self.kappa >= 0.0):
            raise ValueError(f"kappa must be a non-negative number of bits, not {self.kappa!r}")
        if not (math.isfinite(self.beta) and 0.0 < self.beta <= 1.0):
            raise ValueError(f"beta must be in (0, 1], not {self.beta!r}")
        if not (math.isfinite(self.goal_margin) and 0.0 <= self.goal_margin < 1.0):
            raise ValueError(f"goal_margin must be in [0, 1), not {self.goal_margin!r}")

    def resolved_kappa(self, n_goals: int) -> float:
        """kappa in bits: the given value, or 0.5 log2 n_g."""
        return 0.5 * math.log2(n_goals) if self.kappa is None else self.kappa

    def to_json(self) -> JSON:
        return {
            "condition": self.condition,
            "idle_s": self.idle_s,
            "countdown_s": self.countdown_s,
            "require_action": self.require_action,
            "kappa": self.kappa,
            "beta": self.beta,
            "domain": self.domain,
            "gain": self.gain,
            "arrival_tolerance": self.arrival_tolerance,
            "max_autonomy_s": self.max_autonomy_s,
            "centre": self.centre,
            "end_in_human_turn": self.end_in_human_turn,
            "goal_margin": self.goal_margin,
            "blend": self.blend,
            "evidence": self.evidence,
            "goal_evidence": self.goal_evidence,
            "seed": self.seed,
        }

    @classmethod
    def from_json(cls, data: JSON) -> TurnTakingParameters:
        return cls(**{k: data[k] for k in cls().to_json() if k in data})


@dataclass(frozen=True)
class NudgePlan:
    """What the autonomy does in one turn, fixed when the turn starts (Lines 12-16).

    ``strategy``: ``"disambiguate"`` (H > kappa, s*), ``"goal"`` (H <= kappa, beta toward g')
    or ``"control"``; ``kind``: Sec. 6.4.3's case of the move (``"none"``, ``"mode"``,
    ``"location"``, ``"both"``); ``start``/``target``: poses (x, y, theta) at the start of the
    turn and where the robot is driven; ``start_mode``/``mode`` and ``mode_actions`` (issued on
    the first tick); ``entropy`` H(b_g^t) in bits and ``kappa`` (``None`` in the Control
    condition, which does not test it); ``goals``: g' (the tied goals whose mean is the target
    in the Control condition); ``goal_pose`` their (mean) pose; ``fraction``: beta for
    ``"goal"``, 1 otherwise; ``kept``: the share of the planned path kept by
    ``end_in_human_turn`` (1: not shortened); ``distance``/``distance_max``: the Control
    condition's drawn distance and its bound, in cells; ``choice``: s* (``DisambiguationChoice``)
    and ``s_star_pose`` the pose of its cell; ``turn``: the autonomy turn's number (from 1).
    """

    strategy: Strategy
    kind: Nudge
    start: Pose
    target: Pose
    start_mode: int
    mode: int
    mode_actions: tuple[str, ...]
    entropy: float
    kappa: float | None
    goals: tuple[int, ...]
    goal_pose: Pose | None
    fraction: float
    kept: float
    distance: float | None
    distance_max: float | None
    choice: DisambiguationChoice | None
    s_star_pose: Pose | None
    turn: int

    def to_json(self) -> JSON:
        out: JSON = {
            "strategy": self.strategy,
            "kind": self.kind,
            "turn": self.turn,
            "start": _pose_json(self.start),
            "target": _pose_json(self.target),
            "start_mode": self.start_mode,
            "mode": self.mode,
            "mode_actions": list(self.mode_actions),
            "entropy": _r(self.entropy),
            "kappa": None if self.kappa is None else _r(self.kappa),
            "goals": list(self.goals),
            "goal_pose": None if self.goal_pose is None else _pose_json(self.goal_pose),
            "fraction": _r(self.fraction),
            "kept": _r(self.kept),
            "distance": None if self.distance is None else _r(self.distance),
            "distance_max": None if self.distance_max is None else _r(self.distance_max),
            "s_star": None,
        }
        if self.choice is not None and self.s_star_pose is not None:
            c = self.choice
            out["s_star"] = {
                "cell": list(c.coordinates[:-1]),
                "mode": c.coordinates[-1],
                "pose": _pose_json(self.s_star_pose),
                "D": _r(c.metric),
                "information": _r(c.information),
                "distance": _r(c.distance),
                "current_D": _r(c.current_metric),
                "state": c.state,
                "candidates": c.candidates,
                "ties": c.ties,
                "steps": c.steps,
                "domain": c.domain,
                "unit": c.unit,
            }
        return out


@dataclass(frozen=True)
class TurnStep:
    """One tick: ``command`` for ``world.step`` and ``internals``, the JSON record (the same
    attribute names as ``pipeline.Assisted``); ``turn`` the state after the tick."""

    command: Command
    internals: JSON
    turn: Turn


class TurnTaking:
    """Algorithm 4 over one point-robot trial (module docstring).

    - ``world``: the trial's ``PointRobotModes`` (read every tick; never stepped here).
    - ``mdp``: its ``GridMDP`` (``GridMDP.from_point_robot``).
    - ``inference``: ``InterfaceBayes`` over the MDP's policies (eq. 6.7), the belief b_g.
    - ``disambiguation``: D(s) and s* over the same likelihoods (eqs. 6.15-6.16).
    - ``parameters``: ``TurnTakingParameters`` (default: its defaults).
    - ``rho``: alpha's (rho1, rho2, rho3) (default ``Rho.chapter6(n_g)``; one goal: alpha = rho3).
    - ``mapping``: the true mapping f for phi_m = f(a) without an interface layer (default the
      sip-and-puff's under the world's paradigm, Sec. 6.7.1).
    - ``interface``: chapter 4's ``InterfaceAssist`` (phi_m from keys or pressure, Algorithm 2
      on the human's command) for ``step``; default none.

    ``from_world`` builds all of it from a world. Per tick: ``tick(now, dt, phi_m, command)``
    (phi_m and the human's command given) or ``step(command, dt, held, pressed, pressure,
    now)`` (as ``SharedControl.step``).
    """

    def __init__(
        self,
        world: PointRobotModes,
        mdp: GridMDP,
        inference: InterfaceBayes,
        disambiguation: Disambiguation,
        parameters: TurnTakingParameters | None = None,
        rho: Rho | None = None,
        mapping: ControlMapping | None = None,
        interface: InterfaceAssist | None = None,
    ) -> None:
        self.world = world
        self.mdp = mdp
        self.inference = inference
        self.disambiguation = disambiguation
        self.parameters = TurnTakingParameters() if parameters is None else parameters
        self.interface = interface
        self.n_goals = inference.n_goals
        if disambiguation.n_goals != self.n_goals or len(world.spec.goals) != self.n_goals:
            raise ValueError("the world, the inference and the disambiguation have other goals")
        if inference.n_states != mdp.n_states or disambiguation.mdp.n_states != mdp.n_states:
            raise ValueError("the inference and the disambiguation need the MDP's states")
        self.rho = (
            rho
            if rho is not None
            else (Rho.chapter6(self.n_goals) if self.n_goals >= 2 else Rho(0.0, 1.0, 0.8))
        )
        self.kappa = self.parameters.resolved_kappa(self.n_goals)
        if mapping is None:
            mapping = (
                interface.mapping
                if interface is not None
                else default_mapping("sip-and-puff", mdp.switching)
            )
        self.mapping = mapping
        self._phi: dict[str, str] = dict(mapping.pairs)
        spec = world.spec
        self.goal_poses: tuple[Pose, ...] = tuple((g.x, g.y, wrap_pi(g.theta)) for g in spec.goals)
        self.limits: Pose = world.speed_limits
        grid = world.grid
        self.cell: Pose = (grid.cell_width, grid.cell_height, grid.theta_bin)
        self.tolerance: Pose = (
            self.parameters.arrival_tolerance * self.cell[0],
            self.parameters.arrival_tolerance * self.cell[1],
            self.parameters.arrival_tolerance * self.cell[2],
        )
        self.rng = np.random.default_rng(self.parameters.seed)
        self.reset()

    @classmethod
    def from_world(
        cls,
        world: PointRobotModes,
        parameters: TurnTakingParameters | None = None,
        user: UserModel | None = None,
        mdp_parameters: MDPParameters | None = None,
        rho: Rho | None = None,
        lam: float = DEFAULT_LAMBDA,
        prior: npt.ArrayLike | None = None,
        interface: InterfaceAssist | None = None,
    ) -> TurnTaking:
        """Everything from the world: the MDP over its discretisation, value iteration for its
        goals' cells, InterfaceBayes with ``prior`` (default uniform) and D(s) with ``lam``
        (default 1.0, Sec. 6.7.3). ``user``: p(phi_i | a) and p(phi_m | phi_i) (default: the
        interface layer's, else the sip-and-puff mixture with w = 0.1 in both, the spec's
        default ``wUniform``). Costs one value iteration (a few ms on 10 x 10 x 8 x 3)."""
        mdp = GridMDP.from_point_robot(world, mdp_parameters)
        policies = mdp.solve(goal_cells(world))
        if user is None:
            if interface is not None:
                user = interface.user
            else:
                mapping = default_mapping("sip-and-puff", mdp.switching)
                user = UserModel.mixture(mapping, 0.1, 0.1)
        idle = (TurnTakingParameters() if parameters is None else parameters).goal_evidence
        inference = InterfaceBayes(
            mdp.idle_at_goals(policies) if idle == "idle" else policies.policy,
            user,
            mdp.actions,
            prior=prior,
        )
        # D(s) scores the next action issued: p(a | s, g, acting), uniform at g's goal.
        likelihoods = (
            interface_likelihoods(policies.policy, user, mdp.actions)
            if idle == "idle"
            else inference.likelihoods
        )
        disambiguation = Disambiguation(mdp, policies.goals, likelihoods, lam=lam)
        return cls(world, mdp, inference, disambiguation, parameters, rho, None, interface)

    # -- state ---------------------------------------------------------------------------------

    def reset(self) -> None:
        """Back to the start of a trial: the human's turn, the inference's prior."""
        self.inference.reset()
        self.rng = np.random.default_rng(self.parameters.seed)
        self.turn: Turn = "human"
        self.human_turns = 1
        self.autonomy_turns = 0
        self.plan: NudgePlan | None = None
        self._clock = 0.0
        self._autonomy_start = 0.0
        self._first_autonomy_tick = False
        self._begin_human(0.0)

    def _begin_human(self, now: float) -> None:
        self.turn = "human"
        self._turn_start = now
        self._acted = False
        self._last_action = now
        self._countdown_end = math.inf
        self._last_phi = NONE
        self._last_state = self.state_index()

    def state_index(self) -> int:
        """The flat index of s^t = ``world.discrete_state()`` in the MDP."""
        ix, iy, itheta, mode = self.world.discrete_state()
        shape = self.mdp.state_shape
        return ((ix * shape[1] + iy) * shape[2] + itheta) * shape[3] + mode

    @property
    def belief(self) -> FloatArray:
        """b_g^t (a copy)."""
        return self.inference.belief

    # -- per tick ------------------------------------------------------------------------------

    def step(
        self,
        command: Command,
        dt: float,
        held: Sequence[str] = (),
        pressed: Sequence[str] = (),
        pressure: float | None = None,
        now: float | None = None,
    ) -> TurnStep:
        """One tick as ``SharedControl.step``: the keyboard's ``command``, or with an interface
        layer the device action measured from ``held``/``pressed`` keys or ``pressure`` (and
        Algorithm 2 on it). ``now`` defaults to the sum of the earlier ticks' ``dt``."""
        time_now = self._clock if now is None else now
        layer: JSON | None = None
        if self.interface is not None:
            phi_m = self.interface.measure(held, pressed, pressure)
            if phi_m != NONE:
                checked = self.interface.step(self.world.task_view(), phi_m, self.belief)
                command, layer = checked.command, checked.internals
            else:
                command = Command()
        else:
            phi_m = self.measured(command)
        result = self.tick(time_now, dt, phi_m, command)
        if layer is not None:
            result.internals["interface"] = layer
        return result

    def measured(self, command: Command) -> str:
        """phi_m = f(a) for the command's task-level action a: its first mode action f maps,
        else movePos/moveNeg by the sign of the active axis' velocity; ``"none"`` otherwise."""
        for action in command.actions:
            phi = self._phi.get(action)
            if phi is not None:
                return phi
        velocity = self._velocity(command)
        axes = self.world.mode_axes[self.world.mode]
        if len(axes) == 1:
            v = velocity[next(iter(axes))]
            if v != 0.0:
                return self._phi.get(CONTROL_ACTIONS[0] if v > 0 else CONTROL_ACTIONS[1], NONE)
        return NONE

    def tick(self, now: float, dt: float, phi_m: str, command: Command) -> TurnStep:
        """One tick of Algorithm 4 at time ``now`` (s) lasting ``dt`` (s): ``phi_m`` is the
        measured interface-level action (``"none"`` for none) and ``command`` the human's
        command u_h (normalised velocity and mode actions). Returns the command for the world."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, not {dt!r}")
        self._clock = now + dt
        p = self.parameters
        events: list[str] = []
        velocity = self._velocity(command)
        active = phi_m != NONE or any(v != 0.0 for v in velocity) or bool(command.actions)
        if self.turn == "autonomy":
            arrived = self._arrived()
            if arrived or now >= self._autonomy_start + p.max_autonomy_s - TIME_EPS:
                events.append("arrived" if arrived else "autonomy_timeout")
                self.human_turns += 1
                self._begin_human(now)
                events.append("human_turn")
            else:
                return self._autonomy_tick(now, dt, events, active)
        if self.turn == "countdown":
            if active:
                self.turn = "human"
                events.append("countdown_cancelled")
            elif now >= self._countdown_end - TIME_EPS:
                return self._start_autonomy(now, dt, events, active)
            else:
                return self._countdown_tick(now, events)
        if active:
            return self._human_tick(now, dt, phi_m, command, velocity, events)
        if (self._acted or not p.require_action) and now >= self._last_action + p.idle_s - TIME_EPS:
            self.turn = "countdown"
            self._countdown_end = self._last_action + p.idle_s + p.countdown_s
            events.append("countdown")
            if now >= self._countdown_end - TIME_EPS:
                return self._start_autonomy(now, dt, events, active)
            return self._countdown_tick(now, events)
        return self._human_tick(now, dt, phi_m, command, velocity, events)

    # -- the human's turn (Lines 1-10) ---------------------------------------------------------

    def _human_tick(
        self,
        now: float,
        dt: float,
        phi_m: str,
        command: Command,
        velocity: Pose,
        events: list[str],
    ) -> TurnStep:
        p = self.parameters
        world = self.world
        s = self.state_index()
        if phi_m != NONE or any(v != 0.0 for v in velocity) or command.actions:
            self._acted = True
            self._last_action = now
        updated = False
        if phi_m != NONE and (
            p.evidence == "per-tick" or phi_m != self._last_phi or s != self._last_state
        ):
            self.inference.update(s, phi_m)
            updated = True
        self._last_phi = phi_m
        self._last_state = s
        belief = self.inference.belief
        g_star = int(np.argmax(belief))
        p_star = float(belief[g_star])
        axes = world.mode_axes[world.mode]
        u_h = tuple(v if k in axes else 0.0 for k, v in enumerate(velocity))
        u_a = self._drive(world.pose, self.goal_poses[g_star], dt)
        moving = any(v != 0.0 for v in u_h)
        alpha = 0.0
        if moving and p.blend:
            alpha = self.rho.rho3 if self.n_goals == 1 else self.rho(p_star)
        u_f = (
            tuple(
                min(max(alpha * a + (1.0 - alpha) * h, -1.0), 1.0)
                for a, h in zip(u_a, u_h, strict=True)
            )
            if moving
            else (0.0, 0.0, 0.0)
        )
        out = Command(velocity=u_f, actions=command.actions, all_axes=True)
        record = self._record(now, events, belief, g_star, p_star, s)
        idle = None if not self._acted else max(0.0, now - self._last_action)
        record.update(
            {
                "phi_m": phi_m,
                "belief_updated": updated,
                "alpha": _r(alpha),
                "u_h": [_r(v) for v in u_h],
                "u_a": [_r(v) for v in u_a],
                "u_f": [_r(v) for v in u_f],
                "idle": None if idle is None else _r(idle),
                "idle_left": None if idle is None else _r(max(0.0, p.idle_s - idle)),
            }
        )
        return TurnStep(out, record, self.turn)

    def _countdown_tick(self, now: float, events: list[str]) -> TurnStep:
        p = self.parameters
        left = max(0.0, self._countdown_end - now)
        belief = self.inference.belief
        g_star = int(np.argmax(belief))
        record = self._record(now, events, belief, g_star, float(belief[g_star]), None)
        record["countdown_left"] = _r(left)
        record["countdown_progress"] = _r(1.0 - left / p.countdown_s) if p.countdown_s else 1.0
        return TurnStep(Command(velocity=(0.0, 0.0, 0.0)), record, self.turn)

    # -- the autonomy's turn (Lines 11-16) -----------------------------------------------------

    def _start_autonomy(self, now: float, dt: float, events: list[str], active: bool) -> TurnStep:
        self.turn = "autonomy"
        self.autonomy_turns += 1
        self._autonomy_start = now
        self._first_autonomy_tick = True
        events.append("autonomy_turn")
        self.plan = self._plan()
        return self._autonomy_tick(now, dt, events, active)

    def _plan(self) -> NudgePlan:
        """Lines 12-16 (or the Control condition) from s^t at the start of the turn."""
        world = self.world
        belief = self.inference.belief
        h = entropy(belief, "bits")
        start = world.pose
        mode = world.mode
        if self.parameters.condition == "control":
            return self._plan_control(belief, h, start, mode)
        if h > self.kappa:
            return self._plan_disambiguate(belief, h, start, mode)
        tied = self._tied(belief)
        goal = self._mean_pose(tied)
        beta = self.parameters.beta
        planned = (
            start[0] + beta * (goal[0] - start[0]),
            start[1] + beta * (goal[1] - start[1]),
            start[2] + beta * wrap_pi(goal[2] - start[2]),
        )
        return self._move_plan("goal", start, planned, mode, h, tied, goal, self.kappa, beta)

    def _plan_disambiguate(self, belief: FloatArray, h: float, start: Pose, mode: int) -> NudgePlan:
        """Lines 13-14: s* = argmax D(s) over the domain around s^t (eq. 6.16)."""
        current = self.state_index()
        choice = self.disambiguation.best_state(
            current, belief, self.parameters.domain, self.autonomy_turns
        )
        ix, iy, itheta, target_mode = choice.coordinates
        centre = cell_centre((ix, iy, itheta), self.world.grid)
        here = pose_to_cell(start, self.world.grid)
        if self.parameters.centre == "all":
            planned = (centre[0], centre[1], start[2] + wrap_pi(centre[2] - start[2]))
        else:
            planned = (
                centre[0] if ix != here.ix else start[0],
                centre[1] if iy != here.iy else start[1],
                start[2] + wrap_pi(centre[2] - start[2]) if itheta != here.itheta else start[2],
            )
        target, kept = self._stop_short(start, planned)
        return NudgePlan(
            strategy="disambiguate",
            kind=choice.nudge,
            start=start,
            target=target,
            start_mode=mode,
            mode=target_mode,
            mode_actions=self.mdp.switching.path(mode, target_mode),
            entropy=h,
            kappa=self.kappa,
            goals=(int(np.argmax(belief)),),
            goal_pose=None,
            fraction=1.0,
            kept=kept,
            distance=None,
            distance_max=None,
            choice=choice,
            s_star_pose=centre,
            turn=self.autonomy_turns,
        )

    def _plan_control(self, belief: FloatArray, h: float, start: Pose, mode: int) -> NudgePlan:
        """Sec. 6.7.3's Control condition: toward the (mean of the tied) most probable goal(s),
        a distance drawn uniformly within the local neighbourhood, mode unchanged."""
        tied = self._tied(belief)
        goal = self._mean_pose(tied)
        radius = self.disambiguation.radius
        grid = self.world.grid
        sizes = (grid.nx, grid.ny, grid.ntheta)
        here = pose_to_cell(start, grid)
        # Work in cell units, where the neighbourhood is a box of (2 r + 1) cells per axis.
        position = (start[0] / self.cell[0], start[1] / self.cell[1], start[2] / self.cell[2])
        error = (
            (goal[0] - start[0]) / self.cell[0],
            (goal[1] - start[1]) / self.cell[1],
            wrap_pi(goal[2] - start[2]) / self.cell[2],
        )
        direction = [e if r > 0 else 0.0 for e, r in zip(error, radius, strict=True)]
        length = math.sqrt(sum(d * d for d in direction))
        reach = 0.0
        drawn = 0.0
        planned = start
        if length > 0.0:
            unit = [d / length for d in direction]
            reach = length
            for k, (u, r) in enumerate(zip(unit, radius, strict=True)):
                if u == 0.0:
                    continue
                if k == 2:
                    # Heading bins are centred on k 2 pi / ntheta; the axis wraps around.
                    low, high = here[k] - r - 0.5, here[k] + r + 0.5
                    # The heading in bin units, unwrapped next to its bin's index.
                    offset = here[k] + math.remainder(position[k] - here[k], sizes[k])
                    bound = (high - offset) / u if u > 0 else (low - offset) / u
                else:
                    low, high = max(0, here[k] - r), min(sizes[k], here[k] + r + 1)
                    bound = (high - position[k]) / u if u > 0 else (low - position[k]) / u
                reach = min(reach, bound)
            reach = max(0.0, reach)
            drawn = float(self.rng.uniform(0.0, reach)) if reach > 0.0 else 0.0
            planned = (
                start[0] + drawn * unit[0] * self.cell[0],
                start[1] + drawn * unit[1] * self.cell[1],
                start[2] + drawn * unit[2] * self.cell[2],
            )
        return self._move_plan(
            "control", start, planned, mode, h, tied, goal, None, 1.0, drawn, reach
        )

    def _move_plan(
        self,
        strategy: Strategy,
        start: Pose,
        planned: Pose,
        mode: int,
        h: float,
        goals: tuple[int, ...],
        goal_pose: Pose,
        kappa: float | None,
        fraction: float,
        distance: float | None = None,
        distance_max: float | None = None,
    ) -> NudgePlan:
        """The plan of a nudge that moves towards ``goal_pose`` in the current mode (the Goal
        and Control conditions): ``planned`` stopped short of the other goals, no switch."""
        target, kept = self._stop_short(start, planned)
        return NudgePlan(
            strategy=strategy,
            kind="location" if self._differs(start, target) else "none",
            start=start,
            target=target,
            start_mode=mode,
            mode=mode,
            mode_actions=(),
            entropy=h,
            kappa=kappa,
            goals=goals,
            goal_pose=goal_pose,
            fraction=fraction,
            kept=kept,
            distance=distance,
            distance_max=distance_max,
            choice=None,
            s_star_pose=None,
            turn=self.autonomy_turns,
        )

    def _autonomy_tick(self, now: float, dt: float, events: list[str], active: bool) -> TurnStep:
        plan = self.plan
        assert plan is not None
        actions: tuple[str, ...] = ()
        if self._first_autonomy_tick:
            actions = plan.mode_actions
            self._first_autonomy_tick = False
        velocity = self._drive(self.world.pose, plan.target, dt)
        belief = self.inference.belief
        g_star = int(np.argmax(belief))
        record = self._record(now, events, belief, g_star, float(belief[g_star]), None)
        record["nudge"] = plan.to_json()
        record["autonomy_elapsed"] = _r(now - self._autonomy_start)
        record["human_input_ignored"] = active
        record["u_a"] = [_r(v) for v in velocity]
        return TurnStep(
            Command(velocity=velocity, actions=actions, all_axes=True), record, "autonomy"
        )

    def _arrived(self) -> bool:
        plan = self.plan
        if plan is None or self.world.mode != plan.mode or self._first_autonomy_tick:
            return False
        x, y, theta = self.world.pose
        tx, ty, ttheta = plan.target
        tol = self.tolerance
        return (
            abs(tx - x) <= tol[0]
            and abs(ty - y) <= tol[1]
            and abs(wrap_pi(ttheta - theta)) <= tol[2]
        )

    # -- geometry ------------------------------------------------------------------------------

    def _drive(self, pose: Pose, target: Pose, dt: float) -> Pose:
        """The normalised velocity of x_dot = gain (x* - x), scaled down as a whole so that no
        axis exceeds its speed limit (a straight line to x*); gain at most 1/dt."""
        gain = min(self.parameters.gain, 1.0 / dt)
        limits = self.limits
        vx = gain * (target[0] - pose[0]) / limits[0]
        vy = gain * (target[1] - pose[1]) / limits[1]
        vt = gain * wrap_pi(target[2] - pose[2]) / limits[2]
        top = max(abs(vx), abs(vy), abs(vt))
        if top > 1.0:
            return (vx / top, vy / top, vt / top)
        return (vx, vy, vt)

    def _tied(self, belief: FloatArray) -> tuple[int, ...]:
        top = float(belief.max())
        return tuple(int(g) for g in np.flatnonzero(belief >= top - TIE_TOLERANCE))

    def _mean_pose(self, goals: tuple[int, ...]) -> Pose:
        """The mean of the goals' poses (the heading as the circular mean)."""
        poses = [self.goal_poses[g] for g in goals]
        n = len(poses)
        heading = math.atan2(sum(math.sin(p[2]) for p in poses), sum(math.cos(p[2]) for p in poses))
        return (sum(p[0] for p in poses) / n, sum(p[1] for p in poses) / n, heading)

    def _differs(self, a: Pose, b: Pose) -> bool:
        return any(abs(d) > t for d, t in zip(self._error(a, b), self.tolerance, strict=True))

    @staticmethod
    def _error(a: Pose, b: Pose) -> Pose:
        return (b[0] - a[0], b[1] - a[1], wrap_pi(b[2] - a[2]))

    def _stop_short(self, start: Pose, planned: Pose) -> tuple[Pose, float]:
        """``planned`` moved back along the straight path from ``start`` to (1 - goal_margin)
        of where the path first enters a goal's success region, and the share kept."""
        spec = self.world.spec
        if not self.parameters.end_in_human_turn or self.world.waypoints_visited < len(
            spec.turnLocations
        ):
            return self._wrapped(planned), 1.0
        delta = self._error(start, planned)
        goals = range(self.n_goals) if spec.targetGoal is None else (spec.targetGoal,)
        entries = [
            f
            for g in goals
            if (
                f := _entry(
                    start, delta, self.goal_poses[g], spec.positionThreshold, spec.angleThreshold
                )
            )
            is not None
        ]
        if not entries:
            return self._wrapped(planned), 1.0
        kept = (1.0 - self.parameters.goal_margin) * min(entries)
        target = (
            start[0] + kept * delta[0],
            start[1] + kept * delta[1],
            start[2] + kept * delta[2],
        )
        return self._wrapped(target), kept

    @staticmethod
    def _wrapped(pose: Pose) -> Pose:
        return (pose[0], pose[1], wrap_pi(pose[2]))

    # -- records -------------------------------------------------------------------------------

    def _velocity(self, command: Command) -> Pose:
        if not command.velocity:
            return (0.0, 0.0, 0.0)
        if len(command.velocity) != 3:
            raise ValueError(f"velocity has {len(command.velocity)} components; expected 3 or none")
        vx, vy, vt = (float(v) for v in command.velocity)
        return (vx, vy, vt)

    def _record(
        self,
        now: float,
        events: list[str],
        belief: FloatArray,
        g_star: int,
        p_star: float,
        state: int | None,
    ) -> JSON:
        s = self.state_index() if state is None else state
        return {
            "protocol": "turn-taking",
            "turn": self.turn,
            "events": events,
            "time": _r(now),
            "turn_time": _r(
                now - (self._autonomy_start if self.turn == "autonomy" else self._turn_start)
            ),
            "human_turns": self.human_turns,
            "autonomy_turns": self.autonomy_turns,
            "countdown_left": None,
            "countdown_progress": None,
            "state": list(self.mdp.state(s)),
            "belief": [_r(b) for b in belief],
            "entropy": _r(entropy(belief, "bits")),
            "kappa": _r(self.kappa),
            "inferred_goal": g_star,
            "p_star": _r(p_star),
            "alpha": 0.0,
            "nudge": None,
        }

    def describe(self) -> JSON:
        """The configuration, as sent to the client and stored with the trial (as
        ``SharedControl.describe``)."""
        return self.to_json()

    def keys(self, world_keys: dict[str, str]) -> dict[str, str]:
        """The keys of the trial's help: the world's, or the emulated device's."""
        return world_keys if self.interface is None else self.interface.keys()

    def restore(self, internals: JSON) -> None:
        """A reconnect continues with the human's turn from the last logged belief (the turn's
        clocks start afresh: the participant was away)."""
        belief = internals.get("belief")
        if isinstance(belief, list) and len(belief) == len(self.belief):
            p = np.clip(np.asarray(belief, dtype=float), 0.0, None)
            if p.sum() > 0:
                self.inference.reset(prior=p / p.sum())

    def to_json(self) -> JSON:
        """The configuration, as stored with the trial."""
        return {
            "kind": "turn-taking",
            "parameters": self.parameters.to_json(),
            "kappa_bits": self.kappa,
            "rho": self.rho.to_json(),
            "mapping": self.mapping.to_json(),
            "inference": self.inference.to_json(),
            "disambiguation": self.disambiguation.to_json(),
            "controller": {
                "kind": "linear-ds",
                "gain": self.parameters.gain,
                "speed_limits": list(self.limits),
                "tolerance": list(self.tolerance),
            },
            "interface": None if self.interface is None else self.interface.describe(),
        }


def _entry(start: Pose, delta: Pose, goal: Pose, radius: float, angle: float) -> float | None:
    """The smallest f in [0, 1] with start + f delta inside the goal's success region (position
    error <= ``radius`` and heading error <= ``angle``), or None. The heading moves by
    f delta[2] from start[2] and may pass the goal's heading +- 2 pi."""
    wx, wy = start[0] - goal[0], start[1] - goal[1]
    a = delta[0] * delta[0] + delta[1] * delta[1]
    b = 2.0 * (delta[0] * wx + delta[1] * wy)
    c = wx * wx + wy * wy - radius * radius
    if a == 0.0:
        if c > 0.0:
            return None
        position = (0.0, 1.0)
    else:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return None
        root = math.sqrt(disc)
        position = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a))
    e0 = wrap_pi(start[2] - goal[2])
    best: float | None = None
    for k in (-1, 0, 1):
        e = e0 + 2.0 * math.pi * k
        if delta[2] == 0.0:
            if abs(e) > angle:
                continue
            heading = (0.0, 1.0)
        else:
            lo, hi = (-angle - e) / delta[2], (angle - e) / delta[2]
            heading = (min(lo, hi), max(lo, hi))
        low = max(position[0], heading[0], 0.0)
        high = min(position[1], heading[1], 1.0)
        if low <= high and (best is None or low < best):
            best = low
    return best
