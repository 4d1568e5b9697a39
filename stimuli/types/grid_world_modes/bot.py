"""The ``grid-world-modes`` bot: the grid world's (``stimuli.types.grid_world.bot``), which plans with
the world's own A* whatever its modes."""

from __future__ import annotations

from stimuli.types.bots import Bot
from stimuli.types.grid_world.bot import grid_policy

BOT = Bot.live(grid_policy)
