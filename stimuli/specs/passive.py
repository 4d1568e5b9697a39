"""Bases shared by the passive stimulus types (``stimuli.types.<type>.spec``): a trial whose
response answers its questions, and the media (audio and video) base."""

from __future__ import annotations

from typing import Any

from pydantic import AliasChoices, Field

from stimuli.specs.base import TrialSpec
from stimuli.specs.questions import Question, WithQuestions, check_answers


class QuestionsTrialSpec(TrialSpec, WithQuestions):
    """A trial whose response is ``{"answers": {question_id: value}}``."""

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        return check_answers(self.questions, response)

    def asked_questions(self) -> list[Question]:
        return self.questions


class MediaSpec(QuestionsTrialSpec):
    """Shared by audio and video: the participant may continue once the media ended."""

    src: str = Field(validation_alias=AliasChoices("src", "videoLink", "videoUrl", "audioLink"))
    caption: str | None = None
    mustComplete: bool = True
    autoplay: bool = False
