"""The ``survey`` spec: questions only."""

from __future__ import annotations

from typing import Literal

from stimuli.specs.passive import QuestionsTrialSpec


class SurveySpec(QuestionsTrialSpec):
    """``survey``: questions only (RemoteHRI's text/select/slider and the modern types)."""

    stimulusType: Literal["survey"] = "survey"
    submitLabel: str = "Submit"
