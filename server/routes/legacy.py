"""RemoteHRI's own endpoints, so an unmodified RemoteHRI client runs against this server.

RemoteHRI keeps the participant in an express session cookie; here the cookie holds the session
id and token, and everything else is in the database like any other session.

With several experiments served, each endpoint is also served under ``/x/<slug>/`` (or takes
``?experiment=<slug>``); without either, a root endpoint uses the experiment of the last
``/x/<slug>/`` page this browser opened (``EXPERIMENT_COOKIE``, for RemoteHRI's client, whose
requests are root-absolute), else the first one served. A session answers only for the
experiment it started in: naming another is 409 ``wrong_experiment``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from datetime import UTC, datetime
from typing import Annotated, Any

from fastapi import APIRouter, Cookie, Depends, Header, Path, Query, Request, Response
from sqlalchemy import select
from starlette.concurrency import run_in_threadpool

from server.core.experiment_file import Experiment
from server.core.json_codec import decode_checked, encode
from server.core.settings import Settings
from server.persistence.direct import DirectTransaction, is_duplicate
from server.persistence.models import ParticipantSession
from server.persistence.session_rows import SessionRow
from server.routes.deps import Admin, CatalogDep, Direct, Flow, SettingsDep
from server.routes.documented import errors
from server.services.catalog import Catalog, UnknownExperiment
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.export import remotehri_documents
from server.services.json_values import MAX_DEPTH, deeper_than, unstorable
from server.services.views import ResultSubmission, SessionState

router = APIRouter(tags=["remotehri"])
#: A described session: its state, its current trial as the file writes it, its pk.
Described = tuple[SessionState, dict[str, Any] | None, int]
#: Bodies up to this size are parsed on the event loop (well under a millisecond).
INLINE_PARSE_BYTES = 16 * 1024
COOKIE = "remotehri_session"
LegacyCookie = Annotated[str | None, Cookie(alias=COOKIE)]
#: The slug of the last ``/x/<slug>/`` page opened (set by the client's catch-all in ``app``):
#: the experiment of a root endpoint that names none.
EXPERIMENT_COOKIE = "remotehri_experiment"
#: The per-experiment prefix of every endpoint.
PREFIX = "/x/{slug}"
#: What every served experiment's slug looks like (documented, not enforced: any other name is
#: a 404 naming it, like an unknown slug).
SLUG_SCHEMA = {"pattern": r"^[a-z0-9][a-z0-9-]{0,62}$"}
ExperimentQuery = Annotated[
    str | None,
    Query(
        description="The experiment's slug (as in /e/<slug>); the /x/<slug>/ prefix instead.",
        json_schema_extra=SLUG_SCHEMA,
    ),
]
#: The keys of a ``/getNextStimulus`` body that are stored (the answer and its client times).
STORED_KEYS = ("answer", "clockTime", "latency")
#: What RemoteHRI's client posts to ``/getNextStimulus`` (read by hand: the body is bounded and
#: parsed off the event loop, see ``_read_body``).
LEGACY_NEXT_STIMULUS: dict[str, Any] = {
    "type": "object",
    "properties": {
        "answer": {"description": "The trial's answer, or a batch of key presses (dumpQuery)."},
        "trialIndex": {"type": "integer", "minimum": 0},
        "dumpQuery": {"type": "boolean"},
        "latency": {"type": "number", "minimum": 0, "description": "Seconds."},
        "clockTime": {},
    },
}


def _slug_in_path(
    slug: Annotated[
        str,
        Path(description="The experiment's slug, as in /e/<slug>.", json_schema_extra=SLUG_SCHEMA),
    ],
) -> None:
    """Declares ``/x/{slug}/``'s path parameter (read from ``request.path_params``)."""


def _legacy(method: str, path: str, **options: Any) -> Callable[[Any], Any]:
    """Register an endpoint at ``path`` and at ``/x/{slug}`` + ``path``."""

    def register(endpoint: Any) -> Any:
        router.add_api_route(path, endpoint, methods=[method], **options)
        prefixed = {**options, "dependencies": [*options.get("dependencies", ())]}
        prefixed["dependencies"].append(Depends(_slug_in_path))
        router.add_api_route(PREFIX + path, endpoint, methods=[method], **prefixed)
        return endpoint

    return register


