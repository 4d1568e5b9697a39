"""Experiment.json: the pydantic model of RemoteHRI's format, loading with JSON-path errors, version.

A file is validated whole: every problem is reported with its JSON path, and a file with any
problem is never served.
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
)

from server.core.json_text import (
    JsonTextError,
    decode_json,
    document_problems,
    read_bounded,
)
from server.core.lint import (
    boolean_warning,
    key_warnings,
    known_keys,
    nested_key_warnings,
    string_boolean,
    trial_boolean_warnings,
    trial_findings,
)
from server.core.required_input import RequiredInput
from stimuli.json_path import json_path
from stimuli.registry import REGISTRY
from stimuli.smoke import smoke_trial
from stimuli.specs.base import TrialSpec

RECRUITMENT_PARAMETERS = (
    "PROLIFIC_PID",
    "STUDY_ID",
    "SESSION_ID",
    "workerId",
    "assignmentId",
    "hitId",
)
# The parameters that identify a person (not a study or an assignment): one session per value.
PARTICIPANT_ID_PARAMETERS = ("PROLIFIC_PID", "workerId", "participantId")

ResumePolicy = Literal["resume", "restart", "block"]
CrossDeviceStart = Literal["refuse", "new-attempt"]


class Block(BaseModel):
    """A block: preTrials, then trials (shuffled when ``shuffleTrials``), then postTrials."""

    model_config = ConfigDict(extra="allow")

    blockName: str | None = None
    shuffleTrials: bool = False
    conditions: list[str] | None = Field(
        default=None, description="Only sessions in one of these conditions get this block."
    )
    preTrials: list[dict[str, Any]] = Field(default_factory=list)
    trials: list[dict[str, Any]] = Field(default_factory=list)
    postTrials: list[dict[str, Any]] = Field(default_factory=list)

    @field_validator("shuffleTrials", mode="before")
    @classmethod
    def _flag(cls, value: Any, info: ValidationInfo) -> Any:
        return string_boolean(value, info) if isinstance(value, str) else value


class ExperimentFile(BaseModel):
    """The top level of Experiment.json (RemoteHRI's keys plus this platform's settings)."""

    model_config = ConfigDict(extra="allow")

    experimentName: str | None = None
    slug: str | None = Field(default=None, pattern=r"^[a-z0-9][a-z0-9-]{0,62}$")
    shuffleBlocks: bool = False
    preExperiment: list[dict[str, Any]] = Field(default_factory=list)
    blocks: list[Block] = Field(default_factory=list)
    postExperiment: list[dict[str, Any]] = Field(default_factory=list)
    resumePolicy: ResumePolicy = "resume"
    crossDeviceStart: CrossDeviceStart = Field(
        default="refuse",
        description="A link whose participant id (PROLIFIC_PID, workerId) has a session in "
        "progress, opened in a browser without that session's credentials: 'refuse' (409) or "
        "'new-attempt' (a new session flagged as a repeated attempt). The session in progress "
        "is never handed over.",
    )
    allowAnonymous: bool = Field(
        default=False,
        description="Whether the start page / offers this experiment (and, as the only one "
        "offered, starts it) to a visitor whose link carries no participant id (PROLIFIC_PID, "
        "workerId, participantId). Off by default: such a visitor is asked to open the link "
        "from their study invitation and no session is made. The experiment's own link "
        "/e/<slug> is not affected.",
    )
    requiredInput: list[RequiredInput] | None = Field(
        default=None,
        description="The input devices the study can be done with, any one of them enough "
        "('keyboard', 'gamepad', 'sipAndPuff', 'headArray'): the first page warns a "
        "touch-only device (a phone) before the participant invests time, and offers to go "
        "on anyway. Unset: inferred from the trials (their input devices; the keyboard for "
        "a live trial without one); []: no device needed.",
    )
    completionCode: str | None = None
    completionRedirectUrl: str | None = Field(default=None, pattern=r"^https?://")
    completionMessage: str = "Thank you! Your answers have been saved."
    recordUrlParameters: list[str] = Field(default_factory=lambda: list(RECRUITMENT_PARAMETERS))
    conditions: list[str] = Field(default_factory=list)

    @field_validator("shuffleBlocks", mode="before")
    @classmethod
    def _flag(cls, value: Any, info: ValidationInfo) -> Any:
        return string_boolean(value, info) if isinstance(value, str) else value

    @field_validator("conditions")
    @classmethod
    def _distinct(cls, value: list[str]) -> list[str]:
        if len(set(value)) != len(value):
            raise ValueError("conditions must be distinct")
        return value


@dataclass(frozen=True)
class TrialDefinition:
    """One trial of the file, addressed by its JSON path (``blocks[1].trials[2]``)."""

    trial_id: str
    block_name: str | None
    spec: TrialSpec
    raw: dict[str, Any]

    @property
    def trial_type(self) -> str:
        return self.spec.stimulusType

    def served_spec(self) -> dict[str, Any]:
        """The normalised spec sent to clients: defaults filled in, unknown keys kept."""
        return self.spec.model_dump(mode="json", exclude_none=True)


@dataclass(frozen=True)
class Experiment:
    """A validated experiment file."""

    slug: str
    name: str
    version: str
    path: Path | None
    model: ExperimentFile
    document: dict[str, Any] = field(repr=False)
    trials: dict[str, TrialDefinition] = field(repr=False)
    #: Likely mistakes that do not stop the file from being served, as (json path, message).
    warnings: list[tuple[str, str]] = field(default_factory=list, repr=False)
    #: Trials nobody can finish (their type plugin's ``finishability``), as (json path,
    #: message). The file is still served (RemoteHRI served such trials; a time limit ends
    #: them), but ``remotehri validate`` reports them as errors.
    unfinishable: list[tuple[str, str]] = field(default_factory=list, repr=False)

    @property
    def directory(self) -> Path | None:
        return self.path.parent if self.path else None


class ExperimentFileError(Exception):
    """An experiment file that cannot be served; ``problems`` holds (json path, message) pairs,
    ``warnings`` the likely mistakes found beside them (a misspelt key may explain an error)."""

    def __init__(
        self,
        source: str,
        problems: list[tuple[str, str]],
        warnings: list[tuple[str, str]] | None = None,
    ) -> None:
        # A file name that is not UTF-8 (surrogate-escaped by the OS layer) must still print.
        self.source = printable(source)
        self.problems = problems
        self.warnings = warnings or []
        super().__init__("\n".join(self.lines()))

    def lines(self) -> list[str]:
        return problem_lines(self.source, self.problems)


def printable(source: str) -> str:
    """A file name that prints, even one that is not UTF-8 (surrogate-escaped by the OS)."""
    return source.encode("utf-8", "backslashreplace").decode("utf-8")


def problem_lines(source: str, problems: list[tuple[str, str]], prefix: str = "") -> list[str]:
    """``source: path: message`` lines (``prefix`` before the message, e.g. ``warning: ``)."""
    return [f"{source}: {path or '$'}: {prefix}{message}" for path, message in problems]


def experiment_warnings(document: dict[str, Any]) -> list[tuple[str, str]]:
    """Likely mistakes of a decoded file: misspelt keys (at the top level, in each block and in
    each trial, against the keys its stimulus type knows) and flags written as strings."""
    warnings = key_warnings(document, known_keys(ExperimentFile), "")
    if (message := boolean_warning(document.get("shuffleBlocks"))) is not None:
        warnings.append(("shuffleBlocks", message))
    blocks = document.get("blocks")
    for b, block in enumerate(blocks if isinstance(blocks, list) else []):
        if isinstance(block, dict):
            warnings += key_warnings(block, known_keys(Block), f"blocks[{b}]")
            if (message := boolean_warning(block.get("shuffleTrials"))) is not None:
                warnings.append((f"blocks[{b}].shuffleTrials", message))
    for list_path, _, raw_trials in _trial_lists(document):
        for i, raw in enumerate(raw_trials):
            entry = REGISTRY.get(str(raw.get("stimulusType"))) if isinstance(raw, dict) else None
            if entry is not None:
                path = f"{list_path}[{i}]"
                warnings += key_warnings(raw, known_keys(entry.spec), path)
                warnings += trial_boolean_warnings(raw, entry.spec, path)
                warnings += nested_key_warnings(raw, entry.spec, path)
    return warnings


def _given(value: Any) -> str:
    """A value of the file as a message quotes it: short, and kinds for containers."""
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "an array"
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:30]}...{text[-6:]}"


def _message(item: Any) -> str:
    """pydantic's message, saying what is allowed and what the file gave: ``must be one of
    'button', 'anyKey', not 'hologram'``, ``must be greater than 0, not -3``."""
    message: str = item["msg"].removeprefix("Value error, ")
    kind = item["type"]
    if kind == "extra_forbidden":
        return "unknown key"
    if kind == "missing":
        return "is missing (required)"
    if "input" not in item:
        return message
    if kind in ("literal_error", "enum"):
        expected = str((item.get("ctx") or {}).get("expected", ""))
        allowed = expected.replace(" or ", ", ")
        return f"must be one of {allowed}, not {_given(item['input'])}"
    if message.startswith("Input should be "):
        rest = message.removeprefix("Input should be ")
        return f"must be {rest}, not {_given(item['input'])}"
    return message


def _problems(
    error: ValidationError,
    prefix: str = "",
    raw: dict[str, Any] | None = None,
    legacy_paths: dict[str, str] | None = None,
    hints: dict[str, str] | None = None,
) -> list[tuple[str, str]]:
    problems = []
    for item in error.errors(include_url=False):
        message = _message(item)
        loc = tuple(item["loc"])
        if raw is not None and legacy_paths and loc and loc[0] not in raw:
            # The model filled this field from a legacy key: point at the key the file has.
            legacy = legacy_paths.get(json_path(loc))
            loc = (legacy,) if legacy is not None else loc
        where = json_path(loc, prefix)
        if item["type"] == "extra_forbidden" and hints and where in hints:
            message = f"unknown key: did you mean {hints[where]!r}?"
        problems.append((where, message))
    return problems


def version_of(document: Any) -> str:
    """The experiment's version: SHA-256 of its canonical JSON (whitespace and key order ignored)."""
    canonical = json.dumps(document, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(canonical.encode()).hexdigest()


def slug_for(path: Path) -> str:
    """A URL name from the file name (``Experiment.json`` takes its folder's name)."""
    stem = path.stem if path.stem.lower() != "experiment" else path.resolve().parent.name
    slug = re.sub(r"[^a-z0-9]+", "-", stem.lower()).strip("-")
    return slug[:63] or "experiment"


def _trial_lists(document: dict[str, Any]) -> list[tuple[str, str | None, list[Any]]]:
    """Every trial list of the raw document with its JSON path and block name."""
    lists: list[tuple[str, str | None, list[Any]]] = []

    def add(path: str, block_name: str | None, value: Any) -> None:
        if isinstance(value, list):
            lists.append((path, block_name, value))

    add("preExperiment", None, document.get("preExperiment"))
    blocks = document.get("blocks")
    for b, block in enumerate(blocks if isinstance(blocks, list) else []):
        if isinstance(block, dict):
            name = block.get("blockName")
            for part in ("preTrials", "trials", "postTrials"):
                add(f"blocks[{b}].{part}", name if isinstance(name, str) else None, block.get(part))
    add("postExperiment", None, document.get("postExperiment"))
    return lists


def parse_trial(
    raw: dict[str, Any], path: str, *, stored: bool = False
) -> tuple[TrialSpec | None, list[tuple[str, str]]]:
    """Validate one trial through the stimulus registry (``stored``: see parse_experiment)."""
    kind = raw.get("stimulusType")
    if kind is None:
        return None, [(f"{path}.stimulusType", "is missing")]
    entry = REGISTRY.get(str(kind))
    if entry is None:
        known = ", ".join(sorted(REGISTRY))
        return None, [
            (f"{path}.stimulusType", f"unknown stimulus type {kind!r}; expected one of {known}")
        ]
    try:
        spec = entry.spec.model_validate(raw)
    except ValidationError as error:
        hints: dict[str, str] = {}
        nested_key_warnings(raw, entry.spec, path, hints)
        return None, _problems(error, path, raw, entry.spec.legacy_paths, hints)
    # Numbers written as strings are read by the model: "1" * 400 is an integer no browser holds.
    if stored:
        return spec, []
    served = document_problems(spec.model_dump(mode="json", exclude_none=True), path)
    if not served:
        served = smoke_trial(spec, path)  # a live trial's world is built and stepped once
    return (None, served) if served else (spec, [])


def _json_kind(value: Any) -> str:
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    kinds = {list: "an array", str: "a string", int: "a number", float: "a number"}
    return kinds.get(type(value), f"a Python {type(value).__name__}")


def parse_experiment(
    document: Any, source: str, path: Path | None = None, *, stored: bool = False
) -> Experiment:
    """Validate a decoded Experiment.json; raise ExperimentFileError listing every problem.

    The top level and every trial are checked independently, so one run reports all problems.
    ``stored``: a version read back from the database, served when it was first loaded; its
    values are not checked again (an older, laxer loader may have let NaN into SQLite), so the
    sessions that cite it still resume and export.
    """
    if not isinstance(document, dict):
        message = f"the top level must be a JSON object, not {_json_kind(document)}"
        raise ExperimentFileError(source, [("", message)])
    # Before any model sees it: a value no backend or browser can hold is refused whole.
    problems = [] if stored else document_problems(document)
    if problems:
        raise ExperimentFileError(source, problems)
    warnings = [] if stored else experiment_warnings(document)
    model = None
    try:
        model = ExperimentFile.model_validate(document, context={"stored": stored})
    except ValidationError as error:
        problems += _problems(error)

    trials: dict[str, TrialDefinition] = {}
    unfinishable: list[tuple[str, str]] = []
    for list_path, block_name, raw_trials in _trial_lists(document):
        for i, raw in enumerate(raw_trials):
            if not isinstance(raw, dict):
                continue  # reported by the top-level model
            trial_id = f"{list_path}[{i}]"
            spec, trial_problems = parse_trial(raw, trial_id, stored=stored)
            problems += trial_problems
            if spec is not None:
                trials[trial_id] = TrialDefinition(trial_id, block_name, spec, raw)
                if not stored:
                    certain, likely = trial_findings(spec, trial_id)
                    unfinishable += certain
                    warnings += likely
    if model is not None:
        for b, block in enumerate(model.blocks):
            for condition in block.conditions or []:
                if condition not in model.conditions:
                    problems.append(
                        (
                            f"blocks[{b}].conditions",
                            f"condition {condition!r} is not listed in 'conditions'",
                        )
                    )
    if not problems and not trials:
        problems.append(("blocks", "the experiment has no trials"))
    if problems or model is None:
        raise ExperimentFileError(source, problems, warnings)
    slug = model.slug or (slug_for(path) if path else "experiment")
    name = model.experimentName or (path.stem if path else slug)
    return Experiment(
        slug, name, version_of(document), path, model, document, trials, warnings, unfinishable
    )


def parse_experiment_bytes(data: bytes, source: str, path: Path | None = None) -> Experiment:
    """Decode and validate the bytes of an Experiment.json (strict JSON, see ``json_text``)."""
    try:
        document = decode_json(data)
    except JsonTextError as error:
        raise ExperimentFileError(source, error.problems) from None
    return parse_experiment(document, source, path)


def load_experiment(path: Path) -> Experiment:
    """Read and validate one Experiment.json file."""
    source = str(path)
    try:
        data = read_bounded(path)
    except OSError as error:
        raise ExperimentFileError(
            source, [("", f"cannot read the file: {error.strerror or error}")]
        ) from None
    return parse_experiment_bytes(data, source, path)


def experiment_files(target: Path) -> list[Path]:
    """The experiment files named by a path: the file itself, or every *.json below a folder.

    In a folder, JSON files that are not experiments (no ``blocks`` key, e.g. questionnaire
    fragments) are skipped.
    """
    if target.is_file():
        return [target]
    found = []
    for candidate in sorted(target.rglob("*.json")):
        if any(part.startswith(".") or part == "node_modules" for part in candidate.parts):
            continue
        try:
            document = decode_json(read_bounded(candidate))
        except (OSError, JsonTextError):
            found.append(candidate)  # reported as broken by load_experiment
            continue
        if isinstance(document, dict) and ("blocks" in document or "preExperiment" in document):
            found.append(candidate)
    return found
