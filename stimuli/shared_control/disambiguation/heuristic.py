"""Heuristic intent disambiguation over control modes (Sec. 5.2, Algorithm 3).

Notation (Sec. 5.2.1): n_g goals g^i with positions x_g (and orientations, for the 6-D arm),
the belief p(t) over them, the controllable dimensions K (translational, then rotational:
angular velocities about the world x, y, z axes, as ``Arm6Dof.task_view()`` orders them),
the control modes M (each a list of indices into K; a dimension may be in several modes) and
e^k, the unit command along dimension k.

**Forward projection (Sec. 5.2.3, Algorithm 3 lines 1-10).** From p(t_a) and x_r(t_a) the
command u_h = +e^k (and, separately, -e^k) is held from t_a to t_c in steps of Delta t. Each
step first updates the belief with UpdateIntent(p(t), u_h; Theta) at the pose x_r(t) (line 4)
and then moves the robot with SimulateKinematics (line 5): point-like kinematics, x_r moves
at ``speeds[k]`` (SI units per second; the unit command's speed, the world's speed limit)
along k, or the hand turns at ``speeds[k]`` rad/s about world axis k - d_t, the orientation
q(t) = [cos(phi/2), sin(phi/2) e] (x) q(t_a). p_k(t_b) is the belief after (t_b - t_a) /
Delta t updates and p_k(t_c) after (t_c - t_a) / Delta t (both multiples of Delta t;
t_a = 0 here, so ``t_b`` and ``t_c`` are horizons in seconds). All 2 |K| directions (and,
in ``evaluate_many``, many start states) are projected as one batch: the input term of the
field does not depend on p, so it is evaluated for every step at once and only the Euler
recursion loops over the steps.

**UpdateIntent.** The field-theoretic inference of eq. 5.7 (``DynamicField``, the default,
rebuilt batched by ``BatchedField`` from the field's public parameters: identical to
``DynamicField.update`` for Delta t <= tau), or for Table 5.1 the confidence functions
C1 (proximity, R = 0.3 m) and C2 (directedness) of Sec. 5.3.1 normalised into a belief
(``ConfidenceBelief``, memoryless; ``BatchedConfidence``). The field's agreement term needs
u_a,g^rot, the potential-field autonomy of Sec. 5.5 in orientation space, recomputed at every
projected orientation and normalised as the live pipeline does (divided by the rotational
speeds, clipped to [-1, 1]); only the rotational part of u_a enters eq. 5.7.

**Features (Sec. 5.2.4), per direction.** With p = p_k(t_b):

- Gamma_k = max_i p^i (eq. 5.1);
- Lambda_k = sum_i sum_{j >= i} |p^i - p^j| (eq. 5.2);
- Omega_k = the largest minus the second largest p^i (eq. 5.3), the probabilities taken as a
  multiset: two goals sharing the maximum give Omega_k = 0 (removing "the" maximum removes
  one of them); with a single goal the second largest is taken as 0;
- Upsilon_k = sum_i sum_{j >= i} |dp^i/dx_k - dp^j/dx_k| (eq. 5.4) with the finite
  difference dp/dx_k = (p_k(t_c) - p_k(t_b)) / (x_k(t_c) - x_k(t_b)), the displacement along
  k in the denominator as written (metres, or radians for a rotational k);
- D_k^+- = w Gamma_k Lambda_k Omega_k + (1 - w) Upsilon_k (eq. 5.5), D_k = D_k^+ + D_k^-,
  D_m = sum_{k in m} D_k, m* = argmax_m D_m, k* = argmax_k D_k.

**Degenerate cases (this platform's choices; the dissertation does not discuss them).**

- *Workspace.* ``workspace`` None (default): no limits, as the dissertation's point-like
  kinematics, so x_k(t_c) - x_k(t_b) = speeds[k] (t_c - t_b) is never zero. With a box the
  projected position is clipped onto it (the robot stops at the face, as the arm world does)
  while the belief keeps seeing the commanded u_h, as a live field does when the user pushes
  against a wall; a start outside the box is first clipped onto it.
- *Zero or small displacements.* A direction whose actual travel from t_b to t_c is at most
  ``min_travel`` times the commanded travel is *blocked*: the robot cannot make the motion
  that Algorithm 3 scores, so its D^+- is 0 (its Gamma, Lambda, Omega are still reported and
  Upsilon is 0; no division by zero). Partly clipped directions use their actual
  displacement, which raises Upsilon by at most 1 / ``min_travel``.
- *Ties.* Values within ``tolerance`` (relative to max(1, max |D|)) of the maximum tie. k* is
  None when all D_k tie (Table 5.1's NULL, e.g. C1 far from every goal) and otherwise the
  first of the tied dimensions. m* is None when all D_m tie and no current mode is given,
  else the current mode; among tied maxima the current mode wins if it is one (no needless
  switch), otherwise the first. ``Disambiguation.reason`` says which case applied.
- *Belief.* p(t_a) is renormalised (a logged belief rounded to 6 digits need not sum to 1).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from stimuli.geometry import quat_multiply, rotation_vectors
from stimuli.interfaces.devices import ROBOTS, mode_table
from stimuli.shared_control.autonomy.potential_field import PotentialField
from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.confidence import (
    ConfidenceBelief,
    DirectednessConfidence,
    ProximityConfidence,
    proximity,
    unit_rows,
)
from stimuli.shared_control.inference.dynamic_field import DynamicField, Simplex
from stimuli.shared_control.task import TaskView

JSON = dict[str, Any]
IntArray = npt.NDArray[np.int64]
BoolArray = npt.NDArray[np.bool_]
Modes = tuple[tuple[int, ...], ...]

#: Below this a rotation's sin(angle / 2) counts as 0 (as in ``potential_field``).
_TINY = 1e-12
#: ``DynamicField``'s "settled" threshold for its substeps.
_SETTLED = 1e-12
#: Significant digits of the logged D's and features (``to_json``).
_DIGITS = 6

#: ``choose`` status codes.
UNIQUE, TIED, ALL_EQUAL = 0, 1, 2


# -- small batched helpers -------------------------------------------------------------------


def pairwise_spread(values: FloatArray) -> FloatArray:
    """sum_i sum_{j >= i} |v^i - v^j| over the last axis (the sums of eqs. 5.2 and 5.4).

    With the values sorted ascending, v_(0) <= ... <= v_(n-1), the sum is
    sum_k (2k - n + 1) v_(k): O(n log n) instead of the n^2 pairs.
    """
    n = values.shape[-1]
    ordered = np.sort(values, axis=-1)
    result: FloatArray = ordered @ (2.0 * np.arange(n) - (n - 1))
    return result


def simplex_rows(v: FloatArray, simplex: Simplex = "projection") -> FloatArray:
    """``dynamic_field.constrain`` applied to every row of ``v`` (..., n): by default
    ``project_to_simplex``, the Euclidean projection onto {p >= 0, sum p = 1} (Duchi et al.
    2008), with the same fast path (a row that already is a distribution up to 1e-9 is only
    renormalised); ``"clip-renormalise"``: ``clip_renormalise`` per row."""
    if simplex == "clip-renormalise":
        clipped = np.maximum(v, 0.0)
        sums = clipped.sum(axis=-1, keepdims=True)
        empty = sums[..., 0] <= 0.0
        out: FloatArray = clipped / np.where(empty[..., None], 1.0, sums)
        if empty.any():
            out[empty] = simplex_rows(v[empty])
        return out
    total = v.sum(axis=-1, keepdims=True)
    fast = (v.min(axis=-1, keepdims=True) >= 0.0) & (np.abs(total - 1.0) < 1e-9)
    result: FloatArray = v / np.where(fast, total, 1.0)
    slow = ~fast[..., 0]
    if slow.any():  # the field's Euler step keeps sum p = 1, so mostly only clipped rows
        rows = v[slow]
        ordered = -np.sort(-rows, axis=-1)
        excess = np.cumsum(ordered, axis=-1) - 1.0
        kept = np.count_nonzero(ordered * np.arange(1, v.shape[-1] + 1) > excess, axis=-1)
        theta = excess[np.arange(len(rows)), kept - 1] / kept  # kept >= 1 always
        projected = np.maximum(rows - theta[:, None], 0.0)
        result[slow] = projected / projected.sum(axis=-1, keepdims=True)
    return result


def orientation_autonomy(
    field: PotentialField, orientations: FloatArray, goal_quats: FloatArray
) -> FloatArray:
    """``PotentialField.orientation`` for many current orientations (..., 4) at once: the
    angular velocities u_a,g^rot of Sec. 5.5, shape (..., n_g, 3), same floors, coincident-goal
    rule and speed cap as the field's."""
    q = goal_quats / np.linalg.norm(goal_quats, axis=-1, keepdims=True)
    current = orientations / np.linalg.norm(orientations, axis=-1, keepdims=True)
    others = (np.abs(q @ q.T) < math.cos(0.5 * field.min_angle)).astype(float)
    to_goals = rotation_vectors(q, current)
    sq = np.maximum(np.einsum("...i,...i->...", to_goals, to_goals), field.min_angle**2)
    repel = to_goals / (-field.mu_angular * sq)[..., None]
    u: FloatArray = to_goals + np.einsum("gi,...ir->...gr", others, repel)
    cap = field.max_angular_speed
    if cap is not None:
        norm = np.sqrt(np.einsum("...i,...i->...", u, u))
        u = u * (cap / np.maximum(norm, cap))[..., None]
    return u


