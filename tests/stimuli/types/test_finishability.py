"""Trials nobody can finish (issue 13): errors with their JSON path, warnings where likely."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from server.cli import main
from server.core.experiment_file import ExperimentFileError, load_experiment, parse_experiment
from tests.support import SHARED_EXPERIMENTS

T = "blocks[0].trials[0]"


def grid(**extra: Any) -> dict[str, Any]:
    trial: dict[str, Any] = {"stimulusType": "grid-world", "width": 5, "height": 5}
    trial |= {"goalLocationX": 4, "goalLocationY": 4, "humanAgent": {"x": 0, "y": 0}}
    return trial | extra


def findings(trial: dict[str, Any]) -> tuple[dict[str, str], dict[str, str]]:
    experiment = parse_experiment({"blocks": [{"trials": [trial]}]}, "x")
    return dict(experiment.unfinishable), dict(experiment.warnings)


def wall(x: int) -> list[dict[str, int]]:
    return [{"locationX": x, "locationY": y} for y in range(5)]


def test_a_reachable_grid_goal_has_no_findings() -> None:
    assert findings(grid(obstacles=wall(2)[:4])) == ({}, {})


def test_an_obstacle_on_the_start_cell_is_a_warning() -> None:
    errors, warnings = findings(grid(obstacles=[{"locationX": 0, "locationY": 0}]))
    assert errors == {}
    assert warnings == {
        f"{T}.obstacles[0]": "lies on the start cell (0, 0) of the humanAgent: the robot "
        "starts inside an obstacle"
    }


def test_a_walled_in_grid_goal_is_an_error() -> None:
    errors, _ = findings(grid(obstacles=wall(2)))
    assert list(errors) == [T]
    assert "cannot be reached from the humanAgent's start (0, 0)" in errors[T]


def test_a_wall_of_moving_obstacles_is_not_an_error() -> None:
    moving = [o | {"deltaY": 1} for o in wall(2)]
    assert findings(grid(obstacles=moving)) == ({}, {})


def test_a_goal_under_a_static_obstacle_is_an_error() -> None:
    errors, _ = findings(grid(obstacles=[{"locationX": 4, "locationY": 4, "deltaX": 5}]))
    assert list(errors) == [f"{T}.goalLocationX"]
    assert "(obstacles[0])" in errors[f"{T}.goalLocationX"]


def test_an_autonomous_agent_walled_off_is_an_error() -> None:
    trial = grid(autonomousAgent={"x": 4, "y": 0}, humanAgent={"x": 4, "y": 1})
    trial["obstacles"] = [{"locationX": 3, "locationY": 0}, {"locationX": 4, "locationY": 1}]
    trial.pop("humanAgent")
    errors, _ = findings(trial)
    assert "autonomousAgent's start (4, 0)" in errors[T]


@pytest.mark.parametrize(("goal", "bad"), [(90, False), (-90, False), (45, True), (135, True)])
def test_an_se2_goal_angle_off_the_90_degree_lattice_is_an_error(goal: float, bad: bool) -> None:
    trial = grid(stimulusType="grid-world-se2-modes", goalAngle=goal)
    trial["humanAgent"] = {"x": 0, "y": 0, "angle": 0}
    errors, _ = findings(trial)
    if bad:
        assert list(errors) == [f"{T}.goalAngle"]
        assert errors[f"{T}.goalAngle"].startswith(
            f"{goal % 360:g} cannot be reached: the humanAgent starts at heading 0 and turns in "
            "steps of 90 degrees (reachable headings: 0, 90, 180, 270"
        )
    else:
        assert errors == {}


def contdyn() -> dict[str, Any]:
    document: dict[str, Any] = json.loads(
        (SHARED_EXPERIMENTS / "Experiment_ContDyn.json").read_text()
    )
    return document


def test_remotehri_contdyn_trial_2_cannot_turn_so_cannot_finish() -> None:
    experiment = load_experiment(SHARED_EXPERIMENTS / "Experiment_ContDyn.json")
    assert experiment.warnings == []
    [(path, message)] = experiment.unfinishable
    assert path == "blocks[0].trials[1].humanAgent.rotationMu"
    # 0.3 rad/frame * 60 fps = 18 rad/s^2 against 10 deg/frame * 60 = 600 deg/s^2.
    assert "rotationMu * fps = 18 rad/s^2 (1031 deg/s^2)" in message
    assert "angularAcceleration * fps = 600 deg/s^2" in message
    assert message.endswith("nobody can finish this trial")


def dynamic_trial(**agent: Any) -> dict[str, Any]:
    trial: dict[str, Any] = copy.deepcopy(contdyn()["blocks"][0]["trials"][0])
    trial["humanAgent"] |= agent
    return trial


@pytest.mark.parametrize(
    ("agent", "path"),
    [
        ({"linearMu": 10}, "linearMu"),  # equal: 600 px/s^2 each
        ({"linearMu": 12}, "linearMu"),
        ({"linearAcceleration": 0.5}, "linearAcceleration"),
        ({"maxLinearVelocity": 0}, None),
    ],
)
def test_a_dynamic_robot_that_can_never_drive_is_an_error(
    agent: dict[str, Any], path: str | None
) -> None:
    trial = dynamic_trial(**agent)
    if "linearAcceleration" in agent:
        # 30 px/s^2 against the default friction, full speed lost in 1 s: 100 px/s^2.
        trial["humanAgent"].pop("linearMu")
    errors, _ = findings(trial)
    where = f"{T}.humanAgent" + (f".{path}" if path else "")
    assert list(errors) == [where]
    assert "the humanAgent can never drive" in errors[where]


def test_a_robot_that_cannot_drive_but_coasts_is_a_warning() -> None:
    errors, warnings = findings(dynamic_trial(linearMu=10, lv=2))
    assert errors == {}
    assert "so it can only coast there" in warnings[f"{T}.humanAgent.linearMu"]


def test_friction_just_below_acceleration_lets_the_robot_drive() -> None:
    assert findings(dynamic_trial(linearMu=9.99, rotationMu=0.17)) == ({}, {})


def test_a_robot_that_cannot_turn_but_faces_the_goal_gets_a_warning() -> None:
    trial = dynamic_trial(rotationMu=0.3)
    trial |= {"goalLocationX": 225, "goalLocationY": 0}  # straight down (heading 90)
    errors, warnings = findings(trial)
    assert errors == {}
    assert list(warnings) == [f"{T}.humanAgent.rotationMu"]


def test_a_goal_narrower_than_the_robot_is_an_error() -> None:
    trial = dynamic_trial() | {"goalWidth": 40, "goalHeight": 200, "goalCriterion": "inside"}
    errors, _ = findings(trial)
    assert "narrower than the humanAgent's shorter side (50 px)" in errors[f"{T}.goalWidth"]


def test_a_continuous_goal_walled_in_is_a_warning() -> None:
    trial = dynamic_trial()
    trial["obstacles"] = [{"locationX": 400, "locationY": 0, "width": 20, "height": 700}]
    errors, warnings = findings(trial)
    assert errors == {}
    assert warnings[T].startswith("the goal looks walled in for the humanAgent: on a grid of")
    trial["obstacles"][0]["height"] = 600  # a 100 px gap at the top: a 50 px robot passes
    assert findings(trial) == ({}, {})


def test_a_gap_narrower_than_the_robot_walls_the_goal_in() -> None:
    trial = dynamic_trial()
    trial["obstacles"] = [
        {"locationX": 400, "locationY": 0, "width": 20, "height": 330},
        {"locationX": 400, "locationY": 370, "width": 20, "height": 330},
    ]
    assert list(findings(trial)[1]) == [T]  # 40 px gap, 50 px robot


def test_validate_reports_an_unfinishable_trial_as_an_error(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "walled.json"
    path.write_text(json.dumps({"blocks": [{"trials": [grid(obstacles=wall(2))]}]}))
    assert main(["validate", str(path)]) == 2
    out = capsys.readouterr().out
    assert f"{path}: {T}: the goal cell (4, 4) cannot be reached" in out
    assert "warning:" not in out
    # Still served (RemoteHRI served such trials; their time limit ends them).
    load_experiment(path)
    with pytest.raises(ExperimentFileError):
        parse_experiment({"blocks": [{"trials": []}]}, "x")
