"""Tidy long-format tables of an experiment's data (CSV, JSON) and RemoteHRI's per-participant JSON.

Tables: ``sessions``, ``trials``, ``events``, ``steps`` (one row per live tick), ``prompts`` and
``user_models`` (chapter 4's calibration and fitted matrices, ``calibration_export``).
"""

from __future__ import annotations

import csv
import io
import json
import re
import zipfile
from collections import defaultdict
from collections.abc import Callable, Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.core.db import Database
from server.persistence.models import ParticipantSession, SessionEvent, TrialResult, TrialStep
from server.services.calibration_export import (
    PROMPT_COLUMNS,
    USER_MODEL_COLUMNS,
    prompt_rows,
    user_model_rows,
)
from server.services.catalog import Catalog
from server.services.participants import REMOTEHRI_FORM_PARAMETERS
from server.services.stored_results import experiment_results
from stimuli.registry import REGISTRY

LIVE_TYPES = {kind for kind, entry in REGISTRY.items() if entry.active}

ExportFormat = Literal["csv", "json", "remotehri"]

SESSION_COLUMNS = [
    "session_id",
    "experiment_slug",
    "experiment_version",
    "status",
    "condition",
    "seed",
    "external_id",
    "prolific_pid",
    "study_id",
    "prolific_session_id",
    "worker_id",
    "assignment_id",
    "hit_id",
    "attempt",
    "repeat_of",
    "url_params",
    "user_agent",
    "via",
    "trial_count",
    "current_index",
    "started_at",
    "ended_at",
]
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
TRIAL_COLUMNS = [
    "session_id",
    *EXTERNAL_COLUMNS,
    "attempt",
    "condition",
    "seed",
    "trial_index",
    "trial_id",
    "trial_type",
    "block_name",
    "rt",
    "response",
    "time_elapsed",
    "started_at",
    "ended_at",
    "experiment_version",
    "result_source",
    *SUMMARY_COLUMNS,
    *CLIENT_SUMMARY_COLUMNS,
]
EVENT_COLUMNS = ["session_id", "trial_index", "kind", "payload", "created_at"]


def _iso(moment: datetime | None) -> str | None:
    if moment is None:
        return None
    moment = moment if moment.tzinfo else moment.replace(tzinfo=UTC)
    return moment.astimezone(UTC).isoformat().replace("+00:00", "Z")


def _sessions(db: Session, slug: str) -> list[ParticipantSession]:
    query = (
        select(ParticipantSession)
        .where(ParticipantSession.experiment_slug == slug)
        .order_by(ParticipantSession.pk)
    )
    return list(db.scalars(query))


def session_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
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
        **{key: summary.get(key) if server else None for key in SUMMARY_COLUMNS},
        **{f"client_{key}": summary.get(key) if client else None for key in SUMMARY_COLUMNS},
    }


STEP_COLUMNS = [
    "session_id",
    "trial_index",
    "trial_id",
    "tick",
    "t",
    "mode",
    "snapshot",
    "input",
    "command",
    "events",
    "inferred_goal",
    "alpha",
    "assistance",
]


def step_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    """One row per logged tick of every live trial, in session, trial and tick order."""
    sessions = {s.pk: s for s in _sessions(db, slug)}
    query = (
        select(TrialStep)
        .where(TrialStep.session_pk.in_(sessions))
        .order_by(TrialStep.session_pk, TrialStep.trial_index, TrialStep.tick)
        .execution_options(yield_per=2000)
    )
    for step in db.scalars(query):
        session = sessions[step.session_pk]
        yield {
            "session_id": session.id,
            "trial_index": step.trial_index,
            "trial_id": session.trial_order[step.trial_index]["trial_id"],
            "tick": step.tick,
            "t": step.t,
            "mode": step.mode,
            "snapshot": step.snapshot,
            "input": step.input,
            "command": step.command,
            "events": step.events,
            "inferred_goal": (step.assistance or {}).get("inferred_goal"),
            "alpha": (step.assistance or {}).get("alpha"),
            "assistance": step.assistance,
        }


def event_rows(db: Session, slug: str) -> Iterator[dict[str, Any]]:
    query = (
        select(SessionEvent, ParticipantSession.id)
        .join(ParticipantSession, SessionEvent.session_pk == ParticipantSession.pk)
        .where(ParticipantSession.experiment_slug == slug)
        .order_by(SessionEvent.pk)
        .execution_options(yield_per=500)
    )
    for event, session_id in db.execute(query):
        yield {
            "session_id": session_id,
            "trial_index": event.trial_index,
            "kind": event.kind,
            "payload": event.payload,
            "created_at": _iso(event.created_at),
        }


Rows = Callable[[Session, Catalog, str], Iterator[dict[str, Any]]]


