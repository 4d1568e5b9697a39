"""Linear blending of the human and autonomy commands and the blending factor alpha.

* ``blend(u_h, u_a, alpha)``: u_f = alpha u_a + (1 - alpha) u_h (eq. 5.8; eq. 7.5 with
  alpha = alpha_theta).
* ``Rho`` / ``alpha_rho(p_star, rho)``: alpha as a piecewise linear function of the
  probability p(g*) of the most confident goal (Sec. 5.5 after eq. 5.8, Sec. 6.5):
  0 for p(g*) <= rho1, rho3 (p(g*) - rho1) / (rho2 - rho1) for rho1 < p(g*) <= rho2, rho3
  above rho2. Presets: ``Rho.chapter5(n_g)`` = (1.2/n_g, 1.4/n_g, 0.7) and
  ``Rho.chapter6(n_g)`` = (1.1/n_g, 1.2/n_g, 0.8).
* ``alpha_theta(c, theta)``: the arbitration function of fig. 7.1 over the confidence c,
  parameterised by ``Theta`` (defined in ``stimuli.shared_control.arbitration.tuning``,
  re-exported here).

All three are cheap scalar functions (called once per 60 Hz tick); the parameters are checked
once, when ``Rho``/``Theta`` are constructed.
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass
from typing import Any, SupportsIndex

import numpy as np
import numpy.typing as npt

from stimuli.shared_control.arbitration.tuning import Theta

__all__ = ["Rho", "Theta", "alpha_rho", "alpha_theta", "blend"]

FloatArray = npt.NDArray[np.float64]
JSON = dict[str, Any]


def blend(u_h: npt.ArrayLike, u_a: npt.ArrayLike, alpha: float) -> FloatArray:
    """u_f = alpha u_a + (1 - alpha) u_h (eq. 5.8 / 7.5): a convex combination, alpha in [0, 1].

    alpha = 0 is full teleoperation, alpha = 1 full autonomy. ``u_h`` and ``u_a`` must have
    the same shape (e.g. the 6-D end-effector twist); ``ValueError`` otherwise.
    """
    if not (math.isfinite(alpha) and 0.0 <= alpha <= 1.0):
        raise ValueError(f"alpha must be in [0, 1], got {alpha!r}")
    h = np.asarray(u_h, dtype=float)
    a = np.asarray(u_a, dtype=float)
    if h.shape != a.shape:
        raise ValueError(f"u_h has shape {h.shape} but u_a has shape {a.shape}")
    out: FloatArray = alpha * a + (1.0 - alpha) * h
    return out


def _ramp(x: float, lo: float, hi: float, top: float, name: str) -> float:
    """0 for x <= lo, top (x - lo) / (hi - lo) for lo < x <= hi, top above hi."""
    if math.isnan(x):
        raise ValueError(f"{name} must not be NaN")
    if x <= lo:
        return 0.0
    if x > hi:
        return top
    return min(top, top * (x - lo) / (hi - lo))  # rounding must not overshoot the maximum


@dataclass(frozen=True, slots=True)
class Rho:
    """The parameters rho = (rho1, rho2, rho3) of alpha(p(g*)) (Sec. 5.5, Sec. 6.5).

    rho_i in [0, 1] and rho2 > rho1 (both checked, ``ValueError`` naming the parameter).
    rho1: p(g*) at and below which alpha = 0; rho2: p(g*) above which alpha = rho3, the
    maximum. Call it (``rho(p_star)``) or use ``alpha_rho``.
    """

    rho1: float
    rho2: float
    rho3: float

    def __post_init__(self) -> None:
        for name in ("rho1", "rho2", "rho3"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and 0.0 <= value <= 1.0):
                raise ValueError(f"{name} must be in [0, 1], got {value!r}")
            object.__setattr__(self, name, value)
        if not self.rho2 > self.rho1:
            raise ValueError(f"rho2 ({self.rho2}) must be greater than rho1 ({self.rho1})")

    @classmethod
    def scaled(cls, n_goals: SupportsIndex, a: float, b: float, rho3: float) -> Rho:
        """(a / n_g, b / n_g, rho3): thresholds relative to the uniform belief 1 / n_g.

        Needs n_goals >= 2 for the dissertation's presets: with one goal a / n_g > 1 leaves
        rho1's bound (p(g*) = 1 could never exceed it); ``ValueError`` naming n_goals then.
        """
        try:
            count = operator.index(n_goals)  # ints and numpy integers, not floats
        except TypeError:
            raise ValueError(f"n_goals must be a positive integer, got {n_goals!r}") from None
        if isinstance(n_goals, bool) or count < 1:
            raise ValueError(f"n_goals must be a positive integer, got {n_goals!r}")
        if b / count > 1.0:
            raise ValueError(
                f"n_goals = {count} puts rho2 = {b}/n_goals above 1; "
                f"this preset needs n_goals >= {math.ceil(b)} (construct Rho directly otherwise)"
            )
        return cls(a / count, b / count, rho3)

    @classmethod
    def chapter5(cls, n_goals: SupportsIndex) -> Rho:
        """Chapter 5's defaults (Sec. 5.5): rho1 = 1.2/n_g, rho2 = 1.4/n_g, rho3 = 0.7."""
        return cls.scaled(n_goals, 1.2, 1.4, 0.7)

    @classmethod
    def chapter6(cls, n_goals: SupportsIndex) -> Rho:
        """Chapter 6's defaults (Sec. 6.5): rho1 = 1.1/n_g, rho2 = 1.2/n_g, rho3 = 0.8."""
        return cls.scaled(n_goals, 1.1, 1.2, 0.8)

    def __call__(self, p_star: float) -> float:
        """alpha for the probability p(g*) of the most confident goal; in [0, rho3]."""
        return _ramp(float(p_star), self.rho1, self.rho2, self.rho3, "p_star")

    def to_json(self) -> JSON:
        return {"rho1": self.rho1, "rho2": self.rho2, "rho3": self.rho3}

    @classmethod
    def from_json(cls, data: JSON) -> Rho:
        """``{"rho1", "rho2", "rho3"}``, or ``{"preset": "chapter5" | "chapter6",
        "n_goals": n}``."""
        if "preset" in data:
            presets = {"chapter5": cls.chapter5, "chapter6": cls.chapter6}
            name = data["preset"]
            if name not in presets:
                raise ValueError(f"preset must be one of {', '.join(presets)}, got {name!r}")
            return presets[name](int(data["n_goals"]))
        return cls(float(data["rho1"]), float(data["rho2"]), float(data["rho3"]))


def alpha_rho(p_star: float, rho: Rho) -> float:
    """alpha(p(g*); rho) of Sec. 5.5 / 6.5: piecewise linear, non-decreasing, in [0, rho3]."""
    return rho(p_star)


def alpha_theta(c: float, theta: Theta) -> float:
    """alpha_theta(c) of fig. 7.1 (used in eq. 7.5), in [0, theta3], non-decreasing in c.

    0 for c <= theta1; theta3 (c - theta1) / (theta2 - theta1) for theta1 < c <= theta2;
    theta3 for c > theta2. With theta1 == theta2 the ramp degenerates to a step: 0 for
    c <= theta1 and theta3 for c > theta1 (the limit of the ramp, with the same "<=" at the
    lower breakpoint as the ramp). c is meant to lie in [0, 1] (Sec. 7.2.5) but any finite
    value is accepted (below 0 gives 0, above 1 gives theta3); NaN raises ``ValueError``.
    """
    return _ramp(float(c), theta.theta1, theta.theta2, theta.theta3, "c")
