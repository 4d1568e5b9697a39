"""Tidy long-format tables of an experiment's data (CSV, JSON) and RemoteHRI's per-participant JSON.

Tables: ``sessions``, ``trials``, ``events``, ``steps`` (one row per live tick), ``prompts`` and
``user_models`` (chapter 4's calibration and fitted matrices, ``calibration_export``).

Streamed from the database in constant memory, whatever the study's size: rows are read in
batches (Core rows where they are many, so no ORM identity map grows), each file is written
piece by piece (``table_text``), the RemoteHRI layout one participant's document at a time, and
the zip an HTTP download gets is produced entry by entry as it is sent (``zip_stream``).
"""

from __future__ import annotations

import contextlib
import json
import re
from collections import OrderedDict, defaultdict
from collections.abc import Callable, Generator, Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal

from sqlalchemy import Row, select
from sqlalchemy.orm import Session

from server.core.db import Database
from server.persistence.models import (
    ExperimentVersion,
    ParticipantSession,
    SessionEvent,
    TrialResult,
)
from server.services.calibration_export import prompt_rows, user_model_rows
from server.services.catalog import Catalog
from server.services.export_codebook import CODEBOOK_COLUMNS, codebook_rows, columns, int64_columns
from server.services.export_steps import STEP_COLUMNS as STEP_COLUMNS
from server.services.export_steps import step_cells, step_elements
from server.services.export_steps import step_rows as step_rows
from server.services.participants import REMOTEHRI_FORM_PARAMETERS
from server.services.stored_results import experiment_results
from server.services.table_text import FORMULA_STARTS as FORMULA_STARTS
from server.services.table_text import csv_cell as csv_cell
from server.services.table_text import (
    csv_cell_chunks,
    csv_chunks,
    json_chunks,
    json_element_chunks,
)
from server.services.zip_stream import zip_chunks
from stimuli.registry import REGISTRY

LIVE_TYPES = {kind for kind, entry in REGISTRY.items() if entry.active}

ExportFormat = Literal["csv", "json", "remotehri"]

# Every table's header is its columns in the codebook (``export_codebook``).
SESSION_COLUMNS = columns("sessions")
EXTERNAL_COLUMNS = [
    "external_id",
    "prolific_pid",
    "study_id",
    "prolific_session_id",
    "worker_id",
    "assignment_id",
    "hit_id",
]
# A live trial's result summarises the run; these keys of it get columns of their own: the
# server's measurement, and apart from it what a client reported of a run it made itself
# (RemoteHRI's client runs its worlds in the browser).
SUMMARY_COLUMNS = ["success", "time_s", "path_length", "mode_switches", "collisions"]
CLIENT_SUMMARY_COLUMNS = [f"client_{key}" for key in SUMMARY_COLUMNS]
# Summary keys whose column is a boolean: true or false, empty (null) for anything else.
BOOLEAN_SUMMARIES = {"success"}
TRIAL_COLUMNS = columns("trials")
EVENT_COLUMNS = columns("events")


def _iso(moment: datetime | None) -> str | None:
    if moment is None:
        return None
    moment = moment if moment.tzinfo else moment.replace(tzinfo=UTC)
    return moment.astimezone(UTC).isoformat().replace("+00:00", "Z")


#: Rows fetched from the database at a time.
BATCH_ROWS = 500
SESSIONS = ParticipantSession.__table__


def _sessions(db: Session, slug: str) -> Iterator[Row[Any]]:
    """The experiment's sessions as Core rows (every column), in creation order, streamed."""
    query = (
        select(SESSIONS)
        .where(SESSIONS.c.experiment_slug == slug)
        .order_by(SESSIONS.c.pk)
        .execution_options(yield_per=BATCH_ROWS)
    )
    yield from db.execute(query)


