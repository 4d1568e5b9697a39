"""The ``consent`` bot: it agrees."""

from __future__ import annotations

import random
from typing import Any

from stimuli.types.bots import Bot


def agree(trial: dict[str, Any], rng: random.Random, distortion: float | None) -> Any:
    return {"agreed": True}


BOT = Bot(answer=agree)