def axis_rotations(axis: int, angles: FloatArray) -> FloatArray:
    """Unit quaternions (..., 4) of rotations by ``angles`` about world axis ``axis`` (0-2)."""
    out = np.zeros((*angles.shape, 4))
    out[..., 0] = np.cos(0.5 * angles)
    out[..., 1 + axis] = np.sin(0.5 * angles)
    return out


# -- UpdateIntent for a batch ----------------------------------------------------------------


@runtime_checkable
class BatchedInference(Protocol):
    """UpdateIntent (Algorithm 3, line 4) for B projections at once.

    ``project`` gets the start beliefs (B, n_g), the positions (S, B, d_t) at which updates
    1..S happen (update j sees x_r(t_a + (j - 1) Delta t)), the held commands (B, |K|), the
    goals (n_g, d_t), Delta t, and u_a,g^rot (S, B, n_g, r) normalised (None when not needed
    or unavailable); it returns the belief after each update, (S, B, n_g).
    """

    @property
    def uses_autonomy(self) -> bool:
        """Whether ``project`` reads u_a (so the caller computes it)."""
        ...

    @property
    def memoryless(self) -> bool:
        """Whether the belief after an update depends only on that update's inputs (not on
        the belief before it), so the caller may pass only the steps it reads."""
        ...

    def project(
        self,
        belief: FloatArray,
        positions: FloatArray,
        commands: FloatArray,
        goals: FloatArray,
        dt: float,
        autonomy: FloatArray | None,
    ) -> FloatArray: ...

    def to_json(self) -> JSON: ...


