"""Bot participants for live trials: drive a world over the websocket with held keys and
presses, the way a person at a keyboard does, until the server says ``done``.

The policies are the types' own (``stimuli/types/<type>/bot.py``, found through the
registry): each looks at the scene and the latest snapshot and answers with key meanings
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
import random
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import websockets
from websockets.asyncio.client import ClientConnection
from websockets.exceptions import ConnectionClosed, InvalidMessage, InvalidStatus

from server.bot_retry import (
    DROPPED_CLOSE_CODES,
    Backoff,
    RetryPolicy,
    RetryTally,
    retry_after_s,
)
from server.device_bots import DeviceBot, Frame
from server.services.live.trials import DEFAULT_TIME_LIMIT_S
from stimuli.interfaces.device_input import EVENT_ACTIONS
from stimuli.interfaces.emulation import LABELS
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS
from stimuli.registry import REGISTRY
from stimuli.types.bots import LivePolicy, Stuck, distorted, where

INPUT_PERIOD_S = 0.05
#: How long a bot drives a trial on the wall clock before it gives up.
WALL_TIMEOUT_S = 120.0
#: A lock-step server that sends nothing for this long (wall seconds) has stalled.
LOCKSTEP_READ_TIMEOUT_S = 60.0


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


def can_drive(trial_type: str) -> bool:
    """Whether a bot drives trials of ``trial_type`` live: a registered type with a world whose
    bot (``stimuli/types/<type>/bot.py``) has a policy."""
    entry = REGISTRY.get(trial_type)
    if entry is None or entry.world is None:
        return False
    player = entry.player
    return player is not None and player.policy is not None


class _Dropped(Exception):
    """The connection went away without ``done`` or an error (a server restart, a proxy's
    503, a lost network): a reconnect resumes the trial from its last stored tick."""

    def __init__(self, reason: str, detail: str, retry_after: float | None = None) -> None:
        super().__init__(detail)
        self.reason = reason
        self.retry_after = retry_after


def _handshake_failure(error: Exception) -> _Dropped | None:
    """A failed websocket opening as a drop to retry (refused, timed out, 5xx, 429, no
    valid HTTP answer), or None when it is final (e.g. 404)."""
    if isinstance(error, InvalidStatus):
        status = error.response.status_code
        if status >= 500 or status == 429:
            after = retry_after_s(error.response.headers.get("Retry-After"))
            return _Dropped(
                f"websocket HTTP {status}", f"websocket handshake: HTTP {status}", after
            )
        return None
    if isinstance(error, OSError | TimeoutError | InvalidMessage | ConnectionClosed):
        return _Dropped(type(error).__name__, f"{type(error).__name__}: {error}")
    return None


def _closed(ws: ClientConnection, index: int) -> Exception:
    """What a connection that closed before ``done`` means: a ``_Dropped`` for a lost or
    restarting server, else the trial's end by the server (a RuntimeError with its code)."""
    code = ws.close_code if ws.close_code is not None else 1006
    if code in DROPPED_CLOSE_CODES:
        return _Dropped(f"websocket closed {code}", f"the connection closed with code {code}")
    reason = f": {ws.close_reason}" if ws.close_reason else ""
    return RuntimeError(f"live trial {index} closed before done (code {code}{reason})")


