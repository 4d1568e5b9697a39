"""The streamed export writes what the whole-table exporter wrote: every file's bytes (the
codebook, CSV row by row, JSON element by element with 64-bit integers as strings, RemoteHRI
documents), but the steps table's, which holds the same values with its JSON documents spelt
as stored (``export_steps``); the zip's entries and their order are the files written, byte
for byte, through the service (SQLite and PostgreSQL) and the HTTP route of a real server."""

from __future__ import annotations

import csv
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import httpx
import pytest
from sqlalchemy import select

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import ParticipantSession, TrialStep
from server.services.catalog import Catalog
from server.services.export import (
    CODEBOOK_NAME,
    TABLES,
    ExportFormat,
    answer_columns,
    csv_cell,
    export_zip,
    remotehri_documents,
    wide_trial_rows,
    write_export,
)
from server.services.export_codebook import (
    CODEBOOK_COLUMNS,
    WIDE_COLUMNS,
    WIDE_TABLE,
    codebook_rows,
    remotehri_codebook_rows,
)
from tests.server.services.export_study import SLUG, Study, build_study
from tests.support import ADMIN_HEADERS, running_server, sqlite_url

FORMATS: list[ExportFormat] = ["csv", "json", "remotehri"]


def _whole_files(database: Database, catalog: Catalog, fmt: ExportFormat) -> dict[str, bytes]:
    """Every file of the export as the exporter before streaming built it: each file's whole
    text in memory (a StringIO for CSV, ``json.dumps`` of the list for JSON)."""
    files: dict[str, bytes] = {}
    with database.reader() as db:
        if fmt == "remotehri":
            book = list(remotehri_codebook_rows())
            files["codebook.json"] = json.dumps(book, indent=1, ensure_ascii=False).encode()
            for name, document in remotehri_documents(db, catalog, SLUG):
                files[name] = json.dumps(document, indent=2, ensure_ascii=False).encode()
            return files
        answers = answer_columns(db, catalog, SLUG)
        tables = [(CODEBOOK_NAME, CODEBOOK_COLUMNS, list(codebook_rows(fmt, answers)))]
        for name, table in TABLES.items():
            read = table.json_rows if fmt == "json" else table.rows
            tables.append((name, table.columns, list(read(db, catalog, SLUG))))
            if name == "trials":
                wide = [c.name for c in [*WIDE_COLUMNS, *answers]]
                tables.append((WIDE_TABLE, wide, list(wide_trial_rows(db, SLUG, answers))))
        for name, columns, rows in tables:
            if fmt == "json":
                text = json.dumps(rows, indent=1, ensure_ascii=False)
                files[f"{name}.json"] = text.encode()
                continue
            out = io.StringIO()
            out.write("\ufeff")
            writer = csv.writer(out, lineterminator="\r\n")
            writer.writerow(columns)
            for row in rows:
                writer.writerow([csv_cell(row.get(c)) for c in columns])
            files[f"{name}.csv"] = out.getvalue().encode()
    return files


def _csv_table(data: bytes) -> list[list[str]]:
    text = data.decode()
    assert text.startswith("\ufeff")
    return list(csv.reader(io.StringIO(text.removeprefix("\ufeff"))))


def _same_steps(name: str, streamed: bytes, whole: bytes) -> None:
    """The steps file ``name`` holds the whole file's rows, in its order, with the same
    values: each cell the same text, or JSON text of the same value."""
    if name.endswith(".json"):
        assert json.loads(streamed) == json.loads(whole)
        return
    streamed_rows, whole_rows = _csv_table(streamed), _csv_table(whole)
    assert len(streamed_rows) == len(whole_rows) > 1
    for got, want in zip(streamed_rows, whole_rows, strict=True):
        for cell, expected in zip(got, want, strict=True):
            assert cell == expected or json.loads(cell) == json.loads(expected), (cell, expected)


def _same_files(streamed: dict[str, bytes], whole: dict[str, bytes]) -> None:
    """The same files in the same order, each byte for byte but the steps (``_same_steps``)."""
    assert list(streamed) == list(whole)
    for name, data in streamed.items():
        if name.startswith("steps."):
            _same_steps(name, data, whole[name])
        else:
            assert data == whole[name], name