def named_slug(request: Request) -> tuple[str, str] | None:
    """The experiment a request names, and where: its ``/x/<slug>/`` prefix, else
    ``?experiment=``. A prefix and a query parameter that disagree are refused (409)."""
    in_path = request.path_params.get("slug")
    in_query = request.query_params.get("experiment")
    if in_path is not None and in_query is not None and in_path != in_query:
        raise FlowError(
            409,
            "wrong_experiment",
            f"the path names experiment {in_path!r} and ?experiment= names {in_query!r}",
            [("experiment", "must be the slug of the path's /x/<slug>/ prefix, or left out")],
        )
    if in_path is not None:
        return in_path, "slug"
    return (in_query, "experiment") if in_query is not None else None


def _named(catalog: Catalog, named: tuple[str, str]) -> Experiment:
    slug, where = named
    try:
        return catalog.get(slug)
    except UnknownExperiment:
        raise FlowError(
            404,
            "not_found",
            f"no experiment is served under {slug!r}",
            [(where, "is not the slug of a served experiment")],
        ) from None


def _experiment(catalog: Catalog, request: Request) -> Experiment:
    """The experiment the request names (``named_slug``), else that of the last
    ``/x/<slug>/`` page this browser opened, else the first one served."""
    named = named_slug(request)
    if named is not None:
        return _named(catalog, named)
    remembered = request.cookies.get(EXPERIMENT_COOKIE)
    if remembered in catalog.current:
        return catalog.current[remembered]
    if not catalog.current:
        raise FlowError(404, "not_found", "this server serves no experiment")
    return next(iter(catalog.current.values()))


def check_named(catalog: Catalog, request: Request) -> str | None:
    """The slug the request names, after checking it is served (404 naming it otherwise)."""
    named = named_slug(request)
    return None if named is None else _named(catalog, named).slug


def bound(session: SessionRow | ParticipantSession, slug: str | None) -> None:
    """Refuse (409 ``wrong_experiment``) a session of another experiment than ``slug``."""
    if slug is not None and session.experiment_slug != slug:
        raise FlowError(
            409,
            "wrong_experiment",
            f"this browser's RemoteHRI session belongs to experiment "
            f"{session.experiment_slug!r}, not {slug!r}: go on under "
            f"/x/{session.experiment_slug}/, or call /x/{slug}/startExperiment to start {slug!r}",
        )


def _credentials(cookie: str | None) -> tuple[str, str]:
    if not cookie or "." not in cookie:
        raise FlowError(401, "unauthorized", "no experiment session: call /startExperiment first")
    session_id, token = cookie.split(".", 1)
    return session_id, token


def _js_truthy(value: Any) -> bool:
    return value not in (None, False, 0, "")


def _stimulus(
    state: SessionState, written: dict[str, Any] | None, participant: str
) -> dict[str, Any]:
    """RemoteHRI's stimulus: the trial as the experiment file writes it (``written``: no
    defaults filled in, as RemoteHRI's server sent it; this project's client gets the
    normalised spec) and the keys RemoteHRI adds."""
    if state.trial is None:
        return {"Data": "Done"}
    return {
        **(state.trial.spec if written is None else written),
        "blockName": state.trial.block_name,
        "trialIndex": state.trial.trial_index,
        "trialId": state.trial.trial_id,
        "ParticipantID": participant,
        "TrialHeader": "Trial",
    }


@_legacy("GET", "/getExperimentName", responses=errors(404, 409, 422))
async def get_experiment_name(
    request: Request, catalog: CatalogDep, experiment: ExperimentQuery = None
) -> dict[str, str]:
    """RemoteHRI: the experiment's name."""
    return {"name": _experiment(catalog, request).name}


@_legacy("GET", "/startExperiment", responses=errors(404, 409, 422, 429))
async def start_experiment(
    request: Request,
    response: Response,
    direct: Direct,
    catalog: CatalogDep,
    settings: SettingsDep,
    cookie: LegacyCookie = None,
    user_agent: Annotated[str | None, Header()] = None,
) -> dict[str, str]:
    """RemoteHRI: start (or, under the resume policy, resume) the cookie's session."""
    params = dict(request.query_params)
    params.pop("experiment", None)
    experiment = _experiment(catalog, request)
    resume = _credentials(cookie) if cookie and "." in cookie else None
    started = await direct.start(experiment.slug, params, resume, user_agent, "remotehri")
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
        "Experiment": experiment.name,
        "Time": datetime.now(UTC).isoformat(),
    }


async def _read_body(request: Request, limit: int) -> bytes:
    """The request body, refused with 413 as soon as it grows past ``limit`` bytes."""
    too_large = FlowError(
        413,
        "invalid_request",
        f"Invalid request - the body is larger than {limit} bytes.",
        [("body", f"must be at most {limit} bytes")],
    )
    declared = request.headers.get("content-length", "")
    if declared.isdigit() and int(declared) > limit:
        raise too_large
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise too_large
        chunks.append(chunk)
    return b"".join(chunks)


