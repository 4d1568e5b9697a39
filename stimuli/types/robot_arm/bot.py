"""The ``robot-arm`` bot: switch to hand mode, then move the hand straight at the goal."""

from __future__ import annotations

from typing import Any

from stimuli.types.bots import Bot, hold_along
from stimuli.worlds.base import World


def planar_arm_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Switch to hand mode, then move the hand straight at the goal."""
    if "x" not in scene["modes"][snapshot["mode"]]["axes"]:
        return [], ["mode_next"]
    goal, hand = scene["goal"], snapshot["hand"]
    errors = {"x": goal["x"] - hand["x"], "y": goal["y"] - hand["y"]}
    tolerance = 0.25 * goal["size"] * (1 - scene["win_position_threshold"]) + 0.002
    return hold_along(errors, {"x": tolerance, "y": tolerance}, ["x", "y"]), []


BOT = Bot.live(planar_arm_policy)
