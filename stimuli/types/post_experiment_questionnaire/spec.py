"""The ``post-experiment-questionnaire`` spec: RemoteHRI's closing questionnaire."""

from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from stimuli.specs.passive import QuestionsTrialSpec
from stimuli.specs.questions import Question


def _agreement(qid: str, text: str) -> Question:
    return Question(
        id=qid,
        type="likert",
        text=text,
        points=7,
        anchors=[
            "Strongly disagree",
            "Disagree",
            "Somewhat disagree",
            "Neutral",
            "Somewhat agree",
            "Agree",
            "Strongly agree",
        ],
    )


def default_post_experiment_questions() -> list[Question]:
    """RemoteHRI's post-experiment questionnaire: task difficulty (td1-2), robot interaction (iwr1-4)."""
    return [
        _agreement("td1", "The tasks were easy to complete."),
        _agreement("td2", "I understood what I had to do in every task."),
        _agreement("iwr1", "I felt in control of the robot."),
        _agreement("iwr2", "The robot moved the way I expected."),
        _agreement("iwr3", "I would like to use this robot again."),
        Question(
            id="iwr4",
            type="textarea",
            text="Anything else you would like to tell us?",
            required=False,
        ),
    ]


class PostExperimentQuestionnaireSpec(QuestionsTrialSpec):
    """``post-experiment-questionnaire``: RemoteHRI's closing questionnaire (defaults when empty)."""

    stimulusType: Literal["post-experiment-questionnaire"] = "post-experiment-questionnaire"
    submitLabel: str = "Submit"

    @model_validator(mode="after")
    def _defaults(self) -> PostExperimentQuestionnaireSpec:
        if not self.questions:
            self.questions = default_post_experiment_questions()
        return self
