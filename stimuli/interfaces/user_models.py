"""The user's internal model p(phi_i | a) and input distortion model p(phi_m | phi_i)
(dissertation Sec. 4.2.1, Sec. 4.2.3, Fig. 4.1).

Both are row-stochastic matrices over named action sets, ``ConditionalModel``: row i is the
distribution p(outcome | condition_i). p(phi_i | a) has the task-level actions A as conditions
and the intended interface-level actions as outcomes; p(phi_m | phi_i) has the intended
actions as conditions and the measured ones as outcomes (either set may include ``"none"``
when timeouts are modelled, see ``stimuli.interfaces.calibration``). ``UserModel`` chains them:
p(phi_m | a) = sum_phi_i p(phi_m | phi_i) p(phi_i | a), eq. 4.3, the matrix product.

Sec. 4.3.1's simulated users have mixture models: a delta at the true mapping (f for the
internal model, the identity for the distortion model) mixed with a uniform distribution by the
weight w_uniform, (1 - w) delta + w uniform; footnote 2: w = 0 is the pure delta (a perfect
user), w = 1 the uniform distribution. ``ConditionalModel.delta_uniform`` builds those.

Sampling draws from a ``numpy.random.Generator`` only (one uniform number per draw, inverted
through the row's cumulative distribution), so a seeded generator reproduces a run.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.mapping import ControlMapping

FloatArray = npt.NDArray[np.float64]
#: How far a row may sum from 1 and still count as a distribution.
ROW_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class ConditionalModel:
    """P[i, j] = p(outcomes[j] | conditions[i]): non-negative rows that sum to 1.

    ``matrix`` is copied to a read-only float64 array. ``name`` labels the model in JSON and
    messages (``"p(phi_i|a)"``, ``"p(phi_m|phi_i)"``).
    """

    conditions: tuple[str, ...]
    outcomes: tuple[str, ...]
    matrix: FloatArray
    name: str = ""
    _cumulative: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "conditions", tuple(self.conditions))
        object.__setattr__(self, "outcomes", tuple(self.outcomes))
        for label, names in (("conditions", self.conditions), ("outcomes", self.outcomes)):
            if not names or len(set(names)) != len(names):
                raise ValueError(f"{self.name or 'model'}: {label} must be distinct, non-empty")
        matrix = np.array(self.matrix, dtype=np.float64)
        if matrix.shape != (len(self.conditions), len(self.outcomes)):
            raise ValueError(
                f"{self.name or 'model'}: matrix shape {matrix.shape} is not "
                f"{len(self.conditions)} conditions x {len(self.outcomes)} outcomes"
            )
        if not np.all(np.isfinite(matrix)) or np.any(matrix < 0):
            raise ValueError(f"{self.name or 'model'}: probabilities must be finite and >= 0")
        sums = matrix.sum(axis=1)
        bad = np.flatnonzero(np.abs(sums - 1.0) > ROW_TOLERANCE)
        if bad.size:
            rows = {self.conditions[i]: float(sums[i]) for i in bad}
            raise ValueError(f"{self.name or 'model'}: rows must sum to 1, these do not: {rows}")
        matrix.setflags(write=False)
        cumulative = np.cumsum(matrix, axis=1)
        cumulative[:, -1] = np.inf  # a draw of exactly 1 - ulp always lands in a row
        cumulative.setflags(write=False)
        object.__setattr__(self, "matrix", matrix)
        object.__setattr__(self, "_cumulative", cumulative)

    @classmethod
    def delta_uniform(
        cls,
        conditions: Iterable[str],
        outcomes: Iterable[str],
        w_uniform: float,
        targets: Mapping[str, str] | None = None,
        name: str = "",
    ) -> ConditionalModel:
        """(1 - w) delta(targets[c]) + w uniform over the outcomes, per condition c (Sec. 4.3.1,
        footnote 2). ``targets`` ``None`` maps each condition to the outcome of the same name
        (the identity, for p(phi_m | phi_i))."""
        conds, outs = tuple(conditions), tuple(outcomes)
        if not (math.isfinite(w_uniform) and 0.0 <= w_uniform <= 1.0):
            raise ValueError(f"w_uniform must be in [0, 1], not {w_uniform}")
        matrix = np.full((len(conds), len(outs)), w_uniform / len(outs))
        for i, condition in enumerate(conds):
            target = condition if targets is None else targets[condition]
            if target not in outs:
                raise ValueError(f"the delta of {condition!r} is {target!r}, not an outcome")
            matrix[i, outs.index(target)] += 1.0 - w_uniform
        return cls(conds, outs, matrix, name)

    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.conditions), len(self.outcomes))

    def p(self, condition: str, outcome: str) -> float:
        return float(self.matrix[self.condition_index(condition), self.outcome_index(outcome)])

    def row(self, condition: str) -> FloatArray:
        """p(. | condition) over ``outcomes``."""
        row: FloatArray = self.matrix[self.condition_index(condition)]
        return row

    def column(self, outcome: str) -> FloatArray:
        """p(outcome | .) over ``conditions``: the likelihood of observing ``outcome``."""
        return self.matrix[:, self.outcome_index(outcome)]

    def condition_index(self, condition: str) -> int:
        try:
            return self.conditions.index(condition)
        except ValueError:
            raise KeyError(
                f"{condition!r} is not a condition of {self.name or 'the model'}"
            ) from None

    def outcome_index(self, outcome: str) -> int:
        try:
            return self.outcomes.index(outcome)
        except ValueError:
            raise KeyError(f"{outcome!r} is not an outcome of {self.name or 'the model'}") from None

    def sample(self, condition: str, rng: np.random.Generator) -> str:
        """One outcome drawn from p(. | condition)."""
        return self.outcomes[self.sample_index(self.condition_index(condition), rng)]

    def sample_index(self, condition_index: int, rng: np.random.Generator) -> int:
        """The index of one outcome drawn from row ``condition_index``."""
        row = self._cumulative[condition_index]
        return int(np.searchsorted(row, rng.random(), side="right"))

    def then(self, other: ConditionalModel, name: str = "") -> ConditionalModel:
        """The chained model p(other's outcome | self's condition) = self.matrix @ other.matrix
        (eq. 4.3); self's outcomes must be other's conditions, in the same order."""
        if self.outcomes != other.conditions:
            raise ValueError(
                f"cannot chain {self.name or 'model'} (outcomes {list(self.outcomes)}) with "
                f"{other.name or 'model'} (conditions {list(other.conditions)})"
            )
        product = self.matrix @ other.matrix
        # Re-normalise the rounding of the product so the rows pass the tolerance check.
        product /= product.sum(axis=1, keepdims=True)
        return ConditionalModel(self.conditions, other.outcomes, product, name)

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "conditions": list(self.conditions),
            "outcomes": list(self.outcomes),
            "matrix": self.matrix.tolist(),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ConditionalModel:
        return cls(
            tuple(data["conditions"]),
            tuple(data["outcomes"]),
            np.array(data["matrix"], dtype=np.float64),
            str(data.get("name", "")),
        )


def internal_model(
    mapping: ControlMapping, w_uniform: float = 0.0, outcomes: Iterable[str] | None = None
) -> ConditionalModel:
    """p(phi_i | a): f's delta mixed with a uniform over ``outcomes`` (default Phi of f) by
    ``w_uniform`` (default 0, a user who knows f perfectly)."""
    outs = tuple(mapping.interface_actions if outcomes is None else outcomes)
    return ConditionalModel.delta_uniform(
        mapping.task_actions, outs, w_uniform, dict(mapping.pairs), "p(phi_i|a)"
    )


def distortion_model(interface_actions: Iterable[str], w_uniform: float = 0.0) -> ConditionalModel:
    """p(phi_m | phi_i): the identity mixed with a uniform by ``w_uniform`` (default 0, an
    undistorted interface)."""
    names = tuple(interface_actions)
    return ConditionalModel.delta_uniform(names, names, w_uniform, None, "p(phi_m|phi_i)")


@dataclass(frozen=True, eq=False)
class UserModel:
    """The interface-aware user: p(phi_i | a) followed by p(phi_m | phi_i) (Fig. 4.1)."""

    internal: ConditionalModel
    distortion: ConditionalModel

    def __post_init__(self) -> None:
        if self.internal.outcomes != self.distortion.conditions:
            raise ValueError(
                "p(phi_i|a)'s outcomes must be p(phi_m|phi_i)'s conditions, in the same order: "
                f"{list(self.internal.outcomes)} vs {list(self.distortion.conditions)}"
            )

    @classmethod
    def mixture(
        cls, mapping: ControlMapping, w_internal: float = 0.0, w_distortion: float = 0.0
    ) -> UserModel:
        """Sec. 4.3.1's simulated user: delta-plus-uniform mixtures with weights
        ``w_internal`` in p(phi_i | a) and ``w_distortion`` in p(phi_m | phi_i) over f's Phi."""
        return cls(
            internal_model(mapping, w_internal),
            distortion_model(mapping.interface_actions, w_distortion),
        )

    @property
    def task_actions(self) -> tuple[str, ...]:
        """A, the order of priors and posteriors over task-level actions."""
        return self.internal.conditions

    @property
    def intended_actions(self) -> tuple[str, ...]:
        """The values phi_i can take (the order of posteriors over phi_i)."""
        return self.internal.outcomes

    @property
    def measured_actions(self) -> tuple[str, ...]:
        """The values phi_m can take."""
        return self.distortion.outcomes

    def likelihood(self, phi_m: str) -> FloatArray:
        """p(phi_m | a) for every a in ``task_actions`` (eq. 4.3)."""
        return self.internal.matrix @ self.distortion.column(phi_m)

    def measured_given_task(self) -> ConditionalModel:
        """p(phi_m | a) as one model (eq. 4.3 for every phi_m)."""
        return self.internal.then(self.distortion, "p(phi_m|a)")

    def sample(self, task_action: str, rng: np.random.Generator) -> tuple[str, str]:
        """(phi_i, phi_m) for the task-level action ``task_action``: phi_i from p(phi_i | a),
        then phi_m from p(phi_m | phi_i)."""
        i = self.internal.sample_index(self.internal.condition_index(task_action), rng)
        m = self.distortion.sample_index(i, rng)
        return self.intended_actions[i], self.measured_actions[m]

    def to_json(self) -> dict[str, Any]:
        return {"internal": self.internal.to_json(), "distortion": self.distortion.to_json()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> UserModel:
        return cls(
            ConditionalModel.from_json(data["internal"]),
            ConditionalModel.from_json(data["distortion"]),
        )
