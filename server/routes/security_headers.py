"""Security headers on every answer of the server: pages, API, media, errors, websockets.

A pure ASGI middleware (``@app.middleware("http")`` would buffer streamed exports and never
see a websocket handshake), installed around the whole application so that even the 500 of
Starlette's outermost error handler carries the headers.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from fastapi import FastAPI
from starlette.types import ASGIApp, Message, Receive, Scope, Send


def content_security_policy(media_origins: Sequence[str] = ()) -> str:
    """The policy of the participant app and the researcher workspace.

    The built client is script and style files of its own origin (Vite writes no inline
    script); researcher HTML may carry ``style="…"`` attributes (the demo's welcome picture)
    and ``data:`` images (DOMPurify keeps them), so those two are allowed and nothing else
    inline. ``connect-src 'self'`` covers the API and the live websocket to the same host
    (CSP 3 matches ``ws:``/``wss:`` of the page's own origin). Media hosted elsewhere are
    allowed only from the configured ``media_origins``.
    """
    media = " ".join(["'self'", "data:", *media_origins])
    directives = [
        "default-src 'self'",
        "script-src 'self'",
        "style-src 'self'",
        "style-src-attr 'unsafe-inline'",
        f"img-src {media}",
        f"media-src {media}",
        "connect-src 'self'",
        "font-src 'self'",
        "worker-src 'self'",
        "frame-src 'none'",
        "object-src 'none'",
        "base-uri 'none'",
        "form-action 'self'",
        "frame-ancestors 'none'",
    ]
    return "; ".join(directives)


#: FastAPI's /docs (Swagger UI) and /redoc pages: an inline start-up script and their bundles
#: from the jsDelivr CDN. They show the API's description only, no participant data.
API_DOCS_POLICY = "; ".join(
    [
        "default-src 'none'",
        "script-src 'self' 'unsafe-inline' https://cdn.jsdelivr.net",
        "style-src 'self' 'unsafe-inline' https://cdn.jsdelivr.net https://fonts.googleapis.com",
        "font-src https://fonts.gstatic.com",
        "img-src 'self' data: https://fastapi.tiangolo.com https://cdn.redoc.ly",
        "connect-src 'self'",
        "worker-src 'self' blob:",
        "base-uri 'none'",
        "form-action 'none'",
        "frame-ancestors 'none'",
    ]
)

#: Powerful features the study never uses are off; the Gamepad API (joysticks, sip-and-puff
#: and switch interfaces arrive as gamepads), full screen, media autoplay and copying the
#: completion code stay on for the page's own origin.
PERMISSIONS_POLICY = ", ".join(
    [
        "gamepad=(self)",
        "fullscreen=(self)",
        "autoplay=(self)",
        "clipboard-write=(self)",
        "camera=()",
        "microphone=()",
        "geolocation=()",
        "display-capture=()",
        "payment=()",
        "usb=()",
        "serial=()",
        "hid=()",
        "midi=()",
        "browsing-topics=()",
    ]
)


def security_headers(policy: str) -> list[tuple[bytes, bytes]]:
    """The headers every answer gets (``policy`` is its Content-Security-Policy).

    ``no-referrer``: a participant's page address carries their PROLIFIC_PID, STUDY_ID and
    SESSION_ID, which must not reach the hosts of linked pages or external media; Prolific's
    completion link works by its code and needs no Referer.
    """
    headers = {
        "content-security-policy": policy,
        "x-content-type-options": "nosniff",
        "x-frame-options": "DENY",
        "referrer-policy": "no-referrer",
        "permissions-policy": PERMISSIONS_POLICY,
        "cross-origin-opener-policy": "same-origin",
    }
    return [(name.encode(), value.encode("latin-1")) for name, value in headers.items()]


class SecurityHeaders:
    """Adds ``security_headers`` to every HTTP response and websocket handshake answer.

    A header the response already sets is kept (the media route sends a stricter policy).
    """

    def __init__(self, app: ASGIApp, policy: str, special: dict[str, str] | None = None) -> None:
        self.app = app
        self.headers = security_headers(policy)
        self.special = {path: security_headers(p) for path, p in (special or {}).items()}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        extra = self.special.get(scope.get("path", ""), self.headers)

        async def send_with_headers(message: Message) -> None:
            if message["type"] in (
                "http.response.start",
                "websocket.accept",
                "websocket.http.response.start",
            ):
                message = {**message, "headers": _merged(message.get("headers", ()), extra)}
            await send(message)

        await self.app(scope, receive, send_with_headers)


def _merged(
    headers: Iterable[tuple[bytes, bytes]], extra: list[tuple[bytes, bytes]]
) -> list[tuple[bytes, bytes]]:
    """``headers`` plus each of ``extra`` whose name they do not have."""
    merged = list(headers)
    present = {name.lower() for name, _ in merged}
    merged += [(name, value) for name, value in extra if name not in present]
    return merged


def install(app: FastAPI, media_origins: Sequence[str] = ()) -> None:
    """Wrap the app's whole middleware stack (error handlers included) in ``SecurityHeaders``."""
    docs = {path: API_DOCS_POLICY for path in (app.docs_url, app.redoc_url) if path}
    build = app.build_middleware_stack

    def build_with_headers() -> ASGIApp:
        return SecurityHeaders(build(), content_security_policy(media_origins), docs)

    app.build_middleware_stack = build_with_headers  # type: ignore[method-assign]
