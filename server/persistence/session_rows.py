"""The participant hot path's statements: sessions, results and events as direct SQL.

The same rows the ORM models of ``server.persistence.models`` map (a test checks both read
each other's); only what the hot path needs: find a session, store a result and move the
session on, add an event, and read the session's earlier device checks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from server.persistence.direct import DirectTransaction

_SESSION_COLUMNS = (
    "pk, id, token_hash, experiment_slug, experiment_version, trial_order, current_index, "
    "current_started_at, status, started_at, via, external_id, attempt"
)


@dataclass
class SessionRow:
    """A ``participant_sessions`` row as the hot path reads it."""

    pk: int
    id: str
    token_hash: str
    experiment_slug: str
    experiment_version: str
    trial_order: list[Any]
    current_index: int
    current_started_at: datetime
    status: str
    started_at: datetime
    via: str
    external_id: str | None
    attempt: int


def _session(tx: DirectTransaction, row: tuple[Any, ...]) -> SessionRow:
    return SessionRow(
        pk=row[0],
        id=row[1],
        token_hash=row[2],
        experiment_slug=row[3],
        experiment_version=row[4],
        trial_order=tx.from_json(row[5]),
        current_index=row[6],
        current_started_at=tx.from_moment(row[7]),
        status=row[8],
        started_at=tx.from_moment(row[9]),
        via=row[10],
        external_id=row[11],
        attempt=row[12],
    )


def find_session(tx: DirectTransaction, session_id: str, lock: bool = False) -> SessionRow | None:
    """The session with id ``session_id`` (locked for the transaction with ``lock``)."""
    row = tx.one(
        f"SELECT {_SESSION_COLUMNS} FROM participant_sessions WHERE id = ?"
        + (tx.lock_clause() if lock else ""),
        (session_id,),
    )
    return None if row is None else _session(tx, row)


def sessions_with_start_key(tx: DirectTransaction, slug: str, key_hash: str) -> list[SessionRow]:
    """The sessions of experiment ``slug`` a start with this start-key hash made (but for
    abandoned ones), newest first, locked."""
    rows = tx.all(
        f"SELECT {_SESSION_COLUMNS} FROM participant_sessions WHERE experiment_slug = ? "
        "AND start_key_hash = ? AND status != 'abandoned' ORDER BY pk DESC" + tx.lock_clause(),
        (slug, key_hash),
    )
    return [_session(tx, row) for row in rows]


def sessions_of_person(tx: DirectTransaction, slug: str, external_id: str) -> list[SessionRow]:
    """Every session of ``external_id`` in experiment ``slug``, first attempt first, locked."""
    rows = tx.all(
        f"SELECT {_SESSION_COLUMNS} FROM participant_sessions WHERE experiment_slug = ? "
        "AND external_id = ? ORDER BY pk" + tx.lock_clause(),
        (slug, external_id),
    )
    return [_session(tx, row) for row in rows]


def condition_counts(tx: DirectTransaction, slug: str) -> dict[str | None, int]:
    """How many sessions of experiment ``slug`` (but for abandoned ones) have each condition."""
    rows = tx.all(
        "SELECT condition, COUNT(*) FROM participant_sessions WHERE experiment_slug = ? "
        "AND status != 'abandoned' GROUP BY condition",
        (slug,),
    )
    return {condition: count for condition, count in rows}


@dataclass(frozen=True)
class NewSession:
    """The columns of a ``participant_sessions`` row to insert."""

    id: str
    token_hash: str
    experiment_slug: str
    experiment_version: str
    seed: int
    condition: str | None
    trial_order: list[Any]
    external_id: str | None
    attempt: int
    repeat_of: str | None
    start_key_hash: str | None
    url_params: dict[str, str]
    user_agent: str | None
    via: str
    started_at: datetime
    #: prolific_pid, study_id, ... (``participants._COLUMN_FOR_PARAM``): column -> value.
    recruitment: dict[str, str | None]


def insert_session(tx: DirectTransaction, new: NewSession) -> SessionRow:
    """Insert ``new`` (active, at its first trial) and return it as read back."""
    recruitment = sorted(new.recruitment.items())
    columns = (
        "id, token_hash, experiment_slug, experiment_version, seed, condition, trial_order, "
        "current_index, current_started_at, status, external_id, attempt, repeat_of, "
        "start_key_hash, url_params, user_agent, via, started_at, updated_at"
        + "".join(f", {column}" for column, _ in recruitment)
    )
    moment = tx.moment(new.started_at)
    values = (
        new.id,
        new.token_hash,
        new.experiment_slug,
        new.experiment_version,
        new.seed,
        new.condition,
        tx.json(new.trial_order),
        0,
        moment,
        "active",
        new.external_id,
        new.attempt,
        new.repeat_of,
        new.start_key_hash,
        tx.json(new.url_params),
        new.user_agent,
        new.via,
        moment,
        moment,
        *(value for _, value in recruitment),
    )
    row = tx.one(
        f"INSERT INTO participant_sessions ({columns}) VALUES ({', '.join('?' * len(values))}) "
        "RETURNING pk",
        values,
    )
    assert row is not None
    return SessionRow(
        pk=row[0],
        id=new.id,
        token_hash=new.token_hash,
        experiment_slug=new.experiment_slug,
        experiment_version=new.experiment_version,
        trial_order=new.trial_order,
        current_index=0,
        current_started_at=new.started_at,
        status="active",
        started_at=new.started_at,
        via=new.via,
        external_id=new.external_id,
        attempt=new.attempt,
    )


def set_token_hash(tx: DirectTransaction, session: SessionRow, token_hash: str) -> None:
    """Give ``session`` a new token (its hash)."""
    tx.execute(
        "UPDATE participant_sessions SET token_hash = ? WHERE pk = ?", (token_hash, session.pk)
    )
    session.token_hash = token_hash


def abandon(tx: DirectTransaction, session: SessionRow, moment: datetime) -> None:
    """Mark ``session`` abandoned (replaced by a restart) at ``moment``."""
    stored = tx.moment(moment)
    tx.execute(
        "UPDATE participant_sessions SET status = 'abandoned', ended_at = ?, updated_at = ? "
        "WHERE pk = ?",
        (stored, stored, session.pk),
    )
    session.status = "abandoned"


@dataclass(frozen=True)
class ResultRow:
    """A ``trial_results`` row to insert."""

    trial_index: int
    trial_id: str
    trial_type: str
    block_name: str | None
    response: Any
    rt_ms: float | None
    ended_at: datetime
    time_elapsed_ms: float
    client: dict[str, Any]
    result_source: str


def insert_result(tx: DirectTransaction, session: SessionRow, result: ResultRow) -> None:
    """Insert ``result`` of ``session``; the driver's IntegrityError if its trial has one."""
    tx.execute(
        "INSERT INTO trial_results (session_pk, trial_index, trial_id, trial_type, block_name, "
        "response, rt_ms, started_at, ended_at, time_elapsed_ms, client, experiment_version, "
        "result_source) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (
            session.pk,
            result.trial_index,
            result.trial_id,
            result.trial_type,
            result.block_name,
            tx.json(result.response),
            result.rt_ms,
            tx.moment(session.current_started_at),
            tx.moment(result.ended_at),
            result.time_elapsed_ms,
            tx.json(result.client),
            session.experiment_version,
            result.result_source,
        ),
    )


