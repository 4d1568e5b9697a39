"""Direct transactions (server.persistence.direct): rows the ORM reads back as its own, one
queue of SQLite writers that never blocks the event loop, and failures that stay their own."""

from __future__ import annotations

import asyncio
import sqlite3
import threading
import time
from collections.abc import Callable, Iterator
from datetime import UTC, datetime, timedelta
from pathlib import Path

import pytest
from sqlalchemy import select, text

from server.core.db import Database
from server.persistence.direct import DirectDatabase, DirectTransaction, is_duplicate
from server.persistence.models import ParticipantSession, SessionEvent, TrialResult
from server.persistence.schema import upgrade
from server.persistence.session_rows import find_session, insert_event
from server.services.catalog import Catalog, load_all
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.participants import ParticipantFlow
from server.services.views import ResultSubmission
from tests.server.flow_fixtures import write_experiment
from tests.support import sqlite_url


@pytest.fixture
def flow(tmp_path: Path, database_url: str) -> Iterator[ParticipantFlow]:
    database = Database(database_url)
    upgrade(database)
    catalog = Catalog(database, load_all([write_experiment(tmp_path)]))
    catalog.register()
    yield ParticipantFlow(database, catalog)
    database.dispose()


def test_rows_written_directly_are_the_orms_rows(flow: ParticipantFlow) -> None:
    before = datetime.now(UTC)
    started = flow.start("flow", {"PROLIFIC_PID": "p-1", "STUDY_ID": "s-ü"}, via="api")
    direct = DirectFlow(flow)
    state = asyncio.run(direct.state(started.session.id, started.token))
    assert state.trial is not None
    submission = ResultSubmission(
        trial_index=0, trial_id=state.trial.trial_id, response={"agreed": True}, rt_ms=12.5
    )
    after = asyncio.run(direct.record(started.session.id, started.token, submission))
    assert after.trial_index == 1

    with flow.database.reader() as db:
        session = db.scalars(
            select(ParticipantSession).where(ParticipantSession.id == started.session.id)
        ).one()
        result = db.scalars(select(TrialResult)).one()
        kinds = [e.kind for e in db.scalars(select(SessionEvent))]
    assert (session.prolific_pid, session.study_id) == ("p-1", "s-ü")
    assert session.url_params == {"PROLIFIC_PID": "p-1", "STUDY_ID": "s-ü"}
    assert session.current_index == 1 and session.status == "active"
    assert session.trial_order == started.session.trial_order
    for moment in (session.started_at, result.started_at, result.ended_at):
        aware = moment if moment.tzinfo else moment.replace(tzinfo=UTC)
        assert before - timedelta(seconds=1) <= aware <= datetime.now(UTC)
    assert result.response == {"agreed": True} and result.rt_ms == 12.5
    assert result.result_source == "client" and result.client == {}
    assert kinds == ["started"]


def test_the_orms_changes_are_read_directly(flow: ParticipantFlow) -> None:
    started = flow.start("flow", {"PROLIFIC_PID": "p-2"})
    with flow.database.transaction() as db:
        row = db.scalars(
            select(ParticipantSession).where(ParticipantSession.id == started.session.id)
        ).one()
        row.current_index = 3
        row.status = "completed"

    found = asyncio.run(flow.direct.read(lambda tx: find_session(tx, started.session.id)))
    assert found is not None
    assert (found.current_index, found.status) == (3, "completed")
    assert found.started_at.tzinfo is not None
    assert found.started_at == started.session.started_at


def test_a_failing_write_is_rolled_back_alone(flow: ParticipantFlow) -> None:
    started = flow.start("flow", {"PROLIFIC_PID": "p-3"})
    pk = started.session.pk

    def event(kind: str, fail: bool = False) -> Callable[[DirectTransaction], None]:
        def job(tx: DirectTransaction) -> None:
            insert_event(tx, pk, 0, kind, {"n": kind}, datetime.now(UTC))
            if fail:
                raise FlowError(409, "out_of_order", "refused after writing")

        return job

    async def writes() -> list[BaseException | None]:
        return await asyncio.gather(  # type: ignore[return-value]
            flow.direct.write(event("a")),
            flow.direct.write(event("b", fail=True)),
            flow.direct.write(event("c")),
            return_exceptions=True,
        )

    outcomes = asyncio.run(writes())
    assert outcomes[0] is None and outcomes[2] is None
    assert isinstance(outcomes[1], FlowError)
    with flow.database.reader() as db:
        kinds = [e.kind for e in db.scalars(select(SessionEvent).order_by(SessionEvent.pk))]
    # Concurrent transactions commit in any order (on PostgreSQL each has its connection).
    assert sorted(kinds) == ["a", "c", "started"]


