"""The ``consent`` spec: agreeing continues, declining ends the session."""

from __future__ import annotations

from typing import Any, Literal

from stimuli.specs.base import TrialSpec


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
