"""Direct DBAPI transactions for the participant hot path (state, results, RemoteHRI answers,
session starts).

The ORM costs 20-30x the statement itself per request (``benchmarks/participant_api.py``); the
hot path therefore runs hand-written SQL on the driver's own connections, in transactions
that follow SQLite's and PostgreSQL's strengths:

- SQLite has one writer. Every writer of the process first takes its write lock
  (``Database.write_lock``, which the ORM's transactions take too). A write runs right on the
  event loop when the lock is free (a few statements, tens of microseconds of Python that hold
  the GIL on any thread); otherwise it queues, first come first served, for one writer thread
  (no polling for the lock), which also checkpoints the WAL for the loop's connection. Reads
  run on the calling thread in a short deferred transaction: in WAL mode they never wait for
  a writer; one that meets a lock all the same (another process checkpointing) is retried in
  the thread pool, where it may wait.
- PostgreSQL writers lock the rows they change (``FOR UPDATE``). Reads and writes run on the
  event loop, on this module's own asynchronous psycopg connections: the job is plain code run
  in a greenlet (``bridged``) whose round trips the loop awaits while it serves other
  requests, and its statements go in as few round trips as its reads allow (``_Batches``).
  Through the thread pool (40 threads) 50 concurrent participants queued for threads: p99
  300-440 ms against 180-230 now (``benchmarks/participant_api.py``, 2 workers).

A write returns after its COMMIT: an answer the client receives is committed.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import queue
import sqlite3
import threading
import weakref
from collections.abc import Callable, Sequence
from concurrent.futures import Future
from datetime import UTC, datetime
from functools import partial
from typing import Any, TypeVar, cast

from starlette.concurrency import run_in_threadpool

from server.core.db import Database, sqlite_pragmas
from server.core.json_codec import encode
from server.persistence.bridged import run_bridged, wait_for

T = TypeVar("T")
Params = Sequence[Any]

#: SQLAlchemy's storage format of a DateTime on SQLite (naive UTC), which the ORM reads back.
_SQLITE_DATETIME = "%Y-%m-%d %H:%M:%S.%f"
#: Idle PostgreSQL connections kept for direct transactions (more are opened and closed on
#: demand, up to ``PG_MAX_CONNECTIONS`` per event loop; further transactions wait their turn).
PG_IDLE_CONNECTIONS = 10
PG_MAX_CONNECTIONS = 20
#: The writer thread checkpoints the WAL after so many writes on other threads' connections.
CHECKPOINT_EVERY = 200


def is_duplicate(error: BaseException) -> bool:
    """Whether ``error`` is the driver's unique-constraint violation (a concurrent request
    stored the same row first)."""
    if isinstance(error, sqlite3.IntegrityError):
        return True
    try:
        from psycopg.errors import UniqueViolation
    except ImportError:  # pragma: no cover - psycopg is a dependency
        return False
    return isinstance(error, UniqueViolation)


class DirectTransaction:
    """One transaction's statements on a driver cursor: SQL is written with ``?``
    placeholders and adapted to the driver; JSON and datetimes are stored as the ORM's
    column types store them, so both read each other's rows."""

    def __init__(self, cursor: Any, postgresql: bool) -> None:
        self.cursor = cursor
        self.postgresql = postgresql
        #: Statements run so far (a failed first one ran nothing).
        self.executed = 0

    def execute(self, sql: str, params: Params = ()) -> Any:
        if self.postgresql:
            sql = _pg_sql(sql)
        self.cursor.execute(sql, params)
        self.executed += 1
        return self.cursor

    def one(self, sql: str, params: Params = ()) -> tuple[Any, ...] | None:
        row: tuple[Any, ...] | None = self.execute(sql, params).fetchone()
        return row

    def all(self, sql: str, params: Params = ()) -> list[tuple[Any, ...]]:
        rows: list[tuple[Any, ...]] = self.execute(sql, params).fetchall()
        return rows

    def lock_clause(self) -> str:
        """``FOR UPDATE`` on PostgreSQL; nothing on SQLite, whose writers hold the database."""
        return " FOR UPDATE" if self.postgresql else ""

    def json(self, value: Any) -> Any:
        """``value`` as a JSON column parameter."""
        if self.postgresql:
            from psycopg.types.json import Jsonb

            return Jsonb(value, dumps=_json_text)
        return _json_text(value)

    def from_json(self, stored: Any) -> Any:
        """A JSON column's value (psycopg parses jsonb itself)."""
        return json.loads(stored) if isinstance(stored, str | bytes) else stored

    def moment(self, value: datetime) -> Any:
        """A timezone-aware UTC ``value`` as a DateTime column parameter."""
        if self.postgresql:
            return value
        return value.astimezone(UTC).strftime(_SQLITE_DATETIME)

    @staticmethod
    def from_moment(stored: Any) -> datetime:
        """A DateTime column's value, timezone-aware UTC."""
        moment = datetime.fromisoformat(stored) if isinstance(stored, str) else stored
        assert isinstance(moment, datetime)
        return moment if moment.tzinfo else moment.replace(tzinfo=UTC)


