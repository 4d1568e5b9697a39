"""The contract every goal-inference scheme keeps, so a live trial can swap them.

Notation (Sec. 5.2.1): n_g goals at positions ``goals`` (shape (n_g, d)), robot position
``x_r`` (d,), human command ``u_h`` (d,), the autonomy's command towards each goal ``u_a``
(shape (n_g, d), optional) and the belief p(t) over goals, a probability vector of length n_g.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


class GoalInference(Protocol):
    """A belief over n_g goals, updated once per control tick."""

    @property
    def belief(self) -> FloatArray:
        """The current p(t): non-negative, sums to 1."""
        ...

    def reset(self, n_goals: int) -> FloatArray:
        """Start over with n_goals goals; return the initial belief (the prior)."""
        ...

    def update(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        """Advance the belief by one tick of ``dt`` seconds; return the new p(t)."""
        ...