def _without_catalog(rows: Callable[[Session, str], Iterator[dict[str, Any]]]) -> Rows:
    return lambda db, _catalog, slug: rows(db, slug)


#: Every table of a CSV or JSON export: its columns and its rows.
TABLES: dict[str, tuple[list[str], Rows]] = {
    "sessions": (SESSION_COLUMNS, _without_catalog(session_rows)),
    "trials": (TRIAL_COLUMNS, _without_catalog(trial_rows)),
    "events": (EVENT_COLUMNS, _without_catalog(event_rows)),
    "steps": (STEP_COLUMNS, _without_catalog(step_rows)),
    "prompts": (PROMPT_COLUMNS, prompt_rows),
    "user_models": (USER_MODEL_COLUMNS, user_model_rows),
}


#: What a spreadsheet program reads as the start of a formula (OWASP's "CSV injection" list).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def csv_cell(value: Any) -> Any:
    """A CSV cell: JSON for nested values and booleans, "" for None, numbers as they are, and
    a text that a spreadsheet would run as a formula (``=HYPERLINK(...)``) behind a ``'``."""
    if isinstance(value, dict | list | bool):
        return json.dumps(value, ensure_ascii=False, separators=(",", ":"))
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return "" if value is None else value


def csv_text(columns: list[str], rows: Iterator[dict[str, Any]]) -> str:
    """CSV with a BOM (so spreadsheet programs read UTF-8); JSON cells for nested values; text
    cells that start like a formula are prefixed with ``'`` (JSON exports keep them exact)."""
    out = io.StringIO()
    out.write("\ufeff")
    # RFC 4180 line ends: the writer then quotes every field holding a CR or an LF.
    writer = csv.writer(out, lineterminator="\r\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([csv_cell(row.get(c)) for c in columns])
    return out.getvalue()


def remotehri_documents(
    db: Session, catalog: Catalog, slug: str
) -> Iterator[tuple[str, dict[str, Any]]]:
    """RemoteHRI's per-participant files: ``data-<ExperimentName>-P<n>-<date>.json``."""
    for s in _sessions(db, slug):
        experiment = catalog.version(db, s.experiment_version)
        results = {
            r.trial_index: r
            for r in db.scalars(select(TrialResult).where(TrialResult.session_pk == s.pk))
        }
        keypresses: dict[int, list[Any]] = defaultdict(list)
        for event in db.scalars(
            select(SessionEvent)
            .where(SessionEvent.session_pk == s.pk, SessionEvent.kind == "keypresses")
            .order_by(SessionEvent.pk)
        ):
            keypresses[event.trial_index or 0].append(event.payload)
        participant = f"P{s.pk}"
        stimuli = []
        for index, entry in enumerate(s.trial_order):
            stimulus: dict[str, Any] = {
                **experiment.trials[entry["trial_id"]].served_spec(),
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
            "ExperimentName": experiment.name,
            "StartTime": _iso(s.started_at),
            "EndTime": _iso(s.ended_at),
            "CurrentStimulus": s.current_index,
            "Status": s.status,
            "Attempt": s.attempt,
            "RepeatOf": s.repeat_of,
            **{REMOTEHRI_FORM_PARAMETERS.get(k, k): v for k, v in s.url_params.items()},
            "Stimuli": stimuli,
        }
        name = re.sub(r"[^A-Za-z0-9._ -]+", "_", experiment.name)
        started = s.started_at.date().isoformat()
        yield f"data-{name}-{participant}-{started}.json", document


def export_files(
    database: Database, catalog: Catalog, slug: str, fmt: ExportFormat
) -> Iterator[tuple[str, str]]:
    """(file name, text) for every file of one export."""
    with database.reader() as db:
        if fmt == "remotehri":
            for name, document in remotehri_documents(db, catalog, slug):
                yield name, json.dumps(document, indent=2, ensure_ascii=False)
            return
        for table, (columns, rows) in TABLES.items():
            if fmt == "csv":
                yield f"{table}.csv", csv_text(columns, rows(db, catalog, slug))
            else:
                yield (
                    f"{table}.json",
                    json.dumps(list(rows(db, catalog, slug)), indent=1, ensure_ascii=False),
                )


def write_export(
    database: Database, catalog: Catalog, slug: str, fmt: ExportFormat, out: Path
) -> list[Path]:
    """Write an export into the folder ``out``; return the files written."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in export_files(database, catalog, slug, fmt):
        path = out / name
        path.write_text(text, encoding="utf-8", newline="")
        written.append(path)
    return written


def export_zip(database: Database, catalog: Catalog, slug: str, fmt: ExportFormat) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, text in export_files(database, catalog, slug, fmt):
            archive.writestr(name, text)
    return buffer.getvalue()
