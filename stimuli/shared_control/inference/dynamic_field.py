"""Field-theoretic intent inference (Sec. 5.4.2, eq. 5.7): the belief as a constrained dynamical system.

    dp/dt = (1/tau) [ -P^T p + r ] + lambda sigma(xi(u_h; Theta)),   p kept on the simplex

with the pieces chosen as follows (all per goal i, vectorised over the n_g goals):

- **Time.** t, dt and ``tau`` are in seconds; ``excitation`` and ``inhibition`` (the entries
  of lambda) are per second. The dissertation's simulation used tau = 10 time steps;
  ``benchmarks/reproduce_ch5_inference.py`` makes one step one second, so the default
  tau = 10 s is that value.
- **Goal transitions P.** P = (1 - epsilon) I + epsilon / (n_g - 1) (J - I), the embedded chain
  that keeps a goal with probability 1 - epsilon (``switch_probability``, default 0, P = I).
  -P^T p / tau is a decay: for p on the simplex P^T p = a p + (1 - a)/n_g with
  a = 1 - epsilon n_g / (n_g - 1) in (0, 1], so without input p relaxes to the rest state with
  time constant tau / a (epsilon > 0 only slows the relaxation; it keeps sum p fixed because P
  is row-stochastic).
- **Rest state r.** 1/n_g 1 by default; with a task ``prior`` pi, r = P^T pi, which makes pi
  the fixed point without input (P^T p* = r) for every epsilon; r = pi when epsilon = 0, and
  r = 1/n_g 1 for the uniform prior whatever epsilon, which is eq. 5.7's term exactly.
- **Input xi.** xi^i = (1 + eta^i)/2 + u_h^rot . u_a,g^i^rot + max(0, 1 - ||x_g^i - x_r|| / R),
  directedness + agreement + proximity, where eta^i is the cosine between u_h^trans and
  (x_g^i - x_r)^trans and the agreement is the cosine between the rotational parts (so each
  term is bounded: [0, 1], [-1, 1], [0, 1]). The first ``translational_dims`` components of x,
  u_h and u_a are translational, the rest rotational (default: all translational, as for the
  point robot in R^3, where the agreement is 0; it is also 0 without u_a). Proximity uses the
  translational components and R = ``radius``.
- **sigma and lambda.** sigma(xi) = 1/(1 + e^{-xi}) - 0.5. lambda has ``excitation`` kappa on
  the diagonal and -``inhibition`` iota off it (default iota = kappa/(n_g - 1): every column
  sums to zero, so the input moves probability between goals and keeps sum p = 1; it equals
  kappa n_g/(n_g - 1) (sigma - mean sigma)). With u_h = 0 there is no testable information and
  the whole input term is 0, so the field relaxes to r (the principle of maximum entropy,
  Sec. 5.4.3); the proximity term alone does not drive it.
- **Integration.** Explicit Euler, input held over the tick. The linear part -P^T/tau has
  eigenvalues -1/tau and -a/tau (real, in [-1/tau, 0)); Euler is stable for a step
  h < 2 tau and monotone (no overshoot of the fixed point) for h <= tau, so a tick of dt is
  cut into ceil(dt / tau) equal substeps, each followed by the constraint. For very long ticks
  the substeps stop once p no longer changes (the field has reached its fixed point for the
  held input), at most ``max_substeps``.
- **Constraint** (``simplex``). The dissertation only says p is kept on the probability
  simplex. After each (sub)step p is replaced by

  - ``"projection"`` (default): its Euclidean projection onto the simplex (Duchi et al.
    2008), the closest valid distribution, which subtracts one common offset and clips at 0,
    so it keeps the differences between the surviving goals; or
  - ``"clip-renormalise"``: p clipped at 0 and divided by its sum, as the authors' code does,
    which keeps the ratios between the surviving goals instead (so it rescales their
    differences). If nothing is positive it falls back to the projection.

  The Euler step keeps sum p = 1 (the drive's columns sum to zero), so the two differ only
  once an entry would go negative: the projection then takes the excess from every surviving
  goal equally, clip-renormalise in proportion to their probability. The default stays the
  projection because it is the one the text's "enforced" constraint names without further
  choices (the nearest point of the simplex) and the one this module was tested and tuned
  with (the simulation's kappa and R were chosen with it);
  ``benchmarks/reproduce_ch5_inference.py`` prints both: on its seed 0 the projection scores
  89.6 % and clip-renormalise 87.9 % (benchmarks/README.md).

g* = argmax_i p^i (``argmax_goal`` in ``confidence``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Literal, get_args

import numpy as np

from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.confidence import (
    as_distribution,
    as_vector,
    cosines,
    goal_geometry,
    proximity,
)

JSON = dict[str, Any]

#: How the simplex constraint is enforced (see the module docstring).
Simplex = Literal["projection", "clip-renormalise"]
SIMPLEX_METHODS: tuple[str, ...] = get_args(Simplex)

#: Substeps stop early once no probability moves by more than this.
_SETTLED = 1e-12


def biased_sigmoid(xi: FloatArray) -> FloatArray:
    """sigma(xi) = 1 / (1 + e^{-xi}) - 0.5 (Sec. 5.4.2), in (-0.5, 0.5)."""
    # the same function, in one well-conditioned ufunc: 1/(1+e^-x) - 1/2 = tanh(x/2)/2
    result: FloatArray = 0.5 * np.tanh(0.5 * xi)
    return result


def project_to_simplex(v: FloatArray) -> FloatArray:
    """The Euclidean projection of ``v`` onto {p : p >= 0, sum p = 1} (Duchi et al. 2008)."""
    if v.min() >= 0.0:
        total = float(v.sum())
        if abs(total - 1.0) < 1e-9:
            return v / total
    ordered = np.sort(v)[::-1]
    excess = ordered.cumsum() - 1.0
    # the goals that stay positive are a prefix of the sorted ones: count them
    kept = int(np.count_nonzero(ordered * np.arange(1, len(v) + 1) > excess))
    projected: FloatArray = np.maximum(v - excess[kept - 1] / kept, 0.0)
    projected /= projected.sum()
    return projected


def clip_renormalise(v: FloatArray) -> FloatArray:
    """``v`` clipped at 0 and divided by its sum (the authors' constraint); the Euclidean
    projection when no entry is positive."""
    clipped = np.maximum(v, 0.0)
    total = float(clipped.sum())
    if not total > 0.0:
        return project_to_simplex(v)
    result: FloatArray = clipped / total
    return result


def constrain(v: FloatArray, simplex: Simplex = "projection") -> FloatArray:
    """``v`` put on the probability simplex by ``simplex`` (see the module docstring)."""
    return clip_renormalise(v) if simplex == "clip-renormalise" else project_to_simplex(v)


class DynamicField:
    """Eq. 5.7 as a ``GoalInference``. Parameters (see the module docstring for each symbol;
    the dissertation gives tau = 10 only, the other defaults are the ones
    ``benchmarks/reproduce_ch5_inference.py`` picked for its simulation, one step = 1 s, m):

    - ``tau``: time scale tau in seconds (default 10).
    - ``excitation``: kappa, lambda's diagonal, per second (default 4).
    - ``inhibition``: iota, minus lambda's off-diagonal entries, per second
      (default None: kappa / (n_g - 1), columns summing to zero).
    - ``switch_probability``: epsilon of P (default 0, P = I); below 0.5.
    - ``radius``: R of the proximity term, in the units of x (default 0.05).
    - ``prior``: the task prior pi the field rests at (default uniform); its length fixes n_g.
    - ``translational_dims``: how many leading components are translational (default all).
    - ``max_substeps``: bound on the Euler substeps of one update (default 1000).
    - ``simplex``: how p is kept on the simplex, ``"projection"`` (default, the Euclidean
      projection) or ``"clip-renormalise"`` (the authors' code).
    """

    def __init__(
        self,
        tau: float = 10.0,
        excitation: float = 4.0,
        inhibition: float | None = None,
        switch_probability: float = 0.0,
        radius: float = 0.05,
        prior: Sequence[float] | FloatArray | None = None,
        translational_dims: int | None = None,
        max_substeps: int = 1000,
        simplex: Simplex = "projection",
    ) -> None:
        if not tau > 0.0 or not radius > 0.0:
            raise ValueError("tau and radius must be positive")
        if not 0.0 <= switch_probability < 0.5:
            raise ValueError("switch_probability must be in [0, 0.5)")
        if excitation < 0.0 or (inhibition is not None and inhibition < 0.0):
            raise ValueError("excitation and inhibition are magnitudes: non-negative")
        if max_substeps < 1 or (translational_dims is not None and translational_dims < 0):
            raise ValueError("max_substeps must be >= 1 and translational_dims >= 0")
        if simplex not in SIMPLEX_METHODS:
            raise ValueError(
                f"simplex must be one of {', '.join(SIMPLEX_METHODS)}, got {simplex!r}"
            )
        self.tau = tau
        self.excitation = excitation
        self.inhibition = inhibition
        self.switch_probability = switch_probability
        self.radius = radius
        self.prior = None if prior is None else as_distribution(prior)
        self.translational_dims = translational_dims
        self.max_substeps = max_substeps
        self.simplex: Simplex = simplex
        self._belief = np.ones(1)
        self._rest = np.ones(1)
        self._rest_fixed_point = np.ones(1)
        self._stay = 1.0
        self._leak = 0.0
        self._pull = np.zeros(1)
        self._decay = 0.0
        self._iota = 0.0

    @property
    def belief(self) -> FloatArray:
        return self._belief

    @property
    def rest_state(self) -> FloatArray:
        """The fixed point without input: the prior pi (uniform by default)."""
        return self._rest_fixed_point

    def reset(self, n_goals: int) -> FloatArray:
        if self.prior is not None and len(self.prior) != n_goals:
            raise ValueError(f"prior is for {len(self.prior)} goals, not {n_goals}")
        pi = np.full(n_goals, 1.0 / n_goals) if self.prior is None else self.prior.copy()
        others = max(n_goals - 1, 1)
        epsilon = self.switch_probability if n_goals > 1 else 0.0
        # P^T p = stay * p + leak for p on the simplex (see the module docstring).
        self._stay = 1.0 - epsilon - epsilon / others
        self._leak = epsilon / others
        self._rest = self._stay * pi + self._leak  # r = P^T pi
        self._rest_fixed_point = pi
        # dp/dt without input = pull - decay * p, with p's sum 1 folded into pull
        self._pull = (self._rest - self._leak) / self.tau
        self._decay = self._stay / self.tau
        self._iota = self.excitation / others if self.inhibition is None else self.inhibition
        self._belief = pi.copy()
        return self._belief

    def drive(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        """lambda sigma(xi(u_h; Theta)), the input term of eq. 5.7 (zero when u_h = 0)."""
        u = as_vector(u_h)
        n = len(goals)
        if not u.any():
            return np.zeros(n)
        k = len(u) if self.translational_dims is None else self.translational_dims
        x = as_vector(x_r)[:k]
        g = as_vector(goals)[:, :k]
        geometry = goal_geometry(x, g)
        xi = 0.5 * geometry.cosines(u[:k]) + 0.5
        near = geometry.distances()
        if near.min() < self.radius:
            xi += proximity(near, self.radius)
        if u_a is not None and k < len(u):
            xi += cosines(u[k:], as_vector(u_a)[:, k:])
        s = biased_sigmoid(xi)
        result: FloatArray = (self.excitation + self._iota) * s - self._iota * float(s.sum())
        return result

    def update(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        if not 0.0 <= dt < math.inf:
            raise ValueError("dt must be finite and non-negative")
        if len(self._belief) != len(goals):
            raise ValueError(f"reset for {len(self._belief)} goals, got {len(goals)}")
        drive = self.drive(x_r, u_h, goals, u_a)
        substeps = max(1, math.ceil(dt / self.tau))
        h = dt / substeps
        forcing = h * (self._pull + drive)  # held over the tick
        keep = 1.0 - h * self._decay
        p = self._belief
        for _ in range(min(substeps, self.max_substeps)):
            stepped = constrain(keep * p + forcing, self.simplex)
            settled = substeps > 1 and float(abs(stepped - p).max()) < _SETTLED
            p = stepped
            if settled:
                break
        self._belief = p
        return p

    def to_json(self) -> JSON:
        return {
            "kind": "dynamic-field",
            "tau": self.tau,
            "excitation": self.excitation,
            "inhibition": self.inhibition,
            "switch_probability": self.switch_probability,
            "radius": self.radius,
            "prior": None if self.prior is None else self.prior.tolist(),
            "translational_dims": self.translational_dims,
            "max_substeps": self.max_substeps,
            "simplex": self.simplex,
        }
