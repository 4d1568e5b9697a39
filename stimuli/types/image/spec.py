"""The ``image`` spec: a picture, optional questions, optional auto-continue."""

from __future__ import annotations

from typing import Literal

from pydantic import AliasChoices, Field

from stimuli.specs.passive import QuestionsTrialSpec


class ImageSpec(QuestionsTrialSpec):
    """``image``: a picture, optional questions, optional auto-continue after ``durationMs``."""

    stimulusType: Literal["image"] = "image"
    src: str = Field(validation_alias=AliasChoices("src", "imageLink", "imageUrl"))
    alt: str = ""
    caption: str | None = None
    durationMs: float | None = Field(default=None, gt=0)
