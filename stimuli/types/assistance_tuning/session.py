"""An assistance tuning's cues tune later ``tuned`` confidence arbitrations (Sec. 7.2.4)."""

from __future__ import annotations

from typing import Any

from stimuli.types.session import SessionHooks


def tuning_cues(response: Any) -> list[Any]:
    """The verbal cues the participant gave (``response["cues"]``), in order."""
    cues = response.get("cues", []) if isinstance(response, dict) else []
    return list(cues)


HOOKS = SessionHooks(tuning_cues=tuning_cues)
