"""Information-theoretic intent disambiguation over states (Sec. 6.4.3, eqs. 6.13-6.16).

For every state s the conditional mutual information between the goal and the interface-level
action the user would issue there (eq. 6.13),

    I(s) = sum_{g^{t-1}} b_g^{t-1} sum_{g^t} p(g^t | g^{t-1})
           sum_{phi_m} p(phi_m | g^t, s) log [p(phi_m | g^t, s) / p(phi_m | s)]
         = E_{g^t ~ b'} KL[p(phi_m | g^t, s) || p(phi_m | s)]                        (eq. 6.14)

with b' = b^{t-1} P the belief carried through the goal transitions (eq. 6.12; P = I when no
matrix is given) and p(phi_m | s) = sum_g b'_g p(phi_m | g, s). p(phi_m | g, s) is the array of
``stimuli.shared_control.inference.interface_bayes.interface_likelihoods``, the policy of
eq. 6.1 marginalised through p(phi_i | a) and p(phi_m | phi_i). It is computed exactly, by
enumerating goals and interface-level actions, for all states at once: I(s) = H[p(phi_m | s)]
- sum_g b'_g H[p(phi_m | g, s)], where the conditional entropies depend only on the model and
are computed once. Rounding can leave a difference of ~1e-16 below zero; it is clipped to 0
(I >= 0 exactly). Units: bits by default (``unit="nats"``).

**Monte Carlo** (eq. 6.14 "can be estimated using Monte Carlo techniques by generating samples
according to the generative model in Figure 6.1"): ``mutual_information_mc`` draws N samples
per state g ~ b', a ~ p(a | s, g), phi_i ~ p(phi_i | a), phi_m ~ p(phi_m | phi_i) and offers
three estimators:

- ``"plugin"``: the mutual information of the empirical joint of (g, phi_m). It is biased
  upwards: E[I_hat] - I = (m_{g,phi} - m_g - m_phi + 1) / (2N) nats + O(1/N^2) (Miller 1955;
  Panzeri & Treves 1996), m counting the cells with non-zero probability (for full supports
  (|G| - 1)(|Phi_m| - 1) / (2N)). Where every goal's policy picks the same action (I = 0) the
  estimate is still positive on average, 2N I_hat being chi-square with that many degrees of
  freedom. With |G| = 3 and the sip-and-puff's 4 actions that is 3/N nats, 0.0043 bits at
  N = 1000.
- ``"miller-madow"``: the plug-in estimate minus that first-order bias, with the m counted from
  the samples (unbiased to first order; can be slightly negative).
- ``"density"``: the sample mean of log p(phi_m | g, s) / p(phi_m | s) with the exact
  densities: unbiased, standard error sqrt(Var[log ratio] / N). It needs the model's
  densities, which the plug-in estimators do not (they only need a simulator).

**Metric and optimiser.** D(s) = I(s) - lambda sum_g b_g^{t-1} ||g - Psi_q(s)|| (eq. 6.15),
the distance in cells of the grid over ``distance_axes`` (default: every axis of Q) times
``distance_scale`` (per axis, default 1), the shorter way round on periodic axes (the
heading). lambda defaults to 1.0 (Sec. 6.7.3); Fig. 6.4 uses lambda = 0. s* = argmax D(s)
(eq. 6.16) over a domain:

- ``"local"``: Sec. 6.7.3's "local neighborhood grid of size 3 x 3 centered around the state
  s^t". The 3 x 3 is over the position axes (x, y), the shaded cells of Fig. 6.6, so the
  default ``radius`` is (1, 1) on the first two axes of Q with any further axis (the heading
  theta of the point robot) held at its current value; ``radius=1`` spans every axis
  (3 x 3 x 3). The domain includes every mode, because Sec. 6.4.3 lists a mode switch alone,
  a move alone, or both as the transitions to s* (and D varies most across modes, Fig. 6.4);
  ``all_modes=False`` keeps the current mode.
- ``"global"``: the whole state space (the alternative the discussion of Sec. 6.9 raises).

D is often flat (lambda = 0 and many states alike, Fig. 6.4). Values within
``tie_tolerance`` of the maximum are tied, and a tie goes to the candidate the fewest actions
away (Manhattan cells plus mode switches; the current state first), then to the lowest flat
index: the smallest nudge that is as informative.

``expected_margin`` is the one-step ground truth of the Sec. 6.4.3 validation: the expected
difference between the first and second largest entries of b_g^t after the phi_m the user
would issue in s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.user_models import UserModel
from stimuli.shared_control.autonomy.mdp import GoalPolicies, GridMDP
from stimuli.shared_control.inference.interface_bayes import (
    check_belief,
    check_transition,
    interface_likelihoods,
    task_aligned,
)

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
JSON = dict[str, Any]
Unit = Literal["bits", "nats"]
Domain = Literal["local", "global"]
Estimator = Literal["plugin", "miller-madow", "density"]
Nudge = Literal["none", "mode", "location", "both"]
#: Sec. 6.4.3's cases of the move to s*, by (location changes, mode changes).
NUDGES: dict[tuple[bool, bool], Nudge] = {
    (False, False): "none",
    (False, True): "mode",
    (True, False): "location",
    (True, True): "both",
}
ESTIMATORS: tuple[Estimator, ...] = ("plugin", "miller-madow", "density")
#: Sec. 6.7.3: "lambda was set to be 1.0".
DEFAULT_LAMBDA = 1.0
#: D values this close to the maximum count as tied.
TIE_TOLERANCE = 1e-9
# The Monte Carlo sampler keeps at most this many (state, sample, outcome) cells in memory.
_CHUNK_CELLS = 1 << 21


def _scale(unit: Unit) -> float:
    if unit not in ("bits", "nats"):
        raise ValueError(f"unit must be 'bits' or 'nats', not {unit!r}")
    return 1.0 / math.log(2.0) if unit == "bits" else 1.0


def _states(states: npt.ArrayLike | None, n_states: int) -> IntArray | slice:
    if states is None:
        return slice(None)
    index = np.asarray(states, dtype=np.int64).reshape(-1)
    if index.size and (index.min() < 0 or index.max() >= n_states):
        raise ValueError(f"states must be indices in 0..{n_states - 1}")
    return index


def _likelihoods(likelihoods: npt.ArrayLike) -> FloatArray:
    p = np.asarray(likelihoods, dtype=np.float64)
    if p.ndim != 3:
        raise ValueError(f"p(phi_m | g, s) must have shape (n_g, |S|, |Phi_m|), not {p.shape}")
    return p


def predicted_belief(belief: npt.ArrayLike, transition: npt.ArrayLike | None = None) -> FloatArray:
    """b'_{g^t} = sum_{g^{t-1}} b_g^{t-1} p(g^t | g^{t-1}) (eq. 6.12); b itself without P."""
    b = check_belief(belief, np.asarray(belief).shape[0])
    matrix = check_transition(transition, b.shape[0])
    if matrix is None:
        return b
    predicted: FloatArray = b @ matrix
    return predicted