def session_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    """One row per session of the experiment, with its progress."""
    for s in _sessions(db, slug):
        yield {
            "session_id": s.id,
            "experiment_slug": s.experiment_slug,
            "experiment_version": s.experiment_version,
            "status": s.status,
            "condition": s.condition,
            "seed": s.seed,
            **{c: getattr(s, c) for c in EXTERNAL_COLUMNS},
            "attempt": s.attempt,
            "repeat_of": s.repeat_of,
            "url_params": s.url_params,
            "user_agent": s.user_agent,
            "via": s.via,
            "trial_count": len(s.trial_order),
            "current_index": s.current_index,
            "started_at": _iso(s.started_at),
            "ended_at": _iso(s.ended_at),
        }


def trial_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    for result, s in experiment_results(db, slug):
        yield {
            "session_id": s.id,
            **{c: getattr(s, c) for c in EXTERNAL_COLUMNS},
            "attempt": s.attempt,
            "condition": s.condition,
            "seed": s.seed,
            "trial_index": result.trial_index,
            "trial_id": result.trial_id,
            "trial_type": result.trial_type,
            "block_name": result.block_name,
            "rt": result.rt_ms,
            "response": result.response,
            "time_elapsed": result.time_elapsed_ms,
            "started_at": _iso(result.started_at),
            "ended_at": _iso(result.ended_at),
            "experiment_version": result.experiment_version,
            "result_source": result.result_source,
            **_summaries(result),
        }


def _summaries(result: TrialResult) -> dict[str, Any]:
    """The summary columns of a live trial's result: the server-measured ones when the server
    ran it, the ``client_`` ones when a client reported it; never one in place of the other."""
    summary = result.response if isinstance(result.response, dict) else {}
    live = result.trial_type in LIVE_TYPES
    server = live and result.result_source == "server"
    client = live and result.result_source == "client"
    return {
        **{key: _summary(summary, key) if server else None for key in SUMMARY_COLUMNS},
        **{f"client_{key}": _summary(summary, key) if client else None for key in SUMMARY_COLUMNS},
    }


def _summary(summary: dict[str, Any], key: str) -> Any:
    """The summary's ``key``; a boolean one only when it is true or false (a client's report
    of ``1`` or ``"yes"`` stays in ``response``), so the column holds nothing else."""
    value = summary.get(key)
    if key in BOOLEAN_SUMMARIES and not isinstance(value, bool):
        return None
    return value


EVENTS = SessionEvent.__table__


def event_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    """One row per session event of the experiment, in the order they were stored."""
    query = (
        select(
            SESSIONS.c.id,
            EVENTS.c.trial_index,
            EVENTS.c.kind,
            EVENTS.c.payload,
            EVENTS.c.created_at,
        )
        .join(SESSIONS, EVENTS.c.session_pk == SESSIONS.c.pk)
        .where(SESSIONS.c.experiment_slug == slug)
        .order_by(EVENTS.c.pk)
        .execution_options(yield_per=BATCH_ROWS)
    )
    for session_id, trial_index, kind, payload, created_at in db.execute(query):
        yield {
            "session_id": session_id,
            "trial_index": trial_index,
            "kind": kind,
            "payload": payload,
            "created_at": _iso(created_at),
        }


Rows = Callable[[Session, Catalog, str], Iterator[dict[str, Any]]]
Pieces = Callable[[Session, Catalog, str], Iterator[str]]


@dataclass(frozen=True)
class Table:
    """A table of the CSV and JSON exports: its columns, its rows as values (``rows``, what
    CSV writes; ``json_rows``, what JSON writes), and its text in pieces as each format
    writes it."""

    columns: list[str]
    rows: Rows
    json_rows: Rows
    csv: Pieces
    json: Pieces


def _json_values(int64: frozenset[str], row: dict[str, Any]) -> dict[str, Any]:
    """The row as the JSON export holds it: its 64-bit integers (``int64`` in the codebook,
    seeds) as decimal strings, which JavaScript's numbers would round above 2^53."""
    return {
        key: str(value) if key in int64 and isinstance(value, int) else value
        for key, value in row.items()
    }


def _table(name: str, rows: Rows) -> Table:
    """The table ``name`` of the codebook, its files its rows written by ``table_text``."""
    header = columns(name)
    int64 = int64_columns(name)

    def json_rows(db: Session, catalog: Catalog, slug: str) -> Iterator[dict[str, Any]]:
        values = rows(db, catalog, slug)
        return (_json_values(int64, row) for row in values) if int64 else values

    return Table(
        header,
        rows,
        json_rows,
        csv=lambda db, catalog, slug: csv_chunks(header, rows(db, catalog, slug)),
        json=lambda db, catalog, slug: json_chunks(json_rows(db, catalog, slug)),
    )


