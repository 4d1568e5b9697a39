"""A logged tick as it goes into ``trial_steps``: its JSON columns encoded to text once, on the
live loop, and written by the driver (``executemany`` on SQLite, ``COPY`` on PostgreSQL), so
nothing is serialised again per flush and no ORM or type processing runs per row."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from json import encoder as _json_encoder
from typing import Any, NamedTuple

from sqlalchemy import Connection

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
    "attempt",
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
    #: The session's attempt at the trial (``OpenedTrial.attempt``).
    attempt: int | None = None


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
_RUNS = f"SELECT session_pk, trial_index, generation FROM {LiveRun.__tablename__}"
_POSTGRES_RUNS = f"{_RUNS} WHERE session_pk = ANY(%s) ORDER BY session_pk, trial_index FOR UPDATE"


def insert_steps(connection: Connection, rows: Sequence[EncodedStep]) -> None:
    """Insert ``rows`` in ``connection``'s transaction: one COPY on PostgreSQL (JSONB parses the
    text), one ``executemany`` elsewhere (SQLite keeps JSON as text)."""
    if not rows:
        return
    with _cursor(connection) as cursor:
        if connection.dialect.name == "postgresql":
            with cursor.copy(_POSTGRES_COPY) as copy:
                for row in rows:
                    copy.write_row(row)
        else:
            cursor.executemany(_SQLITE_INSERT, rows)


@contextmanager
def _cursor(connection: Connection) -> Iterator[Any]:
    """A driver cursor in ``connection``'s transaction (SQLAlchemy's statement machinery costs
    more CPU than these few statements' rows)."""
    driver = connection.connection.dbapi_connection
    assert driver is not None
    cursor = driver.cursor()
    try:
        yield cursor
    finally:
        cursor.close()


def generations(
    connection: Connection, trials: Iterable[tuple[int, int]]
) -> dict[tuple[int, int], int]:
    """The current ``LiveRun.generation`` of each (session_pk, trial_index) in ``trials``, its
    row locked until the transaction ends (PostgreSQL; SQLite's writer holds the whole file),
    in key order so that two writers never lock each other's rows crosswise."""
    wanted = set(trials)
    if not wanted:
        return {}
    sessions = sorted({pk for pk, _index in wanted})
    with _cursor(connection) as cursor:
        if connection.dialect.name == "postgresql":
            cursor.execute(_POSTGRES_RUNS, (sessions,))
        else:
            marks = ", ".join("?" * len(sessions))
            cursor.execute(f"{_RUNS} WHERE session_pk IN ({marks})", sessions)
        rows = cursor.fetchall()
    return {(pk, index): generation for pk, index, generation in rows if (pk, index) in wanted}
