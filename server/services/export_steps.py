"""The export's steps table: one row per logged tick of every live trial, in session, trial and
tick order, read the way the database stores it.

The steps are a study's bulk (a million rows for 100 sessions of 10^4 ticks), so they are read
by the driver in batches (a server-side cursor on PostgreSQL) and each step's JSON documents
stay the JSON text the database holds: the CSV cells and the JSON file take that text as it
is, neither parsed nor encoded again (parsing and re-encoding was four fifths of the export's
time). ``inferred_goal`` and ``alpha`` are read out of ``assistance`` by the database's own
JSON operator (``->``); Python reads them only where the database cannot (``_members``).

The text is the stored JSON, so a cell's value is the stored value exactly; only its spelling
is the database's: SQLite keeps the text it was given (ASCII, ``\\u`` escapes), PostgreSQL's
``jsonb`` prints its own (``", "`` separators, its key order).
"""

from __future__ import annotations

import json
import math
import sqlite3
from collections import OrderedDict
from collections.abc import Iterator
from json.encoder import encode_basestring
from typing import Any

from sqlalchemy import ColumnElement, Select, Text, case, cast, func, literal_column, null, select
from sqlalchemy.orm import Session

from server.persistence.models import ParticipantSession, TrialStep
from server.services.export_codebook import columns
from server.services.table_text import csv_cell, json_text_cell

#: The header, from the codebook (``export_codebook``).
STEP_COLUMNS = columns("steps")

STEPS = TrialStep.__table__
SESSIONS = ParticipantSession.__table__

#: Rows fetched from the database at a time: some hundred kilobytes of steps (megabytes of
#: steps with large snapshots).
BATCH_ROWS = 500

# The first characters of a JSON object or array.
_CONTAINER = ("{", "[")
# The -> operator gives a member as JSON text; SQLite has it from 3.38 on.
_SQLITE_ARROW = sqlite3.sqlite_version_info >= (3, 38)
_COMPACT = json.JSONEncoder(ensure_ascii=False, separators=(",", ":"))


class _Session:
    """What every step of one session repeats: its id and its trial ids by trial index, as
    CSV cells and as JSON text."""

    def __init__(self, session_id: str, trial_ids: list[str]) -> None:
        self.id_cell = csv_cell(session_id)
        self.trial_id_cells = [csv_cell(trial_id) for trial_id in trial_ids]
        self.id_json = encode_basestring(session_id)
        self.trial_id_jsons = [encode_basestring(trial_id) for trial_id in trial_ids]


class _Sessions:
    """Each session's ``_Session``, looked up when first asked for; only the most recent are
    kept (the steps arrive session by session)."""

    def __init__(self, db: Session, keep: int = 16) -> None:
        self._db = db
        self._keep = keep
        self._known: OrderedDict[int, _Session] = OrderedDict()

    def of(self, session_pk: int) -> _Session:
        found = self._known.get(session_pk)
        if found is None:
            session_id, order = self._db.execute(
                select(SESSIONS.c.id, SESSIONS.c.trial_order).where(SESSIONS.c.pk == session_pk)
            ).one()
            found = _Session(session_id, [entry["trial_id"] for entry in order])
            self._known[session_pk] = found
            if len(self._known) > self._keep:
                self._known.popitem(last=False)
        return found


def _member(dialect: str, name: str) -> ColumnElement[Any]:
    """``assistance``'s member ``name`` as JSON text; NULL where it is absent, and where the
    database cannot read it (then ``_members`` reads it in Python)."""
    assistance = STEPS.c.assistance
    member = assistance.op("->", return_type=Text)(literal_column(f"'{name}'"))
    if dialect == "postgresql":
        return cast(member, Text)  # the jsonb member as text, not parsed by the driver
    if dialect == "sqlite" and _SQLITE_ARROW:
        # -> fails the whole query on a text SQLite cannot parse (Python's NaN); such rows
        # are left to Python.
        return case((func.json_valid(assistance) == 1, member))
    return null()


def _query(db: Session, slug: str) -> Select[*tuple[Any, ...]]:
    dialect = db.get_bind().dialect.name
    return (
        select(
            STEPS.c.session_pk,
            STEPS.c.trial_index,
            STEPS.c.attempt,
            STEPS.c.tick,
            STEPS.c.t,
            STEPS.c.mode,
            # As text: SQLAlchemy's JSON type (and psycopg for jsonb) would parse them.
            cast(STEPS.c.snapshot, Text),
            cast(STEPS.c.input, Text),
            cast(STEPS.c.command, Text),
            cast(STEPS.c.events, Text),
            _member(dialect, "inferred_goal"),
            _member(dialect, "alpha"),
            cast(STEPS.c.assistance, Text),
        )
        .where(
            STEPS.c.session_pk.in_(select(SESSIONS.c.pk).where(SESSIONS.c.experiment_slug == slug))
        )
        .order_by(STEPS.c.session_pk, STEPS.c.trial_index, STEPS.c.tick)
    )


