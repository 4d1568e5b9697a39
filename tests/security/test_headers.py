"""Security headers on every answer: client pages, API, media, errors, 404s, websockets."""

from __future__ import annotations

import asyncio
import re
from collections.abc import Callable, Iterator
from html.parser import HTMLParser
from pathlib import Path

import httpx
import pytest
from fastapi.testclient import TestClient
from pydantic import ValidationError
from starlette.types import Message, Receive, Scope, Send
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from server.app import create_app
from server.core.experiment_file import load_experiment
from server.core.settings import Settings
from server.routes.security_headers import SecurityHeaders, content_security_policy
from tests.support import ADMIN_HEADERS, DEMO, REPO, ServerProcess

DIST = REPO / "client" / "dist"

#: What every answer carries, whatever its status or type.
EVERYWHERE = {
    "x-content-type-options": "nosniff",
    "x-frame-options": "DENY",
    "referrer-policy": "no-referrer",
}


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    database = tmp_path_factory.mktemp("headers") / "db.sqlite3"
    env = {"REMOTEHRI_MEDIA_ORIGINS": '["https://media.example.org"]'}
    process = ServerProcess([DEMO], f"sqlite:///{database}", env=env).start()
    yield process
    process.stop()


def _directives(policy: str) -> dict[str, list[str]]:
    """``"a x y; b z"`` -> ``{"a": ["x", "y"], "b": ["z"]}``."""
    parts = [d.split() for d in policy.split(";") if d.strip()]
    return {words[0]: words[1:] for words in parts}


def _assert_secured(headers: httpx.Headers, page_policy: bool = True) -> None:
    for name, value in EVERYWHERE.items():
        assert headers.get(name) == value, name
    assert "gamepad=(self)" in headers["permissions-policy"]
    assert "camera=()" in headers["permissions-policy"]
    policy = _directives(headers["content-security-policy"])
    if page_policy:
        assert policy["script-src"] == ["'self'"]
        assert policy["connect-src"] == ["'self'"]
        assert policy["frame-ancestors"] == ["'none'"]
        assert policy["object-src"] == ["'none'"]
        assert policy["img-src"] == ["'self'", "data:", "https://media.example.org"]
        assert policy["media-src"] == ["'self'", "data:", "https://media.example.org"]
    else:
        assert "sandbox" in policy and policy["default-src"] == ["'none'"]


def _first_asset() -> str:
    assets = sorted((DIST / "assets").glob("index-*.js"))
    if not assets:
        pytest.skip("the client is not built (make build)")
    return f"/assets/{assets[0].name}"


REQUESTS: list[tuple[str, str, Callable[[], str], int]] = [
    ("participant page", "GET", lambda: "/e/demo?PROLIFIC_PID=abc", 200),
    ("home page", "GET", lambda: "/", 200),
    ("client script", "GET", _first_asset, 200),
    ("missing asset", "GET", lambda: "/assets/nope.js", 404),
    ("API", "GET", lambda: "/api/experiments/demo", 200),
    ("health", "GET", lambda: "/api/health", 200),
    ("unknown API route", "GET", lambda: "/api/nope", 404),
    ("unknown experiment", "GET", lambda: "/api/experiments/nope", 404),
    ("session without token", "GET", lambda: "/api/sessions/nope", 401),
    ("invalid start", "POST", lambda: "/api/experiments/demo/sessions", 422),
    ("method not allowed", "DELETE", lambda: "/api/health", 405),
    ("missing media", "GET", lambda: "/files/demo/media/nope.png", 404),
    ("refused file", "GET", lambda: "/files/demo/Experiment.json", 404),
    ("RemoteHRI endpoint", "GET", lambda: "/getExperimentName", 200),
]


@pytest.mark.parametrize(
    ("method", "path", "status"),
    [pytest.param(m, p, s, id=name) for name, m, p, s in REQUESTS],
)
def test_every_answer_carries_the_headers(
    server: ServerProcess, method: str, path: Callable[[], str], status: int
) -> None:
    content = b"[" if method == "POST" else None
    reply = httpx.request(
        method, server.url + path(), content=content, headers={"Content-Type": "application/json"}
    )
    assert reply.status_code == status, reply.text[:300]
    _assert_secured(reply.headers)


def test_a_media_file_keeps_its_own_stricter_policy(server: ServerProcess) -> None:
    reply = httpx.get(f"{server.url}/files/demo/media/robot.png")
    assert reply.status_code == 200
    _assert_secured(reply.headers, page_policy=False)


