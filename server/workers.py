"""How ``remotehri serve`` runs: one uvicorn process, or a supervisor and ``--workers N`` of them.

With several workers the supervisor does once what must not race: the experiments are loaded
and checked, the database migrated and every served version registered. Then it binds one
listening socket per worker to the port, all with ``SO_REUSEPORT``, and forks a worker per
socket, which builds its own app (its own database pool, rate limits and live loops) and
serves it. The kernel spreads new connections over the sockets by a hash of their addresses
and ports, so live trials, each a long websocket, are shared out evenly, and a reconnect lands
on any worker: a session's state and a live trial's ownership and steps are in the database
(``LiveRun.generation``), so it resumes there.

The supervisor keeps every socket open, so connections that arrive while a worker is being
replaced wait in its socket's queue instead of being refused. A worker that dies is forked
again (after a growing pause if it keeps dying at once); SIGTERM, SIGINT or SIGHUP stops every
worker gracefully (live trials store their last steps) and then the supervisor; a worker
whose supervisor has gone stops too.
"""

from __future__ import annotations

import contextlib
import errno
import gc
import os
import signal
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import uvicorn
from sqlalchemy.engine import make_url

from server.connection_limits import connection_limit, guarded_http_protocol, raise_file_limit
from server.core.settings import Settings, sqlite_file

#: uvicorn's exit code when a server could not start.
STARTUP_FAILURE = 3
#: A worker that ends sooner than this after its start is taken to have failed at start-up:
#: the next is forked after a pause that doubles each time, up to ``MAX_RESTART_PAUSE_S``.
MIN_UPTIME_S = 5.0
FIRST_RESTART_PAUSE_S = 0.1
MAX_RESTART_PAUSE_S = 5.0
#: uvicorn's graceful shutdown: connections (live trials storing their last steps) get this.
GRACEFUL_SHUTDOWN_S = 5
#: How long the supervisor waits for its workers to stop before it kills them.
STOP_TIMEOUT_S = GRACEFUL_SHUTDOWN_S + 3.0
#: Listening sockets (SO_REUSEPORT) of a single-process server on its port. A busy uvloop
#: process accepts one new connection per listening socket and loop turn: with one socket, 50
#: participants answering without a pause waited 0.4-0.6 s (p99) for their first request on a
#: new connection, with 16 they wait under 0.15 s (benchmarks/participant_api.py).
ACCEPTING_SOCKETS = 16
#: The same for each worker of ``--workers N`` (N x 8 sockets on the port).
ACCEPTING_SOCKETS_PER_WORKER = 8
#: uvicorn's listen backlog.
BACKLOG = 2048
#: The signals that stop the server; the supervisor takes them (and SIGCHLD) synchronously.
STOP_SIGNALS = frozenset({signal.SIGTERM, signal.SIGINT, signal.SIGHUP})


def quiet_garbage_collector() -> None:
    """Keep the cyclic garbage collector from stalling live loops.

    A full collection walks every object of the process (the ORM, pydantic models, MuJoCo
    and pymunk bindings): tens of milliseconds, during which no live trial ticks. Freezing
    what start-up allocated takes it out of every later collection (with the older
    generations then collected a thousand times less often, benchmarks/live_ticks.py measured
    10 differential-drive trials going from 20 ms to about 3 ms tick-lateness p99). The
    thresholds are Python's again (700, 10, 10), so every collection is a small batch: collected
    that rarely, the middle generation took a million objects from a flood of short connections
    (each leaves some 160 objects of cyclic garbage in uvicorn's and websockets' protocols),
    and collecting them stalled every live loop for a second (benchmarks/flood.py). Under 10
    such trials the frequent small collections pause no longer than the young ones did.
    """
    gc.collect()
    gc.freeze()
    gc.set_threshold(700, 10, 10)
    gc.enable()  # ``remotehri serve`` starts with it off


def workers_refusal(settings: Settings) -> str | None:
    """Why ``settings.workers`` processes cannot serve ``settings.database_url`` (None: they
    can). SQLite has one writer: processes would poll for each other's write lock, and each
    process's writer queue only orders its own writes."""
    if settings.workers == 1 or make_url(settings.database_url).get_backend_name() != "sqlite":
        return None
    where = sqlite_file(settings.database_url) or "an in-memory SQLite database"
    return (
        f"--workers {settings.workers} (REMOTEHRI_WORKERS) needs PostgreSQL, and the database "
        f"is {where}: SQLite lets one process write at a time, so the workers would queue "
        "behind each other's writes. Name a postgresql:// database with --database or "
        "REMOTEHRI_DATABASE_URL, or serve with one worker (the default)"
    )


