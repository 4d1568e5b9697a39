"""Data that explains itself (issue 13): every CSV and JSON export holds a codebook of each of
its files' columns, taken from the one list the writers take their headers from; ``success``
is a boolean column; seeds are strings in JSON (exact for JavaScript); file names have no
spaces."""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any, get_args

import pytest
from sqlalchemy import select, update

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import ParticipantSession, TrialResult
from server.services.calibration_export import PROMPT_COLUMNS, USER_MODEL_COLUMNS
from server.services.catalog import Catalog
from server.services.export import TABLES, remotehri_documents, write_export
from server.services.export_codebook import CODEBOOK, CODEBOOK_COLUMNS, ColumnType, columns
from server.services.export_steps import STEP_COLUMNS
from tests.server.services.export_study import LIVE_TYPE, SLUG, build_study
from tests.support import csv_rows

BIG_SEED = 2**63 - 25  # not a double: JavaScript's Number would read 2**63 - 0


@pytest.fixture
def study(tmp_path: Path, database_url: str) -> Iterator[tuple[Database, Catalog]]:
    """The export study, three sessions (the last half done), its first session's seed above
    2^53; the first two sessions' grid-world results made live ones: the first measured by
    the server (a success), the second reported by a client with ``success: 1``."""
    built = build_study(tmp_path / "experiment", database_url, sessions=3, ticks=3)
    experiment = load_experiment(built.experiment)
    database = Database(database_url)
    live = next(t for t, d in experiment.trials.items() if d.spec.stimulusType == LIVE_TYPE)
    with database.engine.begin() as connection:
        pks = list(connection.scalars(select(ParticipantSession.pk).order_by("pk")))
        connection.execute(
            update(ParticipantSession).where(ParticipantSession.pk == pks[0]).values(seed=BIG_SEED)
        )
        reports: list[tuple[str, dict[str, Any]]] = [
            ("server", {"success": True, "time_s": 2.5}),
            ("client", {"success": 1, "time_s": 3.0}),
        ]
        for pk, (source, response) in zip(pks[:2], reports, strict=True):
            connection.execute(
                update(TrialResult)
                .where(TrialResult.session_pk == pk, TrialResult.trial_id == live)
                .values(trial_type=LIVE_TYPE, result_source=source, response=response)
            )
    try:
        yield database, Catalog(database, [experiment])
    finally:
        database.dispose()


def _files(study: tuple[Database, Catalog], fmt: Any, out: Path) -> dict[str, str]:
    database, catalog = study
    return {p.name: p.read_text("utf-8") for p in write_export(database, catalog, SLUG, fmt, out)}


def test_every_csv_file_is_in_the_codebook_column_by_column(
    study: tuple[Database, Catalog], tmp_path: Path
) -> None:
    files = _files(study, "csv", tmp_path / "csv")
    assert next(iter(files)) == "codebook.csv"
    book = csv_rows(files["codebook.csv"])
    assert list(book[0]) == CODEBOOK_COLUMNS
    for name, text in files.items():
        header = next(csv.reader(io.StringIO(text.removeprefix("\ufeff"))))
        assert header == [r["column"] for r in book if r["file"] == name], name
    assert {r["file"] for r in book} == set(files)
    assert all(r["meaning"] and r["source"] for r in book)
    assert {r["type"] for r in book} <= set(get_args(ColumnType))


def test_every_json_file_is_in_the_codebook_key_by_key(
    study: tuple[Database, Catalog], tmp_path: Path
) -> None:
    files = {n: json.loads(t) for n, t in _files(study, "json", tmp_path / "json").items()}
    book = files["codebook.json"]
    assert {r["file"] for r in book} == set(files)
    for name, rows in files.items():
        described = [r["column"] for r in book if r["file"] == name]
        assert all(list(row) == described for row in rows), name
    assert files["steps.json"] and files["trials.json"]


def test_every_table_has_the_codebooks_columns() -> None:
    """A column the writers add without a codebook entry fails here (or in the two tests
    above, which read the files written)."""
    assert list(TABLES) == [t for t in CODEBOOK if t != "codebook"]
    for name, table in TABLES.items():
        assert table.columns == columns(name)
        assert len(set(table.columns)) == len(table.columns), name
    assert columns("steps") == STEP_COLUMNS
    assert columns("prompts") == PROMPT_COLUMNS
    assert columns("user_models") == USER_MODEL_COLUMNS


def test_success_is_a_boolean_column(study: tuple[Database, Catalog], tmp_path: Path) -> None:
    trials = csv_rows(_files(study, "csv", tmp_path / "csv")["trials.csv"])
    live = [t for t in trials if t["trial_type"] == LIVE_TYPE]
    assert [(t["success"], t["client_success"]) for t in live] == [("true", ""), ("", "")]
    assert [(t["time_s"], t["client_time_s"]) for t in live] == [("2.5", ""), ("", "3.0")]
    assert {t["success"] for t in trials} | {t["client_success"] for t in trials} <= {
        "true",
        "false",
        "",
    }
    exact = json.loads(_files(study, "json", tmp_path / "json")["trials.json"])
    assert {t["success"] for t in exact} | {t["client_success"] for t in exact} <= {
        True,
        False,
        None,
    }
    assert [t["client_success"] for t in exact if t["trial_type"] == LIVE_TYPE] == [None, None]


def test_seeds_are_strings_in_json_and_numbers_in_csv(
    study: tuple[Database, Catalog], tmp_path: Path
) -> None:
    database, _ = study
    with database.reader() as db:
        seeds = list(db.scalars(select(ParticipantSession.seed).order_by(ParticipantSession.pk)))
    assert seeds[0] == BIG_SEED
    exact = {n: json.loads(t) for n, t in _files(study, "json", tmp_path / "json").items()}
    assert [s["seed"] for s in exact["sessions.json"]] == [str(seed) for seed in seeds]
    assert {t["seed"] for t in exact["trials.json"]} == {str(seed) for seed in seeds}
    files = _files(study, "csv", tmp_path / "csv")
    assert [s["seed"] for s in csv_rows(files["sessions.csv"])] == [str(seed) for seed in seeds]
    assert {t["seed"] for t in csv_rows(files["trials.csv"])} == {str(seed) for seed in seeds}
    book = csv_rows(files["codebook.csv"])
    assert {r["type"] for r in book if r["column"] == "seed"} == {"int64"}


def test_file_names_have_no_spaces(study: tuple[Database, Catalog], tmp_path: Path) -> None:
    database, catalog = study
    with database.reader() as db:
        names = [name for name, _ in remotehri_documents(db, catalog, SLUG)]
    assert names and all(n.startswith("data-Export_study-P") for n in names)  # "Export study"
    for fmt in ("csv", "json", "remotehri"):
        assert not any(" " in name for name in _files(study, fmt, tmp_path / fmt)), fmt
