"""A logged tick as it goes into ``trial_steps``: its JSON columns encoded to text once, on the
live loop, and written by the driver (``executemany`` on SQLite, ``COPY`` on PostgreSQL), so
nothing is serialised again per flush and no ORM or type processing runs per row."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Sequence
from json import encoder as _json_encoder
from typing import Any, NamedTuple

from sqlalchemy import Connection, select, tuple_

from server.persistence.models import LiveRun, TrialStep

STEP_COLUMNS = (
    "session_pk",
    "trial_index",
    "tick",
    "t",
    "snapshot",
    "input",
    "command",
    "mode",
    "events",
    "assistance",
)


class EncodedStep(NamedTuple):
    """One row of ``trial_steps`` with its JSON columns as JSON text."""

    session_pk: int
    trial_index: int
    tick: int
    t: float
    snapshot: str
    input: str
    command: str
    mode: str | None
    events: str
    assistance: str


def _encoder() -> Callable[[Any], str]:
    """Compact, strict JSON (NaN and infinities raise ``ValueError``), ASCII as SQLAlchemy's
    JSON type wrote it. The C encoder is called directly: ``JSONEncoder.encode`` builds it
    anew on every call, which costs more than encoding a snapshot."""
    make = getattr(_json_encoder, "c_make_encoder", None)
    if make is None:  # a Python without the C accelerator
        return json.JSONEncoder(separators=(",", ":"), allow_nan=False).encode

    def fail(value: Any) -> Any:
        raise TypeError(f"{type(value).__name__} is not JSON")

    encode = make(
        None, fail, _json_encoder.encode_basestring_ascii, None, ":", ",", False, False, False
    )
    return lambda value: "".join(encode(value, 0))


#: ``value`` as compact JSON text; ``ValueError`` for a NaN or infinity anywhere in it.
encode_json: Callable[[Any], str] = _encoder()

_TABLE = TrialStep.__tablename__
_COLUMN_LIST = ", ".join(STEP_COLUMNS)
_SQLITE_INSERT = (
    f"INSERT INTO {_TABLE} ({_COLUMN_LIST}) VALUES ({', '.join('?' * len(STEP_COLUMNS))})"
)
_POSTGRES_COPY = f"COPY {_TABLE} ({_COLUMN_LIST}) FROM STDIN"


def insert_steps(connection: Connection, rows: Sequence[EncodedStep]) -> None:
    """Insert ``rows`` in ``connection``'s transaction: one COPY on PostgreSQL (JSONB parses the
    text), one ``executemany`` elsewhere (SQLite keeps JSON as text)."""
    if not rows:
        return
    if connection.dialect.name == "postgresql":
        driver = connection.connection.dbapi_connection
        assert driver is not None
        with driver.cursor() as cursor, cursor.copy(_POSTGRES_COPY) as copy:  # type: ignore[attr-defined]
            for row in rows:
                copy.write_row(row)
    else:
        connection.exec_driver_sql(_SQLITE_INSERT, list(rows))


def generations(
    connection: Connection, trials: Iterable[tuple[int, int]]
) -> dict[tuple[int, int], int]:
    """The current ``LiveRun.generation`` of each (session_pk, trial_index) in ``trials``, its
    row locked until the transaction ends (PostgreSQL; SQLite's writer holds the whole file),
    in key order so that two writers never lock each other's rows crosswise."""
    keys = sorted(set(trials))
    if not keys:
        return {}
    runs = LiveRun.__table__
    query = (
        select(runs.c.session_pk, runs.c.trial_index, runs.c.generation)
        .where(tuple_(runs.c.session_pk, runs.c.trial_index).in_(keys))
        .order_by(runs.c.session_pk, runs.c.trial_index)
        .with_for_update()
    )
    return {(pk, index): generation for pk, index, generation in connection.execute(query)}