def _json_text(value: Any) -> str:
    return encode(value).decode()


_PG_SQL: dict[str, str] = {}


def _pg_sql(sql: str) -> str:
    adapted = _PG_SQL.get(sql)
    if adapted is None:
        adapted = _PG_SQL[sql] = sql.replace("%", "%%").replace("?", "%s")
    return adapted


ConnectionJob = Callable[[sqlite3.Connection], Any]


def _write_transaction(
    connection: sqlite3.Connection, job: Callable[[DirectTransaction], T], begun: bool = False
) -> T:
    """Run ``job`` in a write transaction on ``connection`` (``begun``: already open):
    committed, or rolled back and raised."""
    if not begun:
        connection.execute("BEGIN IMMEDIATE")
    try:
        result = job(DirectTransaction(connection.cursor(), postgresql=False))
        connection.execute("COMMIT")
    except BaseException:
        if connection.in_transaction:
            connection.execute("ROLLBACK")
        raise
    return result


def _checkpoint(connection: sqlite3.Connection) -> None:
    connection.execute("PRAGMA wal_checkpoint(PASSIVE)")


class _SqliteWriter:
    """The one thread that runs this process's queued SQLite writes, in arrival order."""

    def __init__(self, path: str, lock: threading.RLock) -> None:
        self._path = path
        self._lock = lock
        # A job of None stops the thread.
        self._jobs: queue.SimpleQueue[tuple[ConnectionJob | None, Future[Any], bool]] = (
            queue.SimpleQueue()
        )
        self._thread = threading.Thread(target=self._run, name="sqlite-writer", daemon=True)
        self._stopped = False
        self._thread.start()

    def submit(self, job: ConnectionJob, locked: bool = True) -> Future[Any]:
        """Queue ``job``, run with the writer's connection (holding the write lock unless
        ``locked`` is false: a checkpoint runs beside writers)."""
        future: Future[Any] = Future()
        if self._stopped:
            future.set_exception(RuntimeError("the database is closed"))
        else:
            self._jobs.put((job, future, locked))
        return future

    def stop(self) -> None:
        self._stopped = True
        done: Future[None] = Future()
        self._jobs.put((None, done, False))
        self._thread.join(timeout=30)

    def _run(self) -> None:
        connection = _connect_sqlite(self._path)
        try:
            while True:
                job, future, locked = self._jobs.get()
                if job is None:
                    future.set_result(None)
                    return
                if not future.set_running_or_notify_cancel():
                    continue
                try:
                    with self._lock if locked else contextlib.nullcontext():
                        result = job(connection)
                except BaseException as error:
                    future.set_exception(error)
                else:
                    future.set_result(result)
        finally:
            connection.close()


def _libpq_url(database: Database) -> str:
    """The database's URL as libpq takes it (no SQLAlchemy driver name)."""
    return database.engine.url.set(drivername="postgresql").render_as_string(hide_password=False)


def _is_busy(error: sqlite3.OperationalError) -> bool:
    """Whether ``error`` says another connection holds a lock this one needs."""
    message = str(error)
    return "locked" in message or "busy" in message


def _connect_sqlite(path: str, busy_timeout_ms: int = 15000) -> sqlite3.Connection:
    connection = sqlite3.connect(
        path, isolation_level=None, check_same_thread=False, timeout=busy_timeout_ms / 1000
    )
    sqlite_pragmas(connection, None)
    connection.execute(f"PRAGMA busy_timeout={busy_timeout_ms}")
    return connection


