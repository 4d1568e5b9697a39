"""Participant sessions: start or resume, current state, results."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Header

from server.routes.deps import Flow, Token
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


@router.post("/experiments/{slug}/sessions", response_model=StartResponse, responses=errors(429))
def start_session(
    slug: str,
    body: StartRequest,
    flow: Flow,
    user_agent: Annotated[str | None, Header()] = None,
) -> StartResponse:
    """Start a session or resume one under the experiment's resume policy."""
    resume = (body.resume.session_id, body.resume.token) if body.resume else None
    started = flow.start(slug, body.url_params, resume, user_agent, start_key=body.start_key)
    return StartResponse(
        session_id=started.session.id, token=started.token, resumed=started.resumed
    )


@router.get("/sessions/{session_id}", response_model=SessionState)
def get_session(session_id: str, flow: Flow, token: Token) -> SessionState:
    """The session's current trial, or its completion."""
    return flow.state(session_id, token)


@router.post("/sessions/{session_id}/results", response_model=SessionState)
def post_result(session_id: str, body: ResultSubmission, flow: Flow, token: Token) -> SessionState:
    """Store the result of the current trial (idempotent per trial index)."""
    return flow.record(session_id, token, body)