_COPY_RESULTS = (  # each copy repeats its (session, trial): a unique violation
    "INSERT INTO trial_results (session_pk, trial_index, trial_id, trial_type, response, "
    "started_at, ended_at, time_elapsed_ms, client, experiment_version, result_source) "
    "SELECT session_pk, trial_index, trial_id, trial_type, response, started_at, ended_at, "
    "time_elapsed_ms, client, experiment_version, result_source FROM trial_results"
)


def _answered_session(flow: ParticipantFlow, person: str) -> int:
    """A started session with its first trial answered; its pk."""
    started = flow.start("flow", {"PROLIFIC_PID": person})
    direct = DirectFlow(flow)
    state = asyncio.run(direct.state(started.session.id, started.token))
    assert state.trial is not None
    submission = ResultSubmission(
        trial_index=0, trial_id=state.trial.trial_id, response={"agreed": True}
    )
    asyncio.run(direct.record(started.session.id, started.token, submission))
    return started.session.pk


def _event_kinds(flow: ParticipantFlow) -> list[str]:
    with flow.database.reader() as db:
        return [e.kind for e in db.scalars(select(SessionEvent).order_by(SessionEvent.pk))]


def test_a_statement_that_fails_at_the_database_keeps_nothing_of_its_transaction(
    flow: ParticipantFlow,
) -> None:
    """On PostgreSQL a statement without rows to read is sent with the next read or with the
    COMMIT: its failure still comes out of ``write`` as the driver's unique violation (which
    the hot path answers), nothing of the transaction is kept, the reads in between see the
    transaction's own writes, and the connection serves the next transaction."""
    pk = _answered_session(flow, "p-4")
    before = _event_kinds(flow)
    seen: list[int] = []

    def job(tx: DirectTransaction) -> None:
        insert_event(tx, pk, 0, "first", {}, datetime.now(UTC))
        row = tx.one("SELECT COUNT(*) FROM session_events WHERE kind = ?", ("first",))
        assert row is not None
        seen.append(row[0])
        insert_event(tx, pk, 0, "second", {}, datetime.now(UTC))
        tx.execute(_COPY_RESULTS)

    with pytest.raises(Exception) as raised:
        asyncio.run(flow.direct.write(job))
    assert is_duplicate(raised.value), raised.value
    assert seen == [1]
    assert _event_kinds(flow) == before
    asyncio.run(
        flow.direct.write(lambda tx: insert_event(tx, pk, 0, "after", {}, datetime.now(UTC)))
    )
    assert _event_kinds(flow) == [*before, "after"]


def test_a_job_that_raises_after_its_writes_keeps_none_of_them(flow: ParticipantFlow) -> None:
    pk = _answered_session(flow, "p-5")
    before = _event_kinds(flow)

    def job(tx: DirectTransaction) -> None:
        insert_event(tx, pk, 0, "written", {}, datetime.now(UTC))
        assert tx.one("SELECT 1") is not None
        insert_event(tx, pk, 0, "queued", {}, datetime.now(UTC))
        raise FlowError(409, "out_of_order", "refused after writing")

    with pytest.raises(FlowError):
        asyncio.run(flow.direct.write(job))
    assert _event_kinds(flow) == before


