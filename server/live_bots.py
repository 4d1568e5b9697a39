"""Bot participants for live trials: drive a world over the websocket with held keys and
presses, the way a person at a keyboard does, until the server says ``done``.

Each policy looks at the scene and the latest snapshot and answers with key meanings
(``"+x"`` held, ``"up"`` pressed); the bot turns them into keys with the key map the server
sent in ``welcome.control.keys``. A local copy of the world (restored from each snapshot)
lets a policy plan, e.g. A* in a grid.
"""

from __future__ import annotations

import asyncio
import json
import math
import random
import time
from collections.abc import Callable
from typing import Any

import websockets

from stimuli.registry import REGISTRY
from stimuli.worlds.base import World

Policy = Callable[[World, dict[str, Any], dict[str, Any]], tuple[list[str], list[str]]]
INPUT_PERIOD_S = 0.05


def grid_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Press the first action of the human's A* plan (any move starts an agent-only trial)."""
    world.restore(snapshot)
    if not scene.get("has_human"):
        return [], [] if snapshot.get("started") else ["up"]
    action = world.planned_action()  # type: ignore[attr-defined]
    return [], [action] if isinstance(action, str) else []


def point_robot_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Drive the current mode's axes towards the target goal; switch mode when they are done."""
    goals = scene["goals"]
    goal = goals[scene["target_goal"]] if scene.get("target_goal") is not None else goals[0]
    pose = snapshot["pose"]
    error = {
        "x": goal["x"] - pose["x"],
        "y": goal["y"] - pose["y"],
        "theta": math.remainder(goal["theta"] - pose["theta"], math.tau),
    }
    tolerance = {
        "x": 0.4 * scene["position_threshold"],
        "y": 0.4 * scene["position_threshold"],
        "theta": 0.4 * scene["angle_threshold"],
    }
    axes = scene["modes"][snapshot["mode"]]["axes"]
    held = [("+" if error[a] > 0 else "-") + a for a in axes if abs(error[a]) > tolerance[a]]
    if held:
        return held, []
    return [], ["mode_next"]


def _hold_along(
    errors: dict[str, float], tolerance: dict[str, float], axes: list[str]
) -> list[str]:
    return [("+" if errors[a] > 0 else "-") + a for a in axes if abs(errors[a]) > tolerance[a]]


def planar_arm_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Switch to hand mode, then move the hand straight at the goal."""
    if "x" not in scene["modes"][snapshot["mode"]]["axes"]:
        return [], ["mode_next"]
    goal, hand = scene["goal"], snapshot["hand"]
    errors = {"x": goal["x"] - hand["x"], "y": goal["y"] - hand["y"]}
    tolerance = 0.25 * goal["size"] * (1 - scene["win_position_threshold"]) + 0.002
    return _hold_along(errors, {"x": tolerance, "y": tolerance}, ["x", "y"]), []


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
    held = _hold_along(errors, tolerance, list(snapshot["mode_axes"]))
    return (held, []) if held else ([], ["mode_next"])


POLICIES: dict[str, Policy] = {
    "robot-arm": planar_arm_policy,
    "robot-arm-6dof": arm6_policy,
    "grid-world": grid_policy,
    "grid-world-modes": grid_policy,
    "grid-world-se2-modes": grid_policy,
    "point-robot-modes": point_robot_policy,
}


def can_drive(trial_type: str) -> bool:
    return trial_type in POLICIES and REGISTRY[trial_type].world is not None


async def drive_live_trial(
    base_url: str,
    session_id: str,
    token: str,
    trial: dict[str, Any],
    rng: random.Random,
    timeout_s: float = 120.0,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run one live trial to its end; return (the stored summary, the SessionState that follows)."""
    kind = trial["trial_type"]
    entry = REGISTRY[kind]
    assert entry.world is not None
    world = entry.world(entry.spec.model_validate(trial["spec"]))
    world.reset(seed=0)
    policy = POLICIES[kind]
    url = base_url.replace("http://", "ws://", 1) + (
        f"/ws/sessions/{session_id}/trials/{trial['trial_index']}"
    )
    async with websockets.connect(url, open_timeout=30, max_size=2**24) as ws:
        await ws.send(json.dumps({"v": 1, "type": "hello", "token": token}))
        welcome = json.loads(await ws.recv())
        if welcome["type"] != "welcome":
            raise RuntimeError(f"live trial {trial['trial_index']} refused: {welcome}")
        keys = {meaning: key for key, meaning in welcome["control"]["keys"].items()}
        scene, snapshot = welcome["scene"], welcome["snapshot"]
        deadline = time.monotonic() + timeout_s
        seq = 0
        while time.monotonic() < deadline:
            held, pressed = policy(world, scene, snapshot)
            seq += 1
            now = time.monotonic() * 1000
            await ws.send(
                json.dumps(
                    {
                        "v": 1,
                        "type": "input",
                        "seq": seq,
                        "t": now,
                        "keys": [keys[m] for m in held if m in keys],
                        "events": [
                            {"key": keys[m], "down": True, "t": now} for m in pressed if m in keys
                        ],
                    }
                )
            )
            # Read what arrived until the next input is due (a person reacts at that pace too).
            until = time.monotonic() + INPUT_PERIOD_S * rng.uniform(0.8, 1.5)
            while (left := until - time.monotonic()) > 0:
                try:
                    message = json.loads(await asyncio.wait_for(ws.recv(), left))
                except TimeoutError:
                    break
                if message["type"] == "snapshot":
                    snapshot = message["snapshot"]
                elif message["type"] == "done":
                    return message["summary"], message["state"]
                elif message["type"] == "error":
                    raise RuntimeError(f"live trial {trial['trial_index']}: {message}")
        raise TimeoutError(
            f"live trial {trial['trial_index']} ({kind}) not done in {timeout_s:g} s"
        )
