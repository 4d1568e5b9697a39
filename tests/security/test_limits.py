"""Nothing one client sends may take what others need (issue 11): huge websocket frames,
bodies that never end or never come, half-open connections, connection floods, session-start
floods, admin-token guessing, NUL bytes in URLs and non-ASCII tokens. Every refusal is a 4xx
or 503 in the documented error shape, against a real server process on loopback."""

from __future__ import annotations

import base64
import json
import os
import select
import socket
import struct
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest

from server.services.rate_limit import AddressLimiter, Rate, address_key
from tests.support import ADMIN_HEADERS, DEMO, REPO, ServerProcess, running_server

SLUG = "demo"
#: Limits small enough to cross in a test, on a server the tests of this module share. Each
#: test that counts requests per address sends from a loopback address of its own.
LIMITS = {
    "REMOTEHRI_SESSION_START_BURST": "3",
    "REMOTEHRI_SESSION_STARTS_PER_MINUTE": "1",
    "REMOTEHRI_ADMIN_FAILURE_BURST": "3",
    "REMOTEHRI_ADMIN_FAILURES_PER_MINUTE": "1",
    "REMOTEHRI_HEADER_TIMEOUT_S": "1",
    "REMOTEHRI_BODY_TIMEOUT_S": "1",
}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    database = tmp_path_factory.mktemp("limits") / "db.sqlite3"
    with running_server([DEMO], f"sqlite:///{database}", env=LIMITS) as running:
        yield running


def _http(server: ServerProcess, source: str = "127.0.0.1") -> httpx.Client:
    """A client whose connections come from loopback address ``source``."""
    transport = httpx.HTTPTransport(local_address=source)
    return httpx.Client(base_url=server.url, transport=transport, timeout=10)


def _connect(server: ServerProcess, source: str = "127.0.0.1") -> socket.socket:
    conn = socket.create_connection(
        ("127.0.0.1", server.port), timeout=10, source_address=(source, 0)
    )
    return conn


def _read_until_closed(conn: socket.socket, timeout: float) -> bytes:
    """Everything the server sends until it closes the connection; fails after ``timeout``."""
    deadline = time.monotonic() + timeout
    data = b""
    while True:
        left = deadline - time.monotonic()
        assert left > 0, f"the server held the connection for {timeout} s; it sent {data[:200]!r}"
        if select.select([conn], [], [], left)[0]:
            try:
                chunk = conn.recv(65536)
            except ConnectionResetError:
                return data
            if not chunk:
                return data
            data += chunk


def _response(raw: bytes) -> tuple[int, dict[str, str], dict[str, Any]]:
    """Status, headers and JSON body of one raw HTTP/1.1 response."""
    head, _, body = raw.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    headers = dict(line.split(": ", 1) for line in lines[1:])
    lowered = {k.lower(): v for k, v in headers.items()}
    return int(lines[0].split()[1]), lowered, json.loads(body)


def _refused(status: int, body: dict[str, Any], expected: int) -> dict[str, Any]:
    assert status == expected, body
    detail: dict[str, Any] = body["detail"]
    assert set(detail) == {"code", "message", "errors"}, detail
    return detail


# -- websocket frames ------------------------------------------------------------------------


def _websocket(server: ServerProcess) -> socket.socket:
    """A websocket to a live-trial URL, handshake done, nothing sent (unauthenticated)."""
    conn = _connect(server)
    key = base64.b64encode(os.urandom(16)).decode()
    conn.sendall(
        (
            f"GET /ws/sessions/nobody/trials/0 HTTP/1.1\r\nHost: 127.0.0.1\r\n"
            f"Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
            "Sec-WebSocket-Version: 13\r\n\r\n"
        ).encode()
    )
    head = b""
    while b"\r\n\r\n" not in head:
        head += conn.recv(4096)
    assert head.startswith(b"HTTP/1.1 101"), head
    return conn


