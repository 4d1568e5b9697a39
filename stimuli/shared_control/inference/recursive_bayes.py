"""Recursive Bayesian goal inference (Sec. 5.4.3 after [87]; eq. 6.6 of Sec. 6.4.2).

    p(g^t | u_h^{0:t}) = eta p(u_h^t | g^t) sum_{g^{t-1}} p(g^t | g^{t-1}) p(g^{t-1} | u_h^{0:t-1})

Prediction with the goal-transition matrix P (P[i, j] = p(g^t = j | g^{t-1} = i)), then the
likelihood of the command, then normalisation (eta).

**Transitions.** By default the goal persists with probability 1 - epsilon and otherwise jumps
to one of the other n_g - 1 goals uniformly, as a continuous-time chain with ``switch_rate``
r jumps per second: over a tick of dt seconds epsilon(dt) = (1 - 1/n_g)(1 - e^{-r dt n_g/(n_g-1)})
(about r dt for small dt, at most 1 - 1/n_g for huge dt, where P mixes to uniform in one tick),
so the belief's dynamics do not depend on the tick rate. This P is doubly stochastic, so its
stationary distribution is uniform. ``transition`` replaces it by a fixed row-stochastic
matrix applied once per update, whatever dt (its stationary distribution need not be uniform).

**Likelihood.** A von Mises-Fisher model of the command direction around the straight line to
the goal: p(u_h | g) proportional to exp(beta dt cos theta_g), theta_g the angle between u_h and
x_g - x_r (the vMF normaliser is the same for every goal and cancels in eta). ``concentration``
beta is per second, so the evidence gathered per second, not per tick, is fixed: at 60 Hz each
tick carries 1/60 of a one-second observation. A goal at the robot's position has cos = 0. A
zero command gives a uniform likelihood: the belief then only follows P and converges to P's
stationary distribution (Sec. 5.4.3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.confidence import (
    as_distribution,
    as_vector,
    goal_geometry,
)

JSON = dict[str, Any]


class RecursiveBayes:
    """The recursive Bayesian belief update with a goal-transition matrix (a ``GoalInference``).

    Parameters (defaults: the values ``benchmarks/reproduce_ch5_inference.py`` uses, rounded;
    one of its time steps is one second):

    - ``concentration``: beta of the likelihood, per second (default 4.3, the vMF fit of the
      benchmark's command noise).
    - ``switch_rate``: r of the default P, goal switches per second (default 0.04, about the
      benchmark's 0.25 switches per 6.5 steps).
    - ``transition``: a fixed n_g x n_g row-stochastic P applied once per update instead.
    - ``prior``: the initial belief p(g^0) (default uniform); its length fixes n_g.
    """

    def __init__(
        self,
        concentration: float = 4.3,
        switch_rate: float = 0.04,
        transition: Sequence[Sequence[float]] | FloatArray | None = None,
        prior: Sequence[float] | FloatArray | None = None,
    ) -> None:
        if concentration < 0.0 or switch_rate < 0.0:
            raise ValueError("concentration and switch_rate must be non-negative")
        self.concentration = concentration
        self.switch_rate = switch_rate
        self.transition = None if transition is None else _stochastic_matrix(transition)
        self.prior = None if prior is None else as_distribution(prior)
        self._belief = np.ones(1)

    @property
    def belief(self) -> FloatArray:
        return self._belief

    def reset(self, n_goals: int) -> FloatArray:
        for given, name in ((self.transition, "transition"), (self.prior, "prior")):
            if given is not None and len(given) != n_goals:
                raise ValueError(f"{name} is for {len(given)} goals, not {n_goals}")
        self._belief = np.full(n_goals, 1.0 / n_goals) if self.prior is None else self.prior.copy()
        return self._belief

    def predict(self, dt: float) -> FloatArray:
        """sum_{g^{t-1}} p(g^t | g^{t-1}) p(g^{t-1} | ...): the belief carried through P."""
        b = self._belief
        if self.transition is not None:
            predicted: FloatArray = b @ self.transition
            return predicted
        n = len(b)
        if n == 1:
            return b
        epsilon = (1.0 - 1.0 / n) * -math.expm1(-self.switch_rate * dt * n / (n - 1))
        # P = (1 - epsilon) I + epsilon / (n - 1) (J - I) applied without the matrix.
        stay = 1.0 - epsilon - epsilon / (n - 1)
        mixed: FloatArray = stay * b + epsilon / (n - 1)
        return mixed

    def log_likelihood(
        self, x_r: FloatArray, u_h: FloatArray, goals: FloatArray, dt: float
    ) -> FloatArray:
        """log p(u_h | g) up to a constant: beta dt cos theta_g (all zero for u_h = 0)."""
        geometry = goal_geometry(as_vector(x_r), as_vector(goals))
        result: FloatArray = (self.concentration * dt) * geometry.cosines(as_vector(u_h))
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
        predicted = self.predict(dt)
        log_likelihood = self.log_likelihood(x_r, u_h, goals, dt)
        likelihood = np.exp(log_likelihood - log_likelihood.max())
        posterior = predicted * likelihood
        total = float(posterior.sum())
        if not total > 0.0:  # every supported goal's likelihood underflowed: go by the largest
            supported = np.where(predicted > 0.0, log_likelihood, -np.inf)
            posterior = (supported == supported.max()) * predicted
            total = float(posterior.sum())
        self._belief = np.asarray(posterior / total, dtype=np.float64)
        return self._belief

    def to_json(self) -> JSON:
        return {
            "kind": "recursive-bayes",
            "concentration": self.concentration,
            "switch_rate": self.switch_rate,
            "transition": None if self.transition is None else self.transition.tolist(),
            "prior": None if self.prior is None else self.prior.tolist(),
        }


def _stochastic_matrix(values: Sequence[Sequence[float]] | FloatArray) -> FloatArray:
    m = np.array(values, dtype=np.float64)
    if (
        m.ndim != 2
        or m.shape[0] != m.shape[1]
        or np.any(m < 0.0)
        or not np.allclose(m.sum(axis=1), 1.0)
    ):
        raise ValueError("a transition matrix must be square, non-negative, rows summing to 1")
    result: FloatArray = m / m.sum(axis=1, keepdims=True)
    return result
