"""Bot participants for live trials: drive a world over the websocket with held keys and
presses, the way a person at a keyboard does, until the server says ``done``.

Each policy looks at the scene and the latest snapshot and answers with key meanings
(``"+x"`` held, ``"up"`` pressed); the bot turns them into keys with the key map the server
sent in ``welcome.control.keys``, or, in a trial with an ``input`` device, into that device's
raw samples (``server.device_bots``: joystick axes and buttons, a pressure signal, switches).
A local copy of the world (restored from each snapshot) lets a policy plan, e.g. A* in a grid.
``distortion`` W replaces a produced interface-level action by a uniformly random one with
probability W (Sec. 4.3.1), for device trials and for keys emulating a device alike.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import random
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import websockets
from websockets.exceptions import ConnectionClosed

from server.device_bots import DeviceBot, Frame, distorted
from server.services.live.trials import DEFAULT_TIME_LIMIT_S
from stimuli.interfaces.device_input import EVENT_ACTIONS
from stimuli.interfaces.emulation import LABELS
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS
from stimuli.registry import REGISTRY
from stimuli.specs.input_device import InputPart
from stimuli.worlds.base import Command, World

Policy = Callable[[World, dict[str, Any], dict[str, Any]], tuple[list[str], list[str]]]
INPUT_PERIOD_S = 0.05
#: How long a bot drives a trial on the wall clock before it gives up.
WALL_TIMEOUT_S = 120.0
#: A lock-step server that sends nothing for this long (wall seconds) has stalled.
LOCKSTEP_READ_TIMEOUT_S = 60.0


def grid_policy(
    world: World, scene: dict[str, Any], snapshot: dict[str, Any]
) -> tuple[list[str], list[str]]:
    """Press the first action of the human's A* plan (any move starts an agent-only trial)."""
    world.restore(snapshot)
    if not scene.get("has_human"):
        return [], [] if snapshot.get("started") else ["up"]
    action = world.planned_action()  # type: ignore[attr-defined]
    return [], [action] if isinstance(action, str) else []


def _hold_along(
    errors: dict[str, float], tolerance: dict[str, float], axes: list[str]
) -> list[str]:
    return [("+" if errors[a] > 0 else "-") + a for a in axes if abs(errors[a]) > tolerance[a]]


def _switch_mode(
    scene: dict[str, Any], errors: dict[str, float], tolerance: dict[str, float]
) -> list[str]:
    """The press that moves on to an axis still off: ``mode_next`` where the paradigm offers
    it, else (direct switching: Fig. 5.5's buttons) ``mode:<k>`` of the mode holding the axis
    with the largest error relative to its tolerance."""
    offered = scene.get("mode_actions") or ["mode_next"]
    if "mode_next" in offered:
        return ["mode_next"]
    off = [a for a in errors if abs(errors[a]) > tolerance[a]]
    if not off:
        return []
    worst = max(off, key=lambda a: abs(errors[a]) / tolerance[a])
    for k, mode in enumerate(scene["modes"]):
        if worst in mode["axes"] and f"mode:{k}" in offered:
            return [f"mode:{k}"]
    return []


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
    held = _hold_along(error, tolerance, scene["modes"][snapshot["mode"]]["axes"])
    return (held, []) if held else ([], _switch_mode(scene, error, tolerance))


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
    return (held, []) if held else ([], _switch_mode(scene, errors, tolerance))


_DRIVE_CHOICES: tuple[tuple[str, ...], ...] = (
    ("+linear",),
    ("+linear", "+angular"),
    ("+linear", "-angular"),
    ("+angular",),
    ("-angular",),
    ("-linear",),
    (),
)
_CELL_PX = 25.0