def move_on(tx: DirectTransaction, session: SessionRow, ended_at: datetime | None) -> None:
    """Store ``session``'s ``current_index``, ``status`` and start of its current trial (and
    its end, unless ``ended_at`` is None)."""
    moment = tx.moment(session.current_started_at)
    tx.execute(
        "UPDATE participant_sessions SET current_index = ?, current_started_at = ?, "
        "updated_at = ?, status = ?, ended_at = COALESCE(?, ended_at) WHERE pk = ?",
        (
            session.current_index,
            moment,
            moment,
            session.status,
            None if ended_at is None else tx.moment(ended_at),
            session.pk,
        ),
    )


def insert_event(
    tx: DirectTransaction,
    session_pk: int,
    trial_index: int | None,
    kind: str,
    payload: Any,
    created_at: datetime,
    attempt: int | None = None,
) -> None:
    """Insert a ``session_events`` row (``attempt``: a key-press batch's, ``trial_attempt``)."""
    tx.execute(
        "INSERT INTO session_events (session_pk, trial_index, kind, payload, created_at, attempt)"
        " VALUES (?, ?, ?, ?, ?, ?)",
        (session_pk, trial_index, kind, tx.json(payload), tx.moment(created_at), attempt),
    )


def trial_attempt(tx: DirectTransaction, session_pk: int, trial_index: int) -> int:
    """The session's attempt at trial ``trial_index`` so far: 1, plus one for every time the
    session was resumed at that trial (a resumed client runs the trial again from its start)."""
    row = tx.one(
        "SELECT COUNT(*) FROM session_events WHERE session_pk = ? AND trial_index = ? "
        "AND kind = 'resumed'",
        (session_pk, trial_index),
    )
    return 1 + int(row[0] if row is not None else 0)


def earlier_responses(
    tx: DirectTransaction, session_pk: int, trial_types: Sequence[str], before_index: int
) -> list[tuple[str, Any]]:
    """(trial id, response) of the session's results of ``trial_types`` below
    ``before_index``, newest first."""
    if not trial_types:
        return []
    marks = ", ".join("?" for _ in trial_types)
    rows = tx.all(
        "SELECT trial_id, response FROM trial_results WHERE session_pk = ? "
        f"AND trial_type IN ({marks}) AND trial_index < ? ORDER BY trial_index DESC",
        (session_pk, *trial_types, before_index),
    )
    return [(trial_id, tx.from_json(response)) for trial_id, response in rows]


def stored_version(tx: DirectTransaction, version: str) -> tuple[Any, str | None, str] | None:
    """The stored document, source path and slug of experiment ``version``."""
    row = tx.one(
        "SELECT document, source_path, slug FROM experiment_versions WHERE version = ?", (version,)
    )
    return None if row is None else (tx.from_json(row[0]), row[1], row[2])
