"""``remotehri serve --workers N``: real supervisor and worker processes on PostgreSQL.

Which worker a connection landed on is read from ``/proc``: the worker that holds the server
side of the connection's socket. The kernel picks a worker per connection (a hash of its
ports), so a test that needs a given worker opens connections until one lands there.
"""

from __future__ import annotations

import asyncio
import contextlib
import http.client
import json
import os
import select
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import psycopg
import pytest
from websockets.exceptions import ConnectionClosed

from server.cli import main
from server.workers import ACCEPTING_SOCKETS_PER_WORKER, listening_sockets
from tests.server.services.live.live_fixtures import (
    LiveClient,
    wait_for_steps,
    write_point_robot_experiment,
)
from tests.support import (
    REPO,
    Participant,
    ServerProcess,
    csv_rows,
    exported_files,
    free_port,
    new_postgres_database,
    running_server,
    sqlite_url,
)

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

SLUG = "live"


# -- which process serves a connection --------------------------------------------------------


def children(pid: int) -> set[int]:
    """The live (not zombie) child processes of ``pid``."""
    found = set()
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            stat = Path(f"/proc/{entry}/stat").read_text()
        except OSError:
            continue
        state, parent = stat.rsplit(")", 1)[1].split()[:2]
        if int(parent) == pid and state != "Z":
            found.add(int(entry))
    return found


def wait_for_workers(
    server: ServerProcess, count: int, gone: Iterable[int] = (), timeout: float = 30.0
) -> list[int]:
    """The supervisor's ``count`` workers, once it has exactly so many and none of ``gone``."""
    assert server.process is not None
    excluded = set(gone)
    deadline = time.monotonic() + timeout
    while True:
        workers = children(server.process.pid)
        if len(workers) == count and not workers & excluded:
            return sorted(workers)
        assert time.monotonic() < deadline, f"workers {workers}, wanted {count} new ones"
        server.process.wait(0.02)


def _tcp_sockets() -> Iterator[tuple[int, int, str, int]]:
    """(local port, remote port, state, inode) of every TCP socket of the machine."""
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as lines:
            next(lines)
            for line in lines:
                fields = line.split()
                local, remote = (int(f.rsplit(":", 1)[1], 16) for f in fields[1:3])
                yield local, remote, fields[3], int(fields[9])


def _server_inodes(server_port: int, client_port: int) -> set[int]:
    """The inodes of the server side of the loopback TCP connection from ``client_port``."""
    return {
        inode
        for local, remote, _state, inode in _tcp_sockets()
        if inode and local == server_port and remote == client_port
    }


def _listening_inodes(port: int) -> set[int]:
    """The inodes of the sockets listening on ``port`` (TCP state 0A)."""
    return {
        inode for local, _remote, state, inode in _tcp_sockets() if state == "0A" and local == port
    }


def _held(pid: int, inodes: set[int]) -> set[int]:
    """Which of the socket ``inodes`` process ``pid`` has open."""
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return set()
    held = set()
    for fd in fds:
        with contextlib.suppress(OSError):  # closed meanwhile
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
            if link.startswith("socket:[") and int(link[8:-1]) in inodes:
                held.add(int(link[8:-1]))
    return held


def _holds(pid: int, inodes: set[int]) -> bool:
    return bool(_held(pid, inodes))


def worker_of(sock: socket.socket, server_port: int, workers: Iterable[int]) -> int:
    """The worker that accepted the connection ``sock`` is the client side of (waiting until
    one has: a new connection waits in the listening socket's queue for a moment)."""
    client_port = sock.getsockname()[1]
    deadline = time.monotonic() + 10.0
    while True:
        inodes = _server_inodes(server_port, client_port)
        for pid in workers:
            if inodes and _holds(pid, inodes):
                return pid
        assert time.monotonic() < deadline, f"no worker of {sorted(workers)} took the connection"
        select.select([], [], [], 0.005)  # the worker's loop has yet to accept it


def connection_to(server: ServerProcess, worker: int, workers: list[int]) -> socket.socket:
    """A connection that the kernel gave to ``worker``."""
    for _ in range(200):
        sock = socket.create_connection(("127.0.0.1", server.port), timeout=10)
        if worker_of(sock, server.port, workers) == worker:
            return sock
        sock.close()
    raise AssertionError(f"200 connections and none reached worker {worker}")


