"""The participant flow's rules: start or resume a session, serve the current trial, store
results.

No participant state lives in process memory between requests: every call reads the session
from the database, so any server process sharing the database can serve any participant.
Starting runs on direct SQL (``server.persistence.direct``); the rules for results and views
(``admit``, ``check_result``, ``progress``, ``view``) are shared by the HTTP hot path
(``server.services.direct_flow``) and the live loop's ORM transactions (``store``,
``describe``).
"""

from __future__ import annotations

import hashlib
import hmac
import secrets
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from functools import partial
from typing import Any, Protocol

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.core.db import Database
from server.core.experiment_file import PARTICIPANT_ID_PARAMETERS, Experiment, TrialDefinition
from server.core.required_input import required_input
from server.persistence import session_rows as rows
from server.persistence.direct import DirectDatabase, DirectTransaction, is_duplicate
from server.persistence.models import ParticipantSession, TrialResult
from server.persistence.session_rows import SessionRow
from server.services.catalog import Catalog, UnknownExperiment
from server.services.device_settings import session_input_spec
from server.services.errors import FlowError
from server.services.json_values import unstorable
from server.services.ordering import build_order
from server.services.views import (
    Completion,
    ExperimentRef,
    ResultSubmission,
    SessionState,
    TrialView,
)
from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec

MAX_PARAM_LENGTH = 200

# The key space of the advisory locks that serialise one person's session starts (PostgreSQL).
_PG_START_LOCKS = 0x52485354
# RemoteHRI's pre-experiment form sends age, sex, hand and race as a, s, h, r.
REMOTEHRI_FORM_PARAMETERS = {
    "a": "Age",
    "s": "Sex",
    "h": "Hand",
    "r": "Race",
    "c": "Coursework",
    "l": "Language",
}
_COLUMN_FOR_PARAM = {
    "PROLIFIC_PID": "prolific_pid",
    "STUDY_ID": "study_id",
    "SESSION_ID": "prolific_session_id",
    "workerId": "worker_id",
    "assignmentId": "assignment_id",
    "hitId": "hit_id",
}


def _hash(token: str) -> str:
    # surrogatepass: a token sent as JSON may hold a lone surrogate; it still hashes (and
    # matches nothing) instead of raising.
    return hashlib.sha256(token.encode("utf-8", "surrogatepass")).hexdigest()


def is_session_id(session_id: str) -> bool:
    """Whether ``session_id`` could name a session (ids are hex: anything else names none,
    and a NUL never reaches SQL)."""
    return session_id.isascii() and session_id.isalnum()


def token_matches(token_hash: str, token: str | None) -> bool:
    """Whether ``token`` is the token whose hash is ``token_hash`` (in constant time)."""
    return token is not None and hmac.compare_digest(token_hash, _hash(token))


def unauthorized() -> FlowError:
    """The same refusal whether the session id exists or the token is wrong."""
    return FlowError(401, "unauthorized", "unknown session or wrong token")


def _now() -> datetime:
    return datetime.now(UTC)


def _aware(moment: datetime) -> datetime:
    # SQLite hands back naive datetimes; everything stored is UTC.
    return moment if moment.tzinfo else moment.replace(tzinfo=UTC)


@dataclass(frozen=True)
class Started:
    session: SessionRow
    token: str
    resumed: bool


class SessionLike(Protocol):
    """What the flow reads of a session: the ORM row or ``session_rows.SessionRow``."""

    pk: int
    id: str
    experiment_version: str
    trial_order: list[Any]
    current_index: int
    current_started_at: datetime
    status: str
    started_at: datetime
    via: str


@dataclass(frozen=True)
class Admitted:
    """A result that may be stored: by whom it was produced ("client" or "server") and
    whether it must fit its trial."""

    source: str
    validate: bool


@dataclass(frozen=True)
class Progress:
    """Where a session stands after a result: its next trial index, status and end."""

    current_index: int
    status: str
    ended_at: datetime | None


@dataclass(frozen=True)
class _StartRequest:
    """What a start asks for: the recorded link parameters and whom they name, the stored
    credentials, the hash of the client's start key, and where it came from."""

    params: dict[str, str]
    external_id: str | None
    resume: tuple[str, str] | None
    start_key_hash: str | None
    user_agent: str | None
    via: str


