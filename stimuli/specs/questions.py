"""Survey questions: the question model, RemoteHRI's legacy question types, answer validation."""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, model_validator

from stimuli.specs.base import SpecModel

QuestionType = Literal[
    "text",
    "textarea",
    "number",
    "slider",
    "dropdown",
    "single",
    "multiple",
    "likert",
    "likert-matrix",
]

# RemoteHRI's Survey component knows 0/"text", 1/"select" and 2/"slider".
_LEGACY_TYPES: dict[str, QuestionType] = {
    "0": "text",
    "1": "dropdown",
    "2": "slider",
    "select": "dropdown",
    "radio": "single",
    "choice": "single",
    "checkbox": "multiple",
    "checkboxes": "multiple",
    "free-text": "text",
    "matrix": "likert-matrix",
}


class MatrixItem(SpecModel):
    """One row of a Likert matrix."""

    id: str
    text: str


class Question(SpecModel):
    """One survey question (normalised: every question has an ``id`` and a modern ``type``)."""

    id: str = ""
    type: QuestionType = "text"
    text: str = ""
    required: bool = True
    options: list[str] | None = None
    min: float | None = None
    max: float | None = None
    step: float | None = None
    initial: float | None = None
    minDescription: str | None = None
    maxDescription: str | None = None
    points: Literal[5, 7] | None = None
    anchors: list[str] | None = None
    items: list[MatrixItem] | None = None
    placeholder: str | None = None
    requireMovement: bool | None = Field(
        default=None,
        description="Sliders only (jsPsych's require_movement): the participant must move or "
        "set the slider (a drag, a click, even on its current value, or an arrow key) before "
        "it counts as answered; an untouched slider sends no answer. Default: the slider's "
        "'required'. The way on stays disabled while a required slider is untouched.",
    )

    @model_validator(mode="before")
    @classmethod
    def _legacy_type(cls, data: Any) -> Any:
        if isinstance(data, dict) and "type" in data:
            raw = str(data["type"]).strip().lower()
            data = {**data, "type": _LEGACY_TYPES.get(raw, raw)}
        if isinstance(data, dict) and isinstance(data.get("items"), list):
            data = {
                **data,
                "items": [
                    {"id": f"item{i + 1}", "text": item} if isinstance(item, str) else item
                    for i, item in enumerate(data["items"])
                ],
            }
        return data

    @model_validator(mode="after")
    def _complete(self) -> Question:
        if self.type in ("dropdown", "single", "multiple") and not self.options:
            raise ValueError(f"a '{self.type}' question needs a non-empty 'options' list")
        if self.options is not None and len(set(self.options)) != len(self.options):
            raise ValueError("'options' must not repeat")
        if self.type == "slider":
            self.min = 0.0 if self.min is None else self.min
            self.max = 100.0 if self.max is None else self.max
            if self.initial is None:
                # RemoteHRI starts a slider at floor((min + max) / 2).
                # Halved first: min + max of two finite extremes (-1.7e308 each) overflows.
                self.initial = float(math.floor(self.min / 2 + self.max / 2))
            if self.requireMovement is None:
                # A required slider left where it started is no answer (NASA-TLX's six 50s).
                self.requireMovement = self.required
        if self.min is not None and self.max is not None and self.min > self.max:
            raise ValueError(f"'min' ({self.min}) is larger than 'max' ({self.max})")
        if self.type in ("likert", "likert-matrix"):
            if self.points is None:
                self.points = 7 if self.anchors is not None and len(self.anchors) == 7 else 5
            if self.anchors is not None and len(self.anchors) != self.points:
                raise ValueError(
                    f"'anchors' has {len(self.anchors)} labels for a {self.points}-point scale"
                )
        if self.type == "likert-matrix":
            if not self.items:
                raise ValueError("a 'likert-matrix' question needs a non-empty 'items' list")
            ids = [item.id for item in self.items]
            if len(set(ids)) != len(ids):
                raise ValueError("matrix item ids must be unique")
        return self

    def check_answer(self, value: Any) -> str | None:
        """What is wrong with ``value`` as an answer to this question, or None when it is fine."""
        if value is None or value == "" or value == [] or value == {}:
            if not self.required:
                return None
            if self.type == "slider" and self.requireMovement:
                # The client sends no answer for a slider the participant never moved.
                return "this slider is required: it must be moved or set"
            return "this question is required"
        if self.type in ("text", "textarea"):
            return None if isinstance(value, str) else "must be text"
        if self.type in ("number", "slider"):
            if isinstance(value, bool) or not isinstance(value, int | float):
                return "must be a number"
            if not math.isfinite(value):
                return "must be a finite number"
            if self.min is not None and value < self.min:
                return f"must be at least {self.min:g}"
            if self.max is not None and value > self.max:
                return f"must be at most {self.max:g}"
            return None
        if self.type in ("dropdown", "single"):
            return None if value in (self.options or []) else "must be one of the options offered"
        if self.type == "multiple":
            if not isinstance(value, list) or not all(v in (self.options or []) for v in value):
                return "must be a list of the options offered"
            return None if len(set(value)) == len(value) else "must not repeat an option"
        if self.type == "likert":
            return self._check_point(value)
        # likert-matrix
        if not isinstance(value, dict):
            return "must map each item id to a point of the scale"
        known = {item.id for item in self.items or []}
        unknown = sorted(set(value) - known)
        if unknown:
            return f"unknown item(s) {', '.join(unknown)}"
        for item in self.items or []:
            problem = self._check_point(value.get(item.id)) if item.id in value else None
            if problem:
                return f"item '{item.id}' {problem}"
            if self.required and item.id not in value:
                return f"item '{item.id}' is required"
        return None

    def _check_point(self, value: Any) -> str | None:
        if isinstance(value, bool) or not isinstance(value, int):
            return "must be a whole number of the scale"
        return None if 1 <= value <= (self.points or 5) else f"must be between 1 and {self.points}"


def number_questions(questions: list[Question]) -> list[Question]:
    """Give every question without an ``id`` the id ``q<position>`` (1-based); reject repeats."""
    seen: set[str] = set()
    for i, question in enumerate(questions):
        if not question.id:
            question.id = f"q{i + 1}"
        if question.id in seen:
            raise ValueError(f"question id '{question.id}' is used twice")
        seen.add(question.id)
    return questions


def check_answers(questions: list[Question], response: Any) -> list[tuple[str, str]]:
    """Problems with ``response["answers"]`` against ``questions`` as (path, message) pairs."""
    if not isinstance(response, dict):
        return [("response", "must be a JSON object")]
    answers = response.get("answers", {})
    if not isinstance(answers, dict):
        return [("response.answers", "must map question ids to answers")]
    problems: list[tuple[str, str]] = []
    known = {q.id for q in questions}
    problems += [
        (f"response.answers.{key}", "is not a question of this trial")
        for key in sorted(set(answers) - known)
    ]
    for question in questions:
        problem = question.check_answer(answers.get(question.id))
        if problem:
            problems.append((f"response.answers.{question.id}", problem))
    return problems


class WithQuestions(SpecModel):
    """Mixin for trials that ask questions (surveys, and media followed by questions)."""

    questions: list[Question] = Field(default_factory=list)

    @model_validator(mode="after")
    def _number(self) -> WithQuestions:
        number_questions(self.questions)
        return self
