"""Passive stimuli: text, consent, media and surveys."""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import AliasChoices, Field, field_validator, model_validator

from stimuli.specs.base import TrialSpec
from stimuli.specs.questions import Question, WithQuestions, check_answers


class TextDisplaySpec(TrialSpec):
    """``text-display``: researcher HTML and a continuation."""

    stimulusType: Literal["text-display"] = "text-display"
    text: str = ""


class ConsentSpec(TrialSpec):
    """``consent``: agreeing continues; declining ends the session with ``declineMessage``."""

    stimulusType: Literal["consent"] = "consent"
    text: str
    agreeLabel: str = "I agree"
    declineLabel: str = "I do not agree"
    declineMessage: str = (
        "You declined to take part. Thank you for your time; you may close this page."
    )

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        if not isinstance(response, dict) or not isinstance(response.get("agreed"), bool):
            return [("response.agreed", "must be true or false")]
        return []

    def ends_session(self, response: Any) -> bool:
        return isinstance(response, dict) and response.get("agreed") is False

    def decline_message(self) -> str:
        return self.declineMessage


class QuestionsTrialSpec(TrialSpec, WithQuestions):
    """A trial whose response is ``{"answers": {question_id: value}}``."""

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        return check_answers(self.questions, response)

    def asked_questions(self) -> list[Question]:
        return self.questions


class ImageSpec(QuestionsTrialSpec):
    """``image``: a picture, optional questions, optional auto-continue after ``durationMs``."""

    stimulusType: Literal["image"] = "image"
    src: str = Field(validation_alias=AliasChoices("src", "imageLink", "imageUrl"))
    alt: str = ""
    caption: str | None = None
    durationMs: float | None = Field(default=None, gt=0)


class MediaSpec(QuestionsTrialSpec):
    """Shared by audio and video: the participant may continue once the media ended."""

    src: str = Field(validation_alias=AliasChoices("src", "videoLink", "videoUrl", "audioLink"))
    caption: str | None = None
    mustComplete: bool = True
    autoplay: bool = False


class AudioSpec(MediaSpec):
    """``audio``: a recording, then its questions."""

    stimulusType: Literal["audio"] = "audio"


_VTT_PATH = re.compile(r"^[^?#]*\.vtt(?:[?#].*)?$", re.IGNORECASE)


class VideoSpec(MediaSpec):
    """``video``: a video, then its questions (RemoteHRI's ``videoLink`` is accepted).

    ``captions`` names a WebVTT file like ``src`` names the video (relative to the experiment's
    folder, e.g. ``media/robot.vtt``, served from it as ``text/vtt``; or an absolute address);
    the client shows it as the video's default ``<track kind="captions">``.
    """

    stimulusType: Literal["video"] = "video"
    captions: str | None = Field(
        default=None,
        description="A WebVTT (.vtt) captions file, relative to the experiment's folder like "
        "'src' (e.g. 'media/robot.vtt'); shown as the video's default captions track.",
    )
    captionsLanguage: str = Field(
        default="en",
        pattern=r"^[A-Za-z]{2,8}(-[A-Za-z0-9]{1,8})*$",
        description="BCP 47 language tag of the captions (the track's srclang).",
    )
    captionsLabel: str = Field(
        default="Captions", min_length=1, description="The captions track's name in the player."
    )

    @field_validator("captions")
    @classmethod
    def _captions(cls, value: str | None) -> str | None:
        if value is None:
            return None
        value = value.strip()
        if not _VTT_PATH.match(value):
            raise ValueError(f"must name a WebVTT file ending in .vtt, not {value!r}")
        return value


class SurveySpec(QuestionsTrialSpec):
    """``survey``: questions only (RemoteHRI's text/select/slider and the modern types)."""

    stimulusType: Literal["survey"] = "survey"
    submitLabel: str = "Submit"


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