class BatchedField:
    """Eq. 5.7 (``DynamicField``) as a ``BatchedInference``, from the field's public
    parameters (tau, excitation kappa, inhibition iota, switch probability epsilon, prior pi,
    radius R, max_substeps): the same input term lambda sigma(xi) as ``DynamicField.drive`` and
    the same explicit Euler step with the simplex constraint as ``DynamicField.update``. The
    field itself is never reset or updated. With Delta t > tau the substeps stop once every
    row has settled (the field checks its one row), a difference below 1e-12.
    """

    uses_autonomy = True
    memoryless = False

    def __init__(self, field: DynamicField) -> None:
        self.field = field

    def constants(self, n_goals: int) -> tuple[FloatArray, float, float]:
        """(pull, decay, iota) of ``DynamicField.reset(n_goals)``: without input
        dp/dt = pull - decay p, and iota is the off-diagonal inhibition."""
        f = self.field
        if f.prior is not None and len(f.prior) != n_goals:
            raise ValueError(f"the field's prior is for {len(f.prior)} goals, not {n_goals}")
        pi = np.full(n_goals, 1.0 / n_goals) if f.prior is None else f.prior
        others = max(n_goals - 1, 1)
        epsilon = f.switch_probability if n_goals > 1 else 0.0
        stay = 1.0 - epsilon - epsilon / others
        # dp/dt without input: (r - P^T p) / tau with r = P^T pi and P^T p = stay p + leak
        pull: FloatArray = stay * pi / f.tau
        iota = f.excitation / others if f.inhibition is None else f.inhibition
        return pull, stay / f.tau, iota

    def drive(
        self,
        positions: FloatArray,
        commands: FloatArray,
        goals: FloatArray,
        autonomy: FloatArray | None,
    ) -> FloatArray:
        """lambda sigma(xi(u_h; Theta)) for positions (S, B, d_t), commands (B, |K|) and
        u_a^rot (S, B, n_g, r): shape (S, B, n_g); zero for a zero command."""
        f = self.field
        d = goals.shape[1]
        offsets = goals - positions[..., None, :]
        lengths = np.sqrt(np.einsum("...i,...i->...", offsets, offsets))
        heading = unit_rows(commands[:, :d])
        directed = np.einsum("sbnd,bd->sbn", offsets, heading) / np.maximum(lengths, 1e-300)
        xi = 0.5 * directed + 0.5 + proximity(lengths, f.radius)
        if autonomy is not None and commands.shape[1] > d:
            # u_h^rot = 0 makes the agreement 0 whatever u_a is: only turning rows pay for it
            rows = np.flatnonzero(commands[:, d:].any(axis=1))
            turning = unit_rows(commands[rows, d:])
            xi[:, rows] += np.einsum("sbnr,br->sbn", unit_rows(autonomy[:, rows]), turning)
        s = 0.5 * np.tanh(0.5 * xi)
        _, _, iota = self.constants(goals.shape[0])
        result: FloatArray = (f.excitation + iota) * s - iota * s.sum(axis=-1, keepdims=True)
        result[:, ~commands.any(axis=1)] = 0.0
        return result

    def project(
        self,
        belief: FloatArray,
        positions: FloatArray,
        commands: FloatArray,
        goals: FloatArray,
        dt: float,
        autonomy: FloatArray | None,
    ) -> FloatArray:
        f = self.field
        pull, decay, _ = self.constants(goals.shape[0])
        drive = self.drive(positions, commands, goals, autonomy)
        substeps = max(1, math.ceil(dt / f.tau))
        h = dt / substeps
        keep = 1.0 - h * decay
        forcing = h * (pull + drive)  # the input is held over each step
        out = np.empty_like(drive)
        p = belief
        for j in range(len(drive)):
            for _ in range(min(substeps, f.max_substeps)):
                stepped = simplex_rows(keep * p + forcing[j], f.simplex)
                settled = substeps > 1 and float(np.abs(stepped - p).max()) < _SETTLED
                p = stepped
                if settled:
                    break
            out[j] = p
        return out

    def to_json(self) -> JSON:
        return self.field.to_json()


class BatchedConfidence:
    """C1 or C2 of Sec. 5.3.1 made a belief as ``ConfidenceBelief`` does (p = max(c, 0) /
    sum max(c, 0), uniform when no c is positive), for a batch. ``kind`` "c1":
    c = max(0, 1 - ||x_r - x_g|| / R) with R = ``radius`` (default 0.3 m, Sec. 5.3.2);
    "c2": c = u_h^trans . (x_g - x_r). Memoryless: the start belief is ignored."""

    uses_autonomy = False
    memoryless = True

    def __init__(self, kind: Literal["c1", "c2"], radius: float = 0.3) -> None:
        if kind not in ("c1", "c2"):
            raise ValueError(f"kind must be 'c1' or 'c2', not {kind!r}")
        if not radius > 0.0:
            raise ValueError("radius must be positive")
        self.kind = kind
        self.radius = radius

    def project(
        self,
        belief: FloatArray,
        positions: FloatArray,
        commands: FloatArray,
        goals: FloatArray,
        dt: float,
        autonomy: FloatArray | None,
    ) -> FloatArray:
        d = goals.shape[1]
        offsets = goals - positions[..., None, :]
        if self.kind == "c1":
            c = proximity(np.sqrt(np.einsum("...i,...i->...", offsets, offsets)), self.radius)
        else:
            c = np.einsum("sbnd,bd->sbn", offsets, commands[:, :d])
        positive = np.fmax(c, 0.0)
        peak = positive.max(axis=-1, keepdims=True)
        scaled = positive / np.where(peak > 0.0, peak, 1.0)
        total = scaled.sum(axis=-1, keepdims=True)
        uniform = 1.0 / goals.shape[0]
        result: FloatArray = np.where(
            peak > 0.0, scaled / np.where(peak > 0.0, total, 1.0), uniform
        )
        return result

    def to_json(self) -> JSON:
        if self.kind == "c1":
            return {"kind": "confidence-c1", "radius": self.radius}
        return {"kind": "confidence-c2"}


