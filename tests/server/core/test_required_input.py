"""requiredInput: the devices a study needs, declared or inferred from its trials."""

from __future__ import annotations

from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from server.core.required_input import required_input


def experiment(trials: list[dict[str, Any]], **top: Any) -> Any:
    document = {"experimentName": "x", "blocks": [{"trials": trials}], **top}
    return parse_experiment(document, "Experiment.json")


TEXT = {"stimulusType": "text-display", "text": "hi"}
GRID = {
    "stimulusType": "grid-world",
    "width": 5,
    "height": 4,
    "goalLocationX": 3,
    "goalLocationY": 0,
    "humanAgent": {"x": 0, "y": 0},
}


def test_inferred_from_live_trials_and_input_devices() -> None:
    assert required_input(experiment([TEXT])) == []
    assert required_input(experiment([TEXT, GRID])) == ["keyboard"]


def test_declared_wins_in_canonical_order() -> None:
    assert required_input(experiment([GRID], requiredInput=["gamepad", "keyboard"])) == [
        "keyboard",
        "gamepad",
    ]
    assert required_input(experiment([GRID], requiredInput=[])) == []


def test_an_unknown_device_is_refused_at_its_path() -> None:
    with pytest.raises(ExperimentFileError) as caught:
        experiment([TEXT], requiredInput=["telepathy"])
    assert "requiredInput[0]" in str(caught.value)


def test_the_replicas_declare_theirs() -> None:
    from pathlib import Path

    from server.core.experiment_file import load_experiment

    root = Path(__file__).resolve().parents[3] / "experiments"
    declared = {
        p.parent.name: load_experiment(p).model.requiredInput
        for p in sorted(root.glob("*/Experiment.json"))
    }
    assert all(value for value in declared.values()), declared