class DirectDatabase:
    """Direct read and write transactions on ``database`` (module docstring)."""

    def __init__(self, database: Database) -> None:
        self.database = database
        self.postgresql = database.engine.dialect.name == "postgresql"
        self._path = database.engine.url.database or ""
        self._connections = threading.local()
        self._writer: _SqliteWriter | None = None
        self._writer_lock = threading.Lock()
        self._inline_commits = 0
        self._pg_connections = _PgConnections(_libpq_url(database), keep=PG_IDLE_CONNECTIONS)
        self._pg_loop_connections: weakref.WeakKeyDictionary[
            asyncio.AbstractEventLoop, _PgLoopConnections
        ] = weakref.WeakKeyDictionary()
        database.on_dispose(self.close)

    async def read(self, job: Callable[[DirectTransaction], T]) -> T:
        """Run ``job`` in a read-only transaction and return what it returns."""
        if self.postgresql:
            return await self._pg_run_here(job)
        try:
            return self._sqlite_read(job, self._connection("inline_reader", busy_timeout_ms=0))
        except sqlite3.OperationalError as error:
            if not _is_busy(error):
                raise
        return await run_in_threadpool(
            lambda: self._sqlite_read(job, self._connection("waiting_reader"))
        )

    async def write(self, job: Callable[[DirectTransaction], T]) -> T:
        """Run ``job`` in a write transaction; return what it returns once it is committed.

        On SQLite, when no other writer of the process holds the write lock, the job runs
        right here (a job is some tens of microseconds of Python, which hold the GIL on any
        thread); otherwise it waits in the writer thread's queue.
        """
        if self.postgresql:
            return await self._pg_run_here(job)
        if self.database.write_lock.acquire(blocking=False):
            try:
                done, result = self._write_inline(job)
            finally:
                self.database.write_lock.release()
            if done:
                return cast(T, result)
        writer = self._sqlite_writer()
        queued = await asyncio.wrap_future(writer.submit(partial(_write_transaction, job=job)))
        return cast(T, queued)

    def write_blocking(self, job: Callable[[DirectTransaction], T]) -> T:
        """``write`` for a caller on a worker thread (or outside any event loop)."""
        if self.postgresql:
            return self._pg_run(job)
        result: T = self._sqlite_writer().submit(partial(_write_transaction, job=job)).result()
        return result

    def _write_inline(self, job: Callable[[DirectTransaction], T]) -> tuple[bool, Any]:
        """(True, what ``job`` returned) once committed on this thread's connection; (False,
        None) when another process holds SQLite's write lock (the job did not run)."""
        connection = self._connection("inline_writer", busy_timeout_ms=0, autocheckpoint=False)
        try:
            connection.execute("BEGIN IMMEDIATE")
        except sqlite3.OperationalError as error:
            if _is_busy(error):
                return False, None
            raise
        result = _write_transaction(connection, job, begun=True)
        self._inline_commits += 1
        if self._inline_commits % CHECKPOINT_EVERY == 0:
            # Inline connections never checkpoint (it may take milliseconds of I/O on the
            # event loop): the writer thread does it for them.
            self._sqlite_writer().submit(_checkpoint, locked=False)
        return True, result

    def close(self) -> None:
        """Stop the writer thread (after the writes already queued), close idle connections."""
        self._pg_connections.close()
        for connections in list(self._pg_loop_connections.values()):
            connections.close()
        if self._writer is not None:
            self._writer.stop()
            self._writer = None

    def _sqlite_writer(self) -> _SqliteWriter:
        if self._writer is None:
            with self._writer_lock:
                if self._writer is None:
                    self._writer = _SqliteWriter(self._path, self.database.write_lock)
        return self._writer

    def _connection(
        self, name: str, busy_timeout_ms: int = 15000, autocheckpoint: bool = True
    ) -> sqlite3.Connection:
        """This thread's connection ``name`` (several event loops, in tests, may run at once)."""
        connection: sqlite3.Connection | None = getattr(self._connections, name, None)
        if connection is None:
            connection = _connect_sqlite(self._path, busy_timeout_ms)
            if not autocheckpoint:
                connection.execute("PRAGMA wal_autocheckpoint=0")
            setattr(self._connections, name, connection)
        return connection

    @staticmethod
    def _sqlite_read(job: Callable[[DirectTransaction], T], connection: sqlite3.Connection) -> T:
        connection.execute("BEGIN DEFERRED")
        try:
            return job(DirectTransaction(connection.cursor(), postgresql=False))
        finally:
            connection.execute("ROLLBACK")

    async def _pg_run_here(self, job: Callable[[DirectTransaction], T]) -> T:
        """``job`` in a transaction on one of this event loop's connections."""
        loop = asyncio.get_running_loop()
        connections = self._pg_loop_connections.get(loop)
        if connections is None:
            connections = self._pg_loop_connections[loop] = _PgLoopConnections(
                self._pg_connections.url, PG_IDLE_CONNECTIONS, PG_MAX_CONNECTIONS
            )
        async with connections.turn():
            for attempt in range(2):
                connection = await connections.take()
                batches = _Batches(connection)
                try:
                    result = await run_bridged(job, DirectTransaction(batches, postgresql=True))
                    await batches.commit()
                except BaseException as error:
                    if connection.broken and not batches.sent and not attempt:
                        continue  # died while idle (a database restart): nothing ran, again
                    await _roll_back(connection, error)
                    raise
                finally:
                    connections.give_back(connection)
                return result
        raise AssertionError("unreachable")

    def _pg_run(self, job: Callable[[DirectTransaction], T]) -> T:
        for attempt in range(2):
            connection = self._pg_connections.take()
            transaction = DirectTransaction(connection.cursor(), postgresql=True)
            try:
                result = job(transaction)
                connection.commit()
            except BaseException:
                if connection.broken and not transaction.executed and not attempt:
                    continue  # died while idle (a database restart): nothing ran, run it again
                if not connection.broken:
                    connection.rollback()
                raise
            finally:
                self._pg_connections.give_back(connection)
            return result
        raise AssertionError("unreachable")


