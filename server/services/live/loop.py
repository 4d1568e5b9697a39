"""One live trial over one websocket: receive input, tick the world on the server's clock,
send the newest snapshot, log every tick.

The connection's own task reads and applies input. The ticks run elsewhere: on the wall
clock the process's ``Metronome`` ticks the trial with every other trial of its rate and
sends each tick's frame at once if the client's transport can take it, skipping it if not
(``sending.send_now``), so a slow client skips frames and never stalls a tick; on the
lock-step clock (bots and tests) a task of the connection runs the ticks the client grants.
Each tick's step row goes to the trial's ``TrialLog``, which the process's ``StepWriter``
stores off the loop.

A world or pipeline that raises, or whose tick is not finite JSON, ends its trial: the steps
so far are stored with the trial as failed, the client gets an ``error`` (``trial_failed``,
naming the trial, one line without a traceback) and close 1011, the server logs it with the
session and the trial (``trials.log_failure``), and the session moves on. Anything else that
raises while a trial runs (a bug of the loop itself) stores the steps so far and ends the
connection the same way with ``internal_error``; the trial stays current, so a reconnect
resumes it (and meets the bug again: the client's bounded retries end that). Nothing of it
reaches the event loop or another connection.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import time
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.websockets import WebSocket, WebSocketDisconnect, WebSocketState

from server.services.errors import FlowError
from server.services.live.clock import LockstepClock
from server.services.live.protocol import (
    MAX_MESSAGE_BYTES,
    CloseCode,
    Control,
    Done,
    Error,
    FailedTrial,
    Hello,
    Input,
    Ping,
    Pong,
    Step,
    Visibility,
    Welcome,
    client_message,
)
from server.services.live.sending import send_now
from server.services.live.step_writer import StorageLost, TrialLog
from server.services.live.ticks import InputState, TickStats, TrialTicker
from server.services.live.trials import (
    FAILURE_CODE,
    LiveTrials,
    OpenedTrial,
    Replaced,
    TrialFailed,
    failure_message,
    log_failure,
    offered_actions,
)
from stimuli.json_path import json_path
from stimuli.smoke import nonfinite_path

HELLO_TIMEOUT_S = 5.0
#: What a crash may lose of a trial's steps, in its trial time (the writer's interval is wall
#: time, which a lock-step bot outruns).
HALF_A_SECOND = 0.5
MAX_MESSAGES_PER_S = 240.0
#: The code of the ``error`` a connection gets when its trial's steps could not be stored.
STORAGE_FAILED = "storage_failed"
#: The code of the ``error`` a connection gets when the loop itself failed.
INTERNAL_ERROR = "internal_error"


@dataclass(frozen=True)
class _End:
    """Why a trial stopped ticking."""

    kind: Literal["done", "failed", "replaced", "lost"]
    success: bool = False
    message: str = ""
    #: What raised, for the server's log (never sent).
    error: BaseException | None = None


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
        self.stats = TickStats()
        # Set once the trial is open.
        self.lockstep: LockstepClock | None = None
        self.ticker: TrialTicker | None = None
        self.log: TrialLog | None = None
        self.ended: asyncio.Future[_End] | None = None
        self.ticking = False
        self.frames = True  # False once a frame met a closed connection
        self._allowance = MAX_MESSAGES_PER_S
        self._allowance_at = time.monotonic()

    def now(self) -> float:
        """The clock's time: input age and the message rate count in trial time, so a
        lock-step bot meets the same limits per tick as a person."""
        return time.monotonic() if self.lockstep is None else self.lockstep.now()

    async def send(self, message: Any) -> None:
        text = message if isinstance(message, str) else message.model_dump_json()
        if self.ws.client_state == WebSocketState.CONNECTED:
            await self.ws.send_text(text)

    async def close(self, code: int, reason: str = "") -> None:
        if self.ws.client_state == WebSocketState.CONNECTED:
            with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                await self.ws.close(code, reason[:120])

    async def fail(
        self,
        code: str,
        message: str,
        close_code: int,
        path: str | None = None,
        trial: FailedTrial | None = None,
    ) -> None:
        with contextlib.suppress(RuntimeError, WebSocketDisconnect):
            await self.send(Error(code=code, message=message, path=path, trial=trial))
        await self.close(close_code, message)

    async def crash(
        self, trial: OpenedTrial, code: str, message: str, error: BaseException | None
    ) -> None:
        """End the trial's connection with ``code`` and close 1011, logged with the session and
        the trial."""
        named = trial.named()
        log_failure(self.session_id, named, code, message, error)
        await self.fail(code, message, CloseCode.INTERNAL_ERROR, trial=named)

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
            # One message per loop turn: the server's receive returns a queued message without
            # yielding, so a burst would otherwise hold every trial's ticks until it is parsed.
            await asyncio.sleep(0)
            message = await self.receive()
            if isinstance(message, Input):
                self.input.apply(message, self.now())
            elif isinstance(message, Step):
                if self.lockstep is not None:
                    self.lockstep.grant(message.ticks)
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

    # -- ticking --------------------------------------------------------------------------

    def _run_tick(self) -> str | None:
        """One tick: its row logged, the trial ended if it is over or failed; its frame."""
        assert self.ticker is not None and self.log is not None
        try:
            tick = self.ticker.tick()
        except TrialFailed as failed:
            self._end(_End("failed", message=failed.message, error=failed.__cause__ or failed))
            return None
        if tick.done:  # the last row goes with the result, in one transaction
            self.log.rows.append(tick.row)
            self._end(_End("done", success=tick.success))
        else:
            self.trials.writer.add(self.log, tick.row)
        return tick.frame

    def beat(self, deadline: float, started: float) -> float:
        """The metronome's tick (``clock.Ticking``): tick, then send the frame if the client
        can take it now."""
        frame = self._run_tick()
        if frame is not None and self.frames:
            try:
                send_now(self.ws.send_text(frame))
            except Exception:  # the client is gone: its receiver ends the connection
                self.frames = False
        ended = time.monotonic()
        self.stats.add(max(0.0, started - deadline), ended - started)
        return ended

    def fault(self, error: Exception) -> None:
        message = failure_message("the trial's tick failed", error)
        self._end(_End("failed", message=message, error=error))

    async def _lockstep_ticks(self, clock: LockstepClock) -> None:
        """Run the ticks the client grants; send the frame of the last one it granted."""
        while self.ticking:
            await clock.next_tick()
            if not self.ticking:
                return
            started = time.monotonic()
            frame = self._run_tick()
            self.stats.add(0.0, time.monotonic() - started)
            if frame is not None and clock.frame_due():
                with contextlib.suppress(RuntimeError, WebSocketDisconnect):
                    await self.send(frame)

    def _start_ticking(self, trial: OpenedTrial) -> asyncio.Future[None] | None:
        self.log = TrialLog(
            (trial.session_pk, trial.trial_index),
            trial.generation,
            on_replaced=lambda: self._end(_End("replaced")),
            on_lost=lambda message: self._end(_End("lost", message=message)),
            batch_rows=max(1, round(trial.tick_hz * HALF_A_SECOND)),
        )
        self.ticker = TrialTicker(trial, self.input, self.now)
        self.ticking = True
        self.trials.writer.track(self.log)
        if self.lockstep is not None:
            return asyncio.ensure_future(self._lockstep_ticks(self.lockstep))
        self.trials.metronome.add(trial.tick_hz, self)
        return None

    def _stop_ticking(self) -> None:
        """No more ticks; the log's rows stay in it for whoever stores them."""
        if self.ticking:
            self.ticking = False
            if self.ticker is not None:
                self.trials.metronome.remove(self.ticker.trial.tick_hz, self)
        if self.log is not None:
            self.trials.writer.untrack(self.log)

    def _end(self, end: _End) -> None:
        """Stop ticking and say why, unless the trial stopped already."""
        if self.ended is None or self.ended.done() or not self.ticking:
            return
        self._stop_ticking()
        self.ended.set_result(end)

    # -- the connection -------------------------------------------------------------------

    async def run(self) -> None:
        await self.ws.accept()
        try:
            trial = await self._open()
        except WebSocketDisconnect:
            return
        if trial is None:
            return
        if self.trials.clock == "lockstep":
            self.lockstep = LockstepClock(1.0 / trial.tick_hz)
        self._allowance_at = self.now()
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
                clock=self.trials.clock,
                assistance=None if trial.assist is None else trial.assist.describe(),
            )
        except Exception as error:  # the world's or the pipeline's: the trial fails
            self.log = TrialLog((trial.session_pk, trial.trial_index), trial.generation, _no, _no)
            await self._fail(trial, failure_message("the trial could not start", error), error)
            return
        try:
            await self._run(trial, welcome)
        except WebSocketDisconnect:
            pass  # the client went away while hearing why the trial ended
        except Exception as error:  # a bug of the loop, not of the trial's own code
            await self._crashed(trial, error)

    async def _run(self, trial: OpenedTrial, welcome: Welcome) -> None:
        await self.send(welcome)
        self.input.received_at = self.now()
        self.ended = asyncio.get_running_loop().create_future()
        lockstep = self._start_ticking(trial)
        receiver = asyncio.ensure_future(self.receiver())
        try:
            waits: set[asyncio.Future[Any]] = {receiver, self.ended}
            if lockstep is not None:
                waits.add(lockstep)
            await asyncio.wait(waits, return_when=asyncio.FIRST_COMPLETED)
            if self.ended.done():
                await self._ended(trial, self.ended.result())
            else:
                # The receiver ended (the client went away, or the loop's own bug raised), or
                # the lock-step ticks did (only by raising).
                for task in (receiver, lockstep):
                    failure = task.exception() if task is not None and task.done() else None
                    if failure is not None and not isinstance(failure, WebSocketDisconnect):
                        raise failure
                await self._disconnected()
        finally:
            self._stop_ticking()
            tasks = [t for t in (receiver, lockstep) if t is not None]
            for task in tasks:
                task.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

    async def _crashed(self, trial: OpenedTrial, error: Exception) -> None:
        """Store the steps so far (the trial stays current: a reconnect resumes it), then end
        the connection with ``internal_error``."""
        self._stop_ticking()
        if self.log is not None:
            with contextlib.suppress(Exception):  # StorageLost, Replaced: logged by the writer
                await self.trials.writer.store(self.log, self.log.take())
        message = failure_message(f"the live trial stopped at tick {trial.tick}", error)
        await self.crash(trial, INTERNAL_ERROR, message, error)

    async def _disconnected(self) -> None:
        """After a lost connection: store what was stepped, so a reconnect resumes there."""
        self._stop_ticking()
        assert self.log is not None
        await self.trials.writer.store(self.log, self.log.take())

    async def _ended(self, trial: OpenedTrial, end: _End) -> None:
        if end.kind == "done":
            await self._finish(trial, end.success)
        elif end.kind == "failed":
            await self._fail(trial, end.message, end.error)
        elif end.kind == "replaced":
            await self._replaced()
        else:
            await self.crash(trial, STORAGE_FAILED, end.message, None)

    async def _replaced(self) -> None:
        await self.fail("replaced", "this trial was opened in another window", CloseCode.REPLACED)

    @staticmethod
    def _summary(trial: OpenedTrial) -> dict[str, Any]:
        """The trial's result: the world's summary, marked timed out, with the assistance."""
        summary = trial.world.summary()
        if trial.timed_out:
            summary = {**summary, "success": False, "timed_out": True}
        if trial.assist is not None:
            summary = {**summary, "assistance": trial.assist.describe()}
        try:
            json.dumps(summary, allow_nan=False)
        except ValueError:
            path = nonfinite_path(summary, "summary")
            raise ValueError(f"the summary holds a NaN or infinity at {path}") from None
        return summary

    async def _fail(self, trial: OpenedTrial, message: str, error: BaseException | None) -> None:
        """End a trial whose world or pipeline failed: store the steps so far and the trial
        as failed (the session moves on), then log it, tell the client and close 1011."""
        assert self.log is not None
        try:
            await self.trials.writer.call(
                self.log, self.trials.fail, trial, self.log.take(), message
            )
        except Replaced:
            await self._replaced()
            return
        except StorageLost as lost:
            await self.crash(trial, STORAGE_FAILED, lost.message, None)
            return
        except FlowError:
            pass  # the session ended meanwhile: nothing left to store, the client still hears
        await self.crash(trial, FAILURE_CODE, message, error)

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
        except TrialFailed as failed:  # stored as failed and logged: the session has moved on
            await self.fail(
                FAILURE_CODE, failed.message, CloseCode.INTERNAL_ERROR, trial=failed.trial
            )
            return None

    async def _finish(self, trial: OpenedTrial, success: bool) -> None:
        assert self.log is not None
        try:
            summary = self._summary(trial)
        except Exception as error:  # the world's or the pipeline's: the trial fails
            await self._fail(trial, failure_message("the trial's summary failed", error), error)
            return
        try:
            state = await self.trials.writer.call(
                self.log, self.trials.finish, trial, self.log.take(), summary
            )
        except Replaced:
            await self._replaced()
            return
        except StorageLost as lost:
            await self.crash(trial, STORAGE_FAILED, lost.message, None)
            return
        await self.send(
            Done(success=success, summary=summary, state=json.loads(state.model_dump_json()))
        )
        await self.close(CloseCode.NORMAL, "trial finished")


def _no(*_args: Any) -> None:
    """A ``TrialLog`` callback for a trial that never ticked."""
