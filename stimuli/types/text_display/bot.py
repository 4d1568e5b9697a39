"""The ``text-display`` bot: it reads the text (``{}``)."""

from __future__ import annotations

import random
from typing import Any

from stimuli.types.bots import Bot


def read(trial: dict[str, Any], rng: random.Random, distortion: float | None) -> Any:
    return {}


BOT = Bot(answer=read)