class _LiveDriver:
    """One bot's way through one live trial, over as many connections as it takes."""

    def __init__(
        self,
        base_url: str,
        session_id: str,
        token: str,
        trial: dict[str, Any],
        rng: random.Random,
        timeout_s: float | None,
        distortion: float | None,
        retry: RetryPolicy,
        tally: RetryTally,
    ) -> None:
        self.kind = str(trial["trial_type"])
        entry = REGISTRY[self.kind]
        assert entry.world is not None
        self.trial = trial
        self.index = int(trial["trial_index"])
        self.spec = entry.spec.model_validate(trial["spec"])
        self.world = entry.world(self.spec)
        self.world.reset(seed=0)
        player = entry.player
        assert player is not None and player.policy is not None
        #: A fresh policy for the trial (one may keep what it worked out for it).
        self.policy: LivePolicy = player.policy()
        self.url = base_url.replace("http://", "ws://", 1) + (
            f"/ws/sessions/{session_id}/trials/{self.index}"
        )
        self.token = token
        self.rng = rng
        self.w = distortion or 0.0
        self.timeout_s = timeout_s
        self.retry = retry
        self.tally = tally
        self.deadline: float | None = None
        self.lockstep = False
        self.trial_t = 0.0
        #: Input sequence numbers keep rising across connections, as one participant's do.
        self.seq = 0
        #: The newest tick the dropped connection showed (None: no connection dropped).
        self.dropped_at: int | None = None
        self.bot: DeviceBot | None = None

    def now(self) -> float:
        """The trial's clock: the server's trial time in lock-step, else the wall clock."""
        return self.trial_t if self.lockstep else time.monotonic()

    async def run(self) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
        """Drive to ``done``, reconnecting after drops; (summary, state), or (None, None) when
        the server had stored the result before the connection dropped (``not_current`` on
        the reconnect). ``GaveUp`` when the server stays away for the retry budget."""
        backoff = Backoff(self.retry, self.tally, f"live trial {self.index}")
        while True:
            try:
                return await self._connection(backoff)
            except _Dropped as drop:
                await backoff.pause(drop.reason, drop.retry_after, str(drop))

    async def _connection(
        self, backoff: Backoff
    ) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
        try:
            ws = await websockets.connect(self.url, open_timeout=30, max_size=2**24)
        except Exception as error:
            dropped = _handshake_failure(error)
            if dropped is None:
                raise RuntimeError(f"live trial {self.index}: cannot connect: {error}") from error
            raise dropped from None
        async with ws:
            try:
                await ws.send(json.dumps({"v": 1, "type": "hello", "token": self.token}))
                welcome = json.loads(await ws.recv())
            except ConnectionClosed:
                raise _closed(ws, self.index) from None
            if welcome["type"] != "welcome":
                if welcome.get("code") == "not_current" and self.dropped_at is not None:
                    # The result went in with the last steps; only the done was lost.
                    return None, None
                raise RuntimeError(f"live trial {self.index} refused: {welcome}")
            if self.dropped_at is not None:
                self.tally.reconnects += 1
                self.tally.ticks_redone += max(0, self.dropped_at - int(welcome["tick"]))
                self.dropped_at = None
            return await self._drive(ws, welcome, backoff)

    def _start(self, welcome: dict[str, Any]) -> None:
        """Take a welcome's clock; the first one sets the deadline (trial time in lock-step:
        a resumed trial continues its time, so the deadline holds across reconnects)."""
        self.lockstep = welcome.get("clock") == "lockstep"
        self.trial_t = float(welcome["t"])
        if self.deadline is None:
            timeout_s = self.timeout_s
            if timeout_s is None:
                limit = (
                    welcome["scene"].get("time_limit")
                    or self.trial["spec"].get("timeLimit")
                    or DEFAULT_TIME_LIMIT_S
                )
                timeout_s = float(limit) + 5.0 if self.lockstep else WALL_TIMEOUT_S
            self.timeout_s = timeout_s
            self.deadline = self.now() + timeout_s
        device_spec = self.spec.input_part()
        if self.bot is None and device_spec is not None:
            self.bot = DeviceBot(
                device_spec.model_dump(mode="json"), welcome["scene"], self.rng, self.w
            )

    async def _drive(
        self, ws: ClientConnection, welcome: dict[str, Any], backoff: Backoff
    ) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
        self._start(welcome)
        rng, world, policy, bot, w = self.rng, self.world, self.policy, self.bot, self.w
        keys = {meaning: key for key, meaning in welcome["control"]["keys"].items()}
        scene, snapshot = welcome["scene"], welcome["snapshot"]
        tick_hz, tick = float(welcome["tick_hz"]), int(welcome["tick"])
        first_tick = tick
        layer = (welcome.get("assistance") or {}).get("interface") or {}
        device = layer.get("mapping") if bot is None else None
        phis = list(device["interface_actions"]) if device is not None else []
        # A reconnect starts the server's device state afresh: no half breath carries over.
        frames: deque[Frame] = deque()
        inbox: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue()

        async def read() -> None:
            # One reader, so no message is lost to a cancelled recv; None marks the close.
            try:
                with contextlib.suppress(ConnectionClosed):
                    async for text in ws:
                        await inbox.put(json.loads(text))
            finally:
                await inbox.put(None)

        reader = asyncio.ensure_future(read())
        assert self.deadline is not None and self.timeout_s is not None
        stuck = Stuck(where(snapshot), self.now())
        try:
            while self.now() < self.deadline:
                if bot is not None:
                    if not frames:
                        held, pressed = policy(world, scene, snapshot)
                        if stuck.since(snapshot, held, self.now()) and "modes" in scene:
                            # As with keys (below): a held device input that moves nothing
                            # (an assistance filtering it, a wall) makes a person switch mode.
                            held, pressed = [], ["mode_next"]
                            stuck.switched(self.now())
                        frames.extend(bot.frames(held, pressed, snapshot))
                    frame = frames.popleft()
                else:
                    held, pressed = policy(world, scene, snapshot)
                    if stuck.since(snapshot, held, self.now()) and ("mode_next" in keys or device):
                        # Held keys move nothing (an assistance pulling the other way, a
                        # wall): do what a person would, try another mode.
                        held, pressed = [], ["mode_next"]
                        stuck.switched(self.now())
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
                self.seq += 1
                sent_at = 1000.0 * self.now()
                message_out = {
                    "v": 1,
                    "type": "input",
                    "seq": self.seq,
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
                    if self.lockstep:
                        await ws.send(json.dumps({"v": 1, "type": "step", "ticks": ticks}))
                until, target = time.monotonic() + hold, tick + ticks  # wall, lock-step
                while True:
                    if self.lockstep:
                        left = LOCKSTEP_READ_TIMEOUT_S
                    elif (left := until - time.monotonic()) <= 0:
                        break
                    try:
                        message = await asyncio.wait_for(inbox.get(), left)
                    except TimeoutError:
                        if self.lockstep:
                            raise RuntimeError(
                                f"live trial {self.index}: no tick {target} from the "
                                f"lock-step server in {LOCKSTEP_READ_TIMEOUT_S:g} s"
                            ) from None
                        break
                    if message is None:
                        closed = _closed(ws, self.index)
                        if isinstance(closed, _Dropped):
                            self.dropped_at = tick
                        raise closed
                    if message["type"] == "snapshot":
                        snapshot, tick = message["snapshot"], int(message["tick"])
                        self.trial_t = float(message["t"])
                        if tick > first_tick:
                            backoff.succeeded()  # the trial moves on: a new budget
                        if self.lockstep and tick >= target:
                            break
                    elif message["type"] == "done":
                        return message["summary"], message["state"]
                    elif message["type"] == "error":
                        raise RuntimeError(f"live trial {self.index}: {message}")
        finally:
            reader.cancel()
        raise TimeoutError(
            f"live trial {self.index} ({self.kind}) not done in {self.timeout_s:g} s"
            + (" of trial time" if self.lockstep else "")
        )


async def drive_live_trial(
    base_url: str,
    session_id: str,
    token: str,
    trial: dict[str, Any],
    rng: random.Random,
    timeout_s: float | None = None,
    distortion: float | None = None,
    retry: RetryPolicy | None = None,
    tally: RetryTally | None = None,
) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    """Run one live trial to its end; return (the stored summary, the SessionState that follows).

    On a lock-step server (``welcome.clock``) the bot grants the ticks each input is held for
    (``step``) and reads until the last of them, so the trial runs as fast as the server steps
    it; ``timeout_s`` is then trial time (default: a little over the trial's time limit, which
    ends it anyway; on the wall clock 120 s). ``distortion`` W (None: none) replaces each
    produced interface-level action by a uniformly random one with probability W (module
    docstring).

    A connection lost without ``done`` (the server restarted or was killed, a proxy answers
    503) is opened again with ``retry``'s backoff (default ``RetryPolicy()``), counted in
    ``tally``; the server resumes the trial from its last stored tick, and the bot drives on
    from there. When the server had already stored the result (the reconnect answers
    ``not_current``) it returns (None, None): the caller reads the state. A trial the server
    ends with an error is not retried. ``GaveUp`` when the server stays away too long."""
    driver = _LiveDriver(
        base_url,
        session_id,
        token,
        trial,
        rng,
        timeout_s,
        distortion,
        retry or RetryPolicy(),
        tally or RetryTally(),
    )
    return await driver.run()
