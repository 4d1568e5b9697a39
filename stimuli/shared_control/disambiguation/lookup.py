"""Precomputed disambiguation (Sec. 5.3.4: "the algorithm could be used to pre-compute the
disambiguating modes offline").

A ``LookupTable`` holds D_k^+ and D_k^- (eq. 5.5) of a ``Disambiguator`` on a regular grid
over the translational workspace, for one fixed goal set and one set of inference parameters
Theta, built once with ``evaluate_many`` (every grid point in one batched projection). A query
interpolates D_k^+- at x_r multilinearly (trilinear in 3-D) or takes the nearest grid point,
then forms D_k, D_m = sum_{k in m} D_k and m*, k* with the same tie rules as
``Disambiguator`` (D_m is linear in D_k, so interpolating D_k and summing equals interpolating
D_m). Positions outside the grid are clamped onto it.

The approximations, which a direct request does not make:

- **Belief.** p(t_a) is not a grid axis. The table is built for a few prototype beliefs
  (``beliefs``, default only the uniform 1/n_g, the belief at the start of a trial and the
  one eq. 5.7 relaxes to without input; ``belief_bins`` adds, per goal g, beliefs leaning
  towards g), and a query uses the prototype nearest to the live belief in L1 distance. C1 and
  C2 are memoryless, so for them one bin is exact.
- **Orientation.** For a 6-D arm the orientation is not a grid axis either: the rotational
  D_k are those at one reference orientation q_ref (``orientation``; e.g. the start pose, or
  the common orientation of the goals), and the translational D_k too depend on it only
  through the agreement term of eq. 5.7 on the rotational rows, i.e. not at all.
- **Space.** Between grid points D is interpolated; D is not smooth where a projected
  direction enters C1's radius, the field's proximity radius R or the workspace clip, so m*
  can differ from a direct request near those surfaces. ``benchmarks/
  reproduce_ch5_disambiguation.py`` prints how often the two agree.

Tables are saved to and loaded from ``.npz`` files (numpy arrays, plus the parameters as a JSON
string; no pickles).
"""

from __future__ import annotations

import itertools
import json
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from stimuli.shared_control.disambiguation.heuristic import (
    Disambiguation,
    Disambiguator,
    Modes,
    choose,
    mode_reason,
)
from stimuli.shared_control.inference.base import FloatArray

JSON = dict[str, Any]
Method = Literal["trilinear", "nearest"]


def belief_bins(n_goals: int, leans: Sequence[float] = (0.5,)) -> FloatArray:
    """Prototype beliefs for a table: the uniform 1/n_g, then for each ``lean`` lambda
    (default 0.5) and goal g the belief (1 - lambda) / n_g + lambda e_g; shape
    (1 + len(leans) n_g, n_g)."""
    if n_goals < 1 or any(not 0.0 < lean <= 1.0 for lean in leans):
        raise ValueError("need n_goals >= 1 and every lean in (0, 1]")
    uniform = np.full(n_goals, 1.0 / n_goals)
    rows = [uniform] + [
        (1.0 - lean) * uniform + lean * np.eye(n_goals)[g] for lean in leans for g in range(n_goals)
    ]
    return np.array(rows)


