"""The process's one step writer, on a real database: the steps of many trials in one
transaction, a replaced trial's rows dropped and its loop told, rows the database refuses
costing only their own trial, and a finish queued behind the trial's earlier steps."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Iterator
from typing import Any

import pytest
from sqlalchemy import event, func, select

from server.core.db import Database
from server.persistence.models import ExperimentVersion, LiveRun, ParticipantSession, TrialStep
from server.persistence.schema import upgrade
from server.services.live.step_rows import EncodedStep, encode_json
from server.services.live.step_writer import StepWriter, StorageLost, TrialLog


@pytest.fixture
def database(database_url: str) -> Iterator[Database]:
    """A migrated database holding three sessions, each with a live trial 0 at generation 1."""
    db = Database(database_url)
    upgrade(db)
    with db.transaction() as session:
        session.add(ExperimentVersion(version="v1", slug="s", name="S", document={}))
        session.flush()
        for pk in (1, 2, 3):
            session.add(
                ParticipantSession(
                    pk=pk,
                    id=f"session-{pk}",
                    token_hash="-",
                    experiment_slug="s",
                    experiment_version="v1",
                    seed=pk,
                    trial_order=[],
                    url_params={},
                )
            )
        session.flush()
        for pk in (1, 2, 3):
            session.add(LiveRun(session_pk=pk, trial_index=0, generation=1, seed=pk))
    yield db
    db.dispose()


def _rows(session_pk: int, ticks: range, keys: list[str] | None = None) -> list[EncodedStep]:
    """Rows of ``ticks`` of session ``session_pk``'s trial 0."""
    return [
        EncodedStep(
            session_pk=session_pk,
            trial_index=0,
            tick=tick,
            t=tick / 60,
            snapshot=encode_json({"x": tick}),
            input=encode_json({"keys": keys or [], "seq": tick}),
            command=encode_json({"velocity": [1.0]}),
            mode=None,
            events="[]",
            assistance="null",
        )
        for tick in ticks
    ]


def _stored(database: Database) -> dict[int, list[int]]:
    """Stored ticks by session pk."""
    with database.reader() as db:
        rows = db.execute(
            select(TrialStep.session_pk, TrialStep.tick).order_by(
                TrialStep.session_pk, TrialStep.tick
            )
        )
        found: dict[int, list[int]] = {}
        for pk, tick in rows:
            found.setdefault(pk, []).append(tick)
        return found


class Heard:
    """What the writer told the loop about each trial, with an event per message."""

    def __init__(self) -> None:
        self.said: list[tuple[int, str]] = []
        self.event = asyncio.Event()

    def log(self, session_pk: int, generation: int = 1) -> TrialLog:
        def replaced() -> None:
            self.said.append((session_pk, "replaced"))
            self.event.set()

        def lost(message: str) -> None:
            self.said.append((session_pk, message))
            self.event.set()

        return TrialLog((session_pk, 0), generation, replaced, lost)

    async def until(self, count: int) -> None:
        while len(self.said) < count:
            self.event.clear()
            await asyncio.wait_for(self.event.wait(), 10)


def _commits(database: Database) -> list[int]:
    """A list that grows by one with every commit on ``database``'s engine."""
    commits: list[int] = []
    event.listen(database.engine, "commit", lambda _connection: commits.append(1))
    return commits


def test_one_transaction_stores_the_steps_of_every_trial(database: Database) -> None:
    writer = StepWriter(database)
    commits = _commits(database)

    async def run() -> None:
        heard = Heard()
        logs = [heard.log(pk) for pk in (1, 2, 3)]
        for log in logs:
            writer.track(log)
            log.rows += _rows(log.key[0], range(1, 16))
        writer.hand_over()
        assert all(not log.rows for log in logs)
        # A call waits for every batch queued before it.
        await writer.call(logs[0], lambda: None)
        for log in logs:
            writer.untrack(log)
        assert heard.said == []

    asyncio.run(run())
    assert _stored(database) == {pk: list(range(1, 16)) for pk in (1, 2, 3)}
    assert len(commits) == 1
    writer.close()