def test_the_data_download_carries_the_headers(server: ServerProcess) -> None:
    reply = httpx.get(f"{server.url}/api/admin/experiments/demo/export", headers=ADMIN_HEADERS)
    assert reply.status_code == 200 and reply.headers["content-type"] == "application/zip"
    _assert_secured(reply.headers)


def test_the_websocket_handshake_carries_the_headers(server: ServerProcess) -> None:
    url = server.url.replace("http://", "ws://") + "/ws/sessions/nope/trials/0"
    try:
        with connect(url, open_timeout=10) as ws:
            assert ws.response is not None
            headers = ws.response.headers
    except InvalidStatus as refused:
        headers = refused.response.headers
    for name, value in EVERYWHERE.items():
        assert headers.get(name) == value, name
    assert "frame-ancestors 'none'" in headers["content-security-policy"]


def test_the_api_docs_get_the_policy_their_cdn_scripts_need(server: ServerProcess) -> None:
    reply = httpx.get(f"{server.url}/docs")
    assert reply.status_code == 200
    policy = _directives(reply.headers["content-security-policy"])
    assert "https://cdn.jsdelivr.net" in policy["script-src"]
    assert policy["frame-ancestors"] == ["'none'"]
    assert reply.headers["x-frame-options"] == "DENY"


class _Scripts(HTMLParser):
    """Collects whether each ``<script>`` has a ``src`` and whether any ``<style>`` is inline."""

    def __init__(self) -> None:
        super().__init__()
        self.scripts: list[dict[str, str | None]] = []
        self.styles = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag == "script":
            self.scripts.append(dict(attrs))
        elif tag == "style":
            self.styles += 1


@pytest.mark.parametrize("page", [REPO / "client" / "index.html", DIST / "index.html"])
def test_the_client_has_no_inline_script_or_style(page: Path) -> None:
    """The policy has no 'unsafe-inline' for scripts or style elements: every page of the
    client loads them from files."""
    if not page.is_file():
        pytest.skip("the client is not built (make build)")
    parser = _Scripts()
    parser.feed(page.read_text())
    assert parser.scripts and all(s.get("src") for s in parser.scripts), parser.scripts
    assert parser.styles == 0
    assert not re.search(r"\son[a-z]+=", page.read_text()), "inline event handler"


def test_an_unexpected_error_carries_the_headers_too(
    make_database_url: Callable[[str], str],
) -> None:
    """Starlette's outermost handler answers an unhandled exception with a 500: inside the
    headers middleware too."""
    settings = Settings(database_url=make_database_url("sqlite"))
    app = create_app(settings, [load_experiment(DEMO)])

    def boom() -> None:
        raise RuntimeError("a bug")

    app.add_api_route("/api/boom", boom)
    app.router.routes.insert(0, app.router.routes.pop())  # before the client's catch-all
    with TestClient(app, raise_server_exceptions=False) as client:
        reply = client.get("/api/boom")
    assert reply.status_code == 500
    for name, value in EVERYWHERE.items():
        assert reply.headers.get(name) == value, name


def test_streamed_bodies_pass_chunk_by_chunk() -> None:
    """Pure ASGI: each chunk is sent on as the app sends it, nothing is buffered."""
    sent: list[Message] = []
    seen_before_next: list[int] = []

    async def app(scope: Scope, receive: Receive, send: Send) -> None:
        await send({"type": "http.response.start", "status": 200, "headers": []})
        for i in range(3):
            seen_before_next.append(len(sent))
            await send({"type": "http.response.body", "body": b"x", "more_body": i < 2})

    async def receive() -> Message:
        return {"type": "http.request", "body": b""}

    async def send(message: Message) -> None:
        sent.append(message)

    scope: Scope = {"type": "http", "path": "/stream", "headers": []}
    asyncio.run(SecurityHeaders(app, content_security_policy())(scope, receive, send))
    assert seen_before_next == [1, 2, 3]
    assert (b"x-frame-options", b"DENY") in sent[0]["headers"]


@pytest.mark.parametrize(
    "origin",
    ["https://media.example.org; script-src *", "https://a.org\nX-Evil: 1", "javascript:", "*"],
)
def test_a_media_origin_cannot_add_to_the_policy(origin: str) -> None:
    with pytest.raises(ValidationError, match="media_origins"):
        Settings(media_origins=[origin])
