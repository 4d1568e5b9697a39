"""Pure ASGI middlewares that keep one client from taking what others need.

``BodyLimit`` counts a request body's bytes as they arrive (chunked or not, never buffered)
and answers 413 as soon as they pass the limit, or 408 when the body takes too long;
``SessionStartLimit`` rate-limits session starts per address; ``RefuseNul`` answers 400 to a
URL with a NUL byte (no database stores one in text, PostgreSQL refuses it). Their answers
have the error shape of every other (``{"detail": {"code", "message", "errors"}}``).
"""

from __future__ import annotations

import asyncio
import gc
import re
from urllib.parse import unquote_to_bytes

from fastapi import FastAPI, Request, Response
from fastapi.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.core.settings import Settings
from server.services.errors import FlowError
from server.services.rate_limit import AddressLimiter, Limits, RateLimited

#: Session starts, counted per address: the participant API's and RemoteHRI's.
SESSION_STARTS = (
    ("POST", re.compile(r"/api/experiments/[^/]+/sessions/?")),
    ("GET", re.compile(r"/startExperiment/?")),
)


def error_response(error: FlowError, close: bool = False) -> JSONResponse:
    """``error`` as the documented JSON body; a 429 says when to retry; ``close`` ends the
    connection after it (the rest of a refused body is not read)."""
    headers = {"Connection": "close"} if close else {}
    if isinstance(error, RateLimited):
        headers["Retry-After"] = str(error.retry_after_s)
    return JSONResponse({"detail": error.body()}, status_code=error.status, headers=headers)


def client_host(scope: Scope) -> str:
    """The client's address (the proxy's X-Forwarded-For when uvicorn trusts the proxy)."""
    client = scope.get("client")
    return str(client[0]) if client else "unknown"


class BodyLimit:
    """At most ``max_bytes`` of request body, arriving within ``timeout_s``."""

    def __init__(self, app: ASGIApp, max_bytes: int, timeout_s: float) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.timeout_s = timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        declared = _content_length(scope)
        if declared is not None and declared > self.max_bytes:
            await error_response(self._too_large(), close=True)(scope, receive, send)
            return
        await _LimitedRequest(self, scope, receive, send).run()

    def _too_large(self) -> FlowError:
        return FlowError(
            413,
            "invalid_request",
            f"the body is larger than {self.max_bytes} bytes",
            [("body", f"must be at most {self.max_bytes} bytes")],
        )


class _LimitedRequest:
    """One request under a ``BodyLimit``: its body counted, its answer replaced by ours once
    the limit is crossed."""

    def __init__(self, limit: BodyLimit, scope: Scope, receive: Receive, send: Send) -> None:
        self.limit = limit
        self.scope = scope
        self._receive = receive
        self._send = send
        self.received = 0
        self.complete = False
        self.started = False
        self.answered = False
        #: The body ended before its end: refused by us, or the client went away.
        self.cut_off = False
        self.deadline = asyncio.get_running_loop().time() + limit.timeout_s

    async def run(self) -> None:
        try:
            await self.limit.app(self.scope, self.receive, self.send)
        except Exception:
            if not self.answered:
                raise
            # The app failed on the body we cut off (a disconnect mid-body): already answered.
        finally:
            if self.cut_off:
                # The app's buffered chunks (up to the limit) are held by the traceback of the
                # exception that aborted it, a reference cycle: freed by the collector only,
                # which the few allocations of a request may not wake for many such bodies.
                gc.collect(1)

    async def receive(self) -> Message:
        if self.answered:
            return {"type": "http.disconnect"}
        if self.complete:
            return await self._receive()  # after the body: waiting for a disconnect, unbounded
        try:
            async with asyncio.timeout_at(self.deadline):
                message = await self._receive()
        except TimeoutError:
            seconds = f"{self.limit.timeout_s:g}"
            late = FlowError(
                408,
                "invalid_request",
                f"the body did not arrive within {seconds} s",
                [("body", f"must arrive within {seconds} s of the headers")],
            )
            await self._answer(late)
            return {"type": "http.disconnect"}
        if message["type"] == "http.disconnect":
            self.cut_off = True
        elif message["type"] == "http.request":
            self.received += len(message.get("body", b""))
            self.complete = not message.get("more_body", False)
            if self.received > self.limit.max_bytes:
                await self._answer(self.limit._too_large())
                return {"type": "http.disconnect"}
        return message

    async def send(self, message: Message) -> None:
        if self.answered:
            return  # the app's answer to the body we cut off
        if message["type"] == "http.response.start":
            self.started = True
        await self._send(message)

    async def _answer(self, error: FlowError) -> None:
        self.answered = self.cut_off = True
        if not self.started:
            await error_response(error, close=True)(self.scope, self._receive, self._send)


def _content_length(scope: Scope) -> int | None:
    for name, value in scope["headers"]:
        if name == b"content-length":
            return int(value) if value.isdigit() else None
    return None


class SessionStartLimit:
    """Session starts (``SESSION_STARTS``) per address, under ``limiter``'s rate."""

    def __init__(self, app: ASGIApp, limiter: AddressLimiter) -> None:
        self.app = app
        self.limiter = limiter

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and _is_session_start(scope["method"], scope["path"]):
            wait = self.limiter.take(client_host(scope))
            if wait > 0:
                error = RateLimited("session starts", wait)
                await error_response(error)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def _is_session_start(method: str, path: str) -> bool:
    return any(method == m and pattern.fullmatch(path) for m, pattern in SESSION_STARTS)


class RefuseNul:
    """A 400 for a NUL byte in the URL's path or query (a websocket's handshake is refused)."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] in ("http", "websocket"):
            where = _nul_in(scope)
            if where is not None:
                if scope["type"] == "websocket":
                    await send({"type": "websocket.close", "code": 1008, "reason": where})
                    return
                error = FlowError(
                    400,
                    "invalid_request",
                    f"the URL's {where} has a NUL byte (%00)",
                    [(where, "NUL bytes are not allowed")],
                )
                await error_response(error)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def _nul_in(scope: Scope) -> str | None:
    """Which part of the URL holds a NUL byte: "path", "query" or None."""
    if "\x00" in scope["path"]:
        return "path"
    if b"\x00" in unquote_to_bytes(scope.get("query_string", b"")):
        return "query"
    return None


def install_limits(app: FastAPI, settings: Settings, limits: Limits) -> None:
    """Put the limits in front of ``app``'s routes, and answer ``RateLimited`` (raised by the
    admin check) with a Retry-After."""

    async def rate_limited(_request: Request, error: Exception) -> Response:
        assert isinstance(error, RateLimited)
        return error_response(error)

    app.add_exception_handler(RateLimited, rate_limited)
    app.add_middleware(
        BodyLimit, max_bytes=settings.max_body_bytes, timeout_s=settings.body_timeout_s
    )
    app.add_middleware(SessionStartLimit, limiter=limits.session_starts)
    app.add_middleware(RefuseNul)