def uvicorn_config(
    app: Any, settings: Settings, host: str, port: int, log_level: str
) -> uvicorn.Config:
    """The ``uvicorn.Config`` of one server process serving ``app`` under ``settings``' limits."""
    # Every connection is a file descriptor: take all the kernel allows, and stop accepting
    # (503) well before they run out, so a flood of connections cannot starve the database.
    connections = connection_limit(settings.max_connections, raise_file_limit())
    return uvicorn.Config(
        app,
        host=host,
        port=port,
        log_level=log_level,
        workers=1,
        timeout_graceful_shutdown=GRACEFUL_SHUTDOWN_S,
        # Snapshots are small JSON at 60 Hz: compressing each costs more CPU than it saves on
        # loopback or any LAN, and every connection would hold its own zlib contexts.
        ws_per_message_deflate=False,
        # uvicorn's default (16 MiB a message) would let 30 sockets hold half a gigabyte; a
        # bigger frame is refused (1009) from its header, before its payload is read.
        ws_max_size=settings.ws_max_message_bytes,
        http=guarded_http_protocol(settings, connections),
        # uvloop (uvicorn's "auto"), not asyncio's loop: a live trial's tick costs a third
        # less CPU on it and its lateness under floods stays a few ms (asyncio's: 20-30).
        # A saturated uvloop process accepts one connection per listening socket and loop
        # turn: hence ACCEPTING_SOCKETS.
        limit_concurrency=connections,
        timeout_keep_alive=settings.keep_alive_timeout_s,
        h11_max_incomplete_event_size=settings.max_header_bytes,
        forwarded_allow_ips=settings.forwarded_allow_ips,
        backlog=BACKLOG,
    )


def serve_one(app: Any, settings: Settings, host: str, port: int, log_level: str) -> int:
    """Serve ``app`` in this process until a signal stops it; the exit code."""
    server = uvicorn.Server(uvicorn_config(app, settings, host, port, log_level))
    try:
        sockets = listening_sockets(host, port, ACCEPTING_SOCKETS)
    except OSError as error:
        print(
            f"Not serving: cannot listen on {host}:{port}: {_bind_failure(error)}", file=sys.stderr
        )
        return STARTUP_FAILURE
    try:
        with contextlib.suppress(KeyboardInterrupt):
            server.run(sockets=sockets)
    finally:
        for sock in sockets:
            sock.close()
    return 0 if server.started else STARTUP_FAILURE


def _bind_failure(error: OSError) -> str:
    return "address already in use" if error.errno == errno.EADDRINUSE else str(error)


def origin(host: str, port: int) -> str:
    """``http://host:port``, an IPv6 address in brackets."""
    return f"http://[{host}]:{port}" if ":" in host else f"http://{host}:{port}"


def serve_workers(
    settings: Settings, experiments: list[Any], host: str, port: int, log_level: str
) -> int:
    """Listen, prepare the database once, then serve on ``settings.workers`` forked processes
    until a signal stops them; the exit code (2: refused, 3: could not listen)."""
    refusal = workers_refusal(settings)
    if refusal is not None:
        print(f"Not serving: {refusal}", file=sys.stderr)
        return 2
    try:
        sockets = listening_sockets(host, port, settings.workers * ACCEPTING_SOCKETS_PER_WORKER)
    except OSError as error:
        print(
            f"Not serving: cannot listen on {host}:{port}: {_bind_failure(error)}", file=sys.stderr
        )
        return STARTUP_FAILURE
    try:
        return _prepare_and_supervise(settings, experiments, host, sockets, log_level)
    finally:
        for sock in sockets:
            sock.close()


def _prepare_and_supervise(
    settings: Settings,
    experiments: list[Any],
    host: str,
    sockets: list[socket.socket],
    log_level: str,
) -> int:
    """Migrate the database and register the served versions (once, before any worker runs),
    then fork the workers and supervise them; the exit code."""
    from sqlalchemy.exc import SQLAlchemyError

    # The app's modules are imported here, before any fork, so every worker shares them
    # instead of importing them again.
    import server.app  # noqa: F401
    from server.core.db import Database
    from server.persistence.schema import upgrade
    from server.services.catalog import Catalog

    database = Database(settings.database_url)
    try:
        upgrade(database)
        catalog = Catalog(database, experiments)
        catalog.register()
    except SQLAlchemyError as error:
        print(f"Not serving: the database refused: {_first_line(error)}", file=sys.stderr)
        return 2
    finally:
        # The workers open their own connections: none may be shared across the fork.
        database.dispose()
    port = sockets[0].getsockname()[1]
    slugs = ", ".join(f"/e/{slug}" for slug in catalog.current)
    print(
        f"remotehri: serving {slugs} at {origin(host, port)} "
        f"({database.engine.dialect.name}, {settings.workers} workers)",
        flush=True,
    )
    supervisor_pid = os.getpid()

    def run_worker(own: list[socket.socket]) -> int:
        return _worker(settings, experiments, host, port, log_level, own, supervisor_pid)

    # What the imports and the experiments allocated is shared with the workers, untouched.
    gc.freeze()
    gc.enable()  # ``remotehri serve`` starts with it off
    groups = [sockets[i :: settings.workers] for i in range(settings.workers)]
    return Supervisor(groups, run_worker).run()


