"""Small experiment files for the flow tests."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any


def write_experiment(folder: Path, slug: str = "flow", **settings: Any) -> Path:
    """consent, a text, a 3-trial shuffled block (survey, text, image), a closing text."""
    document = {
        "experimentName": f"Flow test {slug}",
        "slug": slug,
        "completionCode": "CODE-123",
        "completionRedirectUrl": "https://example.org/done",
        "preExperiment": [
            {"stimulusType": "consent", "text": "<p>ok?</p>", "declineMessage": "Declined, thanks."}
        ],
        "blocks": [
            {
                "blockName": "main",
                "shuffleTrials": True,
                "preTrials": [{"stimulusType": "text-display", "text": "start"}],
                "trials": [
                    {
                        "stimulusType": "survey",
                        "questions": [
                            {"id": "age", "type": "number", "text": "Age", "min": 18, "max": 99}
                        ],
                    },
                    {"stimulusType": "text-display", "text": "middle", "custom": {"kept": True}},
                    {"stimulusType": "image", "src": "robot.png", "alt": "a robot"},
                ],
                "postTrials": [{"stimulusType": "text-display", "text": "end"}],
            }
        ],
        **settings,
    }
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{slug}.json"
    path.write_text(json.dumps(document))
    return path
