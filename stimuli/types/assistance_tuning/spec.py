"""``assistance-tuning``: between trials the participant asks for more or less assistance.

The verbal cues of table 7.1 (Sec. 7.2.4) as buttons (and, where the browser can listen,
spoken): "More", "Less", "Little More", "Little Less". The response lists the cues in the
order given; a later live trial whose ``sharedControl.arbitration`` is ``tuned`` starts from
its preset and applies every cue of the session's earlier tuning trials, in order, so the next
trial uses the tuned theta. Nothing is kept in server memory: the cues are the stored results.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator

from stimuli.specs.base import TrialSpec

Cue = Literal["more", "less", "little_more", "little_less"]
CUES: tuple[Cue, ...] = ("more", "less", "little_more", "little_less")
MAX_CUES = 100


class AssistanceTuningSpec(TrialSpec):
    """``assistance-tuning``: cue buttons, the cues given so far, and a continuation."""

    stimulusType: Literal["assistance-tuning"] = "assistance-tuning"
    text: str = "<p>Did the robot help you too much or too little? Ask for a change.</p>"
    cues: list[Cue] = Field(default_factory=lambda: list(CUES), min_length=1)
    minCues: int = Field(default=0, ge=0, le=MAX_CUES)
    maxCues: int = Field(default=10, ge=1, le=MAX_CUES)
    speech: bool = Field(
        default=True, description="listen for spoken cues where the browser supports it"
    )

    @model_validator(mode="after")
    def _bounds(self) -> AssistanceTuningSpec:
        if self.minCues > self.maxCues:
            raise ValueError(f"minCues ({self.minCues}) is above maxCues ({self.maxCues})")
        if len(set(self.cues)) != len(self.cues):
            raise ValueError("a cue appears twice in cues")
        return self

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        if not isinstance(response, dict) or not isinstance(response.get("cues"), list):
            return [("response.cues", "must be a list of cues")]
        given: list[Any] = response["cues"]
        problems = [
            (f"response.cues[{i}]", f"must be one of {', '.join(self.cues)}")
            for i, cue in enumerate(given)
            if cue not in self.cues
        ]
        if not self.minCues <= len(given) <= self.maxCues:
            problems.append(
                ("response.cues", f"needs {self.minCues} to {self.maxCues} cues, got {len(given)}")
            )
        return problems