def request_on(
    server: ServerProcess,
    worker: int,
    workers: list[int],
    method: str,
    path: str,
    body: Any = None,
    token: str | None = None,
) -> tuple[int, Any]:
    """``method path`` over a new connection to ``worker``: the status and the JSON answer."""
    connection = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    connection.sock = connection_to(server, worker, workers)
    headers = {"Content-Type": "application/json"}
    if token:
        headers["Authorization"] = f"Bearer {token}"
    try:
        connection.request(
            method, path, body=None if body is None else json.dumps(body), headers=headers
        )
        reply = connection.getresponse()
        return reply.status, json.loads(reply.read())
    finally:
        connection.close()


def live_on(
    server: ServerProcess, participant: Participant, workers: list[int], avoid: int
) -> LiveClient:
    """The live trial's websocket, reconnected until it is served by another worker than
    ``avoid`` (a connection that landed there is closed before its hello takes the trial)."""
    for _ in range(200):
        client = LiveClient(server.url, participant, 1)
        if worker_of(client.ws.socket, server.port, workers) != avoid:
            return client
        client.close()
    raise AssertionError(f"200 websockets and all on worker {avoid}")


@contextmanager
def two_workers(tmp_path: Path, **env: str) -> Iterator[tuple[ServerProcess, str]]:
    """A lock-step ``--workers 2`` server of the point-robot experiment on a new PostgreSQL
    database; the server and the database's URL."""
    path = write_point_robot_experiment(tmp_path, SLUG)
    database = new_postgres_database()
    with running_server(
        [path], database, clock="lockstep", env={"REMOTEHRI_WORKERS": "2", **env}
    ) as server:
        yield server, database


def _started(server: ServerProcess, status: int, answer: Any) -> Participant:
    assert status == 200, answer
    participant = Participant(server.url, SLUG)
    participant.session_id, participant.token = answer["session_id"], answer["token"]
    return participant


# -- the tests ---------------------------------------------------------------------------------


@pytest.mark.postgres
def test_two_workers_serve_one_session_and_its_live_trial_whichever_they_land_on(
    tmp_path: Path,
) -> None:
    with two_workers(tmp_path) as (server, _database):
        a, b = workers = wait_for_workers(server, 2)
        # The session starts on one worker; its state and its results come from the other.
        start = request_on(server, a, workers, "POST", f"/api/experiments/{SLUG}/sessions", {})
        p = _started(server, *start)
        sessions = f"/api/sessions/{p.session_id}"
        status, state = request_on(server, b, workers, "GET", sessions, token=p.token)
        assert status == 200 and state["trial"]["trial_index"] == 0
        answer = {"trial_index": 0, "trial_id": state["trial"]["trial_id"], "response": {}}
        status, after = request_on(
            server, b, workers, "POST", sessions + "/results", answer, p.token
        )
        assert status == 200 and after["trial"]["trial_index"] == 1 and after["trial"]["active"]
        # The same answer again, on the first worker: stored once, the state as it is.
        status, again = request_on(
            server, a, workers, "POST", sessions + "/results", answer, p.token
        )
        assert status == 200 and again["trial_index"] == 1

        # The live trial's websocket reconnects until it has been on both workers; each
        # reconnect resumes where the stored steps end.
        seen: list[int] = []
        tick = 0
        for _ in range(60):
            client = LiveClient(server.url, p, 1)
            seen.append(worker_of(client.ws.socket, server.port, workers))
            welcome = client.hello()
            assert welcome["type"] == "welcome", welcome
            assert (welcome["tick"], welcome["resumed"]) == (tick, tick > 0)
            tick = client.step(10)["tick"]
            client.close()
            wait_for_steps(server.url, SLUG, p.session_id, tick)
            if set(seen) == set(workers) and len(seen) >= 3:
                break
        assert set(seen) == set(workers), seen

        # A second window on the other worker takes the trial over: the first one's next
        # flush finds the newer generation, and it is told it was replaced.
        first = LiveClient(server.url, p, 1)
        on = worker_of(first.ws.socket, server.port, workers)
        assert first.hello()["tick"] == tick
        first.step(5)
        second = live_on(server, p, workers, avoid=on)
        welcome = second.hello()
        # Where the stored steps end: some of the first window's last ticks may be written.
        assert tick <= welcome["tick"] <= tick + 5 and welcome["resumed"], welcome
        refused = _step_until_error(first)
        assert refused["code"] == "replaced", refused
        with pytest.raises(ConnectionClosed) as closed:
            first.recv()
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4409

        done = second.drive(["d"], 3.0)
        assert done["type"] == "done" and done["success"], done
        assert done["state"]["status"] == "completed"
        files = exported_files(server.url, SLUG)
        assert server.process is not None
        # No worker ended, e.g. on a registration that raced another worker's.
        assert "starting another" not in server.process.output(), server.process.output()
    ticks = [int(row["tick"]) for row in csv_rows(files["steps.csv"])]
    assert ticks == list(range(1, len(ticks) + 1)) and len(ticks) > tick  # each once
    trials = csv_rows(files["trials.csv"])
    assert sorted(int(row["trial_index"]) for row in trials) == [0, 1]