async def _roll_back(connection: Any, error: BaseException) -> None:
    """End ``connection``'s failed transaction, or close the connection when its state is
    unknown (cancelled mid-round-trip, broken, or the ROLLBACK itself failing)."""
    if not connection.broken and not isinstance(error, asyncio.CancelledError):
        with contextlib.suppress(Exception):  # failing, it is closed instead (below)
            await connection.execute("ROLLBACK")
            return
    connection.pgconn.finish()


class _Batches:
    """A PostgreSQL transaction's statements in as few round trips as its reads allow, with
    the blocking cursor's face for a job that ``run_bridged`` runs (each round trip waits
    for the loop: ``bridged.wait_for``).

    A statement is sent with the next one whose rows the job reads, or with the COMMIT;
    BEGIN rides with the first. RemoteHRI's answer (BEGIN, the session locked, the result
    inserted, the session moved on, COMMIT) takes two round trips instead of five: each
    costs the driver, the event loop and the database server a wake-up (a bare psycopg loop
    of such a transaction spent 0.46 ms of CPU in five round trips, 0.33 ms in three). The statements of one round trip go as one simple query, bound on
    the client (``ClientCursor``); the first that fails stops the rest and is raised.
    """

    def __init__(self, connection: Any) -> None:
        import psycopg

        self._cursor = psycopg.AsyncClientCursor(connection)
        self._statements: list[str] = ["BEGIN"]
        self._params: list[Any] = []
        #: Whether a round trip of this transaction may have reached the database with its
        #: COMMIT, or came back: then it is never run again on another connection.
        self.sent = False

    def execute(self, sql: str, params: Params) -> _Batches:
        self._statements.append(sql)
        self._params.extend(params)
        return self

    def fetchone(self) -> Any:
        return wait_for(self._send().fetchone())

    def fetchall(self) -> Any:
        return wait_for(self._send().fetchall())

    async def commit(self) -> None:
        self._statements.append("COMMIT")
        self.sent = True
        await self._round_trip()

    def _send(self) -> Any:
        """Send the waiting statements; the cursor on the last one's rows."""
        wait_for(self._round_trip())
        while self._cursor.nextset():
            pass
        return self._cursor

    async def _round_trip(self) -> None:
        statements, params = self._statements, self._params
        self._statements, self._params = [], []
        await self._cursor.execute("; ".join(statements), params)
        self.sent = True


class _PgLoopConnections:
    """One event loop's idle asynchronous psycopg connections, newest first, and the turns of
    at most ``most`` transactions at once."""

    def __init__(self, url: str, keep: int, most: int) -> None:
        self._url = url
        self._keep = keep
        self._idle: list[Any] = []
        self._turns = asyncio.Semaphore(most)

    def turn(self) -> asyncio.Semaphore:
        return self._turns

    async def take(self) -> Any:
        while self._idle:
            connection = self._idle.pop()
            if not connection.closed:
                return connection
        import psycopg

        # Autocommit: ``_Batches`` sends BEGIN and COMMIT itself, with other statements.
        return await psycopg.AsyncConnection.connect(self._url, autocommit=True)

    def give_back(self, connection: Any) -> None:
        if connection.broken or connection.closed or len(self._idle) >= self._keep:
            connection.pgconn.finish()  # closes it without awaiting: nothing is in flight
            return
        self._idle.append(connection)

    def close(self) -> None:
        idle, self._idle = self._idle, []
        for connection in idle:
            connection.pgconn.finish()


class _PgConnections:
    """Idle psycopg connections for direct transactions, newest first (the engine's pool
    pings every connection it hands out: a round trip per request)."""

    def __init__(self, url: str, keep: int) -> None:
        self.url = url
        self._keep = keep
        self._idle: list[Any] = []
        self._lock = threading.Lock()

    def take(self) -> Any:
        with self._lock:
            while self._idle:
                connection = self._idle.pop()
                if not connection.closed:
                    return connection
        import psycopg

        return psycopg.connect(self.url)

    def give_back(self, connection: Any) -> None:
        if connection.broken or connection.closed:
            connection.close()
            return
        with self._lock:
            if len(self._idle) < self._keep:
                self._idle.append(connection)
                return
        connection.close()

    def close(self) -> None:
        with self._lock:
            idle, self._idle = self._idle, []
        for connection in idle:
            connection.close()