def test_a_replaced_trial_loses_its_rows_and_its_loop_hears_of_it(database: Database) -> None:
    writer = StepWriter(database)
    with database.transaction() as db:
        run = db.get(LiveRun, (2, 0))
        assert run is not None
        run.generation = 2  # another connection opened session 2's trial

    async def run_writer() -> None:
        heard = Heard()
        current, replaced = heard.log(1), heard.log(2)
        current.rows += _rows(1, range(1, 11))
        replaced.rows += _rows(2, range(1, 11))
        writer.track(current)
        writer.track(replaced)
        writer.hand_over()
        await heard.until(1)
        assert heard.said == [(2, "replaced")] and replaced.replaced
        # Its later rows are dropped without asking the database again.
        await writer.store(replaced, _rows(2, range(11, 20)))
        await writer.store(current, _rows(1, range(11, 20)))

    asyncio.run(run_writer())
    assert _stored(database) == {1: list(range(1, 20))}
    writer.close()


def test_rows_the_database_refuses_cost_only_their_own_trial(database: Database) -> None:
    writer = StepWriter(database)

    async def run() -> None:
        heard = Heard()
        good, bad = heard.log(1), heard.log(3)
        await writer.store(bad, _rows(3, range(1, 6)))
        writer.track(good)
        writer.track(bad)
        good.rows += _rows(1, range(1, 11))
        bad.rows += _rows(3, range(5, 11))  # tick 5 again: the unique constraint refuses it
        writer.hand_over()
        await heard.until(1)
        assert heard.said[0][0] == 3 and "could not be stored" in heard.said[0][1]
        # What comes after the refused rows is dropped too (no gap for a reconnect to skip),
        # and the trial's finish is refused; the other trial goes on.
        good.rows += _rows(1, range(11, 16))
        bad.rows += _rows(3, range(11, 16))
        writer.hand_over()
        with pytest.raises(StorageLost):
            await writer.call(bad, lambda: None)
        await writer.call(good, lambda: None)

    asyncio.run(run())
    assert _stored(database) == {1: list(range(1, 16)), 3: list(range(1, 6))}
    writer.close()


def test_a_call_runs_in_the_writer_thread_after_the_trials_earlier_steps(
    database: Database,
) -> None:
    writer = StepWriter(database)

    def count_then_thread() -> tuple[int, str]:
        with database.reader() as db:
            stored = db.scalar(select(func.count()).select_from(TrialStep))
        return int(stored or 0), threading.current_thread().name

    async def run() -> Any:
        log = Heard().log(1)
        writer.track(log)
        for batch in (range(1, 11), range(11, 21), range(21, 31)):
            log.rows += _rows(1, batch)
            writer.hand_over()
        writer.untrack(log)
        return await writer.call(log, count_then_thread)

    stored, thread = asyncio.run(run())
    assert stored == 30 and thread == "remotehri-step-writer"
    writer.close()


def test_a_trials_rows_go_to_the_writer_once_they_hold_half_a_second(
    database: Database,
) -> None:
    # A lock-step bot outruns the wall-clock interval: its rows go by count, not by time.
    writer = StepWriter(database, interval_s=3600.0)

    def stored() -> int:
        with database.reader() as db:
            return int(db.scalar(select(func.count()).select_from(TrialStep)) or 0)

    async def run() -> tuple[int, int]:
        log = TrialLog((1, 0), 1, lambda: None, lambda _message: None, batch_rows=30)
        writer.track(log)
        for row in _rows(1, range(1, 76)):
            writer.add(log, row)
        written = await writer.call(log, stored)
        writer.untrack(log)
        return written, len(log.rows)

    assert asyncio.run(run()) == (60, 15)
    writer.close()