@pytest.mark.postgres
def test_a_killed_worker_is_replaced_and_sigterm_stops_every_worker(tmp_path: Path) -> None:
    with two_workers(tmp_path) as (server, database):
        assert server.process is not None
        workers = wait_for_workers(server, 2)
        p = Participant(server.url, SLUG)
        p.start()
        p.post(p.state()["trial"], {})
        client = LiveClient(server.url, p, 1)
        victim = worker_of(client.ws.socket, server.port, workers)
        client.hello()
        client.step(60)
        wait_for_steps(server.url, SLUG, p.session_id, 60)

        # SIGKILL: the worker's connections drop, a new worker takes its socket, and the
        # participant's reconnect (on whichever worker) resumes from the stored ticks.
        os.kill(victim, signal.SIGKILL)
        client.close()
        before, workers = workers, wait_for_workers(server, 2, gone=[victim])
        (replacement,) = set(workers) - set(before)
        status, health = request_on(server, replacement, workers, "GET", "/api/health")
        assert status == 200 and health["status"] == "ok"
        resumed = LiveClient(server.url, p, 1)
        welcome = resumed.hello()
        assert (welcome["tick"], welcome["resumed"]) == (60, True)
        last = resumed.step(10)["tick"]

        # SIGTERM to the supervisor, with the live trial open: every worker shuts down
        # gracefully (the trial stores its last ticks), then the supervisor ends.
        pidfds = [os.pidfd_open(pid) for pid in workers]
        server.process.signal(signal.SIGTERM)
        with pytest.raises(ConnectionClosed):
            resumed.until("never", timeout=15)
        assert server.process.wait(15), "the supervisor did not stop"
        for pidfd in pidfds:
            assert select.select([pidfd], [], [], 0)[0], "a worker outlived its supervisor"
            os.close(pidfd)
        log = server.process.output()
        assert "Traceback" not in log, log
        assert f"pid {victim}) was killed by SIGKILL" in log, log
    with psycopg.connect(database) as db:
        row = db.execute("SELECT count(*), count(DISTINCT tick), max(tick) FROM trial_steps")
        assert row.fetchone() == (last, last, last)


@pytest.mark.postgres
def test_each_worker_accepts_on_several_sockets_of_its_own(tmp_path: Path) -> None:
    """A busy uvloop process accepts one new connection per listening socket and loop turn:
    each worker listens on several (``ACCEPTING_SOCKETS_PER_WORKER``), none shared."""
    with two_workers(tmp_path) as (server, _database):
        workers = wait_for_workers(server, 2)
        inodes = _listening_inodes(server.port)
        held = [_held(pid, inodes) for pid in workers]
        assert [len(own) for own in held] == [ACCEPTING_SOCKETS_PER_WORKER] * 2
        assert not held[0] & held[1]
        assert len(inodes) == 2 * ACCEPTING_SOCKETS_PER_WORKER


@pytest.mark.postgres
def test_per_address_limits_are_shared_out_among_the_workers(tmp_path: Path) -> None:
    """Before: each worker allowed the whole burst, so two allowed twice what was set."""
    settings = {"REMOTEHRI_SESSION_START_BURST": "4", "REMOTEHRI_SESSION_STARTS_PER_MINUTE": "0.01"}
    with two_workers(tmp_path, **settings) as (server, _database):
        workers = wait_for_workers(server, 2)
        statuses = [
            request_on(server, worker, workers, "POST", f"/api/experiments/{SLUG}/sessions", {})[0]
            for worker in workers
            for _ in range(3)
        ]
    # Two starts on each worker, four in all, as the burst says; the third on each is refused.
    assert statuses == [200, 200, 429, 200, 200, 429]


