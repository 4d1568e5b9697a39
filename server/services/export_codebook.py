"""The export's codebook: every table of the CSV and JSON exports and every column of it, with
its type, unit, meaning and where it comes from.

``CODEBOOK`` is the one list the exporters take their headers from (``export.TABLES``,
``export_steps.STEP_COLUMNS``) and the ``codebook`` file of every CSV and JSON export is
written from, so a column cannot be exported without being described.

Types: ``string``; ``integer`` (fits a JavaScript number); ``int64`` (a 64-bit integer such as a
seed: a number in CSV, a decimal string in JSON, since JavaScript readers lose precision above
2^53); ``number`` (a float); ``boolean`` (``true``/``false`` in CSV, true/false in JSON, empty
or null where the row has no such value); ``timestamp`` (ISO 8601, UTC, ``Z``); ``json`` (a
JSON document: as JSON text in a CSV cell, as the value itself in JSON).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any, Literal

ColumnType = Literal["string", "integer", "int64", "number", "boolean", "timestamp", "json"]


@dataclass(frozen=True)
class Column:
    name: str
    type: ColumnType
    unit: str
    meaning: str
    source: str


def _c(name: str, type: ColumnType, meaning: str, source: str, unit: str = "") -> Column:
    return Column(name, type, unit, meaning, source)


_SESSIONS = "participant_sessions"
_RESULTS = "trial_results"
_STEPS = "trial_steps"

_SESSION_ID = _c("session_id", "string", "the session's id", f"{_SESSIONS}.id")
_EXTERNAL = [
    _c("external_id", "string", "the participant's id on the recruiting platform", _SESSIONS),
    _c("prolific_pid", "string", "Prolific's PROLIFIC_PID URL parameter", _SESSIONS),
    _c("study_id", "string", "Prolific's STUDY_ID URL parameter", _SESSIONS),
    _c("prolific_session_id", "string", "Prolific's SESSION_ID URL parameter", _SESSIONS),
    _c("worker_id", "string", "MTurk's workerId URL parameter", _SESSIONS),
    _c("assignment_id", "string", "MTurk's assignmentId URL parameter", _SESSIONS),
    _c("hit_id", "string", "MTurk's hitId URL parameter", _SESSIONS),
]
_ATTEMPT = _c(
    "attempt",
    "integer",
    "the how-manyth session of this external id (1 for the first)",
    f"{_SESSIONS}.attempt",
)
_CONDITION = _c(
    "condition", "string", "the between-subjects condition assigned", f"{_SESSIONS}.condition"
)
_SEED = _c(
    "seed",
    "int64",
    "the session's random seed (its trial order and conditions derive from it)",
    f"{_SESSIONS}.seed",
)
_VERSION = _c(
    "experiment_version",
    "string",
    "SHA-256 of the experiment file's canonical JSON the session ran",
    "experiment file",
)
_TRIAL_INDEX = _c(
    "trial_index", "integer", "the trial's position in the session's order, from 0", ""
)
_TRIAL_ID = _c(
    "trial_id",
    "string",
    "the trial's JSON path in the experiment file, such as blocks[1].trials[2]",
    "experiment file",
)

_SERVER_SUMMARY = "the server's run of a live trial (result_source server)"
_CLIENT_SUMMARY = "a client's report of a live trial it ran (result_source client)"
_SUMMARY: list[tuple[str, ColumnType, str, str]] = [
    (
        "success",
        "boolean",
        "",
        "whether the participant reached the goal; empty/null for a trial without this "
        "measurement (not live, or not measured by this side) or a reported non-boolean",
    ),
    ("time_s", "number", "s", "the run's duration"),
    ("path_length", "number", "world units", "the length of the path the robot drove"),
    ("mode_switches", "integer", "", "how often the control mode was switched"),
    ("collisions", "integer", "", "how many collisions the run had"),
]

CODEBOOK: dict[str, list[Column]] = {
    "sessions": [
        _SESSION_ID,
        _c("experiment_slug", "string", "the experiment's slug", f"{_SESSIONS}.experiment_slug"),
        _VERSION,
        _c("status", "string", "active, completed, ...", f"{_SESSIONS}.status"),
        _CONDITION,
        _SEED,
        *_EXTERNAL,
        _ATTEMPT,
        _c(
            "repeat_of",
            "string",
            "the id of the same person's session this one followed",
            f"{_SESSIONS}.repeat_of",
        ),
        _c("url_params", "json", "the start URL's query parameters", f"{_SESSIONS}.url_params"),
        _c("user_agent", "string", "the browser's User-Agent", f"{_SESSIONS}.user_agent"),
        _c("via", "string", "the route the session started through", f"{_SESSIONS}.via"),
        _c("trial_count", "integer", "how many trials the session's order has", _SESSIONS),
        _c(
            "current_index",
            "integer",
            "the trial the session is at",
            f"{_SESSIONS}.current_index",
        ),
        _c("started_at", "timestamp", "when the session started", f"{_SESSIONS}.started_at"),
        _c("ended_at", "timestamp", "when the session ended", f"{_SESSIONS}.ended_at"),
    ],
    "trials": [
        _SESSION_ID,
        *_EXTERNAL,
        _ATTEMPT,
        _CONDITION,
        _SEED,
        replace(_TRIAL_INDEX, source=f"{_RESULTS}.trial_index"),
        _TRIAL_ID,
        _c("trial_type", "string", "the trial's stimulusType", f"{_RESULTS}.trial_type"),
        _c("block_name", "string", "the trial's block", f"{_RESULTS}.block_name"),
        _c("rt", "number", "the response time", f"{_RESULTS}.rt_ms", "ms"),
        _c("response", "json", "the trial's answer as stored", f"{_RESULTS}.response"),
        _c(
            "time_elapsed",
            "number",
            "time since the session started",
            f"{_RESULTS}.time_elapsed_ms",
            "ms",
        ),
        _c("started_at", "timestamp", "when the trial started", f"{_RESULTS}.started_at"),
        _c("ended_at", "timestamp", "when the result was stored", f"{_RESULTS}.ended_at"),
        _VERSION,
        _c(
            "result_source",
            "string",
            "server: the server measured the result by running the world; client: a client "
            "reported it",
            f"{_RESULTS}.result_source",
        ),
        *[
            _c(key, kind, meaning, f"{_RESULTS}.response.{key}, {_SERVER_SUMMARY}", unit)
            for key, kind, unit, meaning in _SUMMARY
        ],
        *[
            _c(
                f"client_{key}",
                kind,
                meaning,
                f"{_RESULTS}.response.{key}, {_CLIENT_SUMMARY}",
                unit,
            )
            for key, kind, unit, meaning in _SUMMARY
        ],
    ],
    "events": [
        _SESSION_ID,
        replace(_TRIAL_INDEX, source="session_events.trial_index"),
        _c(
            "kind",
            "string",
            "the event's kind (started, resume, keypresses, ...)",
            "session_events",
        ),
        _c("payload", "json", "the event's data as stored", "session_events.payload"),
        _c("created_at", "timestamp", "when the event was stored", "session_events.created_at"),
    ],
    "steps": [
        _SESSION_ID,
        replace(_TRIAL_INDEX, source=f"{_STEPS}.trial_index"),
        _TRIAL_ID,
        _c("tick", "integer", "the live loop's tick, from 1", f"{_STEPS}.tick"),
        _c("t", "number", "the world's time at the tick", f"{_STEPS}.t", "s"),
        _c("mode", "string", "the control mode at the tick", f"{_STEPS}.mode"),
        _c("snapshot", "json", "the world's state after the tick", f"{_STEPS}.snapshot"),
        _c("input", "json", "the participant's input at the tick", f"{_STEPS}.input"),
        _c("command", "json", "the command the robot executed", f"{_STEPS}.command"),
        _c("events", "json", "what happened at the tick (moves, collisions)", f"{_STEPS}.events"),
        _c(
            "inferred_goal",
            "json",
            "the shared-control assistance's inferred goal",
            f"{_STEPS}.assistance.inferred_goal",
        ),
        _c(
            "alpha",
            "number",
            "the assistance's arbitration weight",
            f"{_STEPS}.assistance.alpha",
        ),
        _c("assistance", "json", "the assistance's internals", f"{_STEPS}.assistance"),
    ],
    "prompts": [
        _SESSION_ID,
        replace(_TRIAL_INDEX, source=f"{_RESULTS}.trial_index"),
        _TRIAL_ID,
        _c("protocol", "string", "the calibration protocol", "interface-calibration spec"),
        _c("device", "string", "the input device calibrated", "interface-calibration spec"),
        _c("attempt", "integer", "the calibration attempt, from 0", f"{_RESULTS}.response"),
        _c("phase", "string", "training (with feedback) or test", f"{_RESULTS}.response"),
        _c("position", "integer", "the prompt's position in its phase, from 0", "export"),
        _c("prompt", "json", "what the participant was asked", f"{_RESULTS}.response"),
        _c("response", "json", "the answer; empty for a timeout", f"{_RESULTS}.response"),
        _c("correct", "boolean", "whether the answer was right", "spec's correct answer"),
        _c("rt_ms", "number", "the response time", f"{_RESULTS}.response", "ms"),
        _c("fitted", "boolean", "whether the fit used this prompt", "final attempt's test"),
    ],
    "user_models": [
        _SESSION_ID,
        replace(_TRIAL_INDEX, source=f"{_RESULTS}.trial_index"),
        _TRIAL_ID,
        _c("model", "string", "which matrix: p(phi_i | a) or p(phi_m | phi_i)", "assistance"),
        _c("name", "string", "the matrix's name", f"{_RESULTS}.response.assistance"),
        _c(
            "fitted",
            "boolean",
            "whether the matrix was fitted from the session's calibration",
            f"{_RESULTS}.response.assistance",
        ),
        _c("condition", "json", "the row's conditioning value", f"{_RESULTS}.response"),
        _c("outcome", "json", "the column's outcome value", f"{_RESULTS}.response"),
        _c("p", "number", "the cell's probability", f"{_RESULTS}.response", "probability"),
    ],
}

CODEBOOK_COLUMNS = ["file", "column", "type", "unit", "meaning", "source"]
CODEBOOK["codebook"] = [
    _c("file", "string", "the export's file the row describes", "export"),
    _c("column", "string", "the column (CSV) or key (JSON) of that file", "export"),
    _c("type", "string", "string, integer, int64, number, boolean, timestamp or json", "export"),
    _c("unit", "string", "the value's unit; empty when it has none", "export"),
    _c("meaning", "string", "what the value says", "export"),
    _c("source", "string", "where it comes from (database table.column, file, ...)", "export"),
]


def columns(table: str) -> list[str]:
    """The header of ``table``: its columns' names, in order."""
    return [column.name for column in CODEBOOK[table]]


def int64_columns(table: str) -> frozenset[str]:
    """The columns of ``table`` that the JSON export writes as strings."""
    return frozenset(column.name for column in CODEBOOK[table] if column.type == "int64")


def codebook_rows(extension: str) -> Iterator[dict[str, Any]]:
    """One row per column of every file of a CSV (``csv``) or JSON (``json``) export."""
    for table, described in CODEBOOK.items():
        for column in described:
            yield {
                "file": f"{table}.{extension}",
                "column": column.name,
                "type": column.type,
                "unit": column.unit,
                "meaning": column.meaning,
                "source": column.source,
            }
