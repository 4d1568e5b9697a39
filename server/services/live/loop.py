"""One live trial over one websocket: receive input, tick the world on the server's clock,
send the latest snapshot, log every tick.

Three tasks share the connection: the receiver (validates and applies input), the ticker
(ticks when the clock says: at the trial's rate on the wall clock, so a slow client never
stalls it, or when a lock-step client grants a tick; ``clock``) and the sender (sends only the
newest snapshot, so a slow client skips frames instead of queueing them).

A world or pipeline that raises, or whose tick is not finite JSON, ends its trial: the steps
so far are stored with the trial as failed, the client gets an ``error`` (``trial_failed``)
and close 1011, and the session moves on. Nothing of it reaches the event loop or another
connection.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.websockets import WebSocket, WebSocketDisconnect, WebSocketState

from server.core.experiment_file import json_path
from server.services.errors import FlowError
from server.services.live.clock import LockstepClock, TickClock, make_clock
from server.services.live.protocol import (
    MAX_MESSAGE_BYTES,
    MAX_PENDING_PRESSES,
    CloseCode,
    Control,
    Done,
    Error,
    Hello,
    Input,
    Ping,
    Pong,
    Step,
    TickReport,
    Visibility,
    Welcome,
    client_message,
)
from server.services.live.trials import (
    FAILURE_CODE,
    LiveTrials,
    OpenedTrial,
    Replaced,
    StepRow,
    TrialFailed,
    failure_message,
    offered_actions,
)
from stimuli.interfaces.device_input import Reading, Sample
from stimuli.smoke import nonfinite_path

HELLO_TIMEOUT_S = 5.0
STALE_INPUT_S = 0.25
FLUSH_EVERY_TICKS = 30  # half a second at 60 Hz: what a crash may lose
MAX_MESSAGES_PER_S = 240.0
STATS_WINDOW = 300  # the last five seconds at 60 Hz


@dataclass
class InputState:
    """The latest input, as the receiver leaves it for the ticker."""

    keys: list[str] = field(default_factory=list)
    #: Presses waiting for ticks, oldest first; at most ``MAX_PENDING_PRESSES``.
    pressed: deque[str] = field(default_factory=lambda: deque(maxlen=MAX_PENDING_PRESSES))
    #: Presses pushed out of ``pressed`` by newer ones since the last ``take_dropped``.
    dropped: int = 0
    seq: int = -1
    received_at: float = 0.0
    hidden: bool = False
    raw: dict[str, Any] = field(default_factory=dict)

    def apply(self, message: Input, now: float) -> None:
        if message.seq <= self.seq:
            return  # out of order or repeated: the newer input already applies
        self.seq = message.seq
        self.keys = list(message.keys)
        downs = [e.key for e in message.events if e.down]
        self.dropped += max(0, len(self.pressed) + len(downs) - MAX_PENDING_PRESSES)
        self.pressed.extend(downs)  # a bounded deque: the oldest presses give way
        self.received_at = now
        self.raw = {
            k: v
            for k, v in (
                ("axes", message.axes),
                ("buttons", message.buttons),
                ("pressure", message.pressure),
            )
            if v is not None
        }

    def take_pressed(self) -> list[str]:
        """The presses of this tick: up to the first repeated key; the rest wait for the next
        ticks, so two quick presses of one key make two moves. At most
        ``MAX_PENDING_PRESSES`` of them, whatever a client sends."""
        taken: list[str] = []
        while self.pressed and self.pressed[0] not in taken:
            taken.append(self.pressed.popleft())
        return taken

    def take_dropped(self) -> int:
        """How many presses a flood pushed out since the last call (0 for a person)."""
        dropped, self.dropped = self.dropped, 0
        return dropped


def _shown(internals: dict[str, Any]) -> dict[str, Any]:
    """What the participant's screen may show of the assistance: belief, goal, alpha and,
    with an interface layer, what became of the measured action."""
    shown: dict[str, Any] = {
        k: internals[k] for k in ("belief", "inferred_goal", "alpha") if k in internals
    }
    layer = internals.get("interface")
    if layer is not None:
        shown["interface"] = {k: layer[k] for k in ("phi_m", "phi_out", "reason")}
    if "turn" in internals:  # chapter 6: whose turn, and the hand-over countdown
        shown.update(
            {
                k: internals[k]
                for k in ("turn", "countdown_left", "countdown_progress")
                if k in internals
            }
        )
    return shown


@dataclass
class TickStats:
    """Tick lateness and cost (seconds) of the most recent ticks."""

    lateness: deque[float] = field(default_factory=lambda: deque(maxlen=STATS_WINDOW))
    cost: deque[float] = field(default_factory=lambda: deque(maxlen=STATS_WINDOW))
    ticks: int = 0

    def report(self) -> TickReport | None:
        if not self.lateness:
            return None

        def ms(values: deque[float], q: float) -> float:
            ordered = sorted(values)
            return 1000.0 * ordered[min(len(ordered) - 1, int(q * len(ordered)))]

        return TickReport(
            ticks=self.ticks,
            lateness_p50_ms=ms(self.lateness, 0.5),
            lateness_p99_ms=ms(self.lateness, 0.99),
            cost_p50_ms=ms(self.cost, 0.5),
            cost_p99_ms=ms(self.cost, 0.99),
        )


class LiveConnection:
    """Runs one websocket connection of a live trial to its end."""

    def __init__(
        self, trials: LiveTrials, websocket: WebSocket, session_id: str, trial_index: int
    ) -> None:
        self.trials = trials
        self.ws = websocket
        self.session_id = session_id
        self.trial_index = trial_index
        self.input = InputState()
        self.send_lock = asyncio.Lock()
        self.latest: dict[str, Any] | None = None
        self.new_frame = asyncio.Event()
        self.stats = TickStats()
        self.buffer: list[StepRow] = []
        self.flushing: asyncio.Future[None] | None = None
        # Set once the trial is open (its rate is known); until then the wall clock's time.
        self.clock: TickClock | None = None
        self._allowance = MAX_MESSAGES_PER_S
        self._allowance_at = time.monotonic()

    def now(self) -> float:
        """The clock's time: input age and the message rate count in trial time, so a
        lock-step bot meets the same limits per tick as a person."""
        return time.monotonic() if self.clock is None else self.clock.now()

    async def send(self, message: Any) -> None:
        text = message if isinstance(message, str) else message.model_dump_json()
        async with self.send_lock:
            if self.ws.client_state == WebSocketState.CONNECTED:
                await self.ws.send_text(text)

    async def close(self, code: int, reason: str = "") -> None:
        if self.ws.client_state == WebSocketState.CONNECTED:
            with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                await self.ws.close(code, reason[:120])

    async def fail(self, code: str, message: str, close_code: int, path: str | None = None) -> None:
        with contextlib.suppress(RuntimeError, WebSocketDisconnect):
            await self.send(Error(code=code, message=message, path=path))
        await self.close(close_code, message)

    # -- receiving ------------------------------------------------------------------------

    async def receive(self) -> Any | None:
        """The next valid client message; None after answering an invalid one with an error."""
        frame = await self.ws.receive()
        if frame["type"] == "websocket.disconnect":
            raise WebSocketDisconnect(frame.get("code", CloseCode.NORMAL))
        text = frame.get("text")
        if text is None:
            await self.fail(
                "bad_message", "messages are JSON in text frames, not binary", CloseCode.UNSUPPORTED
            )
            raise WebSocketDisconnect(CloseCode.UNSUPPORTED)
        if not self._within_rate():
            await self.fail(
                "flood", f"more than {MAX_MESSAGES_PER_S:g} messages per second", CloseCode.FLOOD
            )
            raise WebSocketDisconnect(CloseCode.FLOOD)
        if len(text.encode()) > MAX_MESSAGE_BYTES:
            await self.fail(
                "too_big",
                f"a message may have at most {MAX_MESSAGE_BYTES} bytes",
                CloseCode.TOO_BIG,
            )
            raise WebSocketDisconnect(CloseCode.TOO_BIG)
        try:
            return client_message.validate_json(text)
        except ValidationError as error:
            first = error.errors(include_url=False)[0]
            loc = tuple(first["loc"])
            if first["type"] == "json_invalid":
                message = "the message is not JSON"
            elif first["type"] == "union_tag_invalid" or first["type"] == "union_tag_not_found":
                message = "expected a message with type hello, input, visibility, ping or step"
            else:
                message = f"{first['msg']} (at {json_path(loc[1:]) or 'the message'})"
            await self.send(
                Error(code="bad_message", message=message, path=json_path(loc[1:]) or None)
            )
            return None

    def _within_rate(self) -> bool:
        now = self.now()
        self._allowance = min(
            MAX_MESSAGES_PER_S, self._allowance + (now - self._allowance_at) * MAX_MESSAGES_PER_S
        )
        self._allowance_at = now
        if self._allowance < 1.0:
            return False
        self._allowance -= 1.0
        return True

    async def receiver(self) -> None:
        while True:
            message = await self.receive()
            if isinstance(message, Input):
                self.input.apply(message, self.now())
            elif isinstance(message, Step):
                if isinstance(self.clock, LockstepClock):
                    self.clock.grant(message.ticks)
                else:
                    await self.send(
                        Error(
                            code="bad_message",
                            message="step needs a lock-step server (remotehri serve --clock "
                            "lockstep); this one ticks on the wall clock",
                        )
                    )
            elif isinstance(message, Visibility):
                self.input.hidden = message.hidden
            elif isinstance(message, Ping):
                await self.send(Pong(t=message.t, server_t=time.time(), ticks=self.stats.report()))
            elif isinstance(message, Hello):
                await self.send(Error(code="bad_message", message="already authenticated"))

    # -- sending --------------------------------------------------------------------------

    async def sender(self) -> None:
        while True:
            await self.new_frame.wait()
            self.new_frame.clear()
            frame = self.latest
            if frame is not None:
                # json.dumps, not the pydantic Snapshot model: building the model for every
                # frame costs more than stepping most worlds (a test checks the shape).
                await self.send(json.dumps(frame, separators=(",", ":")))

    # -- ticking --------------------------------------------------------------------------

    def _read_device(
        self, trial: OpenedTrial, held: list[str], pressed: list[str], stale: bool
    ) -> Reading | None:
        """The trial's input device on this tick's samples (None without one); read before
        the assistance, whose interface layer takes the measured action from it."""
        if trial.device is None:
            return None
        raw = self.input.raw
        sample = Sample(
            held=held,
            pressed=pressed,
            axes=raw.get("axes"),
            buttons=raw.get("buttons"),
            pressure=raw.get("pressure"),
            stale=stale,
        )
        return trial.device.read(sample, int(getattr(trial.world, "mode", 0)))

    def _tick(self, trial: OpenedTrial, period: float) -> tuple[StepRow, bool, bool]:
        now = self.now()
        stale = self.input.hidden or now - self.input.received_at > STALE_INPUT_S
        held = [] if stale else self.input.keys
        pressed = self.input.take_pressed()
        dropped = self.input.take_dropped()
        if self.input.hidden:
            pressed = []
        reading = self._read_device(trial, held, pressed, stale)
        command = trial.keymap.command(held, pressed) if reading is None else reading.command
        internals = None
        if trial.assist is not None:
            pressure = self.input.raw.get("pressure")
            assisted = trial.assist.step(
                command,
                period,
                held=held,
                pressed=pressed,
                pressure=None if stale or reading is not None else pressure,
            )
            command, internals = assisted.command, assisted.internals
        result = trial.world.step(command, period)
        if not result.done and trial.world.time >= trial.time_limit_s:
            trial.timed_out = True
            result.done, result.success = True, False
            result.events.append({"kind": "timeout", "time_limit_s": trial.time_limit_s})
        snapshot = trial.world.snapshot()
        _check_storable(snapshot, result.events, internals)
        trial.tick += 1
        mode = snapshot.get("mode")
        row = StepRow(
            tick=trial.tick,
            t=trial.world.time,
            snapshot=snapshot,
            input={
                "keys": held,
                "pressed": pressed,
                **({"dropped_presses": dropped} if dropped else {}),
                "seq": self.input.seq,
                "stale": stale,
                **self.input.raw,
                **({} if reading is None else reading.log),
            },
            command=command.to_json(),
            mode=None if mode is None else str(mode),
            events=result.events,
            assistance=internals,
        )
        # protocol.Snapshot's shape; serialised by the sender, only for the frames it sends.
        self.latest = {
            "v": 1,
            "type": "snapshot",
            "tick": trial.tick,
            "t": trial.world.time,
            "ack": self.input.seq,
            "snapshot": snapshot,
            "events": result.events,
            **({} if internals is None else {"assistance": _shown(internals)}),
        }
        return row, result.done, result.success

    async def ticker(self, trial: OpenedTrial, clock: TickClock) -> bool:
        """Tick until the world is done; return success. Steps wait in ``self.buffer`` and go
        to the database every ``FLUSH_EVERY_TICKS`` ticks, one flush at a time."""
        period = 1.0 / trial.tick_hz
        while True:
            lateness = await clock.next_tick()
            started = time.perf_counter()
            try:
                row, done, success = self._tick(trial, period)
            except Exception as error:  # the world's or the pipeline's: the trial fails
                message = failure_message(f"tick {trial.tick + 1} failed", error)
                raise TrialFailed(message) from error
            if clock.frame_due():
                self.new_frame.set()
            self.stats.lateness.append(lateness)
            self.stats.cost.append(time.perf_counter() - started)
            self.stats.ticks += 1
            self.buffer.append(row)
            if done:
                return success
            if self.flushing is not None and self.flushing.done():
                self.flushing.result()  # re-raise Replaced or a database error
                self.flushing = None
            if self.flushing is None and len(self.buffer) >= FLUSH_EVERY_TICKS:
                batch, self.buffer = self.buffer, []
                self.flushing = asyncio.ensure_future(
                    run_in_threadpool(self.trials.flush, trial, batch)
                )

    async def _flush_rest(self, trial: OpenedTrial) -> None:
        """After a lost connection: store what was stepped, so a reconnect resumes there."""
        if self.flushing is not None:
            with contextlib.suppress(Replaced):
                await self.flushing
            self.flushing = None
        batch, self.buffer = self.buffer, []
        with contextlib.suppress(Replaced):
            await run_in_threadpool(self.trials.flush, trial, batch)

    # -- the connection -------------------------------------------------------------------

    async def run(self) -> None:
        await self.ws.accept()
        try:
            trial = await self._open()
        except WebSocketDisconnect:
            return
        if trial is None:
            return
        self.clock = clock = make_clock(self.trials.clock, 1.0 / trial.tick_hz)
        self._allowance_at = clock.now()
        try:
            welcome = Welcome(
                trial_index=trial.trial_index,
                tick_hz=trial.tick_hz,
                tick=trial.tick,
                resumed=trial.resumed,
                scene=trial.world.scene(),
                snapshot=trial.world.snapshot(),
                t=trial.world.time,
                control=Control(
                    axes=list(trial.world.control_axes),
                    actions=list(offered_actions(trial.world)),
                    keys=self._keys(trial),
                ),
                clock=clock.kind,
                assistance=None if trial.assist is None else trial.assist.describe(),
            )
        except Exception as error:  # the world's or the pipeline's: the trial fails
            await self._fail(trial, failure_message("the trial could not start", error))
            return
        await self.send(welcome)
        self.input.received_at = clock.now()
        receiver = asyncio.ensure_future(self.receiver())
        sender = asyncio.ensure_future(self.sender())
        ticker = asyncio.ensure_future(self.ticker(trial, clock))
        try:
            await asyncio.wait({receiver, ticker}, return_when=asyncio.FIRST_COMPLETED)
            if ticker.done():
                await self._finish(trial, ticker)
            else:
                ticker.cancel()
                with contextlib.suppress(asyncio.CancelledError, Replaced, WebSocketDisconnect):
                    await ticker
                await self._flush_rest(trial)
        finally:
            for task in (receiver, sender, ticker):
                task.cancel()
            await asyncio.gather(receiver, sender, ticker, return_exceptions=True)

    @staticmethod
    def _summary(trial: OpenedTrial) -> dict[str, Any]:
        """The trial's result: the world's summary, marked timed out, with the assistance."""
        summary = trial.world.summary()
        if trial.timed_out:
            summary = {**summary, "success": False, "timed_out": True}
        if trial.assist is not None:
            summary = {**summary, "assistance": trial.assist.describe()}
        _check_storable(summary, [], None)
        return summary

    async def _fail(self, trial: OpenedTrial, message: str) -> None:
        """End a trial whose world or pipeline failed: store the steps so far and the trial
        as failed (the session moves on), then tell the client and close 1011."""
        try:
            if self.flushing is not None:
                # Its steps are stored, or lost with the database error it met; Replaced
                # comes again from the failure's own transaction.
                with contextlib.suppress(Exception):
                    await self.flushing
                self.flushing = None
            await run_in_threadpool(self.trials.fail, trial, self.buffer, message)
            self.buffer = []
        except Replaced:
            await self.fail(
                "replaced", "this trial was opened in another window", CloseCode.REPLACED
            )
            return
        except FlowError:
            pass  # the session ended meanwhile: nothing left to store, the client still hears
        await self.fail(FAILURE_CODE, message, CloseCode.INTERNAL_ERROR)

    @staticmethod
    def _keys(trial: OpenedTrial) -> dict[str, str]:
        """Key -> meaning for the on-screen help: the input device's stand-in keys or the key
        map, as the assistance shows them."""
        keys = trial.keymap.describe() if trial.device is None else trial.device.keys()
        return keys if trial.assist is None else trial.assist.keys(keys)

    async def _open(self) -> OpenedTrial | None:
        try:
            first = await asyncio.wait_for(self.receive(), HELLO_TIMEOUT_S)
        except TimeoutError:
            await self.fail(
                "unauthorized", "send hello with the session token first", CloseCode.UNAUTHORIZED
            )
            return None
        if not isinstance(first, Hello):
            await self.fail(
                "unauthorized",
                "the first message must be hello with the session token",
                CloseCode.UNAUTHORIZED,
            )
            return None
        try:
            return await run_in_threadpool(
                self.trials.open, self.session_id, first.token, self.trial_index
            )
        except FlowError as error:
            close = CloseCode.UNAUTHORIZED if error.status == 401 else CloseCode.NOT_CURRENT
            await self.fail(error.code, error.message, close)
            return None
        except TrialFailed as failed:  # already stored as failed: the session has moved on
            await self.fail(FAILURE_CODE, failed.message, CloseCode.INTERNAL_ERROR)
            return None

    async def _finish(self, trial: OpenedTrial, ticker: asyncio.Future[bool]) -> None:
        try:
            success = ticker.result()
            if self.flushing is not None:
                await self.flushing
            try:
                summary = self._summary(trial)
            except Exception as error:  # the world's or the pipeline's: the trial fails
                raise TrialFailed(failure_message("the trial's summary failed", error)) from error
            state = await run_in_threadpool(self.trials.finish, trial, self.buffer, summary)
        except TrialFailed as failed:
            await self._fail(trial, failed.message)
            return
        except Replaced:
            await self.fail(
                "replaced", "this trial was opened in another window", CloseCode.REPLACED
            )
            return
        await self.send(
            Done(success=success, summary=summary, state=json.loads(state.model_dump_json()))
        )
        await self.close(CloseCode.NORMAL, "trial finished")


def _check_storable(snapshot: Any, events: Any, internals: Any) -> None:
    """Raise ``ValueError`` unless a tick's snapshot, events and assistance internals are
    finite JSON (what the steps table and every client can hold)."""
    try:
        json.dumps((snapshot, events, internals), allow_nan=False)
    except ValueError:
        for what, value in (("snapshot", snapshot), ("events", events), ("assistance", internals)):
            path = nonfinite_path(value, what)
            if path is not None:
                raise ValueError(f"the {what} holds a NaN or infinity at {path}") from None
        raise