def negative_entropies(likelihoods: npt.ArrayLike) -> FloatArray:
    """sum_phi p(phi | g, s) log p(phi | g, s) (0 log 0 = 0), nats, (n_g, |S|)."""
    p = _likelihoods(likelihoods)
    logs = np.log(np.where(p > 0.0, p, 1.0))
    result: FloatArray = np.einsum("gsf,gsf->gs", p, logs)
    return result


def mutual_information(
    likelihoods: npt.ArrayLike,
    belief: npt.ArrayLike,
    transition: npt.ArrayLike | None = None,
    states: npt.ArrayLike | None = None,
    unit: Unit = "bits",
    neg_entropies: FloatArray | None = None,
) -> FloatArray:
    """I(phi_m; g | history, s) of eq. 6.13, exactly, for ``states`` (default all).

    ``likelihoods`` p(phi_m | g, s), (n_g, |S|, |Phi_m|); ``belief`` b_g^{t-1}; ``transition``
    p(g^t | g^{t-1}) (default none, eq. 6.7's delta). ``neg_entropies`` may pass
    ``negative_entropies(likelihoods)`` precomputed.
    """
    p = _likelihoods(likelihoods)
    b = predicted_belief(check_belief(belief, p.shape[0]), transition)
    select = _states(states, p.shape[1])
    inner = negative_entropies(p[:, select]) if neg_entropies is None else neg_entropies[:, select]
    return _information(p[:, select], inner, b) * _scale(unit)


