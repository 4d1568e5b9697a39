"""Heuristic confidence functions (Sec. 5.3.1, Sec. 7.2.5) and an adaptor that makes one a belief.

- **C1** (proximity, Sec. 5.3.1): c(x_r, x_g) = max(0, 1 - ||x_r - x_g|| / R).
- **C2** (directedness, Sec. 5.3.1): c(x_r, x_g, u_h) = u_h . (x_g - x_r), the raw dot product.
- **Eq. 7.6** (chapter 7): c^t = w1 (u_h^t . u_a^t) + w2 e^{-d}, per goal, over u_h and u_a
  smoothed by a 0.6 s moving average, recomputed only on ticks where u_h != 0; eq. 7.7 picks
  g* = argmax_g c_g^t (``argmax_goal``).

All functions are vectorised over the n_g goals (``goals`` has shape (n_g, d)). Extreme but
finite coordinates never overflow into NaN: offsets are taken after dividing by a common scale.
``ConfidenceBelief`` turns any ``Confidence`` into a ``GoalInference`` by normalising the
(non-negative part of the) confidences, uniform when they are all zero.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple, Protocol

import numpy as np

from stimuli.shared_control.inference.base import FloatArray

JSON = dict[str, Any]

#: Outside [_SMALL, _LARGE] squares of coordinates could overflow or underflow, so the slow,
#: rescaled path runs.
_LARGE = 1e150
_SMALL = 1e-150
#: Stands in for a zero length in divisions whose numerator is then zero too.
_TINY = 1e-300


def as_vector(value: FloatArray) -> FloatArray:
    """``value`` as a float64 array (no copy when it already is one)."""
    return np.asarray(value, dtype=np.float64)


def as_distribution(values: Sequence[float] | FloatArray) -> FloatArray:
    """A validated prior: a non-empty, non-negative vector summing to 1 (renormalised exactly)."""
    p = np.array(values, dtype=np.float64)
    if p.ndim != 1 or len(p) == 0 or np.any(~(p >= 0.0)) or not math.isclose(p.sum(), 1.0):
        raise ValueError("a prior must be a non-negative vector summing to 1")
    result: FloatArray = p / p.sum()
    return result


class GoalGeometry(NamedTuple):
    """Where the goals are from the robot: ``offsets`` = (x_g - x_r) / scale (n_g, d) and
    ``lengths`` = ||offsets|| (n_g,). ``scale`` is 1 unless coordinates are so large that
    x_g - x_r could overflow; then both are divided by it first and stay finite."""

    offsets: FloatArray
    lengths: FloatArray
    scale: float

    def distances(self) -> FloatArray:
        """||x_g - x_r|| (inf only where the true distance exceeds the float range)."""
        if self.scale == 1.0:
            return self.lengths
        with np.errstate(over="ignore"):
            result: FloatArray = self.lengths * self.scale
        return result

    def cosines(self, u: FloatArray) -> FloatArray:
        """cos of the angle between ``u`` and each x_g - x_r; 0 for a zero u or a goal at x_r."""
        result: FloatArray = (self.offsets @ unit(u)) / np.maximum(self.lengths, _TINY)
        return result


def goal_geometry(x_r: FloatArray, goals: FloatArray) -> GoalGeometry:
    """The ``GoalGeometry`` of ``goals`` (n_g, d) seen from ``x_r`` (d,)."""
    scale = max(float(abs(goals).max()), float(abs(x_r).max()))
    if _SMALL < scale < _LARGE or scale == 0.0:
        offsets = goals - x_r
        return GoalGeometry(offsets, np.sqrt(np.einsum("ij,ij->i", offsets, offsets)), 1.0)
    offsets = goals / scale - x_r / scale
    return GoalGeometry(offsets, np.sqrt(np.einsum("ij,ij->i", offsets, offsets)), scale)


def unit(vector: FloatArray) -> FloatArray:
    """``vector`` (d,) scaled to unit length; the zero vector stays zero (no division by zero)."""
    peak = float(abs(vector).max()) if vector.size else 0.0
    if peak == 0.0:
        return np.zeros_like(vector)
    if _SMALL < peak < _LARGE:
        return vector / math.sqrt(float(vector @ vector))
    scaled = vector / peak
    return scaled / math.sqrt(float(scaled @ scaled))


def unit_rows(vectors: FloatArray) -> FloatArray:
    """Each row of ``vectors`` (n, d) scaled to unit length; zero rows stay zero."""
    peak = abs(vectors).max(axis=-1, keepdims=True)
    scaled = vectors / np.maximum(peak, _TINY)
    norm = np.sqrt(np.einsum("...i,...i->...", scaled, scaled))[..., None]
    result: FloatArray = scaled / np.maximum(norm, _TINY)
    return result


def cosines(u: FloatArray, vectors: FloatArray) -> FloatArray:
    """cos of the angle between ``u`` (d,) and each row of ``vectors`` (n, d); 0 where either is 0."""
    result: FloatArray = unit_rows(vectors) @ unit(u)
    return result


def distances(x_r: FloatArray, goals: FloatArray) -> FloatArray:
    """||x_g - x_r|| for every goal (inf only if the true distance exceeds the float range)."""
    return goal_geometry(as_vector(x_r), as_vector(goals)).distances()


def proximity(distance: FloatArray, radius: float) -> FloatArray:
    """max(0, 1 - d / R) for distances d >= 0, without overflowing for huge d."""
    result: FloatArray = 1.0 - np.minimum(distance, radius) / radius
    return result


def proximity_confidence(x_r: FloatArray, goals: FloatArray, radius: float) -> FloatArray:
    """C1 (Sec. 5.3.1): max(0, 1 - ||x_r - x_g|| / R) for every goal, in [0, 1]."""
    return proximity(distances(x_r, goals), radius)


def directedness_confidence(x_r: FloatArray, goals: FloatArray, u_h: FloatArray) -> FloatArray:
    """C2 (Sec. 5.3.1): u_h . (x_g - x_r) for every goal (unbounded, negative when moving away).

    Products too large for a float saturate at +-max float instead of becoming inf or NaN.
    """
    u = as_vector(u_h)
    geometry = goal_geometry(as_vector(x_r), as_vector(goals))
    peak = float(abs(u).max()) if u.size else 0.0
    if geometry.scale == 1.0 and peak < _LARGE:
        plain: FloatArray = geometry.offsets @ u
        return plain
    if peak == 0.0:
        return np.zeros(len(geometry.offsets))
    with np.errstate(over="ignore", invalid="ignore"):
        product = (geometry.offsets @ (u / peak)) * (geometry.scale * peak)
    saturated: FloatArray = np.nan_to_num(product)
    return saturated


def argmax_goal(values: FloatArray) -> int:
    """g* = argmax_g (eq. 7.7 for confidences, Sec. 5.4.2 for a belief); ties go to the first."""
    return int(np.argmax(values))


class Confidence(Protocol):
    """A per-goal confidence c_g, one value per goal and tick (not necessarily normalised)."""

    def reset(self, n_goals: int) -> None:
        """Forget everything; the next ``evaluate`` starts a new trial with n_goals goals."""
        ...

    def evaluate(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        """c_g for every goal after a tick of ``dt`` seconds."""
        ...

    def to_json(self) -> JSON:
        """The parameters, for logging and for building the same confidence again."""
        ...


class ProximityConfidence:
    """C1 as a ``Confidence``: ``radius`` is R in the units of x (default 0.3 m, Sec. 5.3.2)."""

    def __init__(self, radius: float = 0.3) -> None:
        if not radius > 0.0:
            raise ValueError("radius must be positive")
        self.radius = radius

    def reset(self, n_goals: int) -> None:
        del n_goals

    def evaluate(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        return proximity_confidence(x_r, goals, self.radius)

    def to_json(self) -> JSON:
        return {"kind": "confidence-c1", "radius": self.radius}


class DirectednessConfidence:
    """C2 as a ``Confidence`` (no parameters; negative values mean "moving away")."""

    def reset(self, n_goals: int) -> None:
        del n_goals

    def evaluate(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        return directedness_confidence(x_r, goals, u_h)

    def to_json(self) -> JSON:
        return {"kind": "confidence-c2"}


class MovingAverage:
    """Time-weighted moving average over the last ``window`` seconds, at any (even varying) dt.

    Each sample is held over the ``dt`` that precedes it (zero-order hold), so at every tick
    the result is the exact mean of that piecewise-constant signal over (t - window, t]; the
    oldest sample counts only with the part of its ``dt`` inside the window. Before ``window``
    seconds have passed the mean is over the time seen so far; a tick of zero length changes
    nothing. Samples are arrays of one shape, kept in a buffer that grows only when the window
    holds more ticks than it has room for.
    """

    def __init__(self, window: float = 0.6) -> None:
        if not window > 0.0:
            raise ValueError("window must be positive")
        self.window = window
        self._begins = np.zeros(0)  # when each sample's tick began and ended, in seconds
        self._ends = np.zeros(0)
        self._values = np.zeros((0, 0))
        self._shape: tuple[int, ...] = ()
        self._first = 0
        self._stop = 0
        self._clock = 0.0
        self._mean: FloatArray | None = None

    def reset(self) -> None:
        self._first = 0
        self._stop = 0
        self._clock = 0.0
        self._mean = None

    def push(self, value: FloatArray, dt: float) -> FloatArray:
        """Add the sample of the tick that lasted ``dt`` seconds; return the windowed mean."""
        value = as_vector(value)
        if value.shape != self._shape:
            self._shape = value.shape
            self._begins, self._ends = np.zeros(16), np.zeros(16)
            self._values = np.zeros((16, value.size))
            self.reset()
        if not dt > 0.0:
            return value.copy() if self._mean is None else self._mean
        if self._stop == len(self._ends):
            self._make_room()
        begin, self._clock = self._clock, self._clock + dt
        self._begins[self._stop] = begin
        self._ends[self._stop] = self._clock
        self._values[self._stop] = value.ravel()
        self._stop += 1
        cutoff = self._clock - self.window
        ends = self._ends[self._first : self._stop]
        self._first += int(np.searchsorted(ends, cutoff, side="right"))  # ended before the window
        live = slice(self._first, self._stop)
        weights = self._ends[live] - np.maximum(self._begins[live], cutoff)
        covered = self._clock - max(float(self._begins[self._first]), cutoff)
        mean: FloatArray = ((weights @ self._values[live]) / covered).reshape(self._shape)
        self._mean = mean
        return mean

    def _make_room(self) -> None:
        live = self._stop - self._first
        if live > len(self._ends) // 2:
            size = 2 * len(self._ends)
            begins, ends = np.zeros(size), np.zeros(size)
            values = np.zeros((size, self._values.shape[1]))
        else:
            begins, ends, values = self._begins, self._ends, self._values
        begins[:live] = self._begins[self._first : self._stop]
        ends[:live] = self._ends[self._first : self._stop]
        values[:live] = self._values[self._first : self._stop]
        self._begins, self._ends, self._values = begins, ends, values
        self._first, self._stop = 0, live


class SmoothedConfidence:
    """Chapter 7's confidence (eq. 7.6) per goal, c_g^t = w1 cos(u_h, u_a,g) + w2 e^{-d_g / l}.

    ``window`` (default 0.6 s, footnote 4 of Sec. 7.2.5) is the moving average applied to u_h
    and to each u_a,g before the dot product. d_g = ||x_r - x_g||, divided by ``distance_scale``
    l (default 1, so e^{-d} with d in the units of x, as in eq. 7.6).

    Normalisation, so that c in [0, 1] as Sec. 7.2.5 states: the dot product is taken between
    unit-normalised smoothed commands (a cosine) and clipped at 0, so commands pointing away
    from a goal's autonomy command give no agreement rather than a negative confidence; and
    the weights must satisfy w1, w2 >= 0 and w1 + w2 <= 1 (default w1 = w2 = 0.5).

    c is recomputed only on ticks where the raw u_h is non-zero ("whenever u_h^t != empty");
    otherwise the previous c is returned (zeros before the first command). The moving average
    sees every tick, zero commands included: that only shortens the smoothed vectors, which the
    cosine ignores. Without ``u_a`` the straight line to each goal, x_g - x_r, stands in for
    u_a,g (the point-robot autonomy).
    """

    def __init__(
        self,
        window: float = 0.6,
        w1: float = 0.5,
        w2: float = 0.5,
        distance_scale: float = 1.0,
    ) -> None:
        if w1 < 0.0 or w2 < 0.0 or w1 + w2 > 1.0 + 1e-12:
            raise ValueError("need w1, w2 >= 0 and w1 + w2 <= 1 so that c stays in [0, 1]")
        if not distance_scale > 0.0:
            raise ValueError("distance_scale must be positive")
        self.window = window
        self.w1 = w1
        self.w2 = w2
        self.distance_scale = distance_scale
        self._commands = MovingAverage(window)  # row 0: u_h; row 1 + g: u_a,g
        self._confidence = np.zeros(0)

    @property
    def confidence(self) -> FloatArray:
        """The latest c_g^t (held while u_h is absent)."""
        return self._confidence

    def reset(self, n_goals: int) -> None:
        self._commands.reset()
        self._confidence = np.zeros(n_goals)

    def evaluate(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        x = as_vector(x_r)
        g = as_vector(goals)
        u = as_vector(u_h)
        geometry = goal_geometry(x, g)
        if u_a is None:  # the straight line's direction, whatever its length
            autonomy = geometry.offsets / np.maximum(geometry.lengths, _TINY)[:, None]
        else:
            autonomy = as_vector(u_a)
        if len(self._confidence) != len(g):
            self.reset(len(g))
        smoothed = self._commands.push(np.concatenate((u[None, :], autonomy)), dt)
        if not u.any():
            return self._confidence
        agreement = np.maximum(0.0, cosines(smoothed[0], smoothed[1:]))
        nearness = np.exp(-geometry.distances() / self.distance_scale)
        # min: rounding must not lift a perfect score above 1
        self._confidence = np.minimum(self.w1 * agreement + self.w2 * nearness, 1.0)
        return self._confidence

    def to_json(self) -> JSON:
        return {
            "kind": "confidence-ch7",
            "window": self.window,
            "w1": self.w1,
            "w2": self.w2,
            "distance_scale": self.distance_scale,
        }


class ConfidenceBelief:
    """A ``Confidence`` used as a ``GoalInference``: p = max(c, 0) / sum(max(c, 0)).

    Negative confidences (C2 moving away) count as 0; when no goal has a positive confidence
    (C1 beyond every radius, no command yet) the belief is uniform, 1 / n_g. The belief has no
    memory of its own beyond the confidence's.
    """

    def __init__(self, confidence: Confidence) -> None:
        self.confidence = confidence
        self._belief = np.ones(1)

    @property
    def belief(self) -> FloatArray:
        return self._belief

    def reset(self, n_goals: int) -> FloatArray:
        self.confidence.reset(n_goals)
        self._belief = np.full(n_goals, 1.0 / n_goals)
        return self._belief

    def update(
        self,
        x_r: FloatArray,
        u_h: FloatArray,
        goals: FloatArray,
        dt: float,
        u_a: FloatArray | None = None,
    ) -> FloatArray:
        c = self.confidence.evaluate(x_r, u_h, goals, dt, u_a)
        positive = np.fmax(c, 0.0)  # fmax: a NaN counts as 0
        peak = float(positive.max()) if positive.size else 0.0
        if peak > 0.0:
            positive = positive / peak  # keeps the sum finite for huge raw C2 values
            self._belief = positive / positive.sum()
        else:
            self._belief = np.full(len(c), 1.0 / len(c))
        return self._belief

    def to_json(self) -> JSON:
        return {"kind": "confidence-belief", "confidence": self.confidence.to_json()}
