"""The ``audio`` bot: plausible answers to its questions, and the media played to the end."""

from __future__ import annotations

from stimuli.types.bots import Bot, watch_to_the_end

BOT = Bot(answer=watch_to_the_end)
