"""The steps table is written from the stored JSON text: the same rows in session, trial and
tick order whatever order they were stored in, across batch and chunk boundaries, each value
the one stored (awkward ones included: top-level strings, numbers and booleans, non-ASCII,
an assistance that is no object, SQLite's NaN), CSV cells behind the formula guard; and no
step's JSON is parsed to write it."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import insert, null, select

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import ParticipantSession, TrialStep
from server.services import export_steps, table_text
from server.services.catalog import Catalog
from server.services.export import TABLES, ExportFormat, csv_cell, write_export
from tests.server.services.export_study import SLUG, build_study

#: (snapshot, input, command, events, assistance, mode) of the awkward steps; None as an
#: assistance is JSON null, SQL_NULL the column's NULL.
SQL_NULL = object()
TICKS = 20
AWKWARD: list[tuple[Any, ...]] = [
    ("=1+2", -3, True, [], {"inferred_goal": "=HYPERLINK()", "alpha": -0.5}, "=mode"),
    ({"label": "émigré ☃ \u2028", "q": 'a "b",\nc'}, {"v": -1.5}, [1, "=x"], ["-"], [0.2], "-x"),
    ({}, "", 0, [{"kind": "@k"}], {}, None),
    ({"x": 1}, None, False, [], None, "émigré"),
    ({"x": [1.5e-7, 2.5]}, 5, 1.5, [], {"inferred_goal": None, "alpha": 2}, "translate"),
    ({"x": 2}, "+1", {"a": {"b": []}}, [], SQL_NULL, "\tx"),
]


@pytest.fixture
def study(tmp_path: Path, database_url: str) -> Iterator[tuple[Database, Catalog, list[int]]]:
    """The export study (2 sessions of 20 ticks) and the awkward steps stored in reverse
    order in both sessions; the database, its catalog and the sessions' pks."""
    built = build_study(tmp_path / "experiment", database_url, sessions=2, ticks=TICKS)
    database = Database(database_url)
    try:
        with database.transaction() as db:
            pks = list(db.scalars(select(ParticipantSession.pk).order_by(ParticipantSession.pk)))
            (live,) = set(db.scalars(select(TrialStep.trial_index)))
            rows = [
                _step(pk, live, 100 + n, *values)
                for pk in reversed(pks)
                for n, values in reversed(list(enumerate(AWKWARD)))
            ]
            db.execute(insert(TrialStep), rows)
        yield database, Catalog(database, [load_experiment(built.experiment)]), pks
    finally:
        database.dispose()


def _step(pk: int, index: int, tick: int, *values: Any) -> dict[str, Any]:
    snapshot, input_, command, events, assistance, mode = values
    return {
        "session_pk": pk,
        "trial_index": index,
        "tick": tick,
        "t": tick / 60,
        "snapshot": snapshot,
        "input": input_,
        "command": command,
        "events": events,
        "assistance": null() if assistance is SQL_NULL else assistance,
        "mode": mode,
    }


DOCUMENTS = ["snapshot", "input", "command", "events", "assistance"]


def _expected(database: Database) -> list[dict[str, Any]]:
    """Every step's row as the values stored: the study's read through the ORM, the awkward
    ones as written (SQLAlchemy cannot read a top-level number SQLite stored as one)."""
    with database.reader() as db:
        sessions = {s.pk: s for s in db.scalars(select(ParticipantSession))}
        stored = [
            {
                "pk": s.session_pk,
                "trial_index": s.trial_index,
                "tick": s.tick,
                "t": s.t,
                "mode": s.mode,
                **{name: getattr(s, name) for name in DOCUMENTS},
            }
            for s in db.scalars(select(TrialStep).where(TrialStep.tick < 100))
        ]
    live = stored[0]["trial_index"]
    for pk in sessions:
        for n, (*documents, mode) in enumerate(AWKWARD):
            step = {"pk": pk, "trial_index": live, "tick": 100 + n, "t": (100 + n) / 60}
            step |= {"mode": mode, **dict(zip(DOCUMENTS, documents, strict=True))}
            if step["assistance"] is SQL_NULL:
                step["assistance"] = None
            stored.append(step)
    expected = []
    for step in sorted(stored, key=lambda s: (s["pk"], s["trial_index"], s["tick"])):
        session = sessions[step.pop("pk")]
        members = step["assistance"] if isinstance(step["assistance"], dict) else {}
        expected.append(
            {
                "session_id": session.id,
                "trial_id": session.trial_order[step["trial_index"]]["trial_id"],
                "attempt": step.pop("attempt", None),  # the study's steps were logged without
                **step,
                "inferred_goal": members.get("inferred_goal"),
                "alpha": members.get("alpha"),
            }
        )
    return expected


def _same_cell(cell: str, value: Any) -> bool:
    """Whether a CSV cell holds ``value`` as ``csv_cell`` writes it: a nested value as JSON
    text of the same value, anything else as the very text."""
    if isinstance(value, dict | list):
        return bool(json.loads(cell) == value)
    return cell == str(csv_cell(value))


