"""What a bot answers to a trial it does not drive: the type's own bot
(``stimuli/types/<type>/bot.py``, found through the registry) knows the response, from consent
and questions to calibration prompts and device checks; a live type's says it skipped
(``server.live_bots`` drives the live trials)."""

from __future__ import annotations

import random
from typing import Any

from stimuli.registry import REGISTRY
from stimuli.types.bots import answer_questions


def plausible_response(
    trial: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> Any:
    """A response to ``trial`` (the ``trial`` object of SessionState) the server accepts:
    its type's bot's answer (``Bot.answer``, given ``distortion``), or plausible answers to its
    questions for a type without a bot."""
    spec: dict[str, Any] = trial.get("spec") or {}
    kind = str(trial.get("trial_type") or spec.get("stimulusType") or "")
    entry = REGISTRY.get(kind)
    player = entry.player if entry is not None else None
    if player is None:
        return answer_questions(trial, rng, distortion)
    return player.answer(trial, rng, distortion)