Inference = (
    DynamicField
    | ConfidenceBelief
    | ProximityConfidence
    | DirectednessConfidence
    | BatchedInference
    | Callable[[], DynamicField | ConfidenceBelief]
)


def batched_inference(inference: Inference | None, translational: int = 3) -> BatchedInference:
    """The batched UpdateIntent for Theta: a ``DynamicField`` (default: ``DynamicField()`` with
    ``translational`` translational dimensions), a factory returning one, C1/C2 as
    ``ProximityConfidence`` / ``DirectednessConfidence`` or wrapped in ``ConfidenceBelief``,
    or any ``BatchedInference``. ``TypeError`` for anything else (a scheme with memory the
    projection cannot copy)."""
    if inference is None:
        return BatchedField(DynamicField(translational_dims=translational))
    if isinstance(inference, DynamicField):
        if inference.translational_dims not in (None, translational):
            raise ValueError(
                f"the field has {inference.translational_dims} translational dimensions, "
                f"the disambiguation {translational}"
            )
        return BatchedField(inference)
    confidence = inference.confidence if isinstance(inference, ConfidenceBelief) else inference
    if isinstance(confidence, ProximityConfidence):
        return BatchedConfidence("c1", confidence.radius)
    if isinstance(confidence, DirectednessConfidence):
        return BatchedConfidence("c2")
    if isinstance(inference, BatchedInference):
        return inference
    if callable(inference) and not isinstance(inference, ConfidenceBelief):
        made = inference()
        if not isinstance(made, DynamicField | ConfidenceBelief):
            raise TypeError(f"an inference factory returned {type(made).__name__}")
        return batched_inference(made, translational)
    raise TypeError(f"no batched UpdateIntent for {type(confidence).__name__}")


# -- results ---------------------------------------------------------------------------------


def _json_floats(values: FloatArray) -> list[Any]:
    """Nested lists of ``values`` to 6 significant digits (D's span many orders of magnitude)."""
    rounded: list[Any] = np.vectorize(lambda v: float(f"{v:.{_DIGITS}g}"), otypes=[float])(
        values
    ).tolist()
    return rounded


@dataclass(frozen=True)
class DirectionFeatures:
    """The features of Sec. 5.2.4 for one direction sign (+e^k or -e^k) of every k: arrays of
    shape (..., |K|). ``gamma`` Gamma_k (eq. 5.1), ``lam`` Lambda_k (eq. 5.2), ``omega``
    Omega_k (eq. 5.3), ``upsilon`` Upsilon_k (eq. 5.4), ``d`` D_k^+- (eq. 5.5), ``travel``
    x_k(t_c) - x_k(t_b) (signed, after the workspace clip) and ``blocked`` where that travel
    was too short to count (D = 0, see the module docstring)."""

    gamma: FloatArray
    lam: FloatArray
    omega: FloatArray
    upsilon: FloatArray
    d: FloatArray
    travel: FloatArray
    blocked: BoolArray

    def row(self, i: int) -> DirectionFeatures:
        """The features of start state ``i`` of a batch."""
        return self._select((i,))

    def sign(self, s: int) -> DirectionFeatures:
        """From features of shape (P, 2, |K|), those of +e^k (``s`` 0) or -e^k (1)."""
        return self._select((slice(None), s))

    def _select(self, index: tuple[int | slice, ...]) -> DirectionFeatures:
        return DirectionFeatures(
            self.gamma[index],
            self.lam[index],
            self.omega[index],
            self.upsilon[index],
            self.d[index],
            self.travel[index],
            self.blocked[index],
        )

    @staticmethod
    def concatenate(parts: Sequence[DirectionFeatures]) -> DirectionFeatures:
        """The batches ``parts`` one after the other (along the first axis)."""
        return DirectionFeatures(
            np.concatenate([f.gamma for f in parts]),
            np.concatenate([f.lam for f in parts]),
            np.concatenate([f.omega for f in parts]),
            np.concatenate([f.upsilon for f in parts]),
            np.concatenate([f.d for f in parts]),
            np.concatenate([f.travel for f in parts]),
            np.concatenate([f.blocked for f in parts]),
        )

    def to_json(self) -> JSON:
        return {
            "gamma": _json_floats(self.gamma),
            "lambda": _json_floats(self.lam),
            "omega": _json_floats(self.omega),
            "upsilon": _json_floats(self.upsilon),
            "d": _json_floats(self.d),
            "travel": _json_floats(self.travel),
            "blocked": self.blocked.tolist(),
        }