class ParticipantFlow:
    """Participant-facing operations over one database and catalog."""

    def __init__(self, database: Database, catalog: Catalog) -> None:
        self.database = database
        self.catalog = catalog
        self.direct = DirectDatabase(database)

    # -- starting and resuming -------------------------------------------------------------

    def start(
        self,
        slug: str,
        url_params: dict[str, str],
        resume: tuple[str, str] | None = None,
        user_agent: str | None = None,
        via: str = "api",
        start_key: str | None = None,
    ) -> Started:
        """Start a session, or resume one under the experiment's resume policy.

        Only the stored credentials (``resume``: session id and token) resume a session, or a
        retried start's ``start_key`` the session that start made; a participant id alone
        never hands one over (see ``start_in``).
        """
        job = self.start_job(slug, url_params, resume, user_agent, via, start_key)
        for attempt in range(2):
            try:
                return self.direct.write_blocking(job)
            except Exception as error:
                # Another request started this external id at the same moment: its session now
                # exists, so the second attempt sees it and decides again.
                if attempt or not is_duplicate(error):
                    raise
        raise AssertionError("unreachable")

    def start_job(
        self,
        slug: str,
        url_params: dict[str, str],
        resume: tuple[str, str] | None,
        user_agent: str | None,
        via: str,
        start_key: str | None,
    ) -> Callable[[DirectTransaction], Started]:
        """``start``'s transaction, after checking what needs no database (the experiment and
        the link's parameters)."""
        try:
            experiment = self.catalog.get(slug)
        except UnknownExperiment:
            raise FlowError(404, "not_found", f"no experiment is served under {slug!r}") from None
        params = self._recorded_params(experiment, url_params, via)
        request = _StartRequest(
            params=params,
            external_id=next((params[k] for k in PARTICIPANT_ID_PARAMETERS if params.get(k)), None),
            resume=resume,
            start_key_hash=None if start_key is None else _hash(start_key),
            user_agent=user_agent,
            via=via,
        )
        return partial(self.start_in, experiment=experiment, request=request)

    def _recorded_params(
        self, experiment: Experiment, url_params: dict[str, str], via: str
    ) -> dict[str, str]:
        problems = unstorable(url_params, "url_params")
        if problems:
            raise FlowError(422, "invalid_request", "a URL parameter cannot be stored", problems)
        wanted = set(experiment.model.recordUrlParameters) | set(PARTICIPANT_ID_PARAMETERS)
        if via == "remotehri":
            wanted |= set(REMOTEHRI_FORM_PARAMETERS)
        problems = [
            (f"url_params.{k}", f"is longer than {MAX_PARAM_LENGTH} characters")
            for k, v in url_params.items()
            if k in wanted and len(v) > MAX_PARAM_LENGTH
        ]
        if problems:
            raise FlowError(422, "invalid_request", "a URL parameter is too long", problems)
        return {k: v for k, v in url_params.items() if k in wanted and v != ""}

    def _credentialed(
        self, tx: DirectTransaction, experiment: Experiment, request: _StartRequest
    ) -> SessionRow | None:
        """The session the stored credentials name, if they are right for this link."""
        if request.resume is None or not is_session_id(request.resume[0]):
            return None
        found = rows.find_session(tx, request.resume[0], lock=True)
        if (
            found is not None
            and found.experiment_slug == experiment.slug
            and token_matches(found.token_hash, request.resume[1])
            and self._same_person(found, request)
            # Replaced by a restart: the browser starts afresh.
            and found.status != "abandoned"
        ):
            return found
        return None

    @staticmethod
    def _same_person(session: SessionRow, request: _StartRequest) -> bool:
        # A browser shared by two people: the link names someone else.
        return request.external_id is None or session.external_id in (None, request.external_id)

    def _retried(
        self, tx: DirectTransaction, experiment: Experiment, request: _StartRequest
    ) -> SessionRow | None:
        """The session an earlier start with the same ``start_key`` made (its answer lost)."""
        if request.start_key_hash is None:
            return None
        found = rows.sessions_with_start_key(tx, experiment.slug, request.start_key_hash)
        return next((s for s in found if self._same_person(s, request)), None)

    def start_in(
        self, tx: DirectTransaction, experiment: Experiment, request: _StartRequest
    ) -> Started:
        """Resume, restart, or refuse by the resume policy; ``_create`` a session otherwise.

        With the stored credentials of an active session: ``resume`` returns it (same token),
        ``restart`` abandons it for a new attempt, ``block`` refuses. A retry of a start whose
        answer was lost (the same ``start_key``) gets the session that start made, with a new
        token. Otherwise a session of the same external id that is in progress is never
        touched: the start is refused (409 ``started_elsewhere``), or under
        ``crossDeviceStart: "new-attempt"`` gets a new session flagged as a repeated attempt.
        A finished external id is refused (409 ``already_participated``) unless the
        credentials name that finished session.
        """
        model, via = experiment.model, request.via
        own = self._credentialed(tx, experiment, request)
        token = request.resume[1] if request.resume is not None else ""  # used only with own
        if own is not None and own.status in ("completed", "declined"):
            return Started(own, token, True)
        # The person: the link's id, else that of the session the credentials name.
        person = request.external_id
        if person is None and own is not None:
            person = own.external_id
        self._take_turns(tx, experiment, person or request.start_key_hash)
        retried = self._retried(tx, experiment, request) if own is None else None
        if retried is not None:
            token = secrets.token_urlsafe(32)
            rows.set_token_hash(tx, retried, _hash(token))
            self._event(tx, retried, "resumed", {"via": via, "by": "start_key"})
            return Started(retried, token, True)
        earlier = self._attempts(tx, experiment, person)
        if any(s.status in ("completed", "declined") for s in earlier):
            raise FlowError(
                409,
                "already_participated",
                "You have already taken part in this study. Thank you!",
            )
        in_progress = own or next((s for s in earlier if s.status == "active"), None)
        if in_progress is not None and model.resumePolicy == "block":
            raise FlowError(
                409,
                "resume_blocked",
                "This study cannot be resumed once started. Please contact the "
                "researcher if you were interrupted.",
            )
        if own is not None:
            if model.resumePolicy == "resume":
                self._event(tx, own, "resumed", {"via": via})
                return Started(own, token, True)
            rows.abandon(tx, own, _now())
            self._event(tx, own, "abandoned", {"reason": "restart policy"})
        elif in_progress is not None:
            if model.crossDeviceStart != "new-attempt":
                raise FlowError(
                    409,
                    "started_elsewhere",
                    "This study is already in progress for you in another browser or on "
                    "another device. Please continue it there, or contact the researcher.",
                )
            self._event(tx, in_progress, "repeated_elsewhere", {"via": via})
        follows = in_progress or (earlier[-1] if earlier else None)
        started = self._create(
            tx, experiment, replace(request, external_id=person), earlier, follows
        )
        if in_progress is not None and own is None:
            self._event(
                tx,
                started.session,
                "repeated_attempt",
                {
                    "attempt": started.session.attempt,
                    "repeat_of": in_progress.id,
                    "reason": "started without the credentials of the session in progress",
                },
                0,
            )
        return started

    @staticmethod
    def _take_turns(tx: DirectTransaction, experiment: Experiment, person: str | None) -> None:
        """Serialise, until the transaction ends, the starts of one person (or start key)."""
        if person is None or not tx.postgresql:
            return  # SQLite's writers always take turns
        # Row locks cannot cover a session not yet inserted: concurrent starts of one person
        # take turns on an advisory lock instead.
        digest = hashlib.blake2b(f"{experiment.slug}\x00{person}".encode(), digest_size=4)
        tx.execute(
            "SELECT pg_advisory_xact_lock(CAST(? AS integer), CAST(? AS integer))",
            (_PG_START_LOCKS, int.from_bytes(digest.digest(), "big", signed=True)),
        )

    @staticmethod
    def _attempts(
        tx: DirectTransaction, experiment: Experiment, external_id: str | None
    ) -> list[SessionRow]:
        """Every session of ``external_id`` in this experiment, first attempt first."""
        if external_id is None:
            return []
        return rows.sessions_of_person(tx, experiment.slug, external_id)

    @staticmethod
    def _event(
        tx: DirectTransaction,
        session: SessionRow,
        kind: str,
        payload: dict[str, Any],
        trial_index: int | None = None,
    ) -> None:
        index = session.current_index if trial_index is None else trial_index
        rows.insert_event(tx, session.pk, index, kind, payload, _now())

    def _create(
        self,
        tx: DirectTransaction,
        experiment: Experiment,
        request: _StartRequest,
        earlier: list[SessionRow],
        follows: SessionRow | None,
    ) -> Started:
        """A new session: the attempt after ``earlier`` (the external id's sessions so far),
        recorded as a repeat of ``follows``."""
        seed = secrets.randbits(63)
        condition = self._assign_condition(tx, experiment, seed)
        order = list(build_order(experiment, seed, condition))
        if not order:
            raise FlowError(409, "invalid_request", f"condition {condition!r} leaves no trials")
        token = secrets.token_urlsafe(32)
        params = request.params
        session = rows.insert_session(
            tx,
            rows.NewSession(
                id=secrets.token_hex(16),
                token_hash=_hash(token),
                experiment_slug=experiment.slug,
                experiment_version=experiment.version,
                seed=seed,
                condition=condition,
                trial_order=order,
                external_id=request.external_id,
                attempt=max((s.attempt for s in earlier), default=0) + 1,
                repeat_of=follows.id if follows is not None else None,
                start_key_hash=request.start_key_hash,
                url_params=params,
                user_agent=(request.user_agent or "")[:1000] or None,
                via=request.via,
                started_at=_now(),
                recruitment={
                    column: params.get(param) for param, column in _COLUMN_FOR_PARAM.items()
                },
            ),
        )
        self._event(
            tx, session, "started", {"via": request.via, "seed": seed, "condition": condition}, 0
        )
        return Started(session, token, False)

    def _assign_condition(
        self, tx: DirectTransaction, experiment: Experiment, seed: int
    ) -> str | None:
        """The least-used condition so far (balanced assignment); ties broken by the seed."""
        conditions = experiment.model.conditions
        if not conditions:
            return None
        counts = Counter(dict.fromkeys(conditions, 0))
        for condition, count in rows.condition_counts(tx, experiment.slug).items():
            if condition is not None and condition in counts:
                counts[condition] = count
        fewest = min(counts.values())
        candidates = [c for c in conditions if counts[c] == fewest]
        return candidates[seed % len(candidates)]

    # -- reading --------------------------------------------------------------------------

    @staticmethod
    def _find(db: Session, session_id: str, lock: bool = False) -> ParticipantSession | None:
        if not is_session_id(session_id):
            return None
        query = select(ParticipantSession).where(ParticipantSession.id == session_id)
        if lock:
            query = query.with_for_update()
        return db.scalars(query).first()

    def authenticate(
        self, db: Session, session_id: str, token: str | None, lock: bool = False
    ) -> ParticipantSession:
        """The session if ``token`` is its token; the same error whether the id exists or not."""
        session = self._find(db, session_id, lock)
        if session is None or not token_matches(session.token_hash, token):
            raise unauthorized()
        return session

    def describe(self, db: Session, session: ParticipantSession) -> SessionState:
        """The participant's view of their session (current trial or completion). A trial's
        ``input`` is served with the settings of the session's device check, as the live
        trial's reader uses them (``device_settings.session_input_spec``)."""
        experiment = self.catalog.version(db, session.experiment_version)
        spec = None
        if session.status == "active" and session.current_index < len(session.trial_order):
            index = session.current_index
            definition = experiment.trials[session.trial_order[index]["trial_id"]]
            spec = session_input_spec(db, session, experiment, index, definition.spec)
        return self.view(experiment, session, spec)

    @classmethod
    def view(
        cls, experiment: Experiment, session: SessionLike, spec: TrialSpec | None
    ) -> SessionState:
        """``describe``'s state of ``session``, whose current trial (if active) is served with
        ``spec``."""
        order = session.trial_order
        trial = None
        if spec is not None:
            trial = cls.trial_view(experiment, order, session.current_index, spec)
        completion = None
        if session.status == "completed":
            model = experiment.model
            completion = Completion(
                code=model.completionCode,
                redirect_url=model.completionRedirectUrl,
                message=model.completionMessage,
            )
        elif session.status == "declined":
            declined = experiment.trials[order[session.current_index - 1]["trial_id"]].spec
            completion = Completion(
                code=None,
                redirect_url=None,
                message=declined.decline_message(),
            )
        elif session.status == "abandoned":
            completion = Completion(
                code=None, redirect_url=None, message="This session was replaced by a newer one."
            )
        return SessionState(
            session_id=session.id,
            status=session.status,
            experiment=ExperimentRef(
                slug=experiment.slug,
                name=experiment.name,
                files_base=f"/files/{experiment.slug}/",
                required_input=required_input(experiment),
            ),
            trial_index=session.current_index,
            trial_count=len(order),
            trial=trial,
            completion=completion,
        )

    @staticmethod
    def trial_view(
        experiment: Experiment, order: list[Any], index: int, spec: TrialSpec | None = None
    ) -> TrialView:
        """Trial ``index`` of ``order`` as the client sees it; ``spec`` replaces the file's
        (a spec adjusted for the session, e.g. by its device check)."""
        entry = order[index]
        definition = experiment.trials[entry["trial_id"]]
        if spec is not None:
            definition = replace(definition, spec=spec)
        return TrialView(
            trial_index=index,
            trial_id=definition.trial_id,
            trial_type=definition.trial_type,
            block_name=entry["block_name"],
            active=REGISTRY[definition.trial_type].active,
            spec=definition.served_spec(),
        )

    # -- recording ------------------------------------------------------------------------

    def store(
        self,
        db: Session,
        session: ParticipantSession,
        submission: ResultSubmission,
        validate: bool,
        client_reported: bool = False,
    ) -> None:
        """Store ``submission`` for ``session`` inside the caller's ORM transaction.

        ``validate``: this project's client posted it; it must fit the trial, and a live trial
        refuses it (the server measures that one). Without ``validate`` it is the live loop's
        server-measured result, or with ``client_reported`` a RemoteHRI client's answer, taken
        as it is (RemoteHRI's answers have their own shapes, and its client runs its worlds
        itself) on a session started through RemoteHRI's routes, validated on any other. The
        stored ``result_source`` says which: "server" for the live loop, else "client".
        """
        admitted = self.admit(session, submission, validate, client_reported)
        if admitted is None:
            return  # already stored: idempotent retry
        experiment = self.catalog.version(db, session.experiment_version)
        definition = self.check_result(experiment, session, submission, admitted)
        now = _now()
        db.add(
            TrialResult(
                session_pk=session.pk,
                trial_index=submission.trial_index,
                trial_id=definition.trial_id,
                trial_type=definition.trial_type,
                block_name=session.trial_order[submission.trial_index]["block_name"],
                response=submission.response,
                rt_ms=submission.rt_ms,
                started_at=_aware(session.current_started_at),
                ended_at=now,
                time_elapsed_ms=(now - _aware(session.started_at)).total_seconds() * 1000.0,
                client=submission.client,
                experiment_version=session.experiment_version,
                result_source=admitted.source,
            )
        )
        db.flush()  # the unique (session, trial index) constraint fires here, not at commit
        progress = self.progress(session, definition, submission, now)
        session.current_index = progress.current_index
        session.current_started_at = now
        session.updated_at = now
        session.status = progress.status
        if progress.ended_at is not None:
            session.ended_at = progress.ended_at

    @staticmethod
    def admit(
        session: SessionLike, submission: ResultSubmission, validate: bool, client_reported: bool
    ) -> Admitted | None:
        """Whether ``submission`` is validated and who produced it (``store``); None when its
        trial is already stored (a retry). Raises what a result of the session cannot be:
        unstorable, after the session ended, out of order, or of another trial."""
        if client_reported and session.via != "remotehri":
            validate = True
        index = submission.trial_index
        problems = unstorable(submission.response, "response") + unstorable(
            submission.client, "client"
        )
        if problems:
            raise FlowError(422, "invalid_request", "the result cannot be stored", problems)
        if index < session.current_index:
            return None
        if session.status != "active":
            raise FlowError(409, "session_ended", f"this session is {session.status}")
        if index > session.current_index:
            raise FlowError(
                409,
                "out_of_order",
                f"trial {index} is not the current trial ({session.current_index})",
                [("trial_index", f"expected {session.current_index}")],
            )
        expected_id = session.trial_order[index]["trial_id"]
        if submission.trial_id != expected_id:
            raise FlowError(
                409,
                "out_of_order",
                f"trial {index} of this session is {expected_id}, not {submission.trial_id}",
                [("trial_id", f"expected {expected_id!r}")],
            )
        return Admitted("client" if validate or client_reported else "server", validate)

    @staticmethod
    def check_result(
        experiment: Experiment, session: SessionLike, submission: ResultSubmission, how: Admitted
    ) -> TrialDefinition:
        """The trial ``submission`` answers, after checking that a validated result fits it:
        a live trial refuses it (the server measures that one; see ``store``)."""
        index = submission.trial_index
        definition = experiment.trials[session.trial_order[index]["trial_id"]]
        if how.validate:
            if REGISTRY[definition.trial_type].world is not None:
                raise FlowError(
                    409,
                    "live_trial",
                    f"trial {index} runs live: open /ws/sessions/{session.id}/trials/"
                    f"{index}; its result is stored when it ends",
                )
            problems = definition.spec.validate_response(submission.response)
            if problems:
                raise FlowError(
                    422, "invalid_response", "the response does not fit this trial", problems
                )
        return definition

    @staticmethod
    def progress(
        session: SessionLike,
        definition: TrialDefinition,
        submission: ResultSubmission,
        now: datetime,
    ) -> Progress:
        """Where the session stands once ``submission`` (of ``definition``) is stored."""
        index = submission.trial_index + 1
        if definition.spec.ends_session(submission.response):
            return Progress(index, "declined", now)
        if index >= len(session.trial_order):
            return Progress(index, "completed", now)
        return Progress(index, session.status, None)
