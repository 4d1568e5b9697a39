"""The participant flow's hot operations over direct SQL: read a session's state, store a
result, add an event, and RemoteHRI's answer-and-next in one transaction.

The rules are ``ParticipantFlow``'s own (``admit``, ``check_result``, ``progress``, ``view``
and the device-check settings are shared); only the statements differ: hand-written SQL in
the transactions of ``server.persistence.direct``, instead of the ORM, which cost most of a
request's CPU. Starting a session (rarer, and the most involved rules) stays on the ORM.
"""

from __future__ import annotations

from collections.abc import Callable
from datetime import UTC, datetime
from typing import Any, TypeVar

from server.core.experiment_file import Experiment
from server.persistence.direct import DirectTransaction, is_duplicate
from server.persistence.session_rows import (
    ResultRow,
    SessionRow,
    earlier_responses,
    find_session,
    insert_event,
    insert_result,
    move_on,
    stored_version,
    trial_attempt,
)
from server.services.device_settings import (
    check_types,
    checked_device,
    settings_of_checks,
    with_settings,
)
from server.services.errors import FlowError
from server.services.participants import (
    ParticipantFlow,
    Started,
    is_session_id,
    token_matches,
    unauthorized,
)
from server.services.views import ResultSubmission, SessionState

T = TypeVar("T")


class DirectFlow:
    """A session's state, results, events and start, on direct transactions."""

    def __init__(self, flow: ParticipantFlow) -> None:
        self.flow = flow
        self.catalog = flow.catalog
        self.database = flow.direct

    # -- inside a transaction -------------------------------------------------------------

    def authenticate(
        self, tx: DirectTransaction, session_id: str, token: str | None, lock: bool = False
    ) -> SessionRow:
        """``ParticipantFlow.authenticate`` on a direct transaction."""
        session = find_session(tx, session_id, lock) if is_session_id(session_id) else None
        if session is None or not token_matches(session.token_hash, token):
            raise unauthorized()
        return session

    def experiment(self, tx: DirectTransaction, version: str) -> Experiment:
        """The experiment ``version`` (``Catalog.version`` on a direct transaction)."""
        found = self.catalog.cached(version)
        if found is not None:
            return found
        stored = stored_version(tx, version)
        if stored is None:
            raise LookupError(f"experiment version {version} is not stored")
        return self.catalog.stored(version, *stored)

    def describe(self, tx: DirectTransaction, session: SessionRow) -> SessionState:
        """``ParticipantFlow.describe`` on a direct transaction."""
        experiment = self.experiment(tx, session.experiment_version)
        spec = None
        if session.status == "active" and session.current_index < len(session.trial_order):
            index = session.current_index
            spec = experiment.trials[session.trial_order[index]["trial_id"]].spec
            device = checked_device(spec)
            if device is not None:
                earlier = earlier_responses(tx, session.pk, check_types(), index)
                settings = settings_of_checks(experiment, earlier, device)
                spec = with_settings(spec, settings, f"session {session.id} trial {index}")
        return self.flow.view(experiment, session, spec)

    def store(
        self,
        tx: DirectTransaction,
        session: SessionRow,
        submission: ResultSubmission,
        validate: bool,
        client_reported: bool = False,
    ) -> None:
        """``ParticipantFlow.store`` on a direct transaction (``session`` moves on)."""
        admitted = self.flow.admit(session, submission, validate, client_reported)
        if admitted is None:
            return
        experiment = self.experiment(tx, session.experiment_version)
        definition = self.flow.check_result(experiment, session, submission, admitted)
        now = datetime.now(UTC)
        insert_result(
            tx,
            session,
            ResultRow(
                trial_index=submission.trial_index,
                trial_id=definition.trial_id,
                trial_type=definition.trial_type,
                block_name=session.trial_order[submission.trial_index]["block_name"],
                response=submission.response,
                rt_ms=submission.rt_ms,
                ended_at=now,
                time_elapsed_ms=(now - session.started_at).total_seconds() * 1000.0,
                client=submission.client,
                result_source=admitted.source,
            ),
        )
        progress = self.flow.progress(session, definition, submission, now)
        session.current_index = progress.current_index
        session.current_started_at = now
        session.status = progress.status
        move_on(tx, session, progress.ended_at)

    def add_event_in(
        self,
        tx: DirectTransaction,
        session: SessionRow,
        kind: str,
        payload: Any,
        trial_index: int | None,
    ) -> None:
        """Store a session event (e.g. a batch of RemoteHRI key presses) of an authenticated
        ``session``, bound to trial ``trial_index`` (its current trial if None)."""
        index = session.current_index if trial_index is None else trial_index
        count = max(len(session.trial_order), 1)
        if not 0 <= index < count:
            raise FlowError(
                409,
                "out_of_order",
                f"trial index {index} is not in this session",
                [("trial_index", f"must be below {count}")],
            )
        attempt = trial_attempt(tx, session.pk, index) if kind == "keypresses" else None
        insert_event(tx, session.pk, index, kind, payload, datetime.now(UTC), attempt)

    # -- whole operations -----------------------------------------------------------------

    async def read(self, job: Callable[[DirectTransaction], T]) -> T:
        """Run ``job`` in a read transaction."""
        return await self.database.read(job)

    async def write(self, job: Callable[[DirectTransaction], T]) -> T:
        """Run ``job`` in a write transaction; it is committed when this returns."""
        return await self.database.write(job)

    async def start(
        self,
        slug: str,
        url_params: dict[str, str],
        resume: tuple[str, str] | None = None,
        user_agent: str | None = None,
        via: str = "api",
        start_key: str | None = None,
    ) -> Started:
        """``ParticipantFlow.start`` without blocking a thread on the writer."""
        job = self.flow.start_job(slug, url_params, resume, user_agent, via, start_key)
        try:
            return await self.write(job)
        except Exception as error:
            if not is_duplicate(error):
                raise
        # Another request started this external id at the same moment: its session now
        # exists, so the second attempt sees it and decides again.
        return await self.write(job)

    async def state(self, session_id: str, token: str | None) -> SessionState:
        """The participant's view of their session."""
        return await self.read(
            lambda tx: self.describe(tx, self.authenticate(tx, session_id, token))
        )

    async def record(
        self,
        session_id: str,
        token: str | None,
        submission: ResultSubmission,
        validate: bool = True,
        client_reported: bool = False,
    ) -> SessionState:
        """Store one result, once, in one transaction; return the state that follows.

        Re-posting a stored trial index stores nothing and returns the current state, so a
        client may retry freely (``ParticipantFlow.store`` says what is validated).
        """

        def job(tx: DirectTransaction) -> SessionState:
            session = self.authenticate(tx, session_id, token, lock=True)
            self.store(tx, session, submission, validate, client_reported)
            return self.describe(tx, session)

        try:
            return await self.write(job)
        except Exception as error:
            if not is_duplicate(error):
                raise
            return await self.state(session_id, token)