@dataclass(frozen=True)
class LookupTable:
    """D_k^+- of Algorithm 3 on a grid (see the module docstring).

    ``axes``: the grid's coordinates per translational dimension (increasing, at least 2 each);
    ``beliefs``: the prototype beliefs (n_bins, n_g); ``d_plus``, ``d_minus``: D_k^+ and
    D_k^- of shape (n_bins, *grid shape, |K|); ``modes``: M; ``goal_positions``,
    ``goal_orientations`` and the reference ``orientation`` the table was built for;
    ``parameters``: the ``Disambiguator``'s ``to_json()``; ``tolerance``: its tie tolerance;
    ``build_seconds``: how long ``build`` took.
    """

    axes: tuple[FloatArray, ...]
    beliefs: FloatArray
    d_plus: FloatArray
    d_minus: FloatArray
    modes: Modes
    goal_positions: FloatArray
    goal_orientations: FloatArray | None
    orientation: FloatArray | None
    parameters: JSON
    tolerance: float
    build_seconds: float

    @classmethod
    def build(
        cls,
        disambiguator: Disambiguator,
        goal_positions: npt.ArrayLike,
        lower: Sequence[float] | FloatArray,
        upper: Sequence[float] | FloatArray,
        spacing: float = 0.05,
        *,
        orientation: npt.ArrayLike | None = None,
        goal_orientations: npt.ArrayLike | None = None,
        beliefs: npt.ArrayLike | None = None,
    ) -> LookupTable:
        """Evaluate ``disambiguator`` at every point of the grid from ``lower`` to ``upper``
        (inclusive, per translational dimension) with about ``spacing`` between points
        (default 0.05, in the position's units; each axis gets ceil(extent / spacing) + 1
        equally spaced points), for each prototype belief (default: uniform only). A 6-D
        disambiguator needs the reference ``orientation`` q_ref (4,) and ``goal_orientations``
        (n_g, 4)."""
        started = time.perf_counter()
        goals = np.array(goal_positions, dtype=np.float64)
        lo = np.asarray(lower, dtype=np.float64)
        hi = np.asarray(upper, dtype=np.float64)
        d = disambiguator.translational
        if goals.ndim != 2 or goals.shape[1] != d or lo.shape != (d,) or hi.shape != (d,):
            raise ValueError(f"goals, lower and upper must be over {d} translational dimensions")
        if not np.all(lo < hi) or not spacing > 0.0:
            raise ValueError("need lower < upper and spacing > 0")
        counts = [
            int(np.ceil((h - low) / spacing - 1e-9)) + 1 for low, h in zip(lo, hi, strict=True)
        ]
        axes = tuple(np.linspace(low, h, c) for low, h, c in zip(lo, hi, counts, strict=True))
        points = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, d)
        n_goals = len(goals)
        prototypes = (
            np.full((1, n_goals), 1.0 / n_goals)
            if beliefs is None
            else np.array(beliefs, dtype=np.float64).reshape(-1, n_goals)
        )
        q_ref = None if orientation is None else np.array(orientation, dtype=np.float64)
        goal_q = (
            None if goal_orientations is None else np.array(goal_orientations, dtype=np.float64)
        )
        orientations = None if q_ref is None else np.broadcast_to(q_ref, (len(points), 4))
        plus, minus = [], []
        for belief in prototypes:
            batch = disambiguator.evaluate_many(belief, points, goals, orientations, goal_q)
            plus.append(batch.plus.d.reshape(*counts, -1))
            minus.append(batch.minus.d.reshape(*counts, -1))
        return cls(
            axes=axes,
            beliefs=prototypes / prototypes.sum(axis=1, keepdims=True),
            d_plus=np.stack(plus),
            d_minus=np.stack(minus),
            modes=disambiguator.modes,
            goal_positions=goals,
            goal_orientations=goal_q,
            orientation=q_ref,
            parameters=disambiguator.to_json(),
            tolerance=disambiguator.tolerance,
            build_seconds=time.perf_counter() - started,
        )

    @property
    def shape(self) -> tuple[int, ...]:
        """Points per grid axis."""
        return tuple(len(axis) for axis in self.axes)

    @property
    def nbytes(self) -> int:
        """Memory held by the table's arrays, in bytes."""
        arrays = [*self.axes, self.beliefs, self.d_plus, self.d_minus, self.goal_positions]
        arrays += [a for a in (self.goal_orientations, self.orientation) if a is not None]
        return sum(a.nbytes for a in arrays)

    def matches(
        self,
        goal_positions: npt.ArrayLike,
        goal_orientations: npt.ArrayLike | None = None,
        atol: float = 1e-9,
    ) -> bool:
        """Whether the table was built for these goals (a table is for one goal set)."""
        goals = np.asarray(goal_positions, dtype=np.float64)
        if goals.shape != self.goal_positions.shape or not np.allclose(
            goals, self.goal_positions, atol=atol, rtol=0.0
        ):
            return False
        if self.goal_orientations is None or goal_orientations is None:
            return self.goal_orientations is None and goal_orientations is None
        quats = np.asarray(goal_orientations, dtype=np.float64)
        return quats.shape == self.goal_orientations.shape and bool(
            np.allclose(quats, self.goal_orientations, atol=atol, rtol=0.0)
        )

    def belief_bin(self, belief: npt.ArrayLike | None) -> int:
        """The prototype nearest to ``belief`` in L1 distance (None: to the uniform belief)."""
        n_goals = self.beliefs.shape[1]
        p = (
            np.full(n_goals, 1.0 / n_goals)
            if belief is None
            else np.asarray(belief, dtype=np.float64)
        )
        if p.shape != (n_goals,) or not np.all(np.isfinite(p)) or np.any(p < 0.0) or p.sum() <= 0.0:
            raise ValueError(f"a belief must be {n_goals} non-negative numbers with a positive sum")
        return int(np.argmin(np.abs(self.beliefs - p / p.sum()).sum(axis=1)))

    def interpolate(
        self, positions: npt.ArrayLike, bin_index: int = 0, method: Method = "trilinear"
    ) -> tuple[FloatArray, FloatArray]:
        """D_k^+ and D_k^- at ``positions`` (P, d_t) from belief bin ``bin_index``: shapes (P, |K|)."""
        x = np.atleast_2d(np.asarray(positions, dtype=np.float64))
        d = len(self.axes)
        if x.shape[1] != d or not np.all(np.isfinite(x)):
            raise ValueError(f"positions must be finite, over {d} translational dimensions")
        if method not in ("trilinear", "nearest"):
            raise ValueError(f"method must be 'trilinear' or 'nearest', not {method!r}")
        low = np.empty((len(x), d), dtype=np.int64)
        frac = np.empty((len(x), d))
        for i, axis in enumerate(self.axes):
            c = np.clip(x[:, i], axis[0], axis[-1])
            j = np.clip(np.searchsorted(axis, c, side="right") - 1, 0, len(axis) - 2)
            low[:, i] = j
            frac[:, i] = (c - axis[j]) / (axis[j + 1] - axis[j])
        plus_table, minus_table = self.d_plus[bin_index], self.d_minus[bin_index]
        if method == "nearest":
            index = tuple((low + (frac >= 0.5)).T)
            return plus_table[index], minus_table[index]
        plus = np.zeros((len(x), plus_table.shape[-1]))
        minus = np.zeros_like(plus)
        for corner in itertools.product((0, 1), repeat=d):
            offset = np.array(corner)
            weight = np.prod(np.where(offset == 1, frac, 1.0 - frac), axis=1)[:, None]
            index = tuple((low + offset).T)
            plus += weight * plus_table[index]
            minus += weight * minus_table[index]
        return plus, minus

    def query(
        self,
        position: npt.ArrayLike,
        belief: npt.ArrayLike | None = None,
        current_mode: int | None = None,
        method: Method = "trilinear",
    ) -> Disambiguation:
        """A request answered from the table: D_k^+-, D_k, D_m, m*, k* at x_r = ``position``
        for the prototype nearest to ``belief``; ``reason`` names the bin. No features."""
        if current_mode is not None and not 0 <= current_mode < len(self.modes):
            raise ValueError(f"current_mode {current_mode} is not one of the modes")
        chosen = self.belief_bin(belief)
        plus, minus = self.interpolate(np.asarray(position, dtype=np.float64)[None], chosen, method)
        d_k = plus[0] + minus[0]
        membership = np.zeros((len(d_k), len(self.modes)))
        for i, axes in enumerate(self.modes):
            membership[list(axes), i] = 1.0
        d_m = d_k @ membership
        best_mode, status = choose(d_m[None], self.tolerance, current_mode)
        best_dimension, _ = choose(d_k[None], self.tolerance)
        m, k = int(best_mode[0]), int(best_dimension[0])
        reason = mode_reason(int(status[0]), m, d_m, self.tolerance, current_mode)
        return Disambiguation(
            d_plus=plus[0],
            d_minus=minus[0],
            d_k=d_k,
            d_m=d_m,
            modes=self.modes,
            mode=None if m < 0 else m,
            dimension=None if k < 0 else k,
            reason=f"{reason} (lookup, {method}, belief bin {chosen})",
            source="lookup",
        )

    def to_json(self) -> JSON:
        """A summary for logs (not the arrays): grid, bins, memory, build time, parameters."""
        return {
            "kind": "disambiguation-lookup",
            "lower": [float(a[0]) for a in self.axes],
            "upper": [float(a[-1]) for a in self.axes],
            "shape": list(self.shape),
            "bins": self.beliefs.tolist(),
            "nbytes": self.nbytes,
            "build_seconds": self.build_seconds,
            "parameters": self.parameters,
        }

    def save(self, path: str | Path) -> None:
        """Write the table to an ``.npz`` file (numpy appends ``.npz`` to a path without it)."""
        meta = {
            "modes": [list(m) for m in self.modes],
            "parameters": self.parameters,
            "tolerance": self.tolerance,
            "build_seconds": self.build_seconds,
            "dims": len(self.axes),
        }
        arrays: dict[str, Any] = {f"axis_{i}": a for i, a in enumerate(self.axes)}
        arrays.update(
            beliefs=self.beliefs,
            d_plus=self.d_plus,
            d_minus=self.d_minus,
            goal_positions=self.goal_positions,
        )
        if self.goal_orientations is not None:
            arrays["goal_orientations"] = self.goal_orientations
        if self.orientation is not None:
            arrays["orientation"] = self.orientation
        arrays["meta"] = np.array(json.dumps(meta))
        np.savez(Path(path), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> LookupTable:
        """Read a table written by ``save``."""
        with np.load(Path(path), allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            return cls(
                axes=tuple(np.array(data[f"axis_{i}"]) for i in range(int(meta["dims"]))),
                beliefs=np.array(data["beliefs"]),
                d_plus=np.array(data["d_plus"]),
                d_minus=np.array(data["d_minus"]),
                modes=tuple(tuple(int(k) for k in m) for m in meta["modes"]),
                goal_positions=np.array(data["goal_positions"]),
                goal_orientations=np.array(data["goal_orientations"])
                if "goal_orientations" in data
                else None,
                orientation=np.array(data["orientation"]) if "orientation" in data else None,
                parameters=meta["parameters"],
                tolerance=float(meta["tolerance"]),
                build_seconds=float(meta["build_seconds"]),
            )