@pytest.fixture
def small_pieces(monkeypatch: pytest.MonkeyPatch) -> None:
    """Batches of 4 rows from the database and pieces of 100 characters: every boundary is
    crossed many times."""
    monkeypatch.setattr(export_steps, "BATCH_ROWS", 4)
    monkeypatch.setattr(table_text, "CHUNK_CHARS", 100)


def _steps_file(database: Database, catalog: Catalog, fmt: ExportFormat, out: Path) -> str:
    (steps,) = (p for p in write_export(database, catalog, SLUG, fmt, out) if p.stem == "steps")
    return steps.read_text(encoding="utf-8")


def _check_steps_files(database: Database, catalog: Catalog, out: Path) -> None:
    """The steps files (and ``step_rows``) hold every stored step's values, in order."""
    expected = _expected(database)
    assert len(expected) == 2 * (TICKS + len(AWKWARD))
    assert json.loads(_steps_file(database, catalog, "json", out)) == expected

    text = _steps_file(database, catalog, "csv", out)
    assert text.startswith("\ufeff")
    header, *rows = list(csv.reader(io.StringIO(text.removeprefix("\ufeff"))))
    assert header == export_steps.STEP_COLUMNS
    assert len(rows) == len(expected)
    for row, want in zip(rows, expected, strict=True):
        for column, cell in zip(header, row, strict=True):
            assert _same_cell(cell, want[column]), (column, cell, want[column])
            # A spreadsheet would run none of them (a negative number stays a number).
            assert not cell.startswith(table_text.FORMULA_STARTS) or isinstance(
                want[column], int | float
            ), (column, cell)

    with database.reader() as db:
        assert list(export_steps.step_rows(db, SLUG)) == expected


@pytest.mark.usefixtures("small_pieces")
def test_steps_files_hold_every_stored_value_in_order(
    study: tuple[Database, Catalog, list[int]], tmp_path: Path
) -> None:
    database, catalog, _pks = study
    _check_steps_files(database, catalog, tmp_path / "out")


@pytest.mark.usefixtures("small_pieces")
def test_without_sqlites_arrow_python_reads_the_members(
    study: tuple[Database, Catalog, list[int]], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """SQLite before 3.38 has no ``->``: every assistance is read by Python, to the same."""
    database, catalog, _pks = study
    if database.engine.dialect.name != "sqlite":
        pytest.skip("SQLite's JSON operator only")
    monkeypatch.setattr(export_steps, "_SQLITE_ARROW", False)
    _check_steps_files(database, catalog, tmp_path / "out")


def test_no_step_is_parsed_to_write_its_files(
    study: tuple[Database, Catalog, list[int]], monkeypatch: pytest.MonkeyPatch
) -> None:
    database, catalog, pks = study
    decoded = 0
    decode = json.JSONDecoder.raw_decode

    def counting(self: json.JSONDecoder, text: str, idx: int = 0) -> tuple[Any, int]:
        nonlocal decoded
        decoded += 1
        return decode(self, text, idx)

    monkeypatch.setattr(json.JSONDecoder, "raw_decode", counting)
    with database.reader() as db:
        for fmt in ("csv", "json"):
            decoded = 0
            text = "".join(getattr(TABLES["steps"], fmt)(db, catalog, SLUG))
            assert text.count('"session_id"' if fmt == "json" else "\r\n") >= 2 * TICKS
            # Per session: its trial order, the two assistances that are no object with
            # members, and for CSV the four top-level strings (written unquoted, behind the
            # guard); never the documents of the study's steps (5 x 2 x 20 before).
            assert decoded <= len(pks) * 7, f"{decoded} JSON texts parsed ({fmt})"


def test_an_assistance_sqlite_cannot_parse_is_read_by_python(
    tmp_path: Path, make_database_url: Any
) -> None:
    """Python's json writes NaN, which SQLite's JSON functions refuse: the row's members are
    read by Python instead of failing the whole export."""
    url = make_database_url("sqlite")
    built = build_study(tmp_path / "experiment", url, sessions=1, ticks=2)
    database = Database(url)
    try:
        with database.transaction() as db:
            db.connection().exec_driver_sql(
                'UPDATE trial_steps SET assistance = \'{"inferred_goal": 2, "alpha": NaN}\''
                " WHERE tick = 1"
            )
        catalog = Catalog(database, [load_experiment(built.experiment)])
        text = _steps_file(database, catalog, "csv", tmp_path / "out")
        first = next(csv.DictReader(io.StringIO(text.removeprefix("\ufeff"))))
        assert (first["tick"], first["inferred_goal"], first["alpha"]) == ("1", "2", "nan")
        row = json.loads(_steps_file(database, catalog, "json", tmp_path / "out"))[0]
        assert row["inferred_goal"] == 2 and math.isnan(row["alpha"])
    finally:
        database.dispose()
