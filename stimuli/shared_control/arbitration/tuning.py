"""User-driven tuning of the arbitration parameters theta (Sec. 7.2.4, table 7.1).

theta = (theta1, theta2, theta3) parameterises alpha_theta(c) (eq. 7.5, fig. 7.1; evaluated in
``stimuli.shared_control.arbitration.blending.alpha_theta``): theta1 is the confidence c
above which blending starts, theta2 the c above which alpha is maximal and constant, theta3
that maximum. Bounds (Sec. 7.2.3): every theta_i in [0, 1] and theta1 <= theta2.

A verbal cue changes theta by +-delta-theta (Sec. 7.2.4): delta-theta starts at 0.1 and is
halved whenever a request to increase assistance immediately follows a request to decrease it
or vice versa (so the user does not oscillate around a preference); the halving happens before
the reversing cue is applied, so the reversing cue already takes the smaller step.

Decisions of this platform (the dissertation leaves them open or is inconsistent):

* **Table 7.1's signs** (``table``). The default, ``"printed"`` (``TABLE_PRINTED``), is the
  table exactly as printed: "More" (theta3 up, theta2 down, theta1 down), "Less" (theta3
  down, theta2 up, theta1 down), "Little More" (theta3 up, theta2 down, theta1 up), "Little
  Less" (theta3 down, theta2 up, theta1 no change). Two of its twelve cells move alpha
  against the cue: alpha_theta(c) is non-decreasing in theta3 and non-increasing in theta1
  and theta2 (in the ramp, d alpha / d theta1 = theta3 (c - theta2) / (theta2 - theta1)^2
  <= 0 and d alpha / d theta2 = -theta3 (c - theta1) / (theta2 - theta1)^2 <= 0), so
  "Less"'s theta1 down *raises* alpha for confidences in the ramp and "Little More"'s theta1
  up lowers it; a third, "Little Less"'s theta1 (no change), is not against the cue but
  breaks the symmetry with "Less" and "Little More". ``table="corrected"``
  (``TABLE_CORRECTED``) reads these three cells as typos and uses one rule: every cue moves
  all three parameters in the direction that agrees with it -- "More"/"Little More" =
  (theta1 down, theta2 down, theta3 up), "Less"/"Little Less" = (theta1 up, theta2 up,
  theta3 down) -- so every cue changes alpha_theta(c) monotonically for all c, and "Less"
  undoes "More" (up to the halving and the bounds). A trial chooses with the arbitration's
  ``tuningTable`` key; ``benchmarks/reproduce_ch7_tuning.py`` prints what each table does.
  (``"literal"``, this module's old name of the printed table, is still read.)
* **"Little" cues** use half the current step, delta-theta / 2, and leave delta-theta itself
  unchanged (table 7.1's "delta-theta <- 1/2 delta-theta" column read as the amount of
  change, not as a persistent halving). They count as increase/decrease requests for the
  reversal rule like the full cues.
* **One delta-theta** for the three parameters: every cue changes all of them and the halving
  rule treats them alike, so per-parameter delta-theta_i would always be equal.
* **A floor** ``min_delta`` (default 0.0125 = 0.1 / 8, three reversals) on delta-theta, so
  a long series of reversals keeps cues perceptible; ``min_delta=0`` is the literal rule.
* **Bounds repair** after every cue: each theta_i is clipped to [0, 1]; if then theta1 >
  theta2 (only the printed table's "Little More", which moves them towards each other, can
  do that: clipping keeps their order), both are set to their midpoint, which alpha_theta treats as a step (see ``blending.alpha_theta``). With
  the corrected table theta1 and theta2 move together, so only clipping can bring them
  together.
* **Presets** tel/min/mid/max (Sec. 7.3.2 names them, gives no numbers): ``mid`` = (0.4, 0.7,
  0.5) in the middle of the range; ``min`` and ``max`` are two full initial steps (2 x 0.1)
  along the "More" direction either side of it: ``min`` = (0.6, 0.9, 0.3), ``max`` = (0.2,
  0.5, 0.7) (theta3 = 0.7 as chapter 5's rho3); ``tel`` = (0.8, 1.0, 0.0): theta3 = 0 is
  constant teleoperation (Sec. 7.2.3), its theta1 and theta2 continue the line one more 0.2
  step below ``min`` (theta2 clipped to its bound), so "More" from ``tel`` starts blending only at high
  confidence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import Any, Literal

JSON = dict[str, Any]
TableName = Literal["printed", "corrected"]
#: The table a Tuner uses unless told otherwise: table 7.1 as printed.
DEFAULT_TABLE: TableName = "printed"

#: delta-theta at initialisation (Sec. 7.2.4).
INITIAL_DELTA = 0.1
#: This platform's floor on delta-theta (see the module docstring).
DEFAULT_MIN_DELTA = 0.0125


def _unit_interval(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return value


@dataclass(frozen=True, slots=True)
class Theta:
    """The arbitration parameters theta = {theta1, theta2, theta3} of fig. 7.1.

    theta1: c above which blending starts; theta2: c above which alpha is maximal and
    constant; theta3: that maximum alpha. Each in [0, 1] and theta1 <= theta2 (Sec. 7.2.3),
    checked on construction (``ValueError`` naming the parameter).
    """

    theta1: float
    theta2: float
    theta3: float

    def __post_init__(self) -> None:
        for name in ("theta1", "theta2", "theta3"):
            object.__setattr__(self, name, _unit_interval(name, getattr(self, name)))
        if self.theta1 > self.theta2:
            raise ValueError(
                f"theta1 ({self.theta1}) must not exceed theta2 ({self.theta2}) (Sec. 7.2.3)"
            )

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.theta1, self.theta2, self.theta3)

    def to_json(self) -> JSON:
        return {"theta1": self.theta1, "theta2": self.theta2, "theta3": self.theta3}

    @classmethod
    def from_json(cls, data: JSON) -> Theta:
        return cls(float(data["theta1"]), float(data["theta2"]), float(data["theta3"]))


#: The predefined assistance levels of Sec. 7.3.2 (values: this platform's choice, see the
#: module docstring).
TEL = Theta(0.8, 1.0, 0.0)
MIN = Theta(0.6, 0.9, 0.3)
MID = Theta(0.4, 0.7, 0.5)
MAX = Theta(0.2, 0.5, 0.7)
PRESETS: dict[str, Theta] = {"tel": TEL, "min": MIN, "mid": MID, "max": MAX}


def preset(name: str) -> Theta:
    """The preset assistance level ``name`` (tel, min, mid or max)."""
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; expected one of {', '.join(PRESETS)}") from None


class Cue(StrEnum):
    """The verbal cues of table 7.1."""

    MORE = "more"
    LESS = "less"
    LITTLE_MORE = "little_more"
    LITTLE_LESS = "little_less"

    @property
    def direction(self) -> int:
        """+1 for a request to increase assistance, -1 to decrease it."""
        return 1 if self in (Cue.MORE, Cue.LITTLE_MORE) else -1

    @property
    def fraction(self) -> float:
        """The share of delta-theta the cue applies: 1, or 1/2 for the "Little" cues."""
        return 0.5 if self in (Cue.LITTLE_MORE, Cue.LITTLE_LESS) else 1.0

    @classmethod
    def parse(cls, text: str | Cue) -> Cue:
        """``"More"``, ``"little more"``, ``"Little-Less"``, ``"little_less"``... -> a Cue."""
        if isinstance(text, Cue):
            return text
        key = "_".join(str(text).strip().lower().replace("-", " ").replace("_", " ").split())
        try:
            return cls(key)
        except ValueError:
            raise ValueError(
                f"unknown cue {text!r}; expected one of {', '.join(c.value for c in cls)}"
            ) from None


#: Table 7.1 exactly as printed (the default); signs of the change of (theta1, theta2,
#: theta3) per cue, 0 for "no change".
TABLE_PRINTED: dict[Cue, tuple[int, int, int]] = {
    Cue.MORE: (-1, -1, 1),
    Cue.LESS: (-1, 1, -1),
    Cue.LITTLE_MORE: (1, -1, 1),
    Cue.LITTLE_LESS: (0, 1, -1),
}
#: The three cells against their cue corrected (see the module docstring).
TABLE_CORRECTED: dict[Cue, tuple[int, int, int]] = {
    Cue.MORE: (-1, -1, 1),
    Cue.LESS: (1, 1, -1),
    Cue.LITTLE_MORE: (-1, -1, 1),
    Cue.LITTLE_LESS: (1, 1, -1),
}
TABLES: dict[str, dict[Cue, tuple[int, int, int]]] = {
    "printed": TABLE_PRINTED,
    "corrected": TABLE_CORRECTED,
}


def table_name(name: str) -> TableName:
    """``"printed"`` or ``"corrected"`` (``"literal"``: the printed table's old name)."""
    if name in ("printed", "literal"):
        return "printed"
    if name == "corrected":
        return "corrected"
    raise ValueError(f"table must be one of {', '.join(TABLES)}, got {name!r}")


def repair(theta1: float, theta2: float, theta3: float) -> Theta:
    """Clip each theta_i to [0, 1]; if theta1 > theta2 afterwards, set both to their midpoint."""
    t1, t2, t3 = (min(max(v, 0.0), 1.0) for v in (theta1, theta2, theta3))
    if t1 > t2:
        t1 = t2 = 0.5 * (t1 + t2)
    return Theta(t1, t2, t3)


@dataclass(frozen=True, slots=True)
class AppliedCue:
    """One entry of a Tuner's history: the cue, the step it applied (delta-theta after any
    halving, times the cue's fraction), whether it halved delta-theta, and theta after it."""

    cue: Cue
    step: float
    halved: bool
    theta: Theta

    def to_json(self) -> JSON:
        return {
            "cue": self.cue.value,
            "step": self.step,
            "halved": self.halved,
            "theta": self.theta.to_json(),
        }

    @classmethod
    def from_json(cls, data: JSON) -> AppliedCue:
        return cls(
            Cue.parse(data["cue"]),
            float(data["step"]),
            bool(data["halved"]),
            Theta.from_json(data["theta"]),
        )


@dataclass(frozen=True, slots=True)
class Tuner:
    """The tuning state between trials of a participant session (Sec. 7.2.4); immutable.

    ``theta``: current parameters (default ``MID``, where Sec. 7.3.2's customisation starts);
    ``delta``: current delta-theta (default 0.1, ``INITIAL_DELTA``); ``last_direction``: +1/-1
    for the last cue's direction, 0 before the first; ``min_delta``: floor on delta-theta
    (default ``DEFAULT_MIN_DELTA``); ``table``: ``"printed"`` (default, table 7.1 as printed)
    or ``"corrected"`` (its three cells against the cue corrected); ``history``: the cues applied so far, oldest first.
    """

    theta: Theta = MID
    delta: float = INITIAL_DELTA
    last_direction: int = 0
    min_delta: float = DEFAULT_MIN_DELTA
    table: TableName = DEFAULT_TABLE
    history: tuple[AppliedCue, ...] = ()

    def __post_init__(self) -> None:
        if not (math.isfinite(self.min_delta) and 0.0 <= self.min_delta <= 1.0):
            raise ValueError(f"min_delta must be in [0, 1], got {self.min_delta!r}")
        if not (math.isfinite(self.delta) and 0.0 < self.delta <= 1.0):
            raise ValueError(f"delta must be in (0, 1], got {self.delta!r}")
        if self.delta < self.min_delta:
            raise ValueError(f"delta ({self.delta}) must not be below min_delta ({self.min_delta})")
        if self.last_direction not in (-1, 0, 1):
            raise ValueError(f"last_direction must be -1, 0 or 1, got {self.last_direction!r}")
        object.__setattr__(self, "table", table_name(self.table))

    @classmethod
    def from_preset(cls, name: str, **kwargs: Any) -> Tuner:
        """A fresh Tuner starting at preset ``name`` (tel, min, mid or max)."""
        return cls(theta=preset(name), **kwargs)

    def apply(self, cue: Cue | str) -> Tuner:
        """The state after verbal cue ``cue``: halve delta-theta on a reversal (not below
        ``min_delta``), move theta by the cue's signs times the step, repair the bounds."""
        cue = Cue.parse(cue)
        direction = cue.direction
        halved = self.last_direction != 0 and direction != self.last_direction
        delta = max(0.5 * self.delta, self.min_delta) if halved else self.delta
        step = delta * cue.fraction
        s1, s2, s3 = TABLES[self.table][cue]
        t = self.theta
        theta = repair(t.theta1 + s1 * step, t.theta2 + s2 * step, t.theta3 + s3 * step)
        entry = AppliedCue(cue, step, halved, theta)
        return replace(
            self,
            theta=theta,
            delta=delta,
            last_direction=direction,
            history=(*self.history, entry),
        )

    def to_json(self) -> JSON:
        return {
            "theta": self.theta.to_json(),
            "delta": self.delta,
            "last_direction": self.last_direction,
            "min_delta": self.min_delta,
            "table": self.table,
            "history": [h.to_json() for h in self.history],
        }

    @classmethod
    def from_json(cls, data: JSON) -> Tuner:
        table = table_name(str(data.get("table", DEFAULT_TABLE)))
        return cls(
            theta=Theta.from_json(data["theta"]),
            delta=float(data.get("delta", INITIAL_DELTA)),
            last_direction=int(data.get("last_direction", 0)),
            min_delta=float(data.get("min_delta", DEFAULT_MIN_DELTA)),
            table=table,
            history=tuple(AppliedCue.from_json(h) for h in data.get("history", ())),
        )
