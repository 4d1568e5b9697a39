"""From an analog sip-and-puff pressure to its interface-level actions (Table 4.1: soft puff,
soft sip, hard puff, hard sip).

Units and sign: the signal is a signed gauge pressure, positive for a puff (blowing) and
negative for a sip (suction). The thresholds are in the signal's own unit; the defaults are
in normalised units, 1.0 being the sensor's full scale (as a browser gamepad axis or an
Origin-style USB device reports it). For a sensor in kPa pass thresholds in kPa. The
dissertation gives no pressure values ("inherent difficulty in breath regulation",
Sec. 4.4.1), so the defaults are this platform's choices.

Bands of |p| for each direction (each direction has its own ``Bands``, since sipping is
usually weaker than puffing):

- ``[0, soft)``: the neutral band around zero, ``"none"``;
- ``[soft, soft_limit)``: soft;
- ``[soft_limit, hard)``: the hysteresis band: it keeps the previous classification if that
  was the soft or hard action of the same direction, and reads soft otherwise (coming from
  neutral or from the other direction), so a pressure hovering around one threshold does not
  flicker between soft and hard;
- ``[hard, inf)``: hard.

Defaults: puff and sip both ``Bands(soft=0.1, soft_limit=0.4, hard=0.6)``: below 10 % of full
scale is breathing noise, a soft action has a 30 % wide band, and the 20 % hysteresis band
is wider than the ripple of a held breath.

A hard action passes through the soft band on its way up; which samples count as a mode
switch (e.g. the first sample classified hard) is the caller's choice, not the classifier's.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from stimuli.interfaces.devices import HARD_PUFF, HARD_SIP, SOFT_PUFF, SOFT_SIP
from stimuli.interfaces.mapping import NONE


@dataclass(frozen=True)
class Bands:
    """Magnitude thresholds of one direction: ``0 < soft <= soft_limit <= hard``."""

    soft: float = 0.1
    soft_limit: float = 0.4
    hard: float = 0.6

    def __post_init__(self) -> None:
        values = (self.soft, self.soft_limit, self.hard)
        if (
            not all(math.isfinite(v) for v in values)
            or not 0 < self.soft <= self.soft_limit <= self.hard
        ):
            raise ValueError(f"thresholds need 0 < soft <= soft_limit <= hard, not {values}")

    def to_json(self) -> dict[str, float]:
        return {"soft": self.soft, "soft_limit": self.soft_limit, "hard": self.hard}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Bands:
        return cls(float(data["soft"]), float(data["soft_limit"]), float(data["hard"]))


@dataclass(frozen=True)
class SipPuffThresholds:
    """The bands of puffs (p > 0) and of sips (p < 0)."""

    puff: Bands = field(default_factory=Bands)
    sip: Bands = field(default_factory=Bands)

    def to_json(self) -> dict[str, Any]:
        return {"puff": self.puff.to_json(), "sip": self.sip.to_json()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> SipPuffThresholds:
        return cls(Bands.from_json(data["puff"]), Bands.from_json(data["sip"]))


def classify(pressure: float, thresholds: SipPuffThresholds, previous: str = NONE) -> str:
    """The interface-level action of one pressure sample, given the ``previous`` one."""
    if not math.isfinite(pressure):
        raise ValueError(f"pressure {pressure!r} is not finite")
    if pressure >= 0:
        bands, soft, hard = thresholds.puff, SOFT_PUFF, HARD_PUFF
    else:
        bands, soft, hard = thresholds.sip, SOFT_SIP, HARD_SIP
    magnitude = abs(pressure)
    if magnitude < bands.soft:
        return NONE
    if magnitude < bands.soft_limit:
        return soft
    if magnitude < bands.hard:
        return previous if previous in (soft, hard) else soft
    return hard


class SipPuffClassifier:
    """Classifies a stream of pressure samples, remembering the last classification for the
    hysteresis band."""

    def __init__(self, thresholds: SipPuffThresholds | None = None) -> None:
        self.thresholds = thresholds or SipPuffThresholds()
        self.state = NONE

    def reset(self) -> None:
        self.state = NONE

    def update(self, pressure: float) -> str:
        """The classification of the next sample (also kept in ``state``)."""
        self.state = classify(pressure, self.thresholds, self.state)
        return self.state

    def classify_series(self, pressures: Iterable[float]) -> list[str]:
        """``update`` over a sequence of samples."""
        return [self.update(p) for p in pressures]