def _without_catalog(rows: Callable[[Session, str], Iterator[dict[str, Any]]]) -> Rows:
    return lambda db, _catalog, slug: rows(db, slug)


#: Every table of a CSV or JSON export, as the codebook lists them. The steps, a study's
#: bulk, are written from their stored JSON text (``export_steps``), the same values as their
#: rows'.
TABLES: dict[str, Table] = {
    "sessions": _table("sessions", _without_catalog(session_rows)),
    "trials": _table("trials", _without_catalog(trial_rows)),
    "events": _table("events", _without_catalog(event_rows)),
    "steps": Table(
        STEP_COLUMNS,
        _without_catalog(step_rows),
        _without_catalog(step_rows),
        csv=lambda db, _catalog, slug: csv_cell_chunks(STEP_COLUMNS, step_cells(db, slug)),
        json=lambda db, _catalog, slug: json_element_chunks(step_elements(db, slug)),
    ),
    "prompts": _table("prompts", prompt_rows),
    "user_models": _table("user_models", user_model_rows),
}

#: The codebook's file name in a CSV and a JSON export: first in the folder and the zip.
CODEBOOK_NAME = "codebook"


def codebook_chunks(fmt: Literal["csv", "json"]) -> Iterator[str]:
    """The codebook file of a CSV or JSON export: one row per column of each of its files."""
    if fmt == "csv":
        return csv_chunks(CODEBOOK_COLUMNS, codebook_rows(fmt))
    return json_chunks(codebook_rows(fmt))


RESULTS = TrialResult.__table__


class _ServedSpecs:
    """Each trial's spec as served, by experiment version and trial id: computed once, the
    most recently used ``keep`` of them kept."""

    def __init__(self, db: Session, catalog: Catalog, keep: int = 1024) -> None:
        self._db = db
        self._catalog = catalog
        self._keep = keep
        self._known: OrderedDict[tuple[str, str], dict[str, Any]] = OrderedDict()

    def of(self, version: str, trial_id: str) -> dict[str, Any]:
        """The served spec of trial ``trial_id`` of the experiment at ``version``; shared by
        every caller, so not to be changed."""
        key = (version, trial_id)
        found = self._known.get(key)
        if found is None:
            found = self._catalog.version(self._db, version).trials[trial_id].served_spec()
            self._known[key] = found
            if len(self._known) > self._keep:
                self._known.popitem(last=False)
        else:
            self._known.move_to_end(key)
        return found


def _keypresses(db: Session, session_pk: int) -> dict[int, list[Any]]:
    """The session's batches of RemoteHRI key presses by trial index, in the order stored."""
    batches: dict[int, list[Any]] = defaultdict(list)
    query = (
        select(EVENTS.c.trial_index, EVENTS.c.payload)
        .where(EVENTS.c.session_pk == session_pk, EVENTS.c.kind == "keypresses")
        .order_by(EVENTS.c.pk)
    )
    for trial_index, payload in db.execute(query):
        batches[trial_index or 0].append(payload)
    return batches


def _version_name(db: Session, session: Row[Any]) -> str:
    name = db.scalar(
        select(ExperimentVersion.name).where(
            ExperimentVersion.version == session.experiment_version
        )
    )
    return name or session.experiment_slug


