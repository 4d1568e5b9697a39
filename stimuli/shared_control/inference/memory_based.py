"""Memory-based (minimum-cost) goal prediction, reference [49] of Sec. 5.4.3 (Dragan & Srinivasa).

The robot's trajectory so far, xi_{S->U} from the start S to the current position U = x_r,
is evidence for the goals it is an efficient path to:

    p(g | xi_{S->U}) = eta exp(-C(xi_{S->U}) - V_g(U)) / exp(-V_g(S)) p(g)

with C the cost of the path travelled, beta times its length L, and V_g the cost-to-go,
beta times the straight-line distance ||x_g - x||. The exponent is minus beta times the
detour L + ||x_g - U|| - ||x_g - S|| >= 0 that the path made compared with going straight to g.
The term beta L is the same for every goal and cancels in eta, so only the distances decide.

The prediction has memory but no forgetting: with u_h = 0 the robot does not move and the
belief stays where it was (Fig. 5.4 A); after the intended goal changes the whole path so far
still counts, so it follows switches slowly.

``horizon`` (default None: the whole path, as above) bounds the memory instead: S is the
position ``horizon`` samples back along the path, xi_{S->U} its last ``horizon`` segments. A
sample is an update at which the robot moved; updates at the same position add nothing to the
path, so with u_h = 0 the belief still stays where it was, while after a goal switch the old
part of the path drops out after ``horizon`` moves.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np

from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.confidence import as_distribution, as_vector, distances

JSON = dict[str, Any]


class MemoryBased:
    """Minimum-cost prediction as a ``GoalInference``; tracks the start S and path length L.

    Parameters:

    - ``cost_scale``: beta, cost per unit of path length (default 10 per metre); it sets how
      sharp the belief is, not which goal is most probable.
    - ``prior``: p(g) (default uniform); its length fixes n_g.
    - ``horizon``: None (default) for the whole path; a positive integer h for the path's last
      h samples (see the module docstring).

    S is the robot position at the first update after ``reset`` (with ``horizon``, h moves
    back); u_h, dt and u_a are not used (the prediction reads only where the robot has been).
    ``path_length`` is the whole length travelled since ``reset``.
    """

    def __init__(
        self,
        cost_scale: float = 10.0,
        prior: Sequence[float] | FloatArray | None = None,
        horizon: int | None = None,
    ) -> None:
        if not cost_scale >= 0.0:
            raise ValueError("cost_scale must be non-negative")
        if horizon is not None and (
            isinstance(horizon, bool) or not isinstance(horizon, int) or horizon < 1
        ):
            raise ValueError("horizon must be None or a positive integer")
        self.cost_scale = cost_scale
        self.horizon = horizon
        self._samples: deque[FloatArray] = deque(maxlen=None if horizon is None else horizon + 1)
        self.prior = None if prior is None else as_distribution(prior)
        self._prior = np.ones(1)
        self._belief = np.ones(1)
        self._start: FloatArray | None = None
        self._last: FloatArray | None = None
        self._start_distances = np.zeros(0)
        self.path_length = 0.0

    @property
    def belief(self) -> FloatArray:
        return self._belief

    @property
    def start(self) -> FloatArray | None:
        """S, the robot position at the first update (None before it)."""
        return self._start

    def reset(self, n_goals: int) -> FloatArray:
        if self.prior is not None and len(self.prior) != n_goals:
            raise ValueError(f"prior is for {len(self.prior)} goals, not {n_goals}")
        self._prior = np.full(n_goals, 1.0 / n_goals) if self.prior is None else self.prior
        self._belief = self._prior.copy()
        self._start = None
        self._last = None
        self._samples.clear()
        self.path_length = 0.0
        return self._belief

    def update(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        x = as_vector(x_r)
        g = as_vector(goals)
        if self._start is None or self._last is None:
            self._start = x.copy()
            self._last = x.copy()
            self._start_distances = distances(x, g)
            self._samples.append(x.copy())
        else:
            step = math.dist(self._last, x)
            self.path_length += step
            self._last[:] = x
            if self.horizon is not None:
                if step > 0.0:
                    self._samples.append(x.copy())
                    self._start = self._samples[0]
                self._start_distances = distances(self._start, g)
        with np.errstate(invalid="ignore"):
            detour = distances(x, g) - self._start_distances
        finite = np.isfinite(detour)
        if not finite.all():  # distances beyond the float range: those goals drop out
            if not finite.any():
                return self._belief
            least = detour[finite].min()
            log_weights = np.where(finite, -self.cost_scale * (detour - least), -math.inf)
        else:
            log_weights = -self.cost_scale * (detour - detour.min())
        weights = self._prior * np.exp(log_weights)
        total = float(weights.sum())
        if not total > 0.0:  # the least-detour goals have zero prior: the others underflowed
            weights = self._prior * (log_weights == log_weights[self._prior > 0.0].max())
            total = float(weights.sum())
        self._belief = weights / total
        return self._belief

    def to_json(self) -> JSON:
        return {
            "kind": "memory-based",
            "cost_scale": self.cost_scale,
            "prior": None if self.prior is None else self.prior.tolist(),
            "horizon": self.horizon,
        }