def _free_cells(scene: dict[str, Any], margin: float) -> set[tuple[int, int]]:
    nx, ny = int(scene["width"] // _CELL_PX) + 1, int(scene["height"] // _CELL_PX) + 1
    free = set()
    for i in range(nx):
        for j in range(ny):
            cx, cy = (i + 0.5) * _CELL_PX, (j + 0.5) * _CELL_PX
            inside = (
                margin <= cx <= scene["width"] - margin and margin <= cy <= scene["height"] - margin
            )
            if inside and not any(
                o["x"] - margin <= cx <= o["x"] + o["width"] + margin
                and o["y"] - margin <= cy <= o["y"] + o["height"] + margin
                for o in scene["obstacles"]
                if not o.get("moving")
            ):
                free.add((i, j))
    return free


def _bfs(
    free: set[tuple[int, int]], start: tuple[int, int], goal: tuple[int, int]
) -> list[tuple[int, int]]:
    previous: dict[tuple[int, int], tuple[int, int] | None] = {start: None}
    frontier = [start]
    while frontier and goal not in previous:
        following = []
        for cx, cy in frontier:
            for step in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                cell = (cx + step[0], cy + step[1])
                if cell in free and cell not in previous:
                    previous[cell] = (cx, cy)
                    following.append(cell)
        frontier = following
    if goal not in previous:
        return [goal]
    path = [goal]
    while (before := previous[path[-1]]) is not None:
        path.append(before)
    return path[::-1]


def drive_policy() -> Policy:
    """Differential drive: breadth-first search over 25 px cells for a waypoint, then try each
    key combination on a local copy of the world for 0.25 s and keep the one that ends nearest
    the waypoint (and, near the goal, closest to its heading). Works for the kinematic and the
    dynamic robot alike, whatever their conventions."""
    cache: dict[str, Any] = {}

    def policy(
        world: World, scene: dict[str, Any], snapshot: dict[str, Any]
    ) -> tuple[list[str], list[str]]:
        human = snapshot["human"]
        goal = scene["goal"]
        target = (goal["x"] + goal["width"] / 2, goal["y"] + goal["height"] / 2)
        size = scene["agents"]["human"]
        if "free" not in cache:
            cache["free"] = _free_cells(scene, 0.5 * math.hypot(size["width"], size["height"]) + 4)
        start = (int(human["x"] // _CELL_PX), int(human["y"] // _CELL_PX))
        end = (int(target[0] // _CELL_PX), int(target[1] // _CELL_PX))
        path = _bfs(cache["free"] | {start, end}, start, end)
        way = path[min(len(path) - 1, 4)]
        waypoint = target if way == end else ((way[0] + 0.5) * _CELL_PX, (way[1] + 0.5) * _CELL_PX)
        best: tuple[float, tuple[str, ...]] = (math.inf, ())
        for choice in _DRIVE_CHOICES:
            world.restore(snapshot)
            velocity = tuple(
                1.0 if f"+{axis}" in choice else -1.0 if f"-{axis}" in choice else 0.0
                for axis in world.control_axes
            )
            world.step(Command(velocity), 0.25)
            after = world.snapshot()["human"]
            score = math.hypot(after["x"] - waypoint[0], after["y"] - waypoint[1])
            if (
                goal.get("angle") is not None
                and math.hypot(after["x"] - target[0], after["y"] - target[1]) < 60
            ):
                score += 2.0 * abs(math.remainder(goal["angle"] - after["angle"], 360.0))
            score += 50.0 * (after["collisions"] - human["collisions"])
            if score < best[0]:
                best = (score, choice)
        return list(best[1]), []

    return policy


POLICY_FACTORIES: dict[str, Callable[[], Policy]] = {
    "continuous-world": drive_policy,
    "continuous-world-dynamic": drive_policy,
}

POLICIES: dict[str, Policy] = {
    "robot-arm": planar_arm_policy,
    "robot-arm-6dof": arm6_policy,
    "grid-world": grid_policy,
    "grid-world-modes": grid_policy,
    "grid-world-se2-modes": grid_policy,
    "point-robot-modes": point_robot_policy,
}


def through_device(
    held: list[str],
    pressed: list[str],
    f: dict[str, str],
    scene: dict[str, Any],
    snapshot: dict[str, Any],
    distort: Callable[[str], str] = lambda phi: phi,
) -> tuple[list[str], list[str]]:
    """A policy's key meanings for a trial steered through an emulated 1-D device (chapter 4):
    ``+axis``/``-axis`` of the active mode become movePos/moveNeg and mode actions stay, each
    then its interface-level action f(a), passed through ``distort``, and that action's label
    (``"soft puff"``), which the welcome's key map binds to a key: held for motion, pressed for
    the switch-like actions."""
    axes = scene["modes"][snapshot["mode"]]["axes"]
    moves = [MOVE_POS if meaning[0] == "+" else MOVE_NEG for meaning in held if meaning[1:] in axes]
    phis = [distort(f[a]) for a in (*pressed, *moves[:1]) if a in f]
    held_labels = [LABELS[phi] for phi in phis if phi not in EVENT_ACTIONS]
    return held_labels[:1], [LABELS[phi] for phi in phis if phi in EVENT_ACTIONS]


STUCK_S = 1.0


def _where(snapshot: dict[str, Any]) -> str:
    """Where the robot is (its pose, hand or grid cell), for noticing that it does not move."""
    return json.dumps([snapshot.get(k) for k in ("pose", "hand", "human", "mode")])


def can_drive(trial_type: str) -> bool:
    known = trial_type in POLICIES or trial_type in POLICY_FACTORIES
    return known and REGISTRY[trial_type].world is not None


async def drive_live_trial(
    base_url: str,
    session_id: str,
    token: str,
    trial: dict[str, Any],
    rng: random.Random,
    timeout_s: float | None = None,
    distortion: float | None = None,
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Run one live trial to its end; return (the stored summary, the SessionState that follows).

    On a lock-step server (``welcome.clock``) the bot grants the ticks each input is held for
    (``step``) and reads until the last of them, so the trial runs as fast as the server steps
    it; ``timeout_s`` is then trial time (default: a little over the trial's time limit, which
    ends it anyway; on the wall clock 120 s). ``distortion`` W (None: none) replaces each
    produced interface-level action by a uniformly random one with probability W (module
    docstring)."""
    kind = trial["trial_type"]
    entry = REGISTRY[kind]
    assert entry.world is not None
    spec = entry.spec.model_validate(trial["spec"])
    world = entry.world(spec)
    world.reset(seed=0)
    policy = POLICY_FACTORIES[kind]() if kind in POLICY_FACTORIES else POLICIES[kind]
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
        lockstep = welcome.get("clock") == "lockstep"
        tick_hz, tick, trial_t = float(welcome["tick_hz"]), int(welcome["tick"]), welcome["t"]
        w = distortion or 0.0
        device_spec = getattr(spec, "input", None)
        bot = (
            DeviceBot(device_spec.model_dump(mode="json"), scene, rng, w)
            if isinstance(device_spec, InputPart)
            else None
        )
        layer = (welcome.get("assistance") or {}).get("interface") or {}
        device = layer.get("mapping") if bot is None else None
        phis = list(device["interface_actions"]) if device is not None else []
        frames: deque[Frame] = deque()
        inbox: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue()

        async def read() -> None:
            # One reader, so no message is lost to a cancelled recv; None marks the close.
            try:
                async for text in ws:
                    await inbox.put(json.loads(text))
            finally:
                await inbox.put(None)

        def now() -> float:
            """The trial's clock: the server's trial time in lock-step, else the wall clock."""
            return float(trial_t) if lockstep else time.monotonic()

        reader = asyncio.ensure_future(read())
        if timeout_s is None:
            limit = (
                scene.get("time_limit") or trial["spec"].get("timeLimit") or DEFAULT_TIME_LIMIT_S
            )
            timeout_s = float(limit) + 5.0 if lockstep else WALL_TIMEOUT_S
        deadline = now() + timeout_s
        seq = 0
        last_where, moved_at = _where(snapshot), now()
        try:
            while now() < deadline:
                if bot is not None:
                    if not frames:
                        frames.extend(bot.frames(*policy(world, scene, snapshot), snapshot))
                    frame = frames.popleft()
                else:
                    held, pressed = policy(world, scene, snapshot)
                    where = _where(snapshot)
                    if where != last_where or not held:
                        last_where, moved_at = where, now()
                    elif now() - moved_at > STUCK_S and ("mode_next" in keys or device):
                        # Held keys move nothing (an assistance pulling the other way, a
                        # wall): do what a person would, try another mode.
                        held, pressed = [], ["mode_next"]
                        moved_at = now()
                    if device is not None:
                        held, pressed = through_device(
                            held,
                            pressed,
                            device["f"],
                            scene,
                            snapshot,
                            lambda phi: distorted(phi, phis, w, rng),
                        )
                    frame = Frame(
                        keys=tuple(keys[m] for m in held if m in keys),
                        pressed=tuple(keys[m] for m in pressed if m in keys),
                    )
                seq += 1
                sent_at = 1000.0 * now()
                message_out = {
                    "v": 1,
                    "type": "input",
                    "seq": seq,
                    "t": sent_at,
                    **frame.fields(),
                    "events": [{"key": key, "down": True, "t": sent_at} for key in frame.pressed],
                }
                # Held until the next input (a person reacts at that pace).
                hold = (
                    INPUT_PERIOD_S * rng.uniform(0.8, 1.5) if frame.hold_s is None else frame.hold_s
                )
                ticks = max(1, round(hold * tick_hz))
                with contextlib.suppress(ConnectionClosed):  # "done" may already be waiting
                    await ws.send(json.dumps(message_out))
                    if lockstep:
                        await ws.send(json.dumps({"v": 1, "type": "step", "ticks": ticks}))
                until, target = time.monotonic() + hold, tick + ticks  # wall, lock-step
                while True:
                    if lockstep:
                        left = LOCKSTEP_READ_TIMEOUT_S
                    elif (left := until - time.monotonic()) <= 0:
                        break
                    try:
                        message = await asyncio.wait_for(inbox.get(), left)
                    except TimeoutError:
                        if lockstep:
                            raise RuntimeError(
                                f"live trial {trial['trial_index']}: no tick {target} from the "
                                f"lock-step server in {LOCKSTEP_READ_TIMEOUT_S:g} s"
                            ) from None
                        break
                    if message is None:
                        raise RuntimeError(f"live trial {trial['trial_index']} closed before done")
                    if message["type"] == "snapshot":
                        snapshot, tick, trial_t = message["snapshot"], message["tick"], message["t"]
                        if lockstep and tick >= target:
                            break
                    elif message["type"] == "done":
                        return message["summary"], message["state"]
                    elif message["type"] == "error":
                        raise RuntimeError(f"live trial {trial['trial_index']}: {message}")
        finally:
            reader.cancel()
        raise TimeoutError(
            f"live trial {trial['trial_index']} ({kind}) not done in {timeout_s:g} s"
            + (" of trial time" if lockstep else "")
        )