def direction_features(
    p_b: FloatArray, p_c: FloatArray, travel: FloatArray, blocked: BoolArray, w: float
) -> DirectionFeatures:
    """Gamma, Lambda, Omega from p_k(t_b) and Upsilon from p_k(t_c) - p_k(t_b) over the travel
    x_k(t_c) - x_k(t_b), for beliefs (..., n_g) and travels (...); blocked entries get
    Upsilon = 0 and D = 0."""
    ordered = np.sort(p_b, axis=-1)
    gamma = ordered[..., -1]
    second = ordered[..., -2] if p_b.shape[-1] > 1 else np.zeros_like(gamma)
    omega = gamma - second
    n = p_b.shape[-1]
    lam: FloatArray = ordered @ (2.0 * np.arange(n) - (n - 1))
    spread = pairwise_spread(p_c - p_b)
    distance = np.abs(travel)
    upsilon = np.where(blocked, 0.0, spread / np.where(blocked, 1.0, distance))
    d = np.where(blocked, 0.0, w * gamma * lam * omega + (1.0 - w) * upsilon)
    return DirectionFeatures(gamma, lam, omega, upsilon, d, travel, blocked)


def choose(
    values: FloatArray, tolerance: float, current: int | None = None
) -> tuple[IntArray, IntArray]:
    """argmax over the last axis of ``values`` (P, n) with ties: values within
    ``tolerance`` * max(1, max |v|) of a row's maximum tie. Returns (choice, status) per row:
    status ``UNIQUE``; ``TIED`` (the current index if it is among the maxima, else the first
    of them); ``ALL_EQUAL`` (every value ties: the current index, or -1 without one)."""
    top = values.max(axis=-1, keepdims=True)
    slack = tolerance * np.maximum(1.0, np.abs(values).max(axis=-1, keepdims=True))
    best = values >= top - slack
    count = best.sum(axis=-1)
    choice = np.argmax(best, axis=-1).astype(np.int64)  # the first tied maximum
    status = np.where(count == 1, UNIQUE, TIED).astype(np.int64)
    status[count == values.shape[-1]] = ALL_EQUAL
    if current is not None:
        keep = best[:, current] & (status != UNIQUE)
        choice[keep] = current
    else:
        choice[status == ALL_EQUAL] = -1
    if values.shape[-1] == 1:  # one candidate: it is the choice, nothing to tie with
        choice[:], status[:] = 0, UNIQUE
    return choice, status


def mode_reason(
    status: int, mode: int, d_m: FloatArray, tolerance: float, current: int | None
) -> str:
    if status == UNIQUE:
        return "unique maximum of D_m"
    if status == ALL_EQUAL:
        if current is None:
            return "all D_m equal: no mode disambiguates better than another (no current mode)"
        return "all D_m equal: kept the current mode"
    slack = tolerance * max(1.0, float(np.abs(d_m).max()))
    tied = [int(i) for i in np.flatnonzero(d_m >= d_m.max() - slack)]
    if current is not None and mode == current:
        return f"tie between modes {tied}: kept the current mode"
    return f"tie between modes {tied}: the first of them"


@dataclass(frozen=True)
class Disambiguation:
    """One request's answer (Algorithm 3 and Sec. 5.2.4): D_k^+ (``d_plus``), D_k^-
    (``d_minus``), D_k (``d_k``), D_m (``d_m``, in the order of ``modes``), m* (``mode``) and
    k* (``dimension``), either None as the module docstring describes, ``reason`` for m*, the
    features per direction (``plus``, ``minus``; None from a ``LookupTable``), and
    ``source``: "direct" or "lookup"."""

    d_plus: FloatArray
    d_minus: FloatArray
    d_k: FloatArray
    d_m: FloatArray
    modes: Modes
    mode: int | None
    dimension: int | None
    reason: str
    plus: DirectionFeatures | None = None
    minus: DirectionFeatures | None = None
    source: str = "direct"

    def to_json(self) -> JSON:
        """What a live trial logs per request: the metric, m*, k*, D_m, D_k and the features."""
        out: JSON = {
            "metric": "disambiguation-heuristic",
            "source": self.source,
            "mode": self.mode,
            "dimension": self.dimension,
            "reason": self.reason,
            "modes": [list(m) for m in self.modes],
            "d_m": _json_floats(self.d_m),
            "d_k": _json_floats(self.d_k),
            "d_k_plus": _json_floats(self.d_plus),
            "d_k_minus": _json_floats(self.d_minus),
        }
        if self.plus is not None and self.minus is not None:
            out["features"] = {"plus": self.plus.to_json(), "minus": self.minus.to_json()}
        return out


@dataclass(frozen=True)
class DisambiguationBatch:
    """``Disambiguator.evaluate_many``: D_k^+-, D_m per start state (P, ...), m* and k* as
    arrays with -1 for None, and the status codes of ``choose`` for both."""

    plus: DirectionFeatures
    minus: DirectionFeatures
    d_m: FloatArray
    modes: Modes
    mode: IntArray
    mode_status: IntArray
    dimension: IntArray
    dimension_status: IntArray
    tolerance: float
    current: int | None

    @property
    def d_k(self) -> FloatArray:
        result: FloatArray = self.plus.d + self.minus.d
        return result

    def __len__(self) -> int:
        return len(self.mode)

    def result(self, i: int) -> Disambiguation:
        """Start state ``i`` as a ``Disambiguation``."""
        mode = int(self.mode[i])
        dimension = int(self.dimension[i])
        plus, minus = self.plus.row(i), self.minus.row(i)
        return Disambiguation(
            d_plus=plus.d,
            d_minus=minus.d,
            d_k=plus.d + minus.d,
            d_m=self.d_m[i],
            modes=self.modes,
            mode=None if mode < 0 else mode,
            dimension=None if dimension < 0 else dimension,
            reason=mode_reason(
                int(self.mode_status[i]), mode, self.d_m[i], self.tolerance, self.current
            ),
            plus=plus,
            minus=minus,
        )


