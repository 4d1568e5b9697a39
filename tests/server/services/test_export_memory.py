"""The export runs in constant memory: a study whose steps table is far larger than the bound
is exported (files on disk for the CLI, the zip stream for HTTP) with a peak of traced Python
allocations under ``BOUND``, and no ORM object is kept for the rows read."""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest
from sqlalchemy.orm import Session

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.services.catalog import Catalog
from server.services.export import (
    ExportFormat,
    event_rows,
    export_zip,
    session_rows,
    step_rows,
    write_export,
)
from tests.server.services.export_study import SLUG, Study, build_study
from tests.support import sqlite_url

BOUND = 12 * 2**20
#: 3 x 1200 steps whose snapshots carry 5000 characters each: 19 MiB of steps in CSV or
#: JSON, so anything holding the table whole passes the bound (the exporter before streaming
#: peaked at 95 MiB for CSV and its zip, 106 MiB for JSON); streamed, at about 3.5 MiB.
SESSIONS, TICKS, PADDING = 3, 1200, 5000


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> Study:
    folder = tmp_path_factory.mktemp("export-memory")
    return build_study(
        folder / "experiment", sqlite_url(folder), sessions=SESSIONS, ticks=TICKS, padding=PADDING
    )


@pytest.fixture
def exporter(study: Study) -> Iterator[tuple[Database, Catalog]]:
    database = Database(study.database_url)
    yield database, Catalog(database, [load_experiment(study.experiment)])
    database.dispose()


def _peak(run: Callable[[], Any]) -> tuple[Any, int]:
    """What ``run()`` returns and the peak of the Python allocations it made, in bytes."""
    tracemalloc.start()
    try:
        result = run()
        return result, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("fmt", ["csv", "json"])
def test_files_are_written_in_constant_memory(
    exporter: tuple[Database, Catalog], tmp_path: Path, fmt: ExportFormat
) -> None:
    database, catalog = exporter
    written, peak = _peak(lambda: write_export(database, catalog, SLUG, fmt, tmp_path))
    steps = next(p for p in written if p.name == f"steps.{fmt}")
    assert steps.stat().st_size > 1.4 * BOUND
    assert peak < BOUND, f"peak {peak / 2**20:.0f} MiB exporting {fmt}"


def test_the_zip_is_streamed_in_constant_memory(exporter: tuple[Database, Catalog]) -> None:
    database, catalog = exporter

    def drain() -> int:
        return sum(len(chunk) for chunk in export_zip(database, catalog, SLUG, "csv"))

    size, peak = _peak(drain)
    # The exporter before streaming held this archive and the whole text of its entries.
    assert size > 0.6 * BOUND
    assert peak < BOUND, f"peak {peak / 2**20:.0f} MiB streaming the zip"


@pytest.mark.parametrize("rows", [step_rows, event_rows, session_rows])
def test_rows_are_read_without_orm_objects(
    exporter: tuple[Database, Catalog], rows: Callable[[Session, str], Iterator[dict[str, Any]]]
) -> None:
    database, _catalog = exporter
    with database.reader() as db:
        count = 0
        for _row in rows(db, SLUG):
            count += 1
            assert len(db.identity_map) == 0
    assert count >= SESSIONS
