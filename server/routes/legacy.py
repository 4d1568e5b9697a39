"""RemoteHRI's own endpoints, so an unmodified RemoteHRI client runs against this server.

RemoteHRI keeps the participant in an express session cookie; here the cookie holds the session
id and token, and everything else is in the database like any other session.
"""

from __future__ import annotations

from datetime import UTC, datetime
from typing import Annotated, Any

from fastapi import APIRouter, Cookie, Header, Request, Response
from starlette.concurrency import run_in_threadpool

from server.routes.deps import CatalogDep, Flow, SettingsDep
from server.services.errors import FlowError
from server.services.participants import ParticipantFlow
from server.services.views import ResultSubmission, SessionState

router = APIRouter(tags=["remotehri"])
COOKIE = "remotehri_session"
LegacyCookie = Annotated[str | None, Cookie(alias=COOKIE)]


def _default_slug(catalog: CatalogDep, requested: str | None) -> str:
    return requested or next(iter(catalog.current))


def _credentials(cookie: str | None) -> tuple[str, str]:
    if not cookie or "." not in cookie:
        raise FlowError(
            400, "invalid_request", "no experiment session: call /startExperiment first"
        )
    session_id, token = cookie.split(".", 1)
    return session_id, token


def _js_truthy(value: Any) -> bool:
    return value not in (None, False, 0, "")


def _stimulus(state: SessionState, participant: str) -> dict[str, Any]:
    if state.trial is None:
        return {"Data": "Done"}
    return {
        **state.trial.spec,
        "blockName": state.trial.block_name,
        "trialIndex": state.trial.trial_index,
        "trialId": state.trial.trial_id,
        "ParticipantID": participant,
        "TrialHeader": "Trial",
    }


@router.get("/getExperimentName")
def get_experiment_name(catalog: CatalogDep, experiment: str | None = None) -> dict[str, str]:
    """RemoteHRI: the experiment's name."""
    return {"name": catalog.get(_default_slug(catalog, experiment)).name}


@router.get("/startExperiment")
def start_experiment(
    request: Request,
    response: Response,
    flow: Flow,
    catalog: CatalogDep,
    settings: SettingsDep,
    cookie: LegacyCookie = None,
    user_agent: Annotated[str | None, Header()] = None,
) -> dict[str, str]:
    """RemoteHRI: start (or, under the resume policy, resume) the cookie's session."""
    params = dict(request.query_params)
    slug = _default_slug(catalog, params.pop("experiment", None))
    resume = _credentials(cookie) if cookie and "." in cookie else None
    started = flow.start(slug, params, resume, user_agent, via="remotehri")
    response.set_cookie(
        COOKIE,
        f"{started.session.id}.{started.token}",
        httponly=True,
        samesite="lax",
        secure=settings.cookie_secure,
        max_age=7 * 24 * 3600,
    )
    return {
        "Data": "Experiment session initialized",
        "Experiment": catalog.get(slug).name,
        "Time": datetime.now(UTC).isoformat(),
    }


@router.post("/getNextStimulus")
async def get_next_stimulus(
    request: Request, flow: Flow, cookie: LegacyCookie = None
) -> dict[str, Any]:
    """RemoteHRI: current stimulus, a key-press batch (``dumpQuery``), or an answer and the next."""
    try:
        body = await request.json()
    except ValueError:
        raise FlowError(400, "invalid_request", "Invalid request - the body is not JSON.") from None
    if not isinstance(body, dict):
        raise FlowError(400, "invalid_request", "Invalid request - the body must be a JSON object.")
    session_id, token = _credentials(cookie)
    return await _next(flow, session_id, token, body)


async def _next(
    flow: ParticipantFlow, session_id: str, token: str, body: dict[str, Any]
) -> dict[str, Any]:
    answer = body.get("answer")
    index = body.get("trialIndex")
    if index is None and isinstance(answer, dict):
        index = answer.get("trialIndex")
    if index is not None and (isinstance(index, bool) or not isinstance(index, int)):
        raise FlowError(
            400,
            "invalid_request",
            "trialIndex must be a whole number",
            [("trialIndex", "must be a whole number")],
        )
    progress = True
    if body.get("dumpQuery"):
        progress = not _js_truthy(answer)
        if answer is not None:
            # Bound to the trial it names, so a batch that arrives after its trial's answer is
            # still filed under that trial (RemoteHRI filed it under the next one).
            await run_in_threadpool(flow.add_event, session_id, token, "keypresses", answer, index)
    elif _js_truthy(answer):
        _, session = await run_in_threadpool(flow.load, session_id, token)
        trial_index = session.current_index if index is None else index
        order = session.trial_order
        latency = body.get("latency")
        submission = ResultSubmission(
            trial_index=trial_index,
            trial_id=order[trial_index]["trial_id"] if 0 <= trial_index < len(order) else "",
            response=answer,
            rt_ms=float(latency) * 1000.0
            if isinstance(latency, int | float) and not isinstance(latency, bool) and latency >= 0
            else None,
            client={k: body[k] for k in ("clockTime", "latency") if k in body},
        )
        await run_in_threadpool(flow.record, session_id, token, submission, False)
    state, session = await run_in_threadpool(flow.load, session_id, token)
    return {"data": _stimulus(state, f"P{session.pk}"), "progress": progress}


@router.get("/endExperiment")
def end_experiment(
    response: Response, flow: Flow, catalog: CatalogDep, cookie: LegacyCookie = None
) -> dict[str, str]:
    """RemoteHRI: end the session (the data is already stored) and clear the cookie."""
    name = next(iter(catalog.current.values())).name
    if cookie and "." in cookie:
        session_id, token = _credentials(cookie)
        state = flow.state(session_id, token)
        name = state.experiment.name
        flow.add_event(
            session_id,
            token,
            "end_experiment",
            {"status": state.status},
            min(state.trial_index, max(state.trial_count - 1, 0)),
        )
    response.delete_cookie(COOKIE)
    return {
        "Data": "Experiment session terminated",
        "Experiment": name,
        "Time": datetime.now(UTC).isoformat(),
    }