def test_several_workers_on_sqlite_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    path = write_point_robot_experiment(tmp_path, SLUG)
    database = sqlite_url(tmp_path)
    assert main(["serve", str(path), "--database", database, "--workers", "2"]) == 2
    refused = capsys.readouterr().err
    assert "--workers 2" in refused and "PostgreSQL" in refused, refused
    monkeypatch.setenv("REMOTEHRI_WORKERS", "3")
    assert main(["serve", str(path), "--database", database]) == 2
    assert "--workers 3 (REMOTEHRI_WORKERS) needs PostgreSQL" in capsys.readouterr().err
    assert not Path(database.removeprefix("sqlite:///")).exists()  # nothing was opened
    assert main(["serve", str(path), "--database", database, "--workers", "0"]) == 2
    assert "Not serving: workers: " in capsys.readouterr().err


def test_workers_never_share_a_port_with_another_server(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Sockets with SO_REUSEPORT would share the port with another server's: a second
    ``--workers`` server on it is refused before it touches the database."""
    path = write_point_robot_experiment(tmp_path, SLUG)
    port = free_port()
    taken = listening_sockets("127.0.0.1", port, 2)
    unreachable = "postgresql://nobody@127.0.0.1:1/never-contacted"
    try:
        argv = ["serve", str(path), "--database", unreachable, "--workers", "2"]
        assert main([*argv, "--port", str(port)]) == 3
    finally:
        for sock in taken:
            sock.close()
    assert f"cannot listen on 127.0.0.1:{port}: address already in use" in capsys.readouterr().err


CRASHING_WORKERS = """
import socket, sys
from server.workers import Supervisor

with socket.socket() as sock:
    sys.exit(Supervisor([[sock]], lambda _sockets: 1).run())
"""


def test_a_worker_that_keeps_failing_at_start_is_retried_ever_more_slowly() -> None:
    supervisor = subprocess.Popen(
        [sys.executable, "-c", CRASHING_WORKERS], cwd=REPO, stderr=subprocess.PIPE, text=True
    )
    assert supervisor.stderr is not None
    try:
        pauses = []
        for line in supervisor.stderr:
            assert "exited with code 1" in line, line
            pauses.append(line.rsplit("starting another in ", 1)[1].strip())
            if len(pauses) == 4:
                break
        assert pauses == ["0.1 s", "0.2 s", "0.4 s", "0.8 s"]
        supervisor.send_signal(signal.SIGTERM)
        assert supervisor.wait(10) == 0
    finally:
        supervisor.kill()
        supervisor.wait()


# -- helpers -----------------------------------------------------------------------------------


def _step_until_error(client: LiveClient, timeout: float = 10.0) -> dict[str, Any]:
    """Grant ticks one at a time until the server answers with an error (a replaced window
    hears it when its steps next go to the database); the error."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        message = client.step(1)
        with contextlib.suppress(TimeoutError):
            if message["type"] != "error":
                message = client.recv(timeout=0.05)  # waits for the answer, not a fixed time
        if message["type"] == "error":
            return message
        assert message["type"] == "snapshot", message
    raise AssertionError(f"no error in {timeout} s (last: {client.last})")


def test_the_workers_connections_send_without_waiting_for_acks() -> None:
    """asyncio sets TCP_NODELAY on the connections of a socket that says it is TCP: without
    it every answer (headers, then body) waited 40 ms for the client's delayed ACK."""
    (listener,) = listening_sockets("127.0.0.1", 0, 1)

    async def accepted_nodelay() -> int:
        accepted: asyncio.Future[int] = asyncio.get_running_loop().create_future()

        class Probe(asyncio.Protocol):
            def connection_made(self, transport: asyncio.BaseTransport) -> None:
                sock = transport.get_extra_info("socket")
                accepted.set_result(sock.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY))
                transport.close()

        server = await asyncio.get_running_loop().create_server(Probe, sock=listener)
        _reader, writer = await asyncio.open_connection("127.0.0.1", listener.getsockname()[1])
        try:
            return await asyncio.wait_for(accepted, 10)
        finally:
            writer.close()
            server.close()

    assert asyncio.run(accepted_nodelay()) == 1
