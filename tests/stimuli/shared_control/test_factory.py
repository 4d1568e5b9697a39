"""The factory above the specs: the parameter names the specs hold as data are the schemes'
keywords, and the values only a scheme knows are refused when the file loads, at their path."""

from __future__ import annotations

import inspect
import json
from pathlib import Path
from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from stimuli.shared_control.arbitration.blending import Rho
from stimuli.shared_control.autonomy.dynamical_system import StableDSEstimator
from stimuli.shared_control.autonomy.potential_field import PotentialField
from stimuli.shared_control.factory import INFERENCE, make_turn_taking, shared_control_problems
from stimuli.shared_control.inference.confidence import SmoothedConfidence
from stimuli.shared_control.protocols.turn_taking import TurnTaking, TurnTakingParameters
from stimuli.specs.active import GridWorldSpec
from stimuli.specs.point_robot import PointRobotModesSpec
from stimuli.specs.shared_control import (
    DS_ESTIMATOR_PARAMETERS,
    INFERENCE_PARAMETERS,
    POTENTIAL_FIELD_PARAMETERS,
    TURN_TAKING_PARAMETERS,
    SharedControlSpec,
)
from stimuli.worlds.grid import GridWorld
from stimuli.worlds.point_robot import PointRobotModes

REPO = Path(__file__).resolve().parents[3]


def keywords(of: Any) -> set[str]:
    return set(inspect.signature(of).parameters)


def test_the_specs_names_are_the_schemes_keywords() -> None:
    assert set(INFERENCE_PARAMETERS) == set(INFERENCE)
    for kind, scheme in INFERENCE.items():
        built = SmoothedConfidence if kind == "confidence" else scheme
        assert set(INFERENCE_PARAMETERS[kind]) == keywords(built) - {"translational_dims"}, kind
    assert set(POTENTIAL_FIELD_PARAMETERS) == keywords(PotentialField)
    assert set(DS_ESTIMATOR_PARAMETERS) == keywords(StableDSEstimator)
    assert set(TURN_TAKING_PARAMETERS) == keywords(TurnTakingParameters)


@pytest.mark.parametrize(
    ("part", "data", "message"),
    [
        ("inference", {"type": "memory-based", "costScale": -1}, "inference 'memory-based'"),
        ("inference", {"type": "dynamic-field", "simplex": "x"}, "simplex must be one of"),
        ("autonomy", {"maxSpeed": -0.1}, "max_speed must be a positive number"),
    ],
)
def test_a_value_the_scheme_refuses_is_a_problem_at_its_part(
    part: str, data: dict[str, Any], message: str
) -> None:
    [(loc, said)] = shared_control_problems(SharedControlSpec.model_validate({part: data}))
    assert loc == (part,)
    assert message in said


def test_good_parts_have_no_problems() -> None:
    spec = SharedControlSpec.model_validate(
        {"inference": {"type": "recursive-bayes", "switchRate": 0.1}, "turnTaking": {}}
    )
    assert shared_control_problems(spec) == []


def test_the_file_is_refused_at_the_parts_json_path() -> None:
    document = {
        "blocks": [
            {
                "trials": [
                    {
                        "stimulusType": "point-robot-modes",
                        "goals": [{"x": 0.2, "y": 0.8}, {"x": 0.8, "y": 0.8}],
                        "sharedControl": {"autonomy": {"maxSpeed": -0.1}},
                    }
                ]
            }
        ]
    }
    with pytest.raises(ExperimentFileError) as refused:
        parse_experiment(document, "assisted.json")
    [(path, message)] = refused.value.problems
    assert path == "blocks[0].trials[0].sharedControl.autonomy"
    assert "max_speed must be a positive number" in message


def _ch6_trial() -> dict[str, Any]:
    path = REPO / "experiments" / "ch6-turn-taking" / "Experiment.json"
    blocks = json.loads(path.read_text())["blocks"]
    found: dict[str, Any] = next(
        trial
        for block in blocks
        for trial in block["trials"]
        if "turnTaking" in trial.get("sharedControl", {})
    )
    return found


def test_turn_taking_is_built_over_a_point_robot_and_refused_over_any_other_world() -> None:
    trial = _ch6_trial()
    spec = PointRobotModesSpec.model_validate(trial)
    assert spec.sharedControl is not None
    world = PointRobotModes.from_spec(spec)
    turns = make_turn_taking(world, spec.sharedControl)
    assert isinstance(turns, TurnTaking)
    rho = spec.sharedControl.arbitration.rho
    assert rho is None or turns.rho == Rho(*rho)
    demo = json.loads((REPO / "experiments" / "demo" / "Experiment.json").read_text())
    cells = next(
        t for b in demo["blocks"] for t in b["trials"] if t["stimulusType"] == "grid-world"
    )
    grid = GridWorld.from_spec(GridWorldSpec.model_validate(cells))
    with pytest.raises(ValueError, match="turn taking runs on point-robot-modes, not GridWorld"):
        make_turn_taking(grid, spec.sharedControl)
    without = spec.sharedControl.model_copy(update={"turnTaking": None})
    with pytest.raises(ValueError, match="no turnTaking"):
        make_turn_taking(world, without)