@pytest.mark.postgres
def test_a_transaction_cancelled_mid_round_trip_keeps_nothing_and_spoils_no_connection(
    tmp_path: Path, make_database_url: Callable[[str], str]
) -> None:
    database = Database(make_database_url("postgresql"))
    upgrade(database)
    catalog = Catalog(database, load_all([write_experiment(tmp_path)]))
    catalog.register()
    flow = ParticipantFlow(database, catalog)
    pk = flow.start("flow", {"PROLIFIC_PID": "p-6"}).session.pk
    before = _event_kinds(flow)

    def slow(tx: DirectTransaction) -> None:
        insert_event(tx, pk, 0, "cancelled", {}, datetime.now(UTC))
        tx.one("SELECT pg_sleep(30)")

    def sleeping() -> list[int]:
        """The backends of this database running the job's sleep."""
        with database.reader() as db:
            query = (
                "SELECT pid FROM pg_stat_activity WHERE datname = current_database() "
                "AND pid <> pg_backend_pid() AND query LIKE '%pg_sleep(30)%'"
            )
            return list(db.execute(text(query)).scalars())

    async def cancelled_then_written() -> None:
        task = asyncio.ensure_future(flow.direct.write(slow))
        deadline = time.monotonic() + 30
        while not (backends := await asyncio.to_thread(sleeping)):
            assert time.monotonic() < deadline, "the job's query never ran"
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task
        with database.transaction() as db:  # the server would sleep on for 30 s
            db.execute(text("SELECT pg_terminate_backend(:pid)"), {"pid": backends[0]})
        for _ in range(3):  # every connection the loop keeps still works
            await flow.direct.write(
                lambda tx: insert_event(tx, pk, 0, "after", {}, datetime.now(UTC))
            )

    try:
        asyncio.run(cancelled_then_written())
        assert _event_kinds(flow) == [*before, "after", "after", "after"]
    finally:
        database.dispose()


def test_sqlite_writes_queue_behind_a_writer_without_blocking_the_loop(tmp_path: Path) -> None:
    """Another process holds SQLite's write lock: the write waits in the writer thread's
    queue, the event loop keeps running, and the write lands once the lock is free."""
    database = Database(sqlite_url(tmp_path))
    upgrade(database)
    catalog = Catalog(database, load_all([write_experiment(tmp_path)]))
    catalog.register()
    flow = ParticipantFlow(database, catalog)
    started = flow.start("flow", {"PROLIFIC_PID": "p-4"})
    other = sqlite3.connect(str(database.engine.url.database), isolation_level=None)
    other.execute("BEGIN IMMEDIATE")  # another process's writer
    direct = DirectDatabase(database)

    def job(tx: DirectTransaction) -> str:
        insert_event(tx, started.session.pk, 0, "queued", {}, datetime.now(UTC))
        return threading.current_thread().name

    async def scenario() -> tuple[int, str]:
        write = asyncio.ensure_future(direct.write(job))
        ticks = 0
        while ticks < 20:  # the loop keeps its turns while the write waits
            await asyncio.sleep(0)
            ticks += 1
        assert not write.done()
        other.execute("COMMIT")
        return ticks, await asyncio.wait_for(write, 30)

    ticks, thread = asyncio.run(scenario())
    assert ticks == 20 and thread == "sqlite-writer"
    with database.reader() as db:
        assert [e.kind for e in db.scalars(select(SessionEvent))] == ["started", "queued"]
    other.close()
    database.dispose()


def test_a_write_holds_back_while_an_orm_transaction_of_the_process_writes(
    tmp_path: Path,
) -> None:
    """The process-wide write lock: an ORM transaction on another thread and a direct write
    take turns (no 'database is locked' after a busy timeout)."""
    database = Database(sqlite_url(tmp_path))
    upgrade(database)
    catalog = Catalog(database, load_all([write_experiment(tmp_path)]))
    catalog.register()
    flow = ParticipantFlow(database, catalog)
    started = flow.start("flow", {"PROLIFIC_PID": "p-5"})
    inside, release = threading.Event(), threading.Event()

    def orm_writer() -> None:
        with database.transaction() as db:
            db.add(
                SessionEvent(session_pk=started.session.pk, trial_index=0, kind="orm", payload={})
            )
            db.flush()
            inside.set()
            release.wait(30)

    thread = threading.Thread(target=orm_writer)
    thread.start()
    assert inside.wait(30)

    def job(tx: DirectTransaction) -> None:
        insert_event(tx, started.session.pk, 0, "direct", {}, datetime.now(UTC))

    async def scenario() -> None:
        write = asyncio.ensure_future(flow.direct.write(job))
        await asyncio.sleep(0)
        assert not write.done()
        release.set()
        await asyncio.wait_for(write, 30)

    asyncio.run(scenario())
    thread.join(30)
    with database.reader() as db:
        kinds = [e.kind for e in db.scalars(select(SessionEvent).order_by(SessionEvent.pk))]
    assert kinds == ["started", "orm", "direct"]
    database.dispose()