def _parse_body(raw: bytes) -> dict[str, Any]:
    """The JSON object of a ``/getNextStimulus`` body (run off the event loop: it may be a MiB)."""
    try:
        body, clean = decode_checked(raw)
    except RecursionError:
        raise FlowError(
            422,
            "invalid_request",
            f"Invalid request - the body is nested deeper than {MAX_DEPTH} levels.",
            [("body", f"must be nested at most {MAX_DEPTH} levels deep")],
        ) from None
    except ValueError:  # not JSON, not UTF-8, or an integer of more than 4300 digits
        raise FlowError(400, "invalid_request", "Invalid request - the body is not JSON.") from None
    if not isinstance(body, dict):
        raise FlowError(400, "invalid_request", "Invalid request - the body must be a JSON object.")
    problems = [
        problem
        for key in STORED_KEYS
        if key in body and (not clean or deeper_than(body[key]))
        for problem in unstorable(body[key], key)
    ]
    if problems:
        raise FlowError(422, "invalid_request", "Invalid request - it cannot be stored.", problems)
    return body


@_legacy(
    "POST",
    "/getNextStimulus",
    response_model=dict[str, Any],
    responses=errors(400, 401, 404, 409, 422),
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {"application/json": {"schema": LEGACY_NEXT_STIMULUS}},
        }
    },
)
async def get_next_stimulus(
    request: Request,
    direct: Direct,
    settings: SettingsDep,
    cookie: LegacyCookie = None,
    experiment: ExperimentQuery = None,
) -> Response:
    """RemoteHRI: current stimulus, a key-press batch (``dumpQuery``), or an answer and the next."""
    return await next_stimulus(request, direct, settings)


async def next_stimulus(request: Request, direct: DirectFlow, settings: Settings) -> Response:
    """``/getNextStimulus``'s answer (also served by ``hot_paths`` without FastAPI's routing)."""
    slug = check_named(direct.catalog, request)
    session_id, token = _credentials(request.cookies.get(COOKIE))
    raw = await _read_body(request, settings.legacy_max_body_bytes)
    # A real answer is parsed in microseconds; only a big one is worth the thread hop that
    # keeps it off the event loop.
    if len(raw) <= INLINE_PARSE_BYTES:
        body = _parse_body(raw)
    else:
        body = await run_in_threadpool(_parse_body, raw)
    return await _next(direct, session_id, token, body, slug)


def _trial_index(body: dict[str, Any], answer: Any) -> int | None:
    index = body.get("trialIndex")
    if index is None and isinstance(answer, dict):
        index = answer.get("trialIndex")
    if isinstance(index, float) and index.is_integer() and index >= 0:
        index = int(index)  # 3.0: a whole number, as JSON Schema's "integer" has it
    if index is not None and (isinstance(index, bool) or not isinstance(index, int) or index < 0):
        raise FlowError(
            400,
            "invalid_request",
            "trialIndex must be a whole number, 0 or more",
            [("trialIndex", "must be a whole number, 0 or more")],
        )
    return index


def _rt_ms(latency: Any) -> float | None:
    """RemoteHRI's ``latency`` (seconds) in milliseconds; None when it is not a number >= 0."""
    if not isinstance(latency, int | float) or isinstance(latency, bool) or latency < 0:
        return None
    try:
        rt_ms = float(latency) * 1000.0
    except OverflowError:  # an integer literal beyond any float, e.g. 10**400
        rt_ms = math.inf
    if not math.isfinite(rt_ms):
        raise FlowError(
            422,
            "invalid_request",
            "latency is too large to be a response time",
            [("latency", "must be a finite number of seconds")],
        )
    return rt_ms