def test_an_oversized_websocket_frame_is_refused_from_its_header(server: ServerProcess) -> None:
    """A frame announcing 16 MiB closes the socket with 1009 and a reason at once: its payload is
    never waited for, let alone held (before: the server read up to 16 MiB per socket)."""
    conn = _websocket(server)
    started = time.monotonic()
    header = struct.pack("!BBQ", 0x81, 0x80 | 127, 16 * 1024 * 1024) + os.urandom(4)
    conn.sendall(header + b"x" * 1024)  # a trickle of the payload, then nothing
    frames = _read_until_closed(conn, timeout=4.0)  # the hello timeout is 5 s
    assert time.monotonic() - started < 4.0
    assert frames[0] == 0x88, frames  # a close frame
    length = frames[1] & 0x7F
    code = struct.unpack("!H", frames[2:4])[0]
    reason = frames[4 : 2 + length].decode()
    assert code == 1009, (code, reason)
    assert "65536" in reason, reason


def test_a_message_at_the_protocol_limit_still_passes(server: ServerProcess) -> None:
    from websockets.sync.client import connect

    with connect(
        server.url.replace("http://", "ws://") + "/ws/sessions/nobody/trials/0", max_size=None
    ) as ws:
        ws.send('{"v": 1, "type": "hello", "token": "' + "t" * 150 + '"}' + " " * 60_000)
        answer = json.loads(ws.recv(timeout=5))
    assert answer["type"] == "error" and answer["code"] == "unauthorized"


# -- request bodies --------------------------------------------------------------------------


def _post_chunked(conn: socket.socket, path: str, total: int) -> int:
    """Send a chunked POST of ``total`` bytes, stopping when the server answers or closes;
    how many body bytes were sent."""
    conn.sendall(
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        "Transfer-Encoding: chunked\r\n\r\n".encode()
    )
    chunk = b"[" * 65536
    sent = 0
    while sent < total:
        if select.select([conn], [], [], 0)[0]:
            break  # the answer (or the close) is there
        try:
            conn.sendall(b"%x\r\n" % len(chunk) + chunk + b"\r\n")
        except (BrokenPipeError, ConnectionResetError):
            break
        sent += len(chunk)
    return sent


def test_a_chunked_body_past_the_limit_is_refused_as_it_arrives(server: ServerProcess) -> None:
    """Before: only Content-Length was checked, so a chunked 200 MB body was read whole."""
    conn = _connect(server, "127.0.0.11")
    sent = _post_chunked(conn, f"/api/experiments/{SLUG}/sessions", 200 * 1024 * 1024)
    status, headers, body = _response(_read_until_closed(conn, timeout=10))
    detail = _refused(status, body, 413)
    assert detail["errors"][0]["path"] == "body"
    assert headers.get("connection") == "close"
    assert sent < 32 * 1024 * 1024, sent  # a little past the 1 MiB limit, in socket buffers


def _rss_mb(server: ServerProcess) -> float:
    assert server.process is not None
    status = Path(f"/proc/{server.process.pid}/status").read_text()
    return (
        int(next(line for line in status.splitlines() if line.startswith("VmRSS:")).split()[1])
        / 1024
    )


def test_the_buffered_part_of_a_refused_body_is_freed_at_once(tmp_path: Path) -> None:
    """Before: what the app had buffered of each refused body (up to the limit) stayed behind
    in a reference cycle until the collector next ran: 32 MiB a request, piling up (316 MB
    after 10)."""
    env = {"REMOTEHRI_MAX_BODY_BYTES": str(32 * 1024 * 1024)}
    with running_server([DEMO], f"sqlite:///{tmp_path / 'db.sqlite3'}", env=env) as server:
        before = _rss_mb(server)
        for _ in range(10):
            conn = _connect(server, "127.0.0.14")
            _post_chunked(conn, f"/api/experiments/{SLUG}/sessions", 64 * 1024 * 1024)
            status, _, body = _response(_read_until_closed(conn, timeout=10))
            _refused(status, body, 413)
        grown = _rss_mb(server) - before
    assert grown < 100, f"the server grew by {grown:.0f} MB"


