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
from server.services.export_codebook import (
    CODEBOOK_COLUMNS,
    WIDE_COLUMNS,
    WIDE_TABLE,
    Column,
    answer_column,
    codebook_rows,
    columns,
    int64_columns,
    remotehri_codebook_rows,
)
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
            "client_clock_time": _client_clock_time(result.client),
            "experiment_version": result.experiment_version,
            "result_source": result.result_source,
            **_summaries(result),
        }


def _client_clock_time(client: Any) -> Any:
    """The ``clockTime`` the client posted with its answer (RemoteHRI's): text as it sent it,
    any other value as its JSON text; None when it sent none."""
    value = client.get("clockTime") if isinstance(client, dict) else None
    return value if value is None or isinstance(value, str) else json.dumps(value)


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
            EVENTS.c.attempt,
            EVENTS.c.payload,
            EVENTS.c.created_at,
        )
        .join(SESSIONS, EVENTS.c.session_pk == SESSIONS.c.pk)
        .where(SESSIONS.c.experiment_slug == slug)
        .order_by(EVENTS.c.pk)
        .execution_options(yield_per=BATCH_ROWS)
    )
    for session_id, trial_index, kind, attempt, payload, created_at in db.execute(query):
        yield {
            "session_id": session_id,
            "trial_index": trial_index,
            "kind": kind,
            "attempt": attempt,
            "payload": payload,
            "created_at": _iso(created_at),
        }


def answer_columns(db: Session, catalog: Catalog, slug: str) -> list[Column]:
    """The wide trials table's ``answer.<question id>`` columns: every question of the
    experiment's stored versions (oldest first), in the order the files ask them, each id
    once."""
    asked: dict[str, tuple[list[str], list[str], list[str]]] = {}
    versions = db.scalars(
        select(ExperimentVersion.version)
        .where(ExperimentVersion.slug == slug)
        .order_by(ExperimentVersion.first_loaded_at, ExperimentVersion.version)
    )
    for version in list(versions):
        experiment = catalog.readable_version(db, version)
        if experiment is None:
            continue
        for trial_id, definition in experiment.trials.items():
            for question in definition.spec.asked_questions():
                kinds, texts, trials = asked.setdefault(question.id, ([], [], []))
                kinds.append(question.type)
                texts.append(question.text)
                if trial_id not in trials:
                    trials.append(trial_id)
    return [answer_column(qid, *described) for qid, described in asked.items()]


def _fits(kind: str, value: Any) -> bool:
    """Whether ``value`` is an answer of the codebook type ``kind``."""
    if value is None:
        return False
    if kind == "string":
        return isinstance(value, str)
    if kind == "number":
        return isinstance(value, int | float) and not isinstance(value, bool)
    if kind == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    return True


def wide_trial_rows(db: Session, slug: str, answers: list[Column]) -> Iterator[dict[str, Any]]:
    """One row per stored trial result, its survey answers one column per question."""
    for result, s in experiment_results(db, slug):
        response = result.response
        given = response.get("answers") if isinstance(response, dict) else None
        given = given if isinstance(given, dict) else {}
        row = {
            "session_id": s.id,
            "external_id": s.external_id,
            "attempt": s.attempt,
            "condition": s.condition,
            "trial_index": result.trial_index,
            "trial_id": result.trial_id,
            "trial_type": result.trial_type,
            "block_name": result.block_name,
        }
        for column in answers:
            value = given.get(column.name.removeprefix("answer."))
            row[column.name] = value if _fits(column.type, value) else None
        yield row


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


def codebook_chunks(
    fmt: Literal["csv", "json"], answers: list[Column] | None = None
) -> Iterator[str]:
    """The codebook file of a CSV or JSON export: one row per column of each of its files
    (``answers``: the wide trials table's answer columns)."""
    if fmt == "csv":
        return csv_chunks(CODEBOOK_COLUMNS, codebook_rows(fmt, answers))
    return json_chunks(codebook_rows(fmt, answers))


RESULTS = TrialResult.__table__


class _WrittenSpecs:
    """Each trial as the experiment file writes it (no defaults filled in, RemoteHRI's keys
    as they are), by experiment version and trial id: the most recently used ``keep`` kept."""

    def __init__(self, db: Session, catalog: Catalog, keep: int = 1024) -> None:
        self._db = db
        self._catalog = catalog
        self._keep = keep
        self._known: OrderedDict[tuple[str, str], dict[str, Any]] = OrderedDict()

    def of(self, version: str, trial_id: str) -> dict[str, Any]:
        """Trial ``trial_id`` of the experiment at ``version`` as written in its file; shared
        by every caller, so not to be changed."""
        key = (version, trial_id)
        found = self._known.get(key)
        if found is None:
            found = self._catalog.version(self._db, version).trials[trial_id].raw
            self._known[key] = found
            if len(self._known) > self._keep:
                self._known.popitem(last=False)
        else:
            self._known.move_to_end(key)
        return found


