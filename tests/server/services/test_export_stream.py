"""The export's streamed response (``server.routes.thread_stream``) under a real uvicorn
server on loopback: its producer runs off the event loop, a few chunks ahead of a client that
stops reading, and is closed when the client goes away, takes nothing for the stall timeout
(the response is then cut off), or the producer fails (the body is cut off, never completed).
"""

from __future__ import annotations

import socket
import threading
from collections.abc import Generator, Iterator
from contextlib import contextmanager
from pathlib import Path

import httpx
import pytest
import uvicorn
from starlette.applications import Starlette
from starlette.requests import Request
from starlette.responses import PlainTextResponse, Response
from starlette.routing import Route

from server.routes.thread_stream import ThreadStreamingResponse

CHUNK = 1 << 16
AHEAD = 4


class Producer:
    """Chunks of ``CHUNK`` bytes without end (or failing after ``fail_after``), counted; the
    first waits for ``gate``; ``closed`` is set when the generator is closed."""

    def __init__(self, fail_after: int | None = None) -> None:
        self.fail_after = fail_after
        self.made = 0
        self.gate = threading.Event()
        self.closed = threading.Event()
        self.thread: threading.Thread | None = None

    def chunks(self) -> Generator[bytes, None, None]:
        self.thread = threading.current_thread()
        try:
            assert self.gate.wait(30), "the test never opened the gate"
            while True:
                if self.made == self.fail_after:
                    raise OSError("the disk went away")
                self.made += 1
                yield b"x" * CHUNK
        finally:
            self.closed.set()


@contextmanager
def serving(producer: Producer, stall_timeout_s: float = 60.0) -> Iterator[int]:
    """A uvicorn server on loopback with ``/stream`` (the producer's response) and ``/ping``;
    its port. The socket listens before the server runs, so clients may connect at once."""

    def stream(_request: Request) -> Response:
        return ThreadStreamingResponse(
            producer.chunks,
            "application/octet-stream",
            ahead=AHEAD,
            stall_timeout_s=stall_timeout_s,
        )

    def ping(_request: Request) -> Response:
        return PlainTextResponse("pong")

    app = Starlette(routes=[Route("/stream", stream), Route("/ping", ping)])
    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(16)
    server = uvicorn.Server(uvicorn.Config(app, log_level="critical", lifespan="off"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        yield sock.getsockname()[1]
    finally:
        server.should_exit = True
        thread.join(10)
        sock.close()


@contextmanager
def stalled_client(port: int) -> Iterator[socket.socket]:
    """A ``GET /stream`` whose client has read the response's first bytes and reads no more."""
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.settimeout(30)
    try:
        sock.connect(("127.0.0.1", port))
        sock.sendall(b"GET /stream HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
        assert sock.recv(4096).startswith(b"HTTP/1.1 200")
        yield sock
    finally:
        sock.close()


def _socket_buffers_chunks() -> int:
    """How many chunks the socket buffers between server and stalled client can hold at most:
    the server's send buffer grown to the kernel's maximum, the client's fixed 4 KiB (doubled
    by the kernel), uvicorn's 64 KiB of transport buffer."""
    send_most = int(Path("/proc/sys/net/ipv4/tcp_wmem").read_text().split()[2])
    return (send_most + 2 * 4096 + (1 << 16)) // CHUNK + 1


def test_the_producer_runs_off_the_event_loop() -> None:
    producer = Producer()
    with serving(producer) as port, httpx.Client(base_url=f"http://127.0.0.1:{port}") as http:
        with http.stream("GET", "/ping") as warm:
            warm.read()
        with stalled_client(port):
            # The producer blocks before its first chunk; the loop answers meanwhile.
            assert http.get("/ping", timeout=5).text == "pong"
            assert producer.thread is not None
            assert producer.thread is not threading.main_thread()
            producer.gate.set()
        assert producer.closed.wait(10)


def test_a_stalled_client_is_cut_off_and_the_producer_stays_a_few_chunks_ahead() -> None:
    producer = Producer()
    producer.gate.set()
    with serving(producer, stall_timeout_s=0.5) as port, stalled_client(port) as sock:
        assert producer.closed.wait(15), "the producer ran on for a client that took nothing"
        # Without the bound it would have made chunks as fast as memory allows.
        assert producer.made <= _socket_buffers_chunks() + AHEAD + 2
        # Cut off: the connection is closed, with no last chunk.
        sock.settimeout(10)
        received = b""
        while data := sock.recv(1 << 20):
            received += data
        assert not received.endswith(b"0\r\n\r\n")


def test_a_client_that_goes_away_closes_the_producer() -> None:
    producer = Producer()
    producer.gate.set()
    with serving(producer) as port:
        with stalled_client(port):
            pass
        assert producer.closed.wait(10), "the producer ran on after its client went away"


def test_a_failing_producer_cuts_the_body_off() -> None:
    producer = Producer(fail_after=3)
    producer.gate.set()
    with serving(producer) as port, httpx.Client(base_url=f"http://127.0.0.1:{port}") as http:
        with pytest.raises(httpx.RemoteProtocolError), http.stream("GET", "/stream") as reply:
            assert reply.status_code == 200
            reply.read()
        assert producer.closed.wait(10)
        assert http.get("/ping").text == "pong"
