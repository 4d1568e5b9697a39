"""The participant hot path's statements: sessions, results and events as direct SQL.

The same rows the ORM models of ``server.persistence.models`` map (a test checks both read
each other's); only what the hot path needs: find a session, store a result and move the
session on, add an event, and read the session's earlier device checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import Any

from server.persistence.direct import DirectTransaction

_SESSION_COLUMNS = (
    "pk, id, token_hash, experiment_version, trial_order, current_index, current_started_at, "
    "status, started_at, via"
)


@dataclass
class SessionRow:
    """A ``participant_sessions`` row as the hot path reads it."""

    pk: int
    id: str
    token_hash: str
    experiment_version: str
    trial_order: list[Any]
    current_index: int
    current_started_at: datetime
    status: str
    started_at: datetime
    via: str


def find_session(tx: DirectTransaction, session_id: str, lock: bool = False) -> SessionRow | None:
    """The session with id ``session_id`` (locked for the transaction with ``lock``)."""
    row = tx.one(
        f"SELECT {_SESSION_COLUMNS} FROM participant_sessions WHERE id = ?"
        + (tx.lock_clause() if lock else ""),
        (session_id,),
    )
    if row is None:
        return None
    return SessionRow(
        pk=row[0],
        id=row[1],
        token_hash=row[2],
        experiment_version=row[3],
        trial_order=tx.from_json(row[4]),
        current_index=row[5],
        current_started_at=tx.from_moment(row[6]),
        status=row[7],
        started_at=tx.from_moment(row[8]),
        via=row[9],
    )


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
) -> None:
    """Insert a ``session_events`` row."""
    tx.execute(
        "INSERT INTO session_events (session_pk, trial_index, kind, payload, created_at) "
        "VALUES (?, ?, ?, ?, ?)",
        (session_pk, trial_index, kind, tx.json(payload), tx.moment(created_at)),
    )


def earlier_responses(
    tx: DirectTransaction, session_pk: int, trial_type: str, before_index: int
) -> list[tuple[str, Any]]:
    """(trial id, response) of the session's results of ``trial_type`` below
    ``before_index``, newest first."""
    rows = tx.all(
        "SELECT trial_id, response FROM trial_results WHERE session_pk = ? AND trial_type = ? "
        "AND trial_index < ? ORDER BY trial_index DESC",
        (session_pk, trial_type, before_index),
    )
    return [(trial_id, tx.from_json(response)) for trial_id, response in rows]


def stored_version(tx: DirectTransaction, version: str) -> tuple[Any, str | None, str] | None:
    """The stored document, source path and slug of experiment ``version``."""
    row = tx.one(
        "SELECT document, source_path, slug FROM experiment_versions WHERE version = ?", (version,)
    )
    return None if row is None else (tx.from_json(row[0]), row[1], row[2])
