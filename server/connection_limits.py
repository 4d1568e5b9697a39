"""What one server process lets connections hold: file descriptors, how many connections,
and how long and how much a connection may take before its request starts.

uvicorn closes an idle keep-alive connection, but not one that never sends a byte, nor one
that sends part of a request and stalls (any byte cancels its keep-alive timer), and its
httptools parser has no limit on the size of a request's headers: thousands of such
half-open connections (slowloris) hold the server's file descriptors and memory for as long
as their senders like. ``guarded_http_protocol`` closes them: a connection has
``header_timeout_s`` from its start (or from its previous response) to complete a request's
headers, at most ``max_header_bytes`` of them, a connection beyond ``max_connections`` is
answered 503 at once, before it holds anything, and one beyond its address's rate of new
connections 429 (a trusted proxy's are not counted: it speaks for many addresses).
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import json
import resource
from http import HTTPStatus
from typing import Any, ClassVar

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

from server.core.settings import Settings
from server.services.errors import FlowError
from server.services.rate_limit import AddressLimiter, Rate, RateLimited

#: File descriptors kept for everything but client connections: the listening socket, the
#: database (SQLite's -wal and -shm, a PostgreSQL pool), logs, worlds' assets, the thread pool.
RESERVED_FDS = 128
#: Where to raise the soft limit when the hard one is unlimited (Linux refuses more anyway).
UNLIMITED_TARGET = 1 << 20


def raise_file_limit() -> int:
    """Raise this process's soft RLIMIT_NOFILE to its hard limit; the soft limit after."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    target = UNLIMITED_TARGET if hard == resource.RLIM_INFINITY else hard
    if soft != resource.RLIM_INFINITY and soft < target:
        with contextlib.suppress(ValueError, OSError):  # e.g. above the kernel's nr_open
            resource.setrlimit(resource.RLIMIT_NOFILE, (target, hard))
    return resource.getrlimit(resource.RLIMIT_NOFILE)[0]


def connection_limit(wanted: int, file_limit: int) -> int:
    """How many connections to accept at once: ``wanted``, lowered to what ``file_limit``
    descriptors leave after ``RESERVED_FDS`` (one descriptor per connection)."""
    return max(16, min(wanted, file_limit - RESERVED_FDS))


def refusal(error: FlowError) -> bytes:
    """A whole HTTP/1.1 response carrying ``error`` in the API's error shape, closing."""
    body = json.dumps({"detail": error.body()}).encode()
    retry = f"retry-after: {error.retry_after_s}\r\n" if isinstance(error, RateLimited) else ""
    head = (
        f"HTTP/1.1 {error.status} {HTTPStatus(error.status).phrase}\r\n"
        "content-type: application/json\r\n"
        f"content-length: {len(body)}\r\n"
        f"{retry}connection: close\r\n\r\n"
    )
    return head.encode("ascii") + body


class GuardedHttpToolsProtocol(HttpToolsProtocol):
    """uvicorn's httptools protocol with a header deadline, a header size limit and load
    shedding (the class attributes; ``guarded_http_protocol`` sets them)."""

    header_timeout_s: ClassVar[float] = 10.0
    max_header_bytes: ClassVar[int] = 64 * 1024
    max_connections: ClassVar[int] = 4096
    #: New connections per address (None: not limited), and the proxies it does not count.
    connection_limiter: ClassVar[AddressLimiter | None] = None
    trusted_proxies: ClassVar[TrustedProxies]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._header_timer: asyncio.TimerHandle | None = None
        self._header_bytes = 0
        self._cycle_before: object = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        if len(self.connections) > self.max_connections:
            self._refuse(
                FlowError(503, "overloaded", "the server has too many connections: retry soon")
            )
            return
        host = self.client[0] if self.client else "unknown"
        if self.connection_limiter is not None and host not in self.trusted_proxies:
            wait = self.connection_limiter.take(host)
            if wait > 0:
                self._refuse(RateLimited("new connections", wait))
                return
        self._await_headers()

    def data_received(self, data: bytes) -> None:
        waiting = self._header_timer is not None
        super().data_received(data)
        if not waiting:
            return
        if (
            self.transport.is_closing()
            or self.transport.get_protocol() is not self  # upgraded to a websocket
            or self.cycle is not self._cycle_before  # the headers are complete
        ):
            self._stop_waiting()
            return
        self._header_bytes += len(data)
        if self._header_bytes > self.max_header_bytes:
            limit = self.max_header_bytes
            self._refuse(
                FlowError(
                    431,
                    "invalid_request",
                    f"the request's headers are larger than {limit} bytes",
                    [("headers", f"must be at most {limit} bytes")],
                )
            )

    def on_response_complete(self) -> None:
        super().on_response_complete()
        # Unless a pipelined request has started already, the next one has its deadline.
        if not self.transport.is_closing() and self.cycle.response_complete:
            self._await_headers()

    def connection_lost(self, exc: Exception | None) -> None:
        self._stop_waiting()
        super().connection_lost(exc)

    def _await_headers(self) -> None:
        self._stop_waiting()
        self._header_bytes = 0
        self._cycle_before = self.cycle
        self._header_timer = self.loop.call_later(self.header_timeout_s, self._headers_late)

    def _stop_waiting(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def _headers_late(self) -> None:
        self._header_timer = None
        if self.transport.is_closing():
            return
        if self._header_bytes == 0:
            self.transport.close()  # an idle connection: nothing to answer
            return
        seconds = f"{self.header_timeout_s:g}"
        self._refuse(
            FlowError(
                408,
                "invalid_request",
                f"the request's headers did not arrive within {seconds} s",
                [("headers", f"must arrive within {seconds} s")],
            )
        )

    def _refuse(self, error: FlowError) -> None:
        self._stop_waiting()
        self.transport.write(refusal(error))
        self.transport.close()


class TrustedProxies:
    """The addresses of ``forwarded_allow_ips``: addresses, networks or "*" (any)."""

    def __init__(self, spec: str) -> None:
        items = [item.strip() for item in spec.split(",") if item.strip()]
        self.any = "*" in items
        self.networks: list[ipaddress.IPv4Network | ipaddress.IPv6Network] = []
        self.names: set[str] = set()
        for item in items:
            try:
                self.networks.append(ipaddress.ip_network(item, strict=False))
            except ValueError:
                self.names.add(item)  # a Unix socket path or a host name, compared as is

    def __contains__(self, host: object) -> bool:
        if self.any or host in self.names:
            return True
        try:
            address = ipaddress.ip_address(str(host))
        except ValueError:
            return False
        return any(address in network for network in self.networks)


def guarded_http_protocol(settings: Settings, max_connections: int) -> type[HttpToolsProtocol]:
    """The HTTP protocol class for ``uvicorn.run(http=...)`` under ``settings``' limits."""
    # Each of ``settings.workers`` processes counts the connections that reach it.
    rate = Rate(60.0 * settings.connections_per_second, settings.connection_burst).share(
        settings.workers
    )
    return type(
        "GuardedHttpToolsProtocol",
        (GuardedHttpToolsProtocol,),
        {
            "header_timeout_s": settings.header_timeout_s,
            "max_header_bytes": settings.max_header_bytes,
            "max_connections": max_connections,
            "connection_limiter": AddressLimiter(rate, settings.rate_limit_addresses),
            "trusted_proxies": TrustedProxies(settings.forwarded_allow_ips),
        },
    )
