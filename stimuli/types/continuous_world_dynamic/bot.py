"""The ``continuous-world-dynamic`` bot: the kinematic drive's
(``stimuli.types.continuous_world.bot``), which plans by stepping a copy of whichever world."""

from __future__ import annotations

from stimuli.types.bots import Bot, skipped
from stimuli.types.continuous_world.bot import drive_policy

BOT = Bot(answer=skipped, policy=drive_policy)
