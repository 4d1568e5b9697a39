"""The ``text-display`` spec: researcher HTML and a continuation."""

from __future__ import annotations

from typing import Literal

from stimuli.specs.base import TrialSpec


class TextDisplaySpec(TrialSpec):
    """``text-display``: researcher HTML and a continuation."""

    stimulusType: Literal["text-display"] = "text-display"
    text: str = ""
