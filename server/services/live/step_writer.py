"""One thread per process writes the steps of every live trial, off the event loop.

Each trial's ticks append encoded rows (``step_rows.EncodedStep``) to its ``TrialLog`` on the
loop. Every ``FLUSH_INTERVAL_S`` the loop hands the rows of all trials to the writer in one
batch, and a trial's rows go on their own once they hold half a second of its trial time (a
lock-step bot's trial outruns the wall clock); the writer stores a batch, with any others
that queued up behind it, in one transaction: one query checks which trials this process
still owns (``LiveRun.generation``), one ``executemany`` (``COPY`` on PostgreSQL) inserts
their rows. A crash (SIGKILL) loses the rows of at most one interval and the batch being
written: well under half a second, of wall-clock and of trial time.

A trial's finish or failure is a call on the same queue (``StepWriter.call``): it runs after
every batch holding earlier steps of the trial, and stores the trial's last steps in its own
transaction with the result. A batch the database refuses is retried trial by trial, so one
trial's rows (say a key name that PostgreSQL's JSONB cannot hold) cost only that trial: its
log is marked lost, and its later rows are dropped, so a reconnect resumes from the last
stored step without a gap.
"""

from __future__ import annotations

import asyncio
import atexit
import contextlib
import logging
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass
from typing import Any, TypeVar

from server.core.db import Database
from server.services.live.step_rows import EncodedStep, generations, insert_steps

#: How often the loop hands the rows of every trial to the writer (seconds, wall clock).
FLUSH_INTERVAL_S = 0.25
#: How long a stopping process waits for the writer to store what it holds (seconds).
CLOSE_TIMEOUT_S = 10.0

T = TypeVar("T")
logger = logging.getLogger(__name__)


class StorageLost(Exception):
    """The database refused a trial's steps; ``message`` says why."""

    def __init__(self, message: str) -> None:
        self.message = message
        super().__init__(message)


class TrialLog:
    """One trial's steps on their way to the database, and what the writer found out.

    ``rows`` belongs to the loop; ``replaced`` and ``lost`` are set by the writer thread, which
    also calls ``on_replaced`` or ``on_lost`` on the loop when it sets them.
    """

    def __init__(
        self,
        key: tuple[int, int],
        generation: int,
        on_replaced: Callable[[], None],
        on_lost: Callable[[str], None],
        batch_rows: int = 30,
    ) -> None:
        self.key = key
        self.generation = generation
        self.rows: list[EncodedStep] = []
        #: Rows that go to the writer at once, whatever the interval (half a second of ticks).
        self.batch_rows = batch_rows
        self.on_replaced = on_replaced
        self.on_lost = on_lost
        self.replaced = False
        self.lost: str | None = None

    def take(self) -> list[EncodedStep]:
        """The rows not handed over yet; the log is empty after."""
        rows, self.rows = self.rows, []
        return rows


@dataclass
class _Batch:
    entries: list[tuple[TrialLog, list[EncodedStep]]]
    written: Future[None] | None = None


@dataclass
class _Call:
    log: TrialLog
    function: Callable[..., Any]
    args: tuple[Any, ...]
    result: Future[Any]