def _keypresses(db: Session, session_pk: int) -> dict[int, dict[int, list[Any]]]:
    """The session's batches of RemoteHRI key presses by trial index and attempt at the trial
    (``session_events.attempt``), in the order stored."""
    batches: dict[int, dict[int, list[Any]]] = defaultdict(lambda: defaultdict(list))
    query = (
        select(EVENTS.c.trial_index, EVENTS.c.attempt, EVENTS.c.payload)
        .where(EVENTS.c.session_pk == session_pk, EVENTS.c.kind == "keypresses")
        .order_by(EVENTS.c.pk)
    )
    for trial_index, attempt, payload in db.execute(query):
        batches[trial_index or 0][attempt or 1].append(payload)
    return batches


#: The questions of RemoteHRI's demographics form, as ``experiments/questionnaires/
#: demographics.json`` asks them: their answers become the participant file's fields of the
#: same name, as RemoteHRI's server stored its form's ``a``, ``s``, ``r`` and ``h``.
DEMOGRAPHICS_FIELDS = ("Age", "Sex", "Race", "Hand")


def _form_text(value: Any) -> str | None:
    """An answer as RemoteHRI's form parameters held it: text (``30``, not ``30.0``); None
    for no answer."""
    if value is None or value == "" or isinstance(value, dict | list):
        return None
    if isinstance(value, float) and value.is_integer():
        return str(int(value))
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _demographics(responses: Iterator[Any]) -> dict[str, str]:
    """RemoteHRI's demographics fields from the answers to questions of those ids (the first
    answer of each, in trial order)."""
    found: dict[str, str] = {}
    for response in responses:
        answers = response.get("answers") if isinstance(response, dict) else None
        if not isinstance(answers, dict):
            continue
        for field in DEMOGRAPHICS_FIELDS:
            text = _form_text(answers.get(field))
            if text is not None and field not in found:
                found[field] = text
    return found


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
    specs = _WrittenSpecs(db, catalog)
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
                    RESULTS.c.client,
                ).where(RESULTS.c.session_pk == s.pk)
            )
        }
        keypresses = _keypresses(db, s.pk)
        participant = f"P{s.pk}"
        started = _iso(s.started_at)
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
            attempts = keypresses.get(index)
            # RemoteHRI's Answer.keypresses: the batches of the trial's last attempt (the one
            # answered); a resumed session's earlier attempts are kept apart beside it.
            last = max(attempts, default=0) if attempts else 0
            if result is not None:
                answer = result.response
                if attempts:
                    answer = {**answer} if isinstance(answer, dict) else {"value": answer}
                    answer["keypresses"] = attempts[last]
                client_clock = _client_clock_time(result.client)
                stimulus.update(
                    {
                        # RemoteHRI's: the client's clockTime (its extendJSON's start time
                        # when the client sent none); the server's beside it.
                        "ClockTime": started if client_clock is None else client_clock,
                        "ServerEndTime": _iso(result.ended_at),
                        "Answer": answer,
                        "ResultSource": result.result_source,
                        "Latency": None if result.rt_ms is None else result.rt_ms / 1000.0,
                        "TrialNumber": index + 1,
                    }
                )
            else:
                stimulus["ClockTime"] = started
                if attempts:
                    stimulus["Answer"] = {"keypresses": attempts[last]}
            if attempts:
                stimulus["KeypressAttempt"] = last
                earlier = [
                    {"attempt": n, "keypresses": batches}
                    for n, batches in sorted(attempts.items())
                    if n != last
                ]
                if earlier:
                    stimulus["EarlierAttemptKeypresses"] = earlier
            stimuli.append(stimulus)
        document = {
            "ExperimentInformationHeader": "ExperimentInformation",
            "ParticipantID": participant,
            "SessionID": s.id,
            "ExperimentName": experiment_name,
            "StartTime": started,
            "EndTime": _iso(s.ended_at),
            "CurrentStimulus": s.current_index,
            "Status": s.status,
            "Attempt": s.attempt,
            "RepeatOf": s.repeat_of,
            # The demographics questionnaire's answers; RemoteHRI's form parameters, sent with
            # the start, win over them.
            **_demographics(results[i].response for i in sorted(results)),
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
            yield f"{CODEBOOK_NAME}.json", json_chunks(remotehri_codebook_rows())
            for name, document in remotehri_documents(db, catalog, slug):
                yield name, iter([json.dumps(document, indent=2, ensure_ascii=False)])
            return
        answers = answer_columns(db, catalog, slug)
        yield f"{CODEBOOK_NAME}.{fmt}", codebook_chunks(fmt, answers)
        for name, table in TABLES.items():
            if fmt == "csv":
                yield f"{name}.csv", table.csv(db, catalog, slug)
            else:
                yield f"{name}.json", table.json(db, catalog, slug)
            if name == "trials":
                yield f"{WIDE_TABLE}.{fmt}", _wide_chunks(db, slug, answers, fmt)


def _wide_chunks(db: Session, slug: str, answers: list[Column], fmt: str) -> Iterator[str]:
    header = [column.name for column in [*WIDE_COLUMNS, *answers]]
    rows = wide_trial_rows(db, slug, answers)
    return csv_chunks(header, rows) if fmt == "csv" else json_chunks(rows)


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