async def _next(
    direct: DirectFlow, session_id: str, token: str, body: dict[str, Any], slug: str | None
) -> Response:
    """The answer to a ``/getNextStimulus`` body, in one transaction: store a key-press batch
    (``dumpQuery``) or an answer, then describe the stimulus that follows (for a session of
    experiment ``slug`` when it is given)."""
    answer = body.get("answer")
    index = _trial_index(body, answer)
    progress = True
    submission: ResultSubmission | None = None
    batch = False
    if body.get("dumpQuery"):
        progress = not _js_truthy(answer)
        # Bound to the trial it names, so a batch that arrives after its trial's answer is
        # still filed under that trial (RemoteHRI filed it under the next one).
        batch = answer is not None
    elif _js_truthy(answer):
        submission = ResultSubmission(
            trial_index=0,  # the session's current trial unless the body names one
            trial_id="",
            response=answer,
            rt_ms=_rt_ms(body.get("latency")),
            client={k: body[k] for k in ("clockTime", "latency") if k in body},
        )

    def described(tx: DirectTransaction, session: SessionRow) -> Described:
        state = direct.describe(tx, session)
        written = None
        if state.trial is not None:
            experiment = direct.experiment(tx, session.experiment_version)
            written = experiment.trials[state.trial.trial_id].raw
        return state, written, session.pk

    def answered(tx: DirectTransaction) -> Described:
        session = direct.authenticate(tx, session_id, token, lock=submission is not None)
        bound(session, slug)
        if batch:
            direct.add_event_in(tx, session, "keypresses", answer, index)
        elif submission is not None:
            trial_index = session.current_index if index is None else index
            order = session.trial_order
            trial_id = order[trial_index]["trial_id"] if trial_index < len(order) else ""
            # A RemoteHRI client runs live trials itself: its answer is stored as
            # client-reported, never as the server's measurement.
            direct.store(
                tx,
                session,
                submission.model_copy(update={"trial_index": trial_index, "trial_id": trial_id}),
                validate=False,
                client_reported=True,
            )
        return described(tx, session)

    def current(tx: DirectTransaction) -> Described:
        session = direct.authenticate(tx, session_id, token)
        bound(session, slug)
        return described(tx, session)

    if batch or submission is not None:
        try:
            state, written, pk = await direct.write(answered)
        except Exception as error:
            if not is_duplicate(error):
                raise
            state, written, pk = await direct.read(current)  # a concurrent repeat stored it
    else:
        state, written, pk = await direct.read(current)
    answer = {"data": _stimulus(state, written, f"P{pk}"), "progress": progress}
    return Response(encode(answer), media_type="application/json")


@_legacy("GET", "/endExperiment", responses=errors(401, 404, 409, 422))
async def end_experiment(
    request: Request,
    response: Response,
    direct: Direct,
    catalog: CatalogDep,
    cookie: LegacyCookie = None,
    experiment: ExperimentQuery = None,
) -> dict[str, str]:
    """RemoteHRI: end the session (the data is already stored) and clear the cookie."""
    slug = check_named(catalog, request)
    name = _experiment(catalog, request).name if catalog.current else ""
    if cookie and "." in cookie:
        session_id, token = _credentials(cookie)

        def ended(tx: DirectTransaction) -> str:
            session = direct.authenticate(tx, session_id, token)
            bound(session, slug)
            state = direct.describe(tx, session)
            last = min(state.trial_index, max(state.trial_count - 1, 0))
            direct.add_event_in(tx, session, "end_experiment", {"status": state.status}, last)
            return state.experiment.name

        name = await direct.write(ended)
    response.delete_cookie(COOKIE)
    return {
        "Data": "Experiment session terminated",
        "Experiment": name,
        "Time": datetime.now(UTC).isoformat(),
    }


@_legacy(
    "GET",
    "/showSessionData",
    dependencies=[Admin],
    response_model=dict[str, Any],
    responses=errors(401, 403, 404, 409, 422, 429),
)
def show_session_data(
    request: Request,
    flow: Flow,
    catalog: CatalogDep,
    session: str | None = None,
    cookie: LegacyCookie = None,
    experiment: ExperimentQuery = None,
) -> dict[str, Any]:
    """RemoteHRI: the session's data so far (RemoteHRI's ``sessdata``, the document of
    ``export --format remotehri``): the cookie's session, or the one ``?session=`` names.
    Unlike RemoteHRI's, only with the admin token."""
    slug = check_named(catalog, request)
    with flow.database.reader() as db:
        if session is None:
            if not cookie or "." not in cookie:
                raise FlowError(
                    401,
                    "unauthorized",
                    "no experiment session: send RemoteHRI's session cookie or ?session=<id>",
                )
            found = flow.authenticate(db, *_credentials(cookie))
        else:
            query = select(ParticipantSession).where(ParticipantSession.id == session)
            named = db.scalars(query).first()
            if named is None:
                raise FlowError(
                    404,
                    "not_found",
                    f"no session {session!r}",
                    [("session", "is not the id of a session")],
                )
            found = named
        bound(found, slug)
        for _, document in remotehri_documents(db, catalog, found.experiment_slug):
            if document["SessionID"] == found.id:
                return document
    raise FlowError(404, "not_found", f"no data for session {found.id!r}")