def test_a_declared_body_past_the_limit_is_refused_before_it_is_sent(
    server: ServerProcess,
) -> None:
    conn = _connect(server, "127.0.0.11")
    conn.sendall(
        f"POST /api/experiments/{SLUG}/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\n"
        f"Content-Type: application/json\r\nContent-Length: {200 * 1024 * 1024}\r\n\r\n".encode()
    )
    status, _, body = _response(_read_until_closed(conn, timeout=10))
    # The default limit (before: 32 MiB, which FastAPI parsed on the event loop for seconds).
    assert "larger than 1048576 bytes" in _refused(status, body, 413)["message"]


def test_a_body_that_stops_arriving_gets_a_408(server: ServerProcess) -> None:
    conn = _connect(server, "127.0.0.12")
    conn.sendall(
        f"POST /api/experiments/{SLUG}/sessions HTTP/1.1\r\nHost: 127.0.0.1\r\n"
        "Content-Type: application/json\r\nContent-Length: 100\r\n\r\n{".encode()
    )
    status, _, body = _response(_read_until_closed(conn, timeout=5))
    assert "within 1 s" in _refused(status, body, 408)["message"]


def test_bodies_under_the_limit_are_served(server: ServerProcess) -> None:
    with _http(server, "127.0.0.13") as http:
        chunks = (part for part in (b'{"url_params": ', b'{"x": "' + b"y" * 500_000 + b'"}}'))
        reply = http.post(
            f"/api/experiments/{SLUG}/sessions",
            content=chunks,
            headers={"content-type": "application/json"},
        )
    assert reply.status_code == 200, reply.text[:300]


# -- half-open connections -------------------------------------------------------------------


def test_a_connection_that_sends_nothing_is_closed(server: ServerProcess) -> None:
    conn = _connect(server)
    assert _read_until_closed(conn, timeout=5) == b""


def test_headers_that_never_end_get_a_408(server: ServerProcess) -> None:
    """Before: a partial request held its connection for as long as the client liked."""
    conn = _connect(server)
    conn.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")
    status, _, body = _response(_read_until_closed(conn, timeout=5))
    assert "within 1 s" in _refused(status, body, 408)["message"]


def test_a_kept_alive_connection_has_the_same_deadline_for_its_next_request(
    server: ServerProcess,
) -> None:
    conn = _connect(server)
    conn.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
    first = b""
    while b'"ok"' not in first:
        first += conn.recv(4096)
    conn.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
    status, _, body = _response(_read_until_closed(conn, timeout=5))
    _refused(status, body, 408)


def test_endless_headers_get_a_431(server: ServerProcess) -> None:
    conn = _connect(server)
    conn.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
    try:
        for i in range(200):
            conn.sendall(f"X-Filler-{i}: {'a' * 1000}\r\n".encode())
    except (BrokenPipeError, ConnectionResetError):
        pass
    status, _, body = _response(_read_until_closed(conn, timeout=5))
    assert "larger than 65536 bytes" in _refused(status, body, 431)["message"]


def test_connections_beyond_the_limit_get_a_503_at_once(tmp_path: Path) -> None:
    """Before: every connection was accepted and held, until the file descriptors ran out."""
    env = {"REMOTEHRI_MAX_CONNECTIONS": "16"}
    with running_server([DEMO], f"sqlite:///{tmp_path / 'db.sqlite3'}", env=env) as server:
        # The server listens on several sockets, which it accepts from in no set order: one
        # of the 17, not necessarily the last, is the one beyond the limit.
        opened = [_connect(server) for _ in range(17)]
        ready, _, _ = select.select(opened, [], [], 5)
        assert len(ready) == 1, f"{len(ready)} of 17 connections were answered at once"
        status, _, body = _response(_read_until_closed(ready[0], timeout=5))
        assert _refused(status, body, 503)["code"] == "overloaded"
        assert not select.select([c for c in opened if c is not ready[0]], [], [], 0.2)[0]
        for conn in opened:
            conn.close()
        deadline = time.monotonic() + 10
        while True:  # the server notices the closes as it reads them
            reply = httpx.get(f"{server.url}/api/health", timeout=5)
            if reply.status_code == 200:
                break
            assert time.monotonic() < deadline, reply.text