def _members(assistance: str) -> tuple[str, str]:
    """``inferred_goal`` and ``alpha`` of an assistance text as JSON text (``null`` when
    absent or not an object), read by Python."""
    value = json.loads(assistance)
    if not isinstance(value, dict):
        return "null", "null"
    return _COMPACT.encode(value.get("inferred_goal")), _COMPACT.encode(value.get("alpha"))


def _batches(db: Session, slug: str) -> Iterator[list[tuple[Any, ...]]]:
    """The experiment's steps as the query's rows, ``BATCH_ROWS`` at a time, read by the
    driver in the session's transaction (a server-side cursor on PostgreSQL): plain tuples,
    no SQLAlchemy row per step. ``inferred_goal`` and ``alpha`` are None where absent, and
    where the database could not read them: a row with both None and an ``assistance`` that
    is no JSON null goes through ``_members``."""
    connection = db.connection()  # begins the session's transaction if nothing has
    compiled = _query(db, slug).compile(dialect=connection.dialect)
    params: Any = compiled.params
    if compiled.positional:
        params = [params[name] for name in compiled.positiontup or ()]
    driver: Any = connection.connection.dbapi_connection  # psycopg's cursor() takes a name
    if connection.dialect.name == "postgresql":
        cursor = driver.cursor(name="export_steps")
    else:
        cursor = driver.cursor()
    try:
        cursor.execute(str(compiled), params)
        while batch := cursor.fetchmany(BATCH_ROWS):
            yield batch
    finally:
        cursor.close()


def step_cells(db: Session, slug: str) -> Iterator[tuple[Any, ...]]:
    """The CSV cells of every step, in ``STEP_COLUMNS`` order: ``table_text.csv_cell`` of
    each value, the JSON documents as their stored text (``json_text_cell``)."""
    sessions = _Sessions(db)
    modes: dict[str | None, Any] = {}
    cell = json_text_cell
    for batch in _batches(db, slug):
        for pk, index, attempt, tick, t, mode, snap, inp, cmd, events, goal, alpha, helped in batch:
            if goal is None and alpha is None and helped is not None and helped != "null":
                goal, alpha = _members(helped)
            s = sessions.of(pk)
            mode_cell = modes.get(mode)
            if mode_cell is None:
                mode_cell = csv_cell(mode)
                if len(modes) < 256:  # a handful of control modes, not a new one per tick
                    modes[mode] = mode_cell
            # An object or array, nearly every document, is its own cell: the call is spared.
            yield (
                s.id_cell,
                index,
                s.trial_id_cells[index],
                attempt,
                tick,
                t,
                mode_cell,
                snap if snap.startswith(_CONTAINER) else cell(snap),
                inp if inp.startswith(_CONTAINER) else cell(inp),
                cmd if cmd.startswith(_CONTAINER) else cell(cmd),
                events if events.startswith(_CONTAINER) else cell(events),
                cell(goal),
                cell(alpha),
                cell(helped),
            )


# An element of the JSON list as json.dumps(rows, indent=1) lays it out: one key a line.
_ELEMENT = "{\n" + ",\n".join(f"  {encode_basestring(c)}: %s" for c in STEP_COLUMNS) + "\n }"


def _number(value: float | None) -> str:
    """A float as JSON text, as ``json.dumps`` writes it (NaN as ``NaN``, None as null)."""
    if isinstance(value, float) and math.isfinite(value):
        return float.__repr__(value)
    return _COMPACT.encode(value)


def step_elements(db: Session, slug: str) -> Iterator[str]:
    """Every step as an element of the JSON list (``table_text.json_element_chunks``), its
    JSON documents spliced in as their stored text."""
    sessions = _Sessions(db)
    modes: dict[str | None, str] = {}
    for batch in _batches(db, slug):
        for pk, index, attempt, tick, t, mode, snap, inp, cmd, events, goal, alpha, helped in batch:
            if goal is None and alpha is None and helped is not None and helped != "null":
                goal, alpha = _members(helped)
            s = sessions.of(pk)
            mode_json = modes.get(mode)
            if mode_json is None:
                mode_json = "null" if mode is None else encode_basestring(mode)
                if len(modes) < 256:
                    modes[mode] = mode_json
            yield _ELEMENT % (
                s.id_json,
                index,
                s.trial_id_jsons[index],
                "null" if attempt is None else attempt,
                tick,
                _number(t),
                mode_json,
                snap,
                inp,
                cmd,
                events,
                goal or "null",
                alpha or "null",
                helped or "null",
            )


def step_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    """One row per logged tick of every live trial, in session, trial and tick order, with
    its JSON documents as values: the JSON export's elements, parsed."""
    return map(json.loads, step_elements(db, slug))
