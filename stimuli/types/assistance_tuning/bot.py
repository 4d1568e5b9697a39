"""The ``assistance-tuning`` bot: a random number of the offered cues."""

from __future__ import annotations

import random
from typing import Any

from stimuli.types.bots import Bot


def cue(trial: dict[str, Any], rng: random.Random, distortion: float | None) -> Any:
    """Between ``minCues`` and ``maxCues`` cues, each drawn from the offered ones."""
    spec: dict[str, Any] = trial.get("spec") or {}
    cues = spec.get("cues") or ["more"]
    count = rng.randint(int(spec.get("minCues", 0)), int(spec.get("maxCues", 1)))
    return {"cues": [rng.choice(cues) for _ in range(count)]}


BOT = Bot(answer=cue)