def _study(tmp_path: Path, database_url: str) -> tuple[Study, Database, Catalog]:
    study = build_study(tmp_path / "experiment", database_url, sessions=3, ticks=40)
    database = Database(database_url)
    return study, database, Catalog(database, [load_experiment(study.experiment)])


def _unzipped(data: bytes) -> dict[str, bytes]:
    archive = zipfile.ZipFile(io.BytesIO(data))
    assert archive.testzip() is None
    return {name: archive.read(name) for name in archive.namelist()}


@pytest.mark.parametrize("fmt", FORMATS)
def test_streamed_files_and_zip_are_the_whole_files(
    tmp_path: Path, database_url: str, fmt: ExportFormat
) -> None:
    _, database, catalog = _study(tmp_path, database_url)
    try:
        whole = _whole_files(database, catalog, fmt)
        written = write_export(database, catalog, SLUG, fmt, tmp_path / "out")
        files = {p.name: p.read_bytes() for p in written}
        _same_files(files, whole)
        zipped = _unzipped(b"".join(export_zip(database, catalog, SLUG, fmt)))
        assert list(zipped) == list(files)
        assert zipped == files
    finally:
        database.dispose()
    if fmt == "csv":
        tables = [CODEBOOK_NAME, *TABLES]
        tables.insert(tables.index("trials") + 1, WIDE_TABLE)
        assert list(whole) == [f"{table}.csv" for table in tables]
    elif fmt == "json":
        assert json.loads(whole["steps.json"])  # not an empty list
    else:
        codebook, *participants = whole
        assert codebook == "codebook.json"  # the RemoteHRI layout explains itself too
        assert len(participants) == 3
        assert all(name.startswith("data-Export_study-P") for name in participants)


def test_streamed_steps_are_the_stored_ticks(tmp_path: Path, database_url: str) -> None:
    """The steps table read in Core batches holds each stored tick as the ORM reads it."""
    _, database, catalog = _study(tmp_path, database_url)
    try:
        with database.reader() as db:
            sessions = {s.pk: s for s in db.scalars(select(ParticipantSession))}
            stored = db.scalars(
                select(TrialStep).order_by(
                    TrialStep.session_pk, TrialStep.trial_index, TrialStep.tick
                )
            )
            expected: list[dict[str, Any]] = [
                {
                    "session_id": sessions[s.session_pk].id,
                    "trial_index": s.trial_index,
                    "trial_id": sessions[s.session_pk].trial_order[s.trial_index]["trial_id"],
                    "attempt": s.attempt,
                    "tick": s.tick,
                    "t": s.t,
                    "mode": s.mode,
                    "snapshot": s.snapshot,
                    "input": s.input,
                    "command": s.command,
                    "events": s.events,
                    "inferred_goal": (s.assistance or {}).get("inferred_goal"),
                    "alpha": (s.assistance or {}).get("alpha"),
                    "assistance": s.assistance,
                }
                for s in stored
            ]
        (steps,) = (
            p
            for p in write_export(database, catalog, SLUG, "json", tmp_path / "out")
            if p.name == "steps.json"
        )
        assert len(expected) == 120
        assert json.loads(steps.read_text(encoding="utf-8")) == expected
    finally:
        database.dispose()


def test_http_export_streams_the_same_zip_entries(tmp_path: Path) -> None:
    url = sqlite_url(tmp_path)
    study, database, catalog = _study(tmp_path, url)
    try:
        expected = {fmt: _whole_files(database, catalog, fmt) for fmt in FORMATS}
        written = {
            fmt: {p.name: p.read_bytes() for p in write_export(database, catalog, SLUG, fmt, out)}
            for fmt in FORMATS
            for out in [tmp_path / f"out-{fmt}"]
        }
    finally:
        database.dispose()
    with running_server([study.experiment], url) as server:
        for fmt in FORMATS:
            reply = httpx.get(
                f"{server.url}/api/admin/experiments/{SLUG}/export",
                params={"format": fmt},
                headers=ADMIN_HEADERS,
                timeout=30,
            )
            assert reply.status_code == 200, reply.text
            assert reply.headers["content-type"] == "application/zip"
            assert reply.headers["content-disposition"] == (
                f'attachment; filename="{SLUG}-{fmt}.zip"'
            )
            entries = _unzipped(reply.content)
            _same_files(entries, expected[fmt])
            assert list(entries) == list(written[fmt])
            assert entries == written[fmt]