def _information(sub: FloatArray, inner: FloatArray, predicted: FloatArray) -> FloatArray:
    """Eq. 6.13 in nats from p(phi_m | g, s) and its negative entropies over the same states."""
    marginal = np.einsum("g,gsf->sf", predicted, sub)
    logs = np.log(np.where(marginal > 0.0, marginal, 1.0))
    information = predicted @ inner - np.einsum("sf,sf->s", marginal, logs)
    result: FloatArray = np.maximum(information, 0.0)
    return result


def plugin_bias(
    support_joint: int, support_goals: int, support_actions: int, samples: int, unit: Unit = "bits"
) -> float:
    """The plug-in estimator's first-order bias (m_{g,phi} - m_g - m_phi + 1) / (2N)."""
    return (support_joint - support_goals - support_actions + 1) / (2.0 * samples) * _scale(unit)


def mutual_information_mc(
    policy: npt.ArrayLike,
    user: UserModel,
    actions: Sequence[str],
    belief: npt.ArrayLike,
    rng: np.random.Generator,
    samples: int = 1000,
    transition: npt.ArrayLike | None = None,
    states: npt.ArrayLike | None = None,
    estimator: Estimator = "plugin",
    unit: Unit = "bits",
) -> FloatArray:
    """A Monte Carlo estimate of eq. 6.14 from ``samples`` draws per state of the generative
    model of Fig. 6.1 (module docstring for the estimators and their bias).

    ``policy`` p(a | s, g), (n_g, |S|, |A|) with A in the order of ``actions``; ``user`` the
    interface models; ``belief`` b_g^{t-1}; ``rng`` the only source of randomness.
    """
    if estimator not in ESTIMATORS:
        raise ValueError(f"estimator must be one of {ESTIMATORS}, not {estimator!r}")
    if samples < 1:
        raise ValueError(f"samples must be at least 1, not {samples}")
    pi = np.asarray(policy, dtype=np.float64)
    n_goals = pi.shape[0]
    b = predicted_belief(check_belief(belief, n_goals), transition)
    select = _states(states, pi.shape[1])
    pi = pi[:, select]
    internal = task_aligned(user, actions)
    distortion = user.distortion.matrix
    n_states, n_actions = pi.shape[1], pi.shape[2]
    n_phi = distortion.shape[1]
    exact = (
        interface_likelihoods(pi, user, actions) if estimator == "density" else np.empty((0, 0, 0))
    )
    cum_goal = _cumulative(b)
    cum_policy = _cumulative(pi)
    cum_internal = _cumulative(internal)
    cum_distortion = _cumulative(distortion)
    result = np.empty(n_states)
    chunk = max(1, _CHUNK_CELLS // (samples * max(n_actions, n_goals, n_phi)))
    for start in range(0, n_states, chunk):
        rows = np.arange(start, min(start + chunk, n_states))
        shape = (rows.size, samples)
        g = _draw(np.broadcast_to(cum_goal, (*shape, n_goals)), rng)
        a = _draw(cum_policy[g, rows[:, None]], rng)
        phi_i = _draw(cum_internal[a], rng)
        phi_m = _draw(cum_distortion[phi_i], rng)
        if estimator == "density":
            own = exact[g, rows[:, None], phi_m]
            mixed = np.einsum("g,gsf->sf", b, exact[:, rows])[np.arange(rows.size)[:, None], phi_m]
            result[rows] = np.mean(np.log(own / mixed), axis=1)
            continue
        local = np.arange(rows.size)[:, None]
        cells = (local * n_goals + g) * n_phi + phi_m
        counts = np.bincount(cells.ravel(), minlength=rows.size * n_goals * n_phi)
        joint = counts.reshape(rows.size, n_goals, n_phi) / samples
        result[rows] = _plugin(joint)
        if estimator == "miller-madow":
            m_joint = np.count_nonzero(joint, axis=(1, 2))
            m_goal = np.count_nonzero(joint.sum(axis=2), axis=1)
            m_phi = np.count_nonzero(joint.sum(axis=1), axis=1)
            result[rows] -= (m_joint - m_goal - m_phi + 1) / (2.0 * samples)
    scaled: FloatArray = result * _scale(unit)
    return scaled


def _cumulative(p: FloatArray) -> FloatArray:
    cum = np.cumsum(p, axis=-1)
    # Ending every row at exactly 1 keeps a draw u < 1 inside the outcomes with mass, even
    # when trailing outcomes have none (a goal with zero belief).
    result: FloatArray = cum / cum[..., -1:]
    return result


def _draw(cumulative: FloatArray, rng: np.random.Generator) -> IntArray:
    """One index per leading cell by inverting the last axis' cumulative distribution."""
    u = rng.random(cumulative.shape[:-1])
    index: IntArray = (u[..., None] >= cumulative).sum(axis=-1).astype(np.int64)
    return index


def _plugin(joint: FloatArray) -> FloatArray:
    goals = joint.sum(axis=2, keepdims=True)
    phis = joint.sum(axis=1, keepdims=True)
    outer = goals * phis
    ratio = np.where(joint > 0.0, joint / np.where(outer > 0.0, outer, 1.0), 1.0)
    result: FloatArray = np.einsum("sgf,sgf->s", joint, np.log(ratio))
    return result


def goal_distances(
    mdp: GridMDP,
    goals: npt.ArrayLike,
    axes: Sequence[int] | None = None,
    scale: Sequence[float] | None = None,
) -> FloatArray:
    """||g - Psi_q(s)|| for every goal and state (n_g, |S|): Euclidean over ``axes`` (default
    all of Q) in cells times ``scale`` per axis, the shorter way round on periodic axes."""
    cells = np.asarray(goals, dtype=np.float64).reshape(-1, mdp.ndim)
    chosen = list(range(mdp.ndim)) if axes is None else [int(k) for k in axes]
    factors = np.ones(len(chosen)) if scale is None else np.asarray(scale, dtype=np.float64)
    if factors.shape != (len(chosen),) or np.any(factors < 0.0):
        raise ValueError(f"scale needs {len(chosen)} non-negative entries")
    delta = np.abs(cells[:, None, chosen] - mdp.locations[None, :, chosen])
    size = np.array(mdp.shape, dtype=np.float64)[chosen]
    periodic = np.array(mdp.periodic)[chosen]
    delta = np.where(periodic, np.minimum(delta, size - delta), delta) * factors
    result: FloatArray = np.sqrt(np.sum(delta * delta, axis=2))
    return result


def expected_margin(
    likelihoods: npt.ArrayLike,
    belief: npt.ArrayLike,
    transition: npt.ArrayLike | None = None,
    states: npt.ArrayLike | None = None,
) -> FloatArray:
    """E_{phi_m ~ p(phi_m | s)} [b_(1)^t - b_(2)^t]: the expected gap between the largest and
    second largest goal probabilities after one measured action in s (eq. 6.6/6.7), the
    ground truth of the Sec. 6.4.3 validation. One goal: the gap to 0, i.e. 1."""
    p = _likelihoods(likelihoods)
    b = predicted_belief(check_belief(belief, p.shape[0]), transition)
    sub = p[:, _states(states, p.shape[1])]
    joint = b[:, None, None] * sub  # p(g, phi_m | s), (n_g, k, |Phi_m|)
    marginal = joint.sum(axis=0)
    if p.shape[0] == 1:
        result_one: FloatArray = marginal.sum(axis=1)
        return result_one
    top = np.partition(joint, p.shape[0] - 2, axis=0)[-2:]
    # Sum over phi_m of p(phi_m | s) (b_(1) - b_(2)): the normaliser p(phi_m | s) cancels.
    result: FloatArray = np.sum(top[1] - top[0], axis=1)
    return result


@dataclass(frozen=True)
class DisambiguationChoice:
    """s* of eq. 6.16 and what a live trial logs about it.

    ``state``/``current``: flat indices of s* and of s^t; ``metric``, ``information`` and
    ``distance``: D(s*), I(s*) and sum_g b_g ||g - Psi_q(s*)||; ``current_metric``: D(s^t);
    ``nudge``: ``"none"`` (s* = s^t), ``"mode"`` (only a mode switch), ``"location"`` (only a
    move) or ``"both"``, the cases (a)-(c) of Sec. 6.4.3; ``steps``: the fewest actions from s^t
    to s*; ``ties``: how many candidates shared the maximum.
    """

    state: int
    coordinates: tuple[int, ...]
    current: int
    current_coordinates: tuple[int, ...]
    metric: float
    information: float
    distance: float
    current_metric: float
    domain: Domain
    candidates: int
    ties: int
    steps: int
    nudge: Nudge
    lam: float
    unit: Unit
    turn: int | None = None

    def to_json(self) -> JSON:
        return {
            "state": self.state,
            "coordinates": list(self.coordinates),
            "current": self.current,
            "current_coordinates": list(self.current_coordinates),
            "metric": self.metric,
            "information": self.information,
            "distance": self.distance,
            "current_metric": self.current_metric,
            "domain": self.domain,
            "candidates": self.candidates,
            "ties": self.ties,
            "steps": self.steps,
            "nudge": self.nudge,
            "lambda": self.lam,
            "unit": self.unit,
            "turn": self.turn,
        }


class Disambiguation:
    """D(s) (eq. 6.15) and s* (eq. 6.16) for one trial's MDP, goals and interface models.

    - ``mdp``: the ``GridMDP``; ``goals``: the goal locations (n_g, dim Q) in its grid.
    - ``likelihoods``: p(phi_m | g, s), (n_g, |S|, |Phi_m|) (``from_policies`` computes it).
    - ``lam``: lambda (default 1.0, Sec. 6.7.3; Fig. 6.4 uses 0).
    - ``radius``/``all_modes``: the local domain (default 3 x 3 over the first two axes, every
      mode; module docstring).
    - ``transition``: p(g^t | g^{t-1}) (default none, eq. 6.7's delta).
    - ``unit``: of I and D, ``"bits"`` (default) or ``"nats"``.
    - ``distance_axes``/``distance_scale``: the regulariser's norm (default: every axis of Q,
      in cells).
    - ``tie_tolerance``: D values this close count as tied (default 1e-9).

    The conditional entropies and goal distances are precomputed, so a call costs one pass
    over the candidate states.
    """

    def __init__(
        self,
        mdp: GridMDP,
        goals: npt.ArrayLike,
        likelihoods: npt.ArrayLike,
        lam: float = DEFAULT_LAMBDA,
        radius: int | Sequence[int] = (1, 1),
        all_modes: bool = True,
        transition: npt.ArrayLike | None = None,
        unit: Unit = "bits",
        distance_axes: Sequence[int] | None = None,
        distance_scale: Sequence[float] | None = None,
        tie_tolerance: float = TIE_TOLERANCE,
    ) -> None:
        p = _likelihoods(likelihoods)
        if p.shape[1] != mdp.n_states:
            raise ValueError(f"likelihoods cover {p.shape[1]} states, the MDP {mdp.n_states}")
        if not (math.isfinite(lam) and lam >= 0.0):
            raise ValueError(f"lambda must be finite and non-negative, not {lam}")
        _scale(unit)
        self.mdp = mdp
        self.goals = np.asarray(goals, dtype=np.int64).reshape(-1, mdp.ndim)
        if self.goals.shape[0] != p.shape[0]:
            raise ValueError(f"{self.goals.shape[0]} goals but likelihoods for {p.shape[0]}")
        self.likelihoods = p
        self.neg_entropies = negative_entropies(p)
        self.lam = float(lam)
        self.radius = mdp.radii(radius)
        self.all_modes = all_modes
        self.transition = check_transition(transition, self.n_goals)
        self.unit: Unit = unit
        self.distance_axes = None if distance_axes is None else tuple(int(k) for k in distance_axes)
        self.distance_scale = (
            None if distance_scale is None else tuple(float(x) for x in distance_scale)
        )
        self.distances = goal_distances(mdp, self.goals, self.distance_axes, self.distance_scale)
        self.tie_tolerance = tie_tolerance

    @classmethod
    def from_policies(
        cls,
        mdp: GridMDP,
        policies: GoalPolicies,
        user: UserModel,
        lam: float = DEFAULT_LAMBDA,
        radius: int | Sequence[int] = (1, 1),
        all_modes: bool = True,
        transition: npt.ArrayLike | None = None,
        unit: Unit = "bits",
        distance_axes: Sequence[int] | None = None,
        distance_scale: Sequence[float] | None = None,
        tie_tolerance: float = TIE_TOLERANCE,
    ) -> Disambiguation:
        """From value iteration's policies (eq. 6.1) and the user's interface models."""
        return cls(
            mdp,
            policies.goals,
            interface_likelihoods(policies.policy, user, mdp.actions),
            lam,
            radius,
            all_modes,
            transition,
            unit,
            distance_axes,
            distance_scale,
            tie_tolerance,
        )

    @property
    def n_goals(self) -> int:
        return int(self.likelihoods.shape[0])

    def _beliefs(self, belief: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """b^{t-1} validated, and b' = b^{t-1} P (eq. 6.12)."""
        b = check_belief(belief, self.n_goals)
        return b, b if self.transition is None else b @ self.transition

    def _evaluate(
        self, belief: FloatArray, predicted: FloatArray, select: IntArray | slice
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(D, I, distance term) over ``select``."""
        information = _information(
            self.likelihoods[:, select], self.neg_entropies[:, select], predicted
        ) * _scale(self.unit)
        distance: FloatArray = belief @ self.distances[:, select]
        metric: FloatArray = information - self.lam * distance if self.lam else information
        return metric, information, distance

    def mutual_information(
        self, belief: npt.ArrayLike, states: npt.ArrayLike | None = None
    ) -> FloatArray:
        """I(s) of eq. 6.13 for ``states`` (default all)."""
        b, predicted = self._beliefs(belief)
        return self._evaluate(b, predicted, _states(states, self.mdp.n_states))[1]

    def distance(self, belief: npt.ArrayLike, states: npt.ArrayLike | None = None) -> FloatArray:
        """sum_g b_g^{t-1} ||g - Psi_q(s)||, eq. 6.15's regulariser without lambda."""
        b = check_belief(belief, self.n_goals)
        result: FloatArray = b @ self.distances[:, _states(states, self.mdp.n_states)]
        return result

    def metric(self, belief: npt.ArrayLike, states: npt.ArrayLike | None = None) -> FloatArray:
        """D(s) of eq. 6.15 for ``states`` (default all)."""
        b, predicted = self._beliefs(belief)
        return self._evaluate(b, predicted, _states(states, self.mdp.n_states))[0]

    def candidates(self, state: int, domain: Domain = "local") -> IntArray:
        """The optimisation domain of eq. 6.16 around ``state``, in flat-index order."""
        if domain == "global":
            return np.arange(self.mdp.n_states, dtype=np.int64)
        if domain == "local":
            return self.mdp.neighbourhood(state, self.radius, self.all_modes)
        raise ValueError(f"domain must be 'local' or 'global', not {domain!r}")

    def best_state(
        self,
        state: int,
        belief: npt.ArrayLike,
        domain: Domain = "local",
        turn: int | None = None,
    ) -> DisambiguationChoice:
        """s* = argmax D(s) over the domain around the current state ``state`` (eq. 6.16);
        ties go to the nearest candidate (module docstring). ``turn`` is passed through to the
        log."""
        current = int(state)
        if not 0 <= current < self.mdp.n_states:
            raise ValueError(f"state {state} is not one of the {self.mdp.n_states} states")
        candidates = self.candidates(current, domain)
        b, predicted = self._beliefs(belief)
        select: IntArray | slice = slice(None) if domain == "global" else candidates
        values, information, distance = self._evaluate(b, predicted, select)
        tied = np.flatnonzero(values >= values.max() - self.tie_tolerance)
        steps = self.mdp.step_distance(current, candidates[tied])
        order = np.lexsort((candidates[tied], steps))[0]
        pick = int(tied[order])
        chosen = int(candidates[pick])
        # Every domain holds the current state (radius >= 0, its own mode).
        here = int(np.searchsorted(candidates, current))
        moved = bool(np.any(self.mdp.locations[chosen] != self.mdp.locations[current]))
        switched = bool(self.mdp.modes[chosen] != self.mdp.modes[current])
        return DisambiguationChoice(
            state=chosen,
            coordinates=self.mdp.state(chosen),
            current=current,
            current_coordinates=self.mdp.state(current),
            metric=float(values[pick]),
            information=float(information[pick]),
            distance=float(distance[pick]),
            current_metric=float(values[here]),
            domain=domain,
            candidates=int(candidates.size),
            ties=int(tied.size),
            steps=int(steps[order]),
            nudge=NUDGES[moved, switched],
            lam=self.lam,
            unit=self.unit,
            turn=turn,
        )

    def to_json(self) -> JSON:
        return {
            "kind": "information-disambiguation",
            "mdp": self.mdp.to_json(),
            "goals": self.goals.tolist(),
            "lambda": self.lam,
            "radius": list(self.radius),
            "all_modes": self.all_modes,
            "transition": None if self.transition is None else self.transition.tolist(),
            "unit": self.unit,
            "distance_axes": None if self.distance_axes is None else list(self.distance_axes),
            "distance_scale": None if self.distance_scale is None else list(self.distance_scale),
            "tie_tolerance": self.tie_tolerance,
        }