def remotehri_documents(
    db: Session, catalog: Catalog, slug: str
) -> Iterator[tuple[str, dict[str, Any]]]:
    """RemoteHRI's per-participant files: ``data-<ExperimentName>-P<n>-<date>.json``, one
    session's document at a time."""
    specs = _ServedSpecs(db, catalog)
    for s in _sessions(db, slug):
        experiment = catalog.readable_version(db, s.experiment_version)
        # A version this server's checks refuse (stored by a looser one): its answers are
        # exported all the same, without the trials' specs.
        unavailable = experiment is None
        experiment_name = experiment.name if experiment is not None else _version_name(db, s)
        results = {
            r.trial_index: r
            for r in db.execute(
                select(
                    RESULTS.c.trial_index,
                    RESULTS.c.response,
                    RESULTS.c.ended_at,
                    RESULTS.c.result_source,
                    RESULTS.c.rt_ms,
                ).where(RESULTS.c.session_pk == s.pk)
            )
        }
        keypresses = _keypresses(db, s.pk)
        participant = f"P{s.pk}"
        stimuli = []
        for index, entry in enumerate(s.trial_order):
            stimulus: dict[str, Any] = {
                **({} if unavailable else specs.of(s.experiment_version, entry["trial_id"])),
                "blockName": entry["block_name"],
                "ParticipantID": participant,
                "TrialHeader": "Trial",
                "trialIndex": index,
            }
            result = results.get(index)
            if result is not None:
                answer = result.response
                if index in keypresses:
                    answer = {**answer} if isinstance(answer, dict) else {"value": answer}
                    answer["keypresses"] = keypresses[index]
                stimulus.update(
                    {
                        "ClockTime": _iso(result.ended_at),
                        "Answer": answer,
                        "ResultSource": result.result_source,
                        "Latency": None if result.rt_ms is None else result.rt_ms / 1000.0,
                        "TrialNumber": index + 1,
                    }
                )
            elif index in keypresses:
                stimulus["Answer"] = {"keypresses": keypresses[index]}
            stimuli.append(stimulus)
        document = {
            "ExperimentInformationHeader": "ExperimentInformation",
            "ParticipantID": participant,
            "SessionID": s.id,
            "ExperimentName": experiment_name,
            "StartTime": _iso(s.started_at),
            "EndTime": _iso(s.ended_at),
            "CurrentStimulus": s.current_index,
            "Status": s.status,
            "Attempt": s.attempt,
            "RepeatOf": s.repeat_of,
            **{REMOTEHRI_FORM_PARAMETERS.get(k, k): v for k, v in s.url_params.items()},
            "Stimuli": stimuli,
        }
        if unavailable:
            document["VersionUnavailable"] = True
        # No spaces or other characters a shell or a URL would need quoted.
        name = re.sub(r"[^A-Za-z0-9._-]+", "_", experiment_name)
        started = s.started_at.date().isoformat()
        yield f"data-{name}-{participant}-{started}.json", document


ExportFile = tuple[str, Iterator[str]]


def export_files(
    database: Database, catalog: Catalog, slug: str, fmt: ExportFormat
) -> Generator[ExportFile, None, None]:
    """(file name, its text in pieces) for every file of one export, read in one database
    transaction: each file's pieces are to be taken before the next file is asked for."""
    with database.reader() as db:
        if fmt == "remotehri":
            for name, document in remotehri_documents(db, catalog, slug):
                yield name, iter([json.dumps(document, indent=2, ensure_ascii=False)])
            return
        yield f"{CODEBOOK_NAME}.{fmt}", codebook_chunks(fmt)
        for name, table in TABLES.items():
            if fmt == "csv":
                yield f"{name}.csv", table.csv(db, catalog, slug)
            else:
                yield f"{name}.json", table.json(db, catalog, slug)


def write_export(
    database: Database, catalog: Catalog, slug: str, fmt: ExportFormat, out: Path
) -> list[Path]:
    """Write an export into the folder ``out``, each file as its pieces come; return the
    files written."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    with contextlib.closing(export_files(database, catalog, slug, fmt)) as files:
        for name, pieces in files:
            path = out / name
            with path.open("w", encoding="utf-8", newline="") as file:
                file.writelines(pieces)
            written.append(path)
    return written


def export_zip(
    database: Database, catalog: Catalog, slug: str, fmt: ExportFormat
) -> Generator[bytes, None, None]:
    """The export as a deflated zip, in chunks as it is written (``zip_stream``); closing the
    iterator early ends the export and gives its database connection back."""
    with contextlib.closing(export_files(database, catalog, slug, fmt)) as files:
        yield from zip_chunks(files)