def listening_sockets(host: str, port: int, count: int) -> list[socket.socket]:
    """``count`` sockets listening on ``host:port`` with ``SO_REUSEPORT`` (``port`` 0: a free
    one). Raises ``OSError`` (EADDRINUSE) if anything listens there already.

    Sockets with ``SO_REUSEPORT`` would share the port with any other process of this user
    that binds it the same way, so a plain bind first makes sure no other server has it;
    afterwards no plain bind succeeds, so no other ``remotehri serve`` can join them.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    if port != 0:
        with socket.socket(family, socket.SOCK_STREAM) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            probe.bind((host, port))
    sockets: list[socket.socket] = []
    try:
        for _ in range(count):
            # IPPROTO_TCP named: asyncio sets TCP_NODELAY only on sockets whose proto says
            # TCP, and without it every answer (headers, then body) waited 40 ms for the
            # client's delayed ACK.
            sock = socket.socket(family, socket.SOCK_STREAM, socket.IPPROTO_TCP)
            sockets.append(sock)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
            sock.bind((host, port))
            port = sock.getsockname()[1]
            sock.listen(BACKLOG)
    except OSError:
        for sock in sockets:
            sock.close()
        raise
    return sockets


def _worker(
    settings: Settings,
    experiments: list[Any],
    host: str,
    port: int,
    log_level: str,
    sockets: list[socket.socket],
    supervisor_pid: int,
) -> int:
    """A forked worker: build the app and serve it on its ``sockets``; the exit code."""
    from sqlalchemy.exc import SQLAlchemyError

    from server.app import create_app

    try:
        app = create_app(settings, experiments)
    except SQLAlchemyError as error:
        _log(f"a worker could not start: the database refused: {_first_line(error)}")
        return STARTUP_FAILURE
    quiet_garbage_collector()
    server = WorkerServer(uvicorn_config(app, settings, host, port, log_level), supervisor_pid)
    with contextlib.suppress(KeyboardInterrupt):
        server.run(sockets=sockets)
    return 0 if server.started else STARTUP_FAILURE


class WorkerServer(uvicorn.Server):
    """uvicorn's server, stopping gracefully when its supervisor is gone (killed with SIGKILL,
    the supervisor could not stop its workers, which would go on holding the port)."""

    def __init__(self, config: uvicorn.Config, supervisor_pid: int) -> None:
        super().__init__(config)
        self.supervisor_pid = supervisor_pid

    async def on_tick(self, counter: int) -> bool:
        if os.getppid() != self.supervisor_pid:
            self.should_exit = True
        return await super().on_tick(counter)


@dataclass
class _Slot:
    """One worker's place: its listening sockets, its process (None while it waits to be
    forked again)."""

    sockets: list[socket.socket]
    pid: int | None = None
    started: float = 0.0
    #: When to fork it again (monotonic), after it ended.
    restart_at: float | None = None
    #: How many times in a row it ended soon after its start.
    quick_deaths: int = 0


class Supervisor:
    """Forks one worker per group of listening sockets, forks a dead one again, stops them
    all on a signal."""

    def __init__(
        self,
        groups: list[list[socket.socket]],
        run_worker: Callable[[list[socket.socket]], int],
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.slots = [_Slot(group) for group in groups]
        self.run_worker = run_worker
        self.clock = clock
        self._mask: set[int | signal.Signals] = set()

    def run(self) -> int:
        """Supervise until a stop signal; 0 once every worker has stopped."""
        watched = {*STOP_SIGNALS, signal.SIGCHLD}
        # SIGCHLD must not be ignored (a parent that ignores it never sees its children end).
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        # Blocked, the signals wait for ``sigtimedwait``: nothing interrupts a fork halfway.
        self._mask = signal.pthread_sigmask(signal.SIG_BLOCK, watched)
        try:
            for slot in self.slots:
                self._fork(slot)
            while True:
                info = signal.sigtimedwait(watched, self._next_wait())
                if info is not None and info.si_signo in STOP_SIGNALS:
                    break
                self._reap()
                self._restart_due()
            self._stop(watched)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, self._mask)
        return 0

    def worker_pids(self) -> list[int]:
        return [slot.pid for slot in self.slots if slot.pid is not None]

    def _next_wait(self) -> float:
        """Seconds until the next restart is due (at most 1: a lost SIGCHLD is caught up)."""
        due = [s.restart_at for s in self.slots if s.restart_at is not None]
        return max(0.0, min([1.0, *(at - self.clock() for at in due)]))

    def _fork(self, slot: _Slot) -> None:
        threads = [t.name for t in threading.enumerate() if t is not threading.main_thread()]
        if threads:
            _log(f"forking a worker while threads run ({', '.join(threads)}): they are not copied")
        pid = os.fork()
        if pid == 0:
            self._child(slot)
        slot.pid, slot.started, slot.restart_at = pid, self.clock(), None

    def _child(self, slot: _Slot) -> None:
        """In the forked worker: its sockets only, signals as uvicorn expects them; never
        returns."""
        code = 1
        try:
            signal.pthread_sigmask(signal.SIG_SETMASK, self._mask)
            for other in self.slots:
                if other is not slot:
                    for sock in other.sockets:
                        sock.close()
            code = self.run_worker(slot.sockets)
        except KeyboardInterrupt:
            code = 0
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
        except BaseException:
            traceback.print_exc()
        finally:
            with contextlib.suppress(Exception):
                sys.stdout.flush()
                sys.stderr.flush()
            # Never the supervisor's exit path (atexit handlers, its sockets' finalizers).
            os._exit(code)

    def _reap(self) -> None:
        """Note every worker that has ended, and when to fork it again."""
        for index, slot in enumerate(self.slots):
            if slot.pid is None:
                continue
            try:
                pid, status = os.waitpid(slot.pid, os.WNOHANG)
            except ChildProcessError:
                pid, status = slot.pid, 0
            if pid == 0:
                continue
            lived = self.clock() - slot.started
            slot.quick_deaths = slot.quick_deaths + 1 if lived < MIN_UPTIME_S else 0
            pause = (
                0.0
                if slot.quick_deaths == 0
                else min(MAX_RESTART_PAUSE_S, FIRST_RESTART_PAUSE_S * 2 ** (slot.quick_deaths - 1))
            )
            _log(
                f"worker {index + 1} (pid {slot.pid}) {_ending(status)} after {lived:.1f} s; "
                f"starting another in {pause:g} s"
            )
            slot.pid, slot.restart_at = None, self.clock() + pause

    def _restart_due(self) -> None:
        now = self.clock()
        for slot in self.slots:
            if slot.pid is None and slot.restart_at is not None and slot.restart_at <= now:
                self._fork(slot)

    def _stop(self, watched: Iterable[signal.Signals]) -> None:
        """SIGTERM to every worker (uvicorn's graceful shutdown); a second stop signal, SIGINT
        (uvicorn then stops at once); SIGKILL to any still running after ``STOP_TIMEOUT_S``."""
        self._signal_all(signal.SIGTERM)
        deadline = self.clock() + STOP_TIMEOUT_S
        while self.worker_pids() and (left := deadline - self.clock()) > 0:
            info = signal.sigtimedwait(set(watched), min(left, 0.5))
            if info is not None and info.si_signo in STOP_SIGNALS:
                self._signal_all(signal.SIGINT)
            self._collect()
        if self.worker_pids():
            _log(f"workers {self.worker_pids()} did not stop in {STOP_TIMEOUT_S:g} s: killed")
            self._signal_all(signal.SIGKILL)
            for pid in self.worker_pids():
                with contextlib.suppress(ChildProcessError):
                    os.waitpid(pid, 0)

    def _collect(self) -> None:
        """Forget every worker that has ended (while stopping: none is forked again)."""
        for slot in self.slots:
            if slot.pid is None:
                continue
            try:
                pid, _status = os.waitpid(slot.pid, os.WNOHANG)
            except ChildProcessError:
                pid = slot.pid
            if pid != 0:
                slot.pid = None

    def _signal_all(self, number: signal.Signals) -> None:
        for pid in self.worker_pids():
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, number)


def _ending(status: int) -> str:
    """How a process with wait status ``status`` ended, in words."""
    code = os.waitstatus_to_exitcode(status)
    if code < 0:
        return f"was killed by {signal.Signals(-code).name}"
    return f"exited with code {code}"


def _first_line(error: BaseException) -> str:
    """``error``'s message without SQLAlchemy's "Background on this error" line."""
    return str(error).splitlines()[0] if str(error) else type(error).__name__


def _log(message: str) -> None:
    print(f"remotehri: {message}", file=sys.stderr, flush=True)
