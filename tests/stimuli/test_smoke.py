"""The smoke run of every live trial at validation (``stimuli.smoke``): a world that cannot
run is refused at the trial's JSON path when its file loads, never when a participant opens it."""

from __future__ import annotations

import time
from typing import Any

import pytest

from server.core.experiment_file import (
    ExperimentFileError,
    experiment_files,
    load_experiment,
    parse_experiment,
)
from stimuli.smoke import check_finite, nonfinite_path, smoke_trial
from tests.support import REPO, remotehri_files

POINT_ROBOT: dict[str, Any] = {
    "stimulusType": "point-robot-modes",
    "start": {"x": 0.2, "y": 0.5},
    "goals": [{"x": 0.8, "y": 0.5}],
}


def _problems(trial: dict[str, Any]) -> list[tuple[str, str]]:
    with pytest.raises(ExperimentFileError) as refused:
        parse_experiment({"blocks": [{"trials": [{"stimulusType": "text-display"}, trial]}]}, "x")
    return refused.value.problems


def test_every_real_file_passes_and_the_largest_validates_fast() -> None:
    files = remotehri_files() + experiment_files(REPO / "experiments")
    for path in files:
        load_experiment(path)  # warm: imports, MuJoCo's compiled models
    slowest = 0.0
    for path in files:
        started = time.perf_counter()
        experiment = load_experiment(path)
        slowest = max(slowest, time.perf_counter() - started)
        for trial_id, definition in experiment.trials.items():
            assert smoke_trial(definition.spec, trial_id) == []
    # The largest files (ch5: 16 MuJoCo arm trials, ch6: 48 turn-taking point robots) take
    # about 0.1 s on a quiet machine; the bound leaves room for a loaded one.
    assert slowest < 2.0


def test_a_world_that_cannot_be_built_is_refused_at_the_trials_path() -> None:
    # A 1 mm robot at 100 m/s: within every bound, but its ticks would need thousands of
    # sub-steps (stimuli.worlds.diff_drive.MAX_SUBSTEPS).
    trial = {
        "stimulusType": "continuous-world",
        "worldWidth": 600,
        "worldHeight": 400,
        "goalLocationX": 400,
        "goalLocationY": 150,
        "humanAgent": {"x": 100, "y": 200, "velocity": 10_000, "width": 0.1, "height": 0.1},
    }
    [(path, message)] = _problems(trial)
    assert path == "blocks[0].trials[1]"
    assert message.startswith("the world cannot be built: at 60 fps a robot point moves")


def test_a_key_map_the_world_cannot_take_is_refused_at_its_path() -> None:
    [(path, message)] = _problems({**POINT_ROBOT, "keyMap": {"q": "fly"}})
    assert path == "blocks[0].trials[1].keyMap"
    assert "fly" in message


def test_a_non_finite_number_is_found_by_its_path() -> None:
    value = {"pose": {"x": 1.0, "y": [0.0, float("nan")]}, "t": 0.5}
    assert nonfinite_path(value) == "pose.y[1]"
    assert nonfinite_path({"a": [1, 2.5, "x"]}) is None
    assert nonfinite_path(float("inf")) == "$"
    with pytest.raises(ValueError, match=r"a snapshot holds a NaN or infinity at pose\.y\[1\]"):
        check_finite(value, "a snapshot")


def test_a_passive_trial_is_not_run() -> None:
    experiment = parse_experiment({"blocks": [{"trials": [{"stimulusType": "text-display"}]}]}, "x")
    [definition] = experiment.trials.values()
    assert smoke_trial(definition.spec, "t") == []