def test_new_connections_are_limited_per_address_but_not_a_trusted_proxys(
    tmp_path: Path,
) -> None:
    """Before: one address could open connections as fast as it liked (each a websocket
    handshake, a half-open connection or a body to refuse, all on the loop of every trial)."""
    env = {"REMOTEHRI_CONNECTION_BURST": "5", "REMOTEHRI_CONNECTIONS_PER_SECOND": "0.01"}
    with running_server([DEMO], f"sqlite:///{tmp_path / 'db.sqlite3'}", env=env) as server:
        for _ in range(5):
            with _http(server, "127.0.0.51") as http:
                assert http.get("/api/health").status_code == 200
        refused = _connect(server, "127.0.0.51")
        status, headers, body = _response(_read_until_closed(refused, timeout=5))
        assert _refused(status, body, 429)["code"] == "rate_limited"
        assert int(headers["retry-after"]) > 60
        with _http(server, "127.0.0.52") as other:  # another address has its own
            assert other.get("/api/health").status_code == 200
        for _ in range(10):  # 127.0.0.1 is the trusted proxy by default: never counted
            with _http(server, "127.0.0.1") as proxy:
                assert proxy.get("/api/health").status_code == 200


def test_the_soft_file_limit_is_raised_to_the_hard_one() -> None:
    code = (
        "import resource\n"
        "soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)\n"
        "resource.setrlimit(resource.RLIMIT_NOFILE, (min(256, hard), hard))\n"
        "from server.connection_limits import connection_limit, raise_file_limit\n"
        "print(raise_file_limit() == hard, connection_limit(4096, 256))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["True", "128"]


# -- rate limits -----------------------------------------------------------------------------


def test_session_starts_are_limited_per_address(server: ServerProcess) -> None:
    """Before: 3000 starts from one address in a minute were 3000 sessions."""
    with _http(server, "127.0.0.21") as http:
        for _ in range(3):
            assert http.post(f"/api/experiments/{SLUG}/sessions", json={}).status_code == 200
        refused = http.post(f"/api/experiments/{SLUG}/sessions", json={})
        detail = _refused(refused.status_code, refused.json(), 429)
        assert detail["code"] == "rate_limited"
        assert 1 <= int(refused.headers["retry-after"]) <= 60
        legacy = http.get("/startExperiment")  # RemoteHRI's start shares the bucket
        _refused(legacy.status_code, legacy.json(), 429)
        assert http.get("/api/experiments").status_code == 200  # other routes are not limited
    with _http(server, "127.0.0.22") as other:
        assert other.post(f"/api/experiments/{SLUG}/sessions", json={}).status_code == 200
        assert other.get("/startExperiment").status_code == 200


def test_a_forwarded_address_is_believed_only_from_a_trusted_proxy(
    server: ServerProcess,
) -> None:
    with _http(server, "127.0.0.23") as untrusted:
        for _ in range(3):
            spoofed = {"x-forwarded-for": f"10.0.0.{_}"}
            assert (
                untrusted.post(
                    f"/api/experiments/{SLUG}/sessions", json={}, headers=spoofed
                ).status_code
                == 200
            )
        reply = untrusted.post(
            f"/api/experiments/{SLUG}/sessions", json={}, headers={"x-forwarded-for": "10.0.1.1"}
        )
        assert reply.status_code == 429  # the header did not make it a new address
    with _http(server, "127.0.0.1") as proxy:  # the default trusted proxy
        reply = proxy.post(
            f"/api/experiments/{SLUG}/sessions", json={}, headers={"x-forwarded-for": "10.0.2.1"}
        )
        assert reply.status_code == 200


def test_wrong_admin_tokens_are_limited_per_address(server: ServerProcess) -> None:
    route = f"/api/admin/experiments/{SLUG}/sessions"
    wrong = {"Authorization": "Bearer not-the-admin-token-at-all"}
    with _http(server, "127.0.0.31") as http:
        for _ in range(5):
            assert http.get(route).status_code == 401  # no token at all is no guess
        for _ in range(3):
            assert http.get(route, headers=wrong).status_code == 401
        refused = http.get(route, headers=ADMIN_HEADERS)  # even the right one, for a while
        _refused(refused.status_code, refused.json(), 429)
        assert int(refused.headers["retry-after"]) >= 1
    with _http(server, "127.0.0.32") as other:
        assert other.get(route, headers=ADMIN_HEADERS).status_code == 200


def test_token_buckets_refill_and_forget_the_oldest_addresses() -> None:
    now = [0.0]
    limiter = AddressLimiter(Rate(per_minute=60, burst=2), max_addresses=3, clock=lambda: now[0])
    assert [limiter.take("10.0.0.1") for _ in range(2)] == [0.0, 0.0]
    assert limiter.take("10.0.0.1") == pytest.approx(1.0)
    now[0] = 0.5
    assert limiter.wait("10.0.0.1") == pytest.approx(0.5)
    now[0] = 1.0
    assert limiter.take("10.0.0.1") == 0.0
    for i in range(2, 12):
        limiter.take(f"10.0.0.{i}")
    assert len(limiter) == 3  # bounded, whatever the number of addresses


def test_ipv6_addresses_are_counted_per_64() -> None:
    assert address_key("2001:db8:1:2:aaaa::1") == address_key("2001:db8:1:2:bbbb::2")
    assert address_key("2001:db8:1:3::1") != address_key("2001:db8:1:2::1")
    assert address_key("::ffff:192.0.2.1") == "192.0.2.1"
    assert address_key("testclient") == "testclient"


# -- URLs and headers that must not reach the database ---------------------------------------


def test_nul_bytes_in_a_url_get_a_400(database_url: str) -> None:
    """Before: PostgreSQL refused the NUL in the session id and the server answered 500."""
    with running_server([DEMO], database_url) as server, httpx.Client(base_url=server.url) as http:
        for url, where in (
            ("/api/sessions/%00", "path"),
            ("/api/sessions/a%00b/results", "path"),
            ("/startExperiment?PROLIFIC_PID=%00", "query"),
        ):
            reply = http.request("POST" if url.endswith("results") else "GET", url)
            detail = _refused(reply.status_code, reply.json(), 400)
            assert detail["errors"][0]["path"] == where, detail
        from websockets.exceptions import InvalidStatus
        from websockets.sync.client import connect

        with pytest.raises(InvalidStatus) as refused:
            connect(server.url.replace("http://", "ws://") + "/ws/sessions/%00/trials/0")
        assert refused.value.response.status_code == 403


def test_a_non_ascii_bearer_token_gets_a_401(server: ServerProcess) -> None:
    """Before: hmac.compare_digest raised TypeError on the admin check, a 500."""
    token = [(b"Authorization", "Bearer t\xe9st-\xff".encode("latin-1"))]
    with _http(server, "127.0.0.41") as http:
        for route in (f"/api/admin/experiments/{SLUG}/sessions", "/api/sessions/someone"):
            reply = http.get(route, headers=token)
            detail = _refused(reply.status_code, reply.json(), 401)
            assert "ASCII" in detail["message"], detail


# -- garbage ---------------------------------------------------------------------------------

GARBAGE_FLOOD = """
import gc, sys
from collections import deque
from server.workers import quiet_garbage_collector

quiet_garbage_collector()
biggest = [0]
gc.callbacks.append(
    lambda phase, info: phase == "stop" and biggest.__setitem__(0, max(biggest[0], info["collected"]))
)
# Like a flood of short connections: each leaves a small cycle that lives a moment (so young
# collections find it alive and promote it) and then dies.
alive = deque(maxlen=500)
for _ in range(600_000):
    a, b = [], []
    a.append(b)
    b.append(a)
    alive.append(a)
print(biggest[0])
"""


def test_a_flood_of_short_lived_garbage_is_collected_in_small_pieces() -> None:
    """Before: gen1 was collected every 1000 young collections, so a flood of connections
    (each leaving ~160 objects of cyclic garbage in uvicorn's and websockets' protocols) piled
    up a million objects there, and their one collection stalled every live loop for a second
    (benchmarks/flood.py). No collection may take on more than a small batch."""
    out = subprocess.run(
        [sys.executable, "-c", GARBAGE_FLOOD], cwd=REPO, capture_output=True, text=True, check=True
    )
    assert int(out.stdout) < 50_000, out.stdout