class StepWriter:
    """The process's step writer: ``track`` a trial's log while it ticks, ``store`` what is
    left when its connection ends, ``call`` its finish or failure."""

    def __init__(self, database: Database, interval_s: float = FLUSH_INTERVAL_S) -> None:
        self.database = database
        self.interval_s = interval_s
        self._jobs: queue.SimpleQueue[_Batch | _Call | None] = queue.SimpleQueue()
        self._thread: threading.Thread | None = None
        self._start_lock = threading.Lock()
        self._exit_registered = False
        # Loop side: the logs handed over every interval, and the timer that does it.
        self._logs: dict[TrialLog, None] = {}
        self._timer: asyncio.TimerHandle | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        database.on_dispose(self.close)

    # -- the loop's side ------------------------------------------------------------------

    def track(self, log: TrialLog) -> None:
        """Hand ``log``'s rows to the writer every interval from now on."""
        loop = asyncio.get_running_loop()
        if loop is not self._loop:  # a timer of an earlier loop (tests run several) is gone
            self._loop, self._timer = loop, None
        self._logs[log] = None
        if self._timer is None:
            self._timer = self._loop.call_later(self.interval_s, self._on_timer)

    def untrack(self, log: TrialLog) -> None:
        """Stop handing ``log``'s rows over (what it holds stays in it)."""
        self._logs.pop(log, None)

    def _on_timer(self) -> None:
        self._timer = None
        self.hand_over()
        if self._logs and self._loop is not None:
            self._timer = self._loop.call_later(self.interval_s, self._on_timer)

    def hand_over(self) -> None:
        """Queue the rows of every tracked log as one batch."""
        entries = [(log, log.take()) for log in self._logs if log.rows]
        if entries:
            self._put(_Batch(entries))

    def add(self, log: TrialLog, row: EncodedStep) -> None:
        """Log ``row``; hand the log's rows over now if they reach its ``batch_rows``."""
        log.rows.append(row)
        if len(log.rows) >= log.batch_rows and log in self._logs:
            self._put(_Batch([(log, log.take())]))

    async def store(self, log: TrialLog, rows: list[EncodedStep]) -> None:
        """Store ``rows`` (the last of ``log``'s) after every earlier batch, and wait until
        they are written, or dropped because the trial was replaced or its steps lost."""
        written: Future[None] = Future()
        self._put(_Batch([(log, rows)], written))
        await asyncio.wrap_future(written)

    async def call(self, log: TrialLog, function: Callable[..., T], *args: Any) -> T:
        """``function(*args)`` in the writer thread, after every batch queued so far; raises
        what it raises, or ``StorageLost`` if earlier steps of ``log`` could not be stored."""
        result: Future[T] = Future()
        self._put(_Call(log, function, args, result))
        return await asyncio.wrap_future(result)

    def _put(self, job: _Batch | _Call) -> None:
        if self._thread is None or not self._thread.is_alive():
            with self._start_lock:
                if self._thread is None or not self._thread.is_alive():
                    self._thread = threading.Thread(
                        target=self._run, name="remotehri-step-writer", daemon=True
                    )
                    self._thread.start()
                    if not self._exit_registered:
                        atexit.register(self.close)
                        self._exit_registered = True
        self._jobs.put(job)

    def close(self, timeout: float = CLOSE_TIMEOUT_S) -> None:
        """Store everything queued, then stop the thread (at the process's exit)."""
        if self._thread is not None and self._thread.is_alive():
            self._jobs.put(None)
            self._thread.join(timeout)

    # -- the writer's thread --------------------------------------------------------------

    def _run(self) -> None:
        while True:
            jobs = [self._jobs.get()]
            with contextlib.suppress(queue.Empty):
                while True:
                    jobs.append(self._jobs.get_nowait())
            entries: list[tuple[TrialLog, list[EncodedStep]]] = []
            written: list[Future[None]] = []
            for job in jobs:
                if isinstance(job, _Batch):
                    entries += job.entries
                    if job.written is not None:
                        written.append(job.written)
                    continue
                self._write(entries, written)
                entries, written = [], []
                if job is None:
                    return
                self._call(job)
            self._write(entries, written)

    def _call(self, job: _Call) -> None:
        if not job.result.set_running_or_notify_cancel():
            return
        if job.log.lost is not None:
            job.result.set_exception(StorageLost(job.log.lost))
            return
        try:
            job.result.set_result(job.function(*job.args))
        except BaseException as error:  # handed to the caller, who decides
            job.result.set_exception(error)

    def _write(
        self, entries: list[tuple[TrialLog, list[EncodedStep]]], written: list[Future[None]]
    ) -> None:
        """Store the rows of ``entries`` (in order per trial) in one transaction, or trial by
        trial if the database refuses that; then resolve ``written``."""
        grouped: dict[TrialLog, list[EncodedStep]] = {}
        for log, rows in entries:
            if log.lost is None and not log.replaced:
                grouped.setdefault(log, []).extend(rows)
        try:
            if grouped:
                try:
                    self._notify_replaced(self._store(grouped))
                except Exception:
                    logger.exception("storing a batch of live steps failed; trial by trial now")
                    for log, rows in grouped.items():
                        self._store_alone(log, rows)
        finally:
            for future in written:
                # A caller cancelled while waiting (its connection's task was cancelled, e.g.
                # at shutdown) cancelled its future: setting it would kill this thread.
                if future.set_running_or_notify_cancel():
                    future.set_result(None)

    def _store(self, grouped: dict[TrialLog, list[EncodedStep]]) -> list[TrialLog]:
        """One transaction: the rows of every log this process still owns; the others'."""
        with self.database.transaction() as db:
            connection = db.connection()
            current = generations(connection, (log.key for log in grouped))
            owned = [log for log in grouped if current.get(log.key) == log.generation]
            insert_steps(connection, [row for log in owned for row in grouped[log]])
        return [log for log in grouped if current.get(log.key) != log.generation]

    def _store_alone(self, log: TrialLog, rows: list[EncodedStep]) -> None:
        try:
            self._notify_replaced(self._store({log: rows}))
        except Exception as error:
            logger.exception("storing the steps of live trial %s failed", log.key)
            log.lost = f"the trial's steps could not be stored: {type(error).__name__}"
            self._on_loop(log.on_lost, log.lost)

    def _notify_replaced(self, logs: list[TrialLog]) -> None:
        for log in logs:
            log.replaced = True
            self._on_loop(log.on_replaced)

    def _on_loop(self, callback: Callable[..., None], *args: Any) -> None:
        loop = self._loop
        if loop is not None:
            with contextlib.suppress(RuntimeError):  # the loop is closed: nobody to tell
                loop.call_soon_threadsafe(callback, *args)
