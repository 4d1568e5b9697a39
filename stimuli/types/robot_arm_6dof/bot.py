"""The ``robot-arm-6dof`` bot: reduce the hand's position and orientation errors to the target
goal in the current mode's axes, switching mode when they are done."""

from __future__ import annotations

import math
from typing import Any

from stimuli.types.bots import Bot, answer_questions, hold_along, switch_mode
from stimuli.worlds.base import World


def _rotation_vector(target: list[float], current: list[float]) -> list[float]:
    """World-frame rotation vector taking quaternion ``current`` to ``target`` ([w, x, y, z])."""
    w1, x1, y1, z1 = target
    w2, x2, y2, z2 = current[0], -current[1], -current[2], -current[3]  # conjugate
    w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    if w < 0:
        w, x, y, z = -w, -x, -y, -z
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-12:
        return [0.0, 0.0, 0.0]
    angle = 2 * math.atan2(norm, w)
    return [angle * x / norm, angle * y / norm, angle * z / norm]


def arm6_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Reduce the position and orientation errors to the target goal in the current mode's
    axes; switch mode when they are done."""
    goals = scene["goals"]
    goal = goals[scene["target_goal"]] if scene.get("target_goal") is not None else goals[0]
    hand = snapshot["hand"]
    position = [g - h for g, h in zip(goal["position"], hand["position"], strict=True)]
    rotation = _rotation_vector(goal["orientation"], hand["orientation"])
    errors = dict(zip(("x", "y", "z", "roll", "pitch", "yaw"), position + rotation, strict=True))
    p_tol, r_tol = 0.3 * scene["position_threshold"], 0.3 * scene["orientation_threshold"]
    tolerance = {a: p_tol for a in ("x", "y", "z")} | {a: r_tol for a in ("roll", "pitch", "yaw")}
    held = hold_along(errors, tolerance, list(snapshot["mode_axes"]))
    return (held, []) if held else ([], switch_mode(scene, errors, tolerance))


#: Not driven, it answers its (absent) questions, as it always has: ``{"answers": {}}``.
BOT = Bot.live(arm6_policy, answer=answer_questions)
