"""The participant routes every request of a study goes through, answered without FastAPI's
routing and dependency injection (which cost more CPU than the request's own work).

``HotPaths`` is a pure ASGI middleware inside the limits: it recognises a session's state
(``GET /api/sessions/{id}``), a result (``POST /api/sessions/{id}/results``) and RemoteHRI's
``POST /getNextStimulus`` (also under ``/x/<slug>/``) and answers them with the same functions the FastAPI routes call,
which stay the documented API. Anything it does not handle itself reaches those routes as
it came: another method or path, a body that is not JSON or does not fit
``ResultSubmission`` (FastAPI's own 422 describes it), so every answer keeps the documented
shape.
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Awaitable

from pydantic import ValidationError
from starlette.requests import Request
from starlette.responses import JSONResponse, Response
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from server.core.settings import Settings
from server.routes.deps import parse_bearer
from server.routes.legacy import next_stimulus
from server.routes.sessions import state_response
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.views import ResultSubmission

_STATE = re.compile(r"/api/sessions/([^/]+)")
_RESULTS = re.compile(r"/api/sessions/([^/]+)/results")
_NEXT_STIMULUS = re.compile(r"(?:/x/([^/]+))?/getNextStimulus")


class HotPaths:
    """Answers the hot participant routes itself (module docstring)."""

    def __init__(self, app: ASGIApp, direct: DirectFlow, settings: Settings) -> None:
        self.app = app
        self.direct = direct
        self.settings = settings

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            method, path = scope["method"], scope["path"]
            if method == "GET" and (match := _STATE.fullmatch(path)):
                await self._answer(scope, receive, send, self._state(scope, match[1]))
                return
            if method == "POST" and (match := _NEXT_STIMULUS.fullmatch(path)):
                # The path parameter the route's ``/x/{slug}/getNextStimulus`` would give.
                params = {} if match[1] is None else {"slug": match[1]}
                request = Request({**scope, "path_params": params}, receive)
                answer = next_stimulus(request, self.direct, self.settings)
                await self._answer(scope, receive, send, answer)
                return
            if method == "POST" and (match := _RESULTS.fullmatch(path)):
                await self._result(scope, receive, send, match[1])
                return
        await self.app(scope, receive, send)

    @staticmethod
    async def _answer(
        scope: Scope, receive: Receive, send: Send, answer: Awaitable[Response]
    ) -> None:
        try:
            response: Response = await answer
        except FlowError as error:
            response = JSONResponse({"detail": error.body()}, status_code=error.status)
        await response(scope, receive, send)

    async def _state(self, scope: Scope, session_id: str) -> Response:
        token = parse_bearer(_header(scope, b"authorization"))
        return state_response(await self.direct.state(session_id, token))

    async def _result(self, scope: Scope, receive: Receive, send: Send, session_id: str) -> None:
        body = await Request(scope, receive).body()
        submission = None
        if (_header(scope, b"content-type") or "").startswith("application/json"):
            with contextlib.suppress(ValidationError):
                submission = ResultSubmission.model_validate_json(body)
        if submission is None:
            # FastAPI's route answers it, with its own account of what does not fit.
            await self.app(scope, _replay(body, receive), send)
            return

        async def answer() -> Response:
            token = parse_bearer(_header(scope, b"authorization"))
            return state_response(await self.direct.record(session_id, token, submission))

        await self._answer(scope, receive, send, answer())


def _header(scope: Scope, name: bytes) -> str | None:
    for key, value in scope["headers"]:
        if key == name:
            return str(value.decode("latin-1"))
    return None


def _replay(body: bytes, receive: Receive) -> Receive:
    """A ``receive`` that gives ``body`` (already read) once, then what ``receive`` gives."""
    given = False

    async def replayed() -> Message:
        nonlocal given
        if given:
            return await receive()
        given = True
        return {"type": "http.request", "body": body, "more_body": False}

    return replayed
