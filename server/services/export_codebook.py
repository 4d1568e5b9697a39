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
        _c(
            "ended_at",
            "timestamp",
            "when the result was stored: the server's clock",
            f"{_RESULTS}.ended_at",
        ),
        _c(
            "client_clock_time",
            "string",
            "the clockTime the client posted with its answer (RemoteHRI's client: its clock "
            "when the trial ended), as sent; empty when it sent none",
            f"{_RESULTS}.client.clockTime",
        ),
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
        _c(
            "attempt",
            "integer",
            "a keypresses batch's attempt at its trial: 1, one more for every resume of the "
            "session at that trial (the client ran the trial again from its start); empty for "
            "other events",
            "session_events.attempt",
        ),
        _c("payload", "json", "the event's data as stored", "session_events.payload"),
        _c("created_at", "timestamp", "when the event was stored", "session_events.created_at"),
    ],
    "steps": [
        _SESSION_ID,
        replace(_TRIAL_INDEX, source=f"{_STEPS}.trial_index"),
        _TRIAL_ID,
        _c(
            "attempt",
            "integer",
            "the session's attempt at the trial when the tick was logged: 1, one more for every "
            "resume of the session at that trial (the run goes on from the last logged tick); "
            "empty for steps logged before attempts were recorded",
            f"{_STEPS}.attempt",
        ),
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

#: The wide trials table (``trials_wide``): one row per trial, these columns, then one
#: ``answer.<question id>`` column per question of the experiment (``answer_column``).
WIDE_COLUMNS: list[Column] = [
    _SESSION_ID,
    _EXTERNAL[0],
    _ATTEMPT,
    _CONDITION,
    replace(_TRIAL_INDEX, source=f"{_RESULTS}.trial_index"),
    _TRIAL_ID,
    _c("trial_type", "string", "the trial's stimulusType", f"{_RESULTS}.trial_type"),
    _c("block_name", "string", "the trial's block", f"{_RESULTS}.block_name"),
]
WIDE_TABLE = "trials_wide"

# What an answer of each question type is; one that is not (a RemoteHRI client's answers
# are stored unchecked) leaves its cell empty and stays in trials' ``response``.
_ANSWER_TYPES: dict[str, ColumnType] = {
    "text": "string",
    "textarea": "string",
    "dropdown": "string",
    "single": "string",
    "number": "number",
    "slider": "number",
    "likert": "integer",
    "multiple": "json",
    "likert-matrix": "json",
}


def answer_column(
    question_id: str, kinds: list[str], texts: list[str], trials: list[str]
) -> Column:
    """The ``answer.<question_id>`` column of the wide trials table: asked as the question
    types ``kinds`` with ``texts`` in ``trials`` (one type unless the experiment reuses an id
    for another kind of question, then ``json``)."""
    types = {_ANSWER_TYPES.get(kind, "json") for kind in kinds}
    kind: ColumnType = types.pop() if len(types) == 1 else "json"
    asked = "; ".join(dict.fromkeys(texts))
    return _c(
        f"answer.{question_id}",
        kind,
        f"the answer to question {question_id!r} ({asked}) of {', '.join(trials)}; empty for "
        "another trial, no answer, or an answer that is not of this type (it stays in "
        "trials' response)",
        f"{_RESULTS}.response.answers.{question_id}",
    )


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


def _row(file: str, column: Column) -> dict[str, Any]:
    return {
        "file": file,
        "column": column.name,
        "type": column.type,
        "unit": column.unit,
        "meaning": column.meaning,
        "source": column.source,
    }


def codebook_rows(extension: str, answers: list[Column] | None = None) -> Iterator[dict[str, Any]]:
    """One row per column of every file of a CSV (``csv``) or JSON (``json``) export; the wide
    trials table after the trials, with the experiment's ``answers`` columns."""
    for table, described in CODEBOOK.items():
        for column in described:
            yield _row(f"{table}.{extension}", column)
        if table == "trials":
            for column in [*WIDE_COLUMNS, *(answers or [])]:
                yield _row(f"{WIDE_TABLE}.{extension}", column)


#: The RemoteHRI layout's files (``export --format remotehri``): what each key of a
#: participant's document and of each of its ``Stimuli`` holds.
REMOTEHRI_FILE = "data-<ExperimentName>-P<n>-<date>.json"
_STIMULUS = "Stimuli[]."
REMOTEHRI_CODEBOOK: list[Column] = [
    _c("ExperimentInformationHeader", "string", "always ExperimentInformation", "RemoteHRI"),
    _c("ParticipantID", "string", "P and the session's number", f"{_SESSIONS}.pk"),
    _c("SessionID", "string", "the session's id", f"{_SESSIONS}.id"),
    _c("ExperimentName", "string", "the experiment's name", "experiment file"),
    _c("StartTime", "timestamp", "when the session started (server)", f"{_SESSIONS}.started_at"),
    _c("EndTime", "timestamp", "when the session ended (server)", f"{_SESSIONS}.ended_at"),
    _c("CurrentStimulus", "integer", "the trial the session is at", f"{_SESSIONS}.current_index"),
    _c("Status", "string", "active, completed, ...", f"{_SESSIONS}.status"),
    _c("Attempt", "integer", _ATTEMPT.meaning, f"{_SESSIONS}.attempt"),
    _c("RepeatOf", "string", "the id of the session this one followed", f"{_SESSIONS}.repeat_of"),
    *[
        _c(
            field,
            "string",
            f"RemoteHRI's demographics field {field}: the start URL's {param} parameter, else "
            f"the answer to question {field!r} (experiments/questionnaires/demographics.json) "
            "as text; absent when neither was given",
            f"{_SESSIONS}.url_params.{param}, {_RESULTS}.response.answers.{field}",
        )
        for field, param in (("Age", "a"), ("Sex", "s"), ("Race", "r"), ("Hand", "h"))
    ],
    _c(
        "<other URL parameter>",
        "string",
        "every other recorded URL parameter under its own name (c: Coursework, l: Language)",
        f"{_SESSIONS}.url_params",
    ),
    _c(
        "VersionUnavailable",
        "boolean",
        "true when today's checks refuse the stored experiment version (no trial keys then)",
        "experiment_versions",
    ),
    _c(
        "Stimuli", "json", "one object per trial of the session's order", f"{_SESSIONS}.trial_order"
    ),
    _c(
        f"{_STIMULUS}<trial key>",
        "json",
        "every key of the trial as written in the experiment file (no defaults filled in)",
        "experiment file",
    ),
    _c(f"{_STIMULUS}blockName", "string", "the trial's block", "experiment file"),
    _c(f"{_STIMULUS}ParticipantID", "string", "as the document's", f"{_SESSIONS}.pk"),
    _c(f"{_STIMULUS}TrialHeader", "string", "always Trial", "RemoteHRI"),
    _c(
        f"{_STIMULUS}trialIndex",
        "integer",
        "the trial's position, from 0",
        f"{_SESSIONS}.trial_order",
    ),
    _c(
        f"{_STIMULUS}ClockTime",
        "string",
        "as RemoteHRI stores it: the clockTime the client posted with its answer; the "
        "session's StartTime for a trial not answered or answered without one",
        f"{_RESULTS}.client.clockTime",
    ),
    _c(
        f"{_STIMULUS}ServerEndTime",
        "timestamp",
        "when the server stored the answer (its clock); absent for a trial not answered",
        f"{_RESULTS}.ended_at",
    ),
    _c(f"{_STIMULUS}Answer", "json", "the trial's answer as stored", f"{_RESULTS}.response"),
    _c(
        f"{_STIMULUS}Answer.keypresses",
        "json",
        "the key-press batches (dumpQuery) of the trial's last attempt, in the order stored",
        "session_events.payload",
    ),
    _c(
        f"{_STIMULUS}KeypressAttempt",
        "integer",
        "the attempt Answer.keypresses belongs to (1 unless the session was resumed at this trial)",
        "session_events.attempt",
    ),
    _c(
        f"{_STIMULUS}EarlierAttemptKeypresses",
        "json",
        "the batches of earlier attempts at the trial, as [{attempt, keypresses}]; absent "
        "when there were none",
        "session_events",
    ),
    _c(
        f"{_STIMULUS}ResultSource",
        "string",
        "server (the server ran the world) or client (a client reported it)",
        f"{_RESULTS}.result_source",
    ),
    _c(f"{_STIMULUS}Latency", "number", "the response time", f"{_RESULTS}.rt_ms", "s"),
    _c(f"{_STIMULUS}TrialNumber", "integer", "trialIndex + 1", f"{_RESULTS}.trial_index"),
]


def remotehri_codebook_rows() -> Iterator[dict[str, Any]]:
    """The RemoteHRI layout's codebook (``codebook.json`` of its export): one row per key of
    the participant files, and the codebook's own columns."""
    for column in REMOTEHRI_CODEBOOK:
        yield _row(REMOTEHRI_FILE, column)
    for column in CODEBOOK["codebook"]:
        yield _row("codebook.json", column)
