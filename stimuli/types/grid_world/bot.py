"""The ``grid-world`` bot: press the first action of the human's A* plan."""

from __future__ import annotations

from typing import Any

from stimuli.types.bots import Bot
from stimuli.worlds.base import World


def grid_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Press the first action of the human's A* plan (any move starts an agent-only trial)."""
    world.restore(snapshot)
    if not scene.get("has_human"):
        return [], [] if snapshot.get("started") else ["up"]
    action = world.planned_action()  # type: ignore[attr-defined]
    return [], [action] if isinstance(action, str) else []


BOT = Bot.live(grid_policy)
