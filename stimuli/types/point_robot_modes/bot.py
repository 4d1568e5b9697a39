"""The ``point-robot-modes`` bot: drive the current mode's axes towards the next turn location,
then the target goal, switching mode when they are done."""

from __future__ import annotations

import math
from typing import Any

from stimuli.types.bots import Bot, answer_questions, hold_along, switch_mode
from stimuli.worlds.base import World


def point_robot_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Drive the current mode's axes towards the next turn location (chapter 4's L-shaped
    paths: the goal counts only after them), then the target goal; switch mode when they are
    done. A turn location without a heading leaves the heading as it is."""
    goals, turns = scene["goals"], scene.get("turn_locations") or []
    pose = snapshot["pose"]
    visited = int(snapshot.get("waypoints_visited", len(turns)))
    if visited < len(turns):
        goal = turns[visited]
    else:
        goal = goals[scene["target_goal"]] if scene.get("target_goal") is not None else goals[0]
    heading = pose["theta"] if goal.get("theta") is None else goal["theta"]
    error = {
        "x": goal["x"] - pose["x"],
        "y": goal["y"] - pose["y"],
        "theta": math.remainder(heading - pose["theta"], math.tau),
    }
    tolerance = {
        "x": 0.4 * scene["position_threshold"],
        "y": 0.4 * scene["position_threshold"],
        "theta": 0.4 * scene["angle_threshold"],
    }
    held = hold_along(error, tolerance, scene["modes"][snapshot["mode"]]["axes"])
    return (held, []) if held else ([], switch_mode(scene, error, tolerance))


#: Not driven, it answers its (absent) questions, as it always has: ``{"answers": {}}``.
BOT = Bot.live(point_robot_policy, answer=answer_questions)
