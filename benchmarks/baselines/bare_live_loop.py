"""The baseline of ``benchmarks/live_ticks.py``: a bare Starlette websocket loop, no database.

    .venv/bin/python benchmarks/baselines/bare_live_loop.py TRIAL.json PORT

(In a folder of its own: ``make reproduce`` runs every script of ``benchmarks/``, and this one
is a server that ``live_ticks.py`` starts.)

Serves ``ws://127.0.0.1:PORT/ws``: each connection gets its own world of the trial in
TRIAL.json (the same world class, reset with a seed, driven by the same key map), and one
shared clock task ticks every connection at the trial's rate: held keys to a command, the
world stepped, its snapshot sent as the same ``snapshot`` message the server sends (through
``json.dumps``). No authentication, step log, device, assistance, limits or middleware: what
any websocket loop stepping these worlds costs. ``hello`` is answered with a ``welcome``,
``input`` sets the held keys and presses, ``ping`` gets a ``pong`` with the tick report of
``server.services.live.protocol.TickReport``, lateness measured as the server measures it.
"""

from __future__ import annotations

import asyncio
import json
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

import uvicorn
from starlette.applications import Starlette
from starlette.routing import WebSocketRoute
from starlette.websockets import WebSocket, WebSocketDisconnect

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from stimuli.interfaces.keyboard import KeyMap  # noqa: E402
from stimuli.registry import REGISTRY  # noqa: E402
from stimuli.specs.limits import tick_rate  # noqa: E402
from stimuli.worlds.base import World, offered_actions  # noqa: E402

WINDOW = 300  # the server's tick report: the last 300 ticks


class BareTrial:
    """One connection's world and latest input."""

    def __init__(self, world: World, keymap: KeyMap, ws: WebSocket) -> None:
        self.world = world
        self.keymap = keymap
        self.ws = ws
        self.keys: list[str] = []
        self.pressed: list[str] = []
        self.seq = -1
        self.tick = 0
        self.ticks = 0
        self.lateness: deque[float] = deque(maxlen=WINDOW)
        self.cost: deque[float] = deque(maxlen=WINDOW)

    def report(self) -> dict[str, Any] | None:
        if not self.lateness:
            return None

        def ms(values: deque[float], q: float) -> float:
            ordered = sorted(values)
            return 1000.0 * ordered[min(len(ordered) - 1, int(q * len(ordered)))]

        return {
            "ticks": self.ticks,
            "lateness_p50_ms": ms(self.lateness, 0.5),
            "lateness_p99_ms": ms(self.lateness, 0.99),
            "cost_p50_ms": ms(self.cost, 0.5),
            "cost_p99_ms": ms(self.cost, 0.99),
        }


class BareLoop:
    """Every connection's world, ticked by one clock."""

    def __init__(self, trial: dict[str, Any]) -> None:
        entry = REGISTRY[trial["stimulusType"]]
        assert entry.world is not None
        self.spec = entry.spec.model_validate(trial)
        self.factory = entry.world
        self.period = 1.0 / tick_rate(self.spec)
        self.trials: dict[BareTrial, None] = {}
        self.clock: asyncio.Task[None] | None = None

    def open(self, ws: WebSocket) -> BareTrial:
        world = self.factory(self.spec)
        world.reset(seed=len(self.trials))
        keymap = KeyMap.for_world(world.control_axes, offered_actions(world))
        trial = BareTrial(world, keymap, ws)
        self.trials[trial] = None
        if self.clock is None:
            self.clock = asyncio.ensure_future(self.run())
        return trial

    async def run(self) -> None:
        deadline = time.monotonic()
        while True:
            deadline += self.period
            await asyncio.sleep(max(0.0, deadline - time.monotonic()))
            now = time.monotonic()
            for trial in tuple(self.trials):
                started = now
                command = trial.keymap.command(trial.keys, trial.pressed)
                trial.pressed = []
                result = trial.world.step(command, self.period)
                trial.tick += 1
                frame = {
                    "v": 1,
                    "type": "snapshot",
                    "tick": trial.tick,
                    "t": trial.world.time,
                    "ack": trial.seq,
                    "snapshot": trial.world.snapshot(),
                    "events": result.events,
                }
                try:
                    await trial.ws.send_text(json.dumps(frame, separators=(",", ":")))
                except (WebSocketDisconnect, RuntimeError, OSError):
                    self.trials.pop(trial, None)
                if result.done:
                    trial.world.reset(seed=trial.tick)
                now = time.monotonic()
                trial.lateness.append(max(0.0, started - deadline))
                trial.cost.append(now - started)
                trial.ticks += 1


def make_app(trial: dict[str, Any]) -> Starlette:
    loop = BareLoop(trial)

    async def endpoint(ws: WebSocket) -> None:
        await ws.accept()
        await ws.receive_text()  # hello
        await ws.send_text(json.dumps({"v": 1, "type": "welcome"}))
        trial = loop.open(ws)
        try:
            while True:
                message = json.loads(await ws.receive_text())
                if message["type"] == "input":
                    trial.seq = message["seq"]
                    trial.keys = message["keys"]
                    trial.pressed += [e["key"] for e in message["events"] if e["down"]]
                elif message["type"] == "ping":
                    pong = {"v": 1, "type": "pong", "t": message["t"], "ticks": trial.report()}
                    await ws.send_text(json.dumps(pong, separators=(",", ":")))
        except WebSocketDisconnect:
            pass
        finally:
            loop.trials.pop(trial, None)

    return Starlette(routes=[WebSocketRoute("/ws", endpoint)])


def served_loop() -> str:
    """The event loop setting of ``remotehri serve``'s uvicorn (``server.workers``)."""
    from server.core.settings import Settings
    from server.workers import uvicorn_config

    return str(uvicorn_config(None, Settings(), "127.0.0.1", 0, "warning").loop)


def main() -> None:
    trial = json.loads(Path(sys.argv[1]).read_text())
    uvicorn.run(
        make_app(trial),
        host="127.0.0.1",
        port=int(sys.argv[2]),
        log_level="warning",
        ws_per_message_deflate=False,
        # The event loop ``remotehri serve`` runs on: the two servers then differ only in
        # what they do per tick.
        loop=served_loop(),
    )


if __name__ == "__main__":
    main()
