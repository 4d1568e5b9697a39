"""Survey questions: legacy types, normalisation and answer validation."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from stimuli.registry import REGISTRY
from stimuli.types.survey.spec import SurveySpec

REPO = Path(__file__).resolve().parents[3]


def survey(*questions: dict[str, object]) -> SurveySpec:
    return SurveySpec.model_validate({"stimulusType": "survey", "questions": list(questions)})


def test_remotehri_question_types_are_mapped() -> None:
    spec = survey(
        {"type": 0, "text": "a"},
        {"type": "1", "text": "b", "options": ["x", "y"]},
        {"type": "slider", "text": "c", "min": 1, "max": 9},
    )
    assert [q.type for q in spec.questions] == ["text", "dropdown", "slider"]
    assert [q.id for q in spec.questions] == ["q1", "q2", "q3"]
    assert spec.questions[2].initial == 5  # RemoteHRI: floor((min + max) / 2)


def test_required_answers_and_paths() -> None:
    spec = survey(
        {"id": "name", "type": "text", "text": "Name"},
        {"id": "note", "type": "textarea", "text": "Note", "required": False},
        {"id": "age", "type": "number", "text": "Age", "min": 18, "max": 99},
        {"id": "pick", "type": "multiple", "text": "Pick", "options": ["a", "b"]},
        {"id": "agree", "type": "likert", "text": "Agree", "points": 7},
        {"id": "grid", "type": "likert-matrix", "text": "Grid", "items": ["one", "two"]},
    )
    ok = {
        "answers": {
            "name": "Ann",
            "age": 30,
            "pick": ["a"],
            "agree": 7,
            "grid": {"item1": 1, "item2": 5},
        }
    }
    assert spec.validate_response(ok) == []
    bad = {
        "answers": {
            "name": "",
            "age": 17,
            "pick": ["a", "a"],
            "agree": 8,
            "grid": {"item1": 1},
            "extra": 1,
        }
    }
    assert spec.validate_response(bad) == [
        ("response.answers.extra", "is not a question of this trial"),
        ("response.answers.name", "this question is required"),
        ("response.answers.age", "must be at least 18"),
        ("response.answers.pick", "must not repeat an option"),
        ("response.answers.agree", "must be between 1 and 7"),
        ("response.answers.grid", "item 'item2' is required"),
    ]
    assert spec.validate_response([]) == [("response", "must be a JSON object")]


def test_booleans_are_not_numbers_and_options_must_be_offered() -> None:
    spec = survey(
        {"id": "n", "type": "number", "text": "n"},
        {"id": "s", "type": "single", "text": "s", "options": ["x"]},
    )
    assert spec.validate_response({"answers": {"n": True, "s": "y"}}) == [
        ("response.answers.n", "must be a number"),
        ("response.answers.s", "must be one of the options offered"),
    ]


@pytest.mark.parametrize(
    "question",
    [
        {"type": "single", "text": "no options"},
        {"type": "likert", "text": "t", "points": 5, "anchors": ["a", "b"]},
        {"type": "likert-matrix", "text": "no items"},
        {"type": "number", "text": "t", "min": 5, "max": 1},
        {"type": "likert", "text": "t", "points": 6},
    ],
)
def test_malformed_questions_are_rejected(question: dict[str, object]) -> None:
    with pytest.raises(ValidationError):
        survey(question)


def test_repeated_question_ids_are_rejected() -> None:
    with pytest.raises(ValidationError, match="used twice"):
        survey({"id": "a", "text": "1"}, {"id": "a", "text": "2"})


def test_consent_decline_ends_the_session() -> None:
    consent = REGISTRY["consent"].spec.model_validate({"stimulusType": "consent", "text": "ok?"})
    assert consent.ends_session({"agreed": False})
    assert not consent.ends_session({"agreed": True})
    assert consent.validate_response({"agreed": "no"}) == [
        ("response.agreed", "must be true or false")
    ]


def test_post_experiment_questionnaire_has_remotehri_defaults() -> None:
    spec = REGISTRY["post-experiment-questionnaire"].spec.model_validate(
        {"stimulusType": "post-experiment-questionnaire"}
    )
    assert [q.id for q in spec.questions] == ["td1", "td2", "iwr1", "iwr2", "iwr3", "iwr4"]  # type: ignore[attr-defined]


def test_required_sliders_require_movement_by_default() -> None:
    spec = survey(
        {"id": "tlx", "type": "slider", "min": 0, "max": 100, "step": 5, "initial": 50},
        {"id": "free", "type": "slider", "required": False},
        {"id": "still", "type": "slider", "requireMovement": False},
        {"id": "name", "type": "text"},
    )
    moves = {q.id: q.requireMovement for q in spec.questions}
    assert moves == {"tlx": True, "free": False, "still": False, "name": None}
    served = spec.model_dump(mode="json")["questions"][0]
    assert served["requireMovement"] is True
    # An untouched slider sends no answer: the server refuses it, naming the slider.
    assert spec.validate_response({"answers": {"name": "Ann", "still": 50}}) == [
        ("response.answers.tlx", "this slider is required: it must be moved or set"),
    ]
    assert spec.validate_response({"answers": {"name": "Ann", "tlx": 50, "still": 50}}) == []


def test_nasa_tlx_sliders_must_be_moved() -> None:
    tlx = json.loads((REPO / "experiments" / "questionnaires" / "nasa-tlx-raw.json").read_text())
    spec = SurveySpec.model_validate(tlx)
    sliders = [q for q in spec.questions if q.type == "slider"]
    assert len(sliders) == 6
    assert all(q.requireMovement for q in sliders)
    problems = spec.validate_response({"answers": {}})
    assert [path for path, _ in problems] == [f"response.answers.{q.id}" for q in sliders]
