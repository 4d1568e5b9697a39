"""Participant sessions: start or resume, current state, results."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header, Response

from server.routes.deps import Direct, Token
from server.routes.documented import errors
from server.services.views import (
    ResultSubmission,
    SessionState,
    StartRequest,
    StartResponse,
)

router = APIRouter(
    prefix="/api",
    tags=["sessions"],
    responses=errors(401, 404, 409, 422),
)


def state_response(state: SessionState) -> Response:
    """``state`` as the JSON answer (serialised once, by pydantic, without FastAPI's second
    validation of a returned model)."""
    return Response(state.model_dump_json(), media_type="application/json")


@router.post("/experiments/{slug}/sessions", response_model=StartResponse, responses=errors(429))
async def start_session(
    slug: str,
    body: StartRequest,
    direct: Direct,
    user_agent: Annotated[str | None, Header()] = None,
) -> StartResponse:
    """Start a session or resume one under the experiment's resume policy."""
    resume = (body.resume.session_id, body.resume.token) if body.resume else None
    started = await direct.start(
        slug, body.url_params, resume, user_agent, start_key=body.start_key
    )
    return StartResponse(
        session_id=started.session.id, token=started.token, resumed=started.resumed
    )


@router.get("/sessions/{session_id}", response_model=SessionState)
async def get_session(session_id: str, direct: Direct, token: Token) -> Response:
    """The session's current trial, or its completion."""
    return state_response(await direct.state(session_id, token))


@router.post("/sessions/{session_id}/results", response_model=SessionState)
async def post_result(
    session_id: str, body: ResultSubmission, direct: Direct, token: Token
) -> Response:
    """Store the result of the current trial (idempotent per trial index)."""
    return state_response(await direct.record(session_id, token, body))
