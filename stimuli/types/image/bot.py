"""The ``image`` bot: plausible answers to its questions (optional ones only sometimes)."""

from __future__ import annotations

from stimuli.types.bots import Bot, answer_questions

BOT = Bot(answer=answer_questions)