# -- Algorithm 3 -----------------------------------------------------------------------------


def modes_for(interface: str, robot: str = "arm-6dof", variant: str | None = None) -> Modes:
    """The control modes of ``interface`` for ``robot`` as index lists into K
    (``stimuli.interfaces.devices.mode_table``, without the gripper): for the arm, Fig. 5.5's
    head array {v_x}, {v_y}, {v_z}, {omega_z}, {omega_y}, {omega_x} and 2-axis joystick
    {v_x, v_y}, {v_x, v_z}, {omega_z, omega_y}, {omega_x}."""
    axes = ROBOTS.get(robot, ())
    table = mode_table(interface, robot, variant)
    return tuple(tuple(axes.index(name) for name in mode) for mode in table)


def _as_array(value: npt.ArrayLike, name: str, shape: tuple[int | None, ...]) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != len(shape) or any(
        want is not None and have != want for have, want in zip(array.shape, shape, strict=True)
    ):
        raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite")
    return array


class Disambiguator:
    """Algorithm 3 and eq. 5.5 for one robot and mode set (see the module docstring).

    - ``modes``: M, each mode a sequence of indices into K (``modes_for`` gives Fig. 5.5's).
    - ``inference``: Theta's UpdateIntent (``batched_inference``; default None:
      ``DynamicField()`` with its defaults, tau = 10 s, kappa = 4 /s, R = 0.05 m).
    - ``translational``: d_t, the number of leading translational dimensions of K
      (default 3); ``rotational``: 0 (default) or 3, angular velocities about world x, y, z
      with quaternion orientations [w, x, y, z].
    - ``dt``: Delta t in seconds (default 0.05); ``t_b``, ``t_c``: t_b - t_a and t_c - t_a in
      seconds, multiples of ``dt`` with 0 < t_b < t_c (defaults 0.5 and 1.5: at the arm's
      0.2 m/s, 10 cm and 30 cm of motion).
    - ``w``: the weight of eq. 5.5 (default 0.5, "empirically set to 0.5").
    - ``speeds``: the speed of the unit command e^k per dimension, SI units per second
      (default 1 for every k; a world's ``speed_limits``).
    - ``autonomy``: the potential field giving u_a,g^rot for the field's agreement term
      (default None: ``PotentialField()``); ``agreement`` False (default True) leaves the
      term out, as the field does without u_a.
    - ``workspace``: (lower, upper) corners of the box x_r stays in (default None: no limit);
      ``min_travel``: the fraction of the commanded travel under which a direction is
      blocked (default 0.5).
    - ``tolerance``: the relative tolerance under which D's tie (default 1e-9).
    - ``chunk``: start states projected per batch in ``evaluate_many`` (default 256), which
      bounds the memory (about 0.2 MB per start state for the 6-D arm with 5 goals).
    """

    def __init__(
        self,
        modes: Sequence[Sequence[int]],
        inference: Inference | None = None,
        *,
        translational: int = 3,
        rotational: int = 0,
        dt: float = 0.05,
        t_b: float = 0.5,
        t_c: float = 1.5,
        w: float = 0.5,
        speeds: Sequence[float] | FloatArray | None = None,
        autonomy: PotentialField | None = None,
        agreement: bool = True,
        workspace: tuple[Sequence[float] | FloatArray, Sequence[float] | FloatArray] | None = None,
        min_travel: float = 0.5,
        tolerance: float = 1e-9,
        chunk: int = 256,
    ) -> None:
        if translational < 1 or rotational not in (0, 3):
            raise ValueError("need translational >= 1 and rotational 0 or 3")
        self.translational = translational
        self.rotational = rotational
        self.n_dims = translational + rotational
        self.modes: Modes = tuple(tuple(int(k) for k in mode) for mode in modes)
        if not self.modes or any(not m or len(set(m)) != len(m) for m in self.modes):
            raise ValueError("M needs at least one mode, each of distinct dimensions")
        if any(not 0 <= k < self.n_dims for m in self.modes for k in m):
            raise ValueError(f"a mode names a dimension outside K = 0..{self.n_dims - 1}")
        self.membership = np.zeros((self.n_dims, len(self.modes)))
        for i, mode in enumerate(self.modes):
            self.membership[list(mode), i] = 1.0
        if not (dt > 0.0 and 0.0 < t_b < t_c and math.isfinite(t_c)):
            raise ValueError("need dt > 0 and 0 < t_b < t_c")
        self.dt, self.t_b, self.t_c = float(dt), float(t_b), float(t_c)
        self.n_b, self.n_c = self._steps(t_b), self._steps(t_c)
        if not 0.0 <= w <= 1.0:
            raise ValueError("w must be in [0, 1]")
        self.w = float(w)
        self.speeds = (
            np.ones(self.n_dims)
            if speeds is None
            else _as_array(speeds, "speeds", (self.n_dims,)).copy()
        )
        if not np.all(self.speeds > 0.0):
            raise ValueError("speeds must be positive")
        self.model = batched_inference(inference, translational)
        self.autonomy = PotentialField() if autonomy is None else autonomy
        self.agreement = agreement
        self.workspace: tuple[FloatArray, FloatArray] | None = None
        if workspace is not None:
            lower = _as_array(workspace[0], "workspace lower", (translational,))
            upper = _as_array(workspace[1], "workspace upper", (translational,))
            if not np.all(lower < upper):
                raise ValueError("the workspace's lower corner must be below its upper corner")
            self.workspace = (lower.copy(), upper.copy())
        if not 0.0 <= min_travel < 1.0:
            raise ValueError("min_travel must be in [0, 1)")
        self.min_travel = float(min_travel)
        if not tolerance >= 0.0 or chunk < 1:
            raise ValueError("tolerance must be >= 0 and chunk >= 1")
        self.tolerance = float(tolerance)
        self.chunk = int(chunk)
        eye = np.eye(self.n_dims)
        # rows of a start state in (sign, k) order: +e^0 .. +e^{K-1}, -e^0 .. -e^{K-1}
        self._commands = np.concatenate((eye, -eye))
        self._signs = np.array([1.0, -1.0])

    def _steps(self, horizon: float) -> int:
        steps = round(horizon / self.dt)
        if steps < 1 or abs(steps * self.dt - horizon) > 1e-9 * max(1.0, horizon):
            raise ValueError(f"{horizon} s is not a positive multiple of dt = {self.dt} s")
        return steps

    @classmethod
    def for_task(
        cls, view: TaskView, inference: Inference | None = None, **options: Any
    ) -> Disambiguator:
        """A disambiguator for a live world's ``TaskView``: its modes, its speed limits as the
        unit command's speeds; ``options`` are the constructor's keywords."""
        d = len(view.translational)
        if view.translational != tuple(range(d)) or view.rotational not in (
            (),
            tuple(range(d, d + 3)),
        ):
            raise ValueError("need K ordered as translational axes, then 3 rotational ones")
        if view.rotational and view.orientation.shape != (4,):
            raise ValueError("rotational dimensions need a quaternion orientation (3-D hand)")
        modes = view.modes or (tuple(range(len(view.control_axes))),)
        options.setdefault("speeds", view.speed_limits)
        return cls(modes, inference, translational=d, rotational=len(view.rotational), **options)

    def evaluate_view(self, view: TaskView, belief: npt.ArrayLike) -> Disambiguation:
        """``evaluate`` at a ``TaskView``'s poses, with its active mode as the current mode."""
        return self.evaluate(
            belief,
            view.position,
            view.goal_positions,
            view.orientation if self.rotational else None,
            view.goal_orientations if self.rotational else None,
            current_mode=view.mode if 0 <= view.mode < len(self.modes) else None,
        )

    def evaluate(
        self,
        belief: npt.ArrayLike,
        position: npt.ArrayLike,
        goal_positions: npt.ArrayLike,
        orientation: npt.ArrayLike | None = None,
        goal_orientations: npt.ArrayLike | None = None,
        current_mode: int | None = None,
    ) -> Disambiguation:
        """Algorithm 3 for one request: p(t_a) (n_g,), x_r(t_a) (d_t,), the goals (n_g, d_t),
        and with rotational dimensions q_r (4,) and the goals' quaternions (n_g, 4);
        ``current_mode`` breaks ties (see the module docstring)."""
        batch = self.evaluate_many(
            np.asarray(belief, dtype=np.float64)[None],
            np.asarray(position, dtype=np.float64)[None],
            goal_positions,
            None if orientation is None else np.asarray(orientation, dtype=np.float64)[None],
            goal_orientations,
            current_mode,
        )
        return batch.result(0)

    def evaluate_many(
        self,
        beliefs: npt.ArrayLike,
        positions: npt.ArrayLike,
        goal_positions: npt.ArrayLike,
        orientations: npt.ArrayLike | None = None,
        goal_orientations: npt.ArrayLike | None = None,
        current_mode: int | None = None,
    ) -> DisambiguationBatch:
        """Algorithm 3 for P start states at once: beliefs (P, n_g) (or one (n_g,) for all),
        positions (P, d_t), orientations (P, 4) when rotational; same goals for all."""
        goals = _as_array(goal_positions, "goal_positions", (None, self.translational))
        n = goals.shape[0]
        x = _as_array(positions, "positions", (None, self.translational))
        p = np.asarray(beliefs, dtype=np.float64)
        if p.ndim == 1:
            p = np.broadcast_to(p, (len(x), len(p)))
        p = _as_array(p, "beliefs", (len(x), n))
        if np.any(p < 0.0) or np.any(p.sum(axis=1) <= 0.0):
            raise ValueError("a belief must be non-negative with a positive sum")
        p = p / p.sum(axis=1, keepdims=True)
        q: FloatArray | None = None
        goal_q: FloatArray | None = None
        if self.rotational:
            if orientations is None or goal_orientations is None:
                raise ValueError("rotational dimensions need orientations and goal_orientations")
            q = _as_array(orientations, "orientations", (len(x), 4))
            goal_q = _as_array(goal_orientations, "goal_orientations", (n, 4))
            if np.any(np.linalg.norm(q, axis=1) < _TINY) or np.any(
                np.linalg.norm(goal_q, axis=1) < _TINY
            ):
                raise ValueError("quaternions must be non-zero")
            q = q / np.linalg.norm(q, axis=1, keepdims=True)
        if current_mode is not None and not 0 <= current_mode < len(self.modes):
            raise ValueError(f"current_mode {current_mode} is not one of the modes")
        if self.workspace is not None:
            x = np.clip(x, *self.workspace)
        parts = [
            self._project(
                p[i : i + self.chunk],
                x[i : i + self.chunk],
                None if q is None else q[i : i + self.chunk],
                goals,
                goal_q,
            )
            for i in range(0, len(x), self.chunk)
        ]
        both = parts[0] if len(parts) == 1 else DirectionFeatures.concatenate(parts)
        plus, minus = both.sign(0), both.sign(1)
        d_k = plus.d + minus.d
        d_m = d_k @ self.membership
        mode, mode_status = choose(d_m, self.tolerance, current_mode)
        dimension, dimension_status = choose(d_k, self.tolerance)
        return DisambiguationBatch(
            plus,
            minus,
            d_m,
            self.modes,
            mode,
            mode_status,
            dimension,
            dimension_status,
            self.tolerance,
            current_mode,
        )

    def _project(
        self,
        beliefs: FloatArray,
        positions: FloatArray,
        orientations: FloatArray | None,
        goals: FloatArray,
        goal_quats: FloatArray | None,
    ) -> DirectionFeatures:
        """Lines 1-11 of Algorithm 3 for start states (P, ...): the features, shape (P, 2, |K|),
        of +e^k (index 0 of axis 1) and -e^k (index 1)."""
        n_start, n_dims, d = len(positions), self.n_dims, self.translational
        steps: FloatArray = np.arange(self.n_c + 1, dtype=np.float64) * self.dt
        velocity = self._commands * self.speeds  # (2K, K), SI per second
        # Motion is along one axis at a time, so clipping the straight line equals clipping
        # after every step.
        path = (
            positions[None, :, None, :] + steps[:, None, None, None] * velocity[None, None, :, :d]
        )
        if self.workspace is not None:
            path = np.clip(path, *self.workspace)
        rows = n_start * 2 * n_dims
        trajectory = path.reshape(self.n_c + 1, rows, d)
        commands = np.tile(self._commands, (n_start, 1))
        autonomy = None
        if (
            self.rotational
            and self.agreement
            and self.model.uses_autonomy
            and orientations is not None
            and goal_quats is not None
        ):
            autonomy = self._autonomy(orientations, goal_quats, steps[: self.n_c], rows, goals)
        start = np.repeat(beliefs, 2 * n_dims, axis=0)
        if self.model.memoryless:
            read = [self.n_b - 1, self.n_c - 1]
            after = self.model.project(
                start,
                trajectory[read],
                commands,
                goals,
                self.dt,
                None if autonomy is None else autonomy[read],
            )
            p_b, p_c = after[0], after[1]
        else:
            after = self.model.project(
                start, trajectory[: self.n_c], commands, goals, self.dt, autonomy
            )
            p_b, p_c = after[self.n_b - 1], after[self.n_c - 1]
        p_b = p_b.reshape(n_start, 2, n_dims, -1)
        p_c = p_c.reshape(n_start, 2, n_dims, -1)
        commanded = (self._signs[:, None] * self.speeds * (self.t_c - self.t_b))[None]
        travel = np.broadcast_to(commanded, (n_start, 2, n_dims)).copy()
        k = np.arange(d)
        moved = path[self.n_c] - path[self.n_b]  # (P, 2K, d)
        travel[:, :, :d] = moved.reshape(n_start, 2, n_dims, d)[:, :, k, k]
        blocked = (np.abs(travel) <= self.min_travel * np.abs(commanded)) | (travel == 0.0)
        return direction_features(p_b, p_c, travel, blocked, self.w)

    def _autonomy(
        self,
        orientations: FloatArray,
        goal_quats: FloatArray,
        times: FloatArray,
        rows: int,
        goals: FloatArray,
    ) -> FloatArray:
        """u_a,g^rot (S, rows, n_g, 3), normalised as the live pipeline does; zero on the
        translational rows, whose u_h^rot = 0 makes the agreement term 0 whatever u_a is."""
        n_start, d, n = len(orientations), self.translational, len(goals)
        out = np.zeros((len(times), n_start, 2, self.n_dims, n, 3))
        rot_speeds = self.speeds[d:]
        for axis in range(3):
            angles = times[:, None] * (self._signs * rot_speeds[axis])  # (S, 2)
            turned = quat_multiply(
                axis_rotations(axis, angles)[:, None], orientations[None, :, None]
            )
            u = orientation_autonomy(self.autonomy, turned, goal_quats)  # (S, P, 2, n, 3)
            out[:, :, :, d + axis] = np.clip(u / rot_speeds, -1.0, 1.0)
        return out.reshape(len(times), rows, n, 3)

    def to_json(self) -> JSON:
        """The parameters (logged with a trial and stored with a ``LookupTable``)."""
        return {
            "kind": "disambiguation-heuristic",
            "modes": [list(m) for m in self.modes],
            "translational": self.translational,
            "rotational": self.rotational,
            "dt": self.dt,
            "t_b": self.t_b,
            "t_c": self.t_c,
            "w": self.w,
            "speeds": self.speeds.tolist(),
            "inference": self.model.to_json(),
            "autonomy": self.autonomy.to_json() if self.agreement else None,
            "workspace": None
            if self.workspace is None
            else [self.workspace[0].tolist(), self.workspace[1].tolist()],
            "min_travel": self.min_travel,
            "tolerance": self.tolerance,
        }
