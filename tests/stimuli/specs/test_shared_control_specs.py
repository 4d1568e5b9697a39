"""The specs of shared control: ``sharedControl`` (and its arbitration's consistency), the
``assistance-tuning`` and ``interface-calibration`` stimuli and their response validation."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import ValidationError

from stimuli.registry import REGISTRY
from stimuli.specs.shared_control import ArbitrationSpec, SharedControlSpec, extra_parameters
from stimuli.types.assistance_tuning.spec import AssistanceTuningSpec
from stimuli.types.interface_calibration.spec import InterfaceCalibrationSpec


def refused(model: Any, data: dict[str, Any]) -> tuple[tuple[Any, ...], str]:
    """The location and message of the one error validating ``data`` raises."""
    with pytest.raises(ValidationError) as caught:
        model.model_validate(data)
    [error] = caught.value.errors()
    return tuple(error["loc"]), str(error["msg"])


# -- sharedControl -------------------------------------------------------------------------------


def test_every_part_has_a_default() -> None:
    spec = SharedControlSpec.model_validate({})
    assert spec.interface is None
    assert spec.inference.type == "dynamic-field" and extra_parameters(spec.inference) == {}
    assert spec.autonomy.type == "potential-field"
    assert spec.arbitration.type == "probability" and spec.arbitration.preset is None


@pytest.mark.parametrize(
    ("arbitration", "message"),
    [
        ({"rho": [0.5, 0.5, 0.7]}, "rho needs rho1 < rho2"),
        ({"rho": [0.6, 0.5, 0.7]}, "rho needs rho1 < rho2"),
        ({"type": "confidence", "theta": [0.6, 0.5, 0.7]}, "theta needs theta1 <= theta2"),
        ({"preset": "mid"}, "preset 'mid' is a confidence preset"),
        ({"type": "probability", "preset": "tel"}, "preset 'tel' is a confidence preset"),
        ({"type": "confidence", "preset": "chapter5"}, "preset 'chapter5' is a probability"),
        ({"type": "confidence", "rho": [0.1, 0.2, 0.3]}, "rho belongs to a probability"),
        ({"theta": [0.1, 0.2, 0.3]}, "theta and tuned belong to a confidence arbitration"),
        ({"tuned": True}, "theta and tuned belong to a confidence arbitration"),
        (
            {"type": "confidence", "tuningTable": "corrected"},
            "tuningTable belongs to a tuned confidence arbitration",
        ),
        ({"type": "confidence", "tuned": True, "tuningTable": "typo"}, "'printed' or 'corrected'"),
        ({"rho": [0.1, 0.2, 1.5]}, "less than or equal to 1"),
        ({"rho": [0.1, 0.2]}, "at least 3 items"),
        ({"type": "blend"}, "'probability', 'confidence' or 'none'"),
    ],
)
def test_an_inconsistent_arbitration_is_refused(arbitration: dict[str, Any], message: str) -> None:
    loc, msg = refused(SharedControlSpec, {"arbitration": arbitration})
    assert loc[0] == "arbitration"
    assert message in msg


@pytest.mark.parametrize(
    "arbitration",
    [
        {"rho": [0.5, 0.51, 0.7]},
        {"preset": "chapter6"},
        {"type": "confidence", "theta": [0.5, 0.5, 0.7]},  # theta1 == theta2: a step
        {"type": "confidence", "preset": "tel", "tuned": True},
        {"type": "confidence", "theta": [0.2, 0.6, 0.8], "tuned": True},
        {"type": "confidence", "tuned": True, "tuningTable": "corrected"},
        {"type": "none"},
    ],
)
def test_a_consistent_arbitration_loads(arbitration: dict[str, Any]) -> None:
    spec = ArbitrationSpec.model_validate(arbitration)
    assert spec.type == arbitration.get("type", "probability")


@pytest.mark.parametrize(
    ("part", "data", "message"),
    [
        ("inference", {"type": "recursive-bayes", "tau": 3}, "has no parameter 'tau'"),
        ("inference", {"type": "dynamic-field", "tua": 3}, "has no parameter 'tua'"),
        ("inference", {"type": "kalman"}, "'dynamic-field', 'recursive-bayes'"),
        ("autonomy", {"type": "potential-field", "gain": 2}, "has no parameter 'gain'"),
        ("autonomy", {"type": "dynamical-system"}, "needs demonstrations"),
        (
            "autonomy",
            {"type": "dynamical-system", "demonstrations": [[[[0, 0]]]], "nComponent": 2},
            "has no parameter 'n_component'",
        ),
        ("interface", {"device": "joystick"}, "'sip-and-puff' or 'head-array'"),
        ("interface", {"policyRationality": 0}, "greater than 0"),
        ("interface", {"internalModel": {"wUniform": 1.2}}, "less than or equal to 1"),
        ("interface", {"internalModel": {"calibration": "survey"}}, "'internal-model'"),
    ],
)
def test_unknown_or_invalid_parameters_are_refused_by_name(  # values: test_factory.py
    part: str, data: dict[str, Any], message: str
) -> None:
    loc, msg = refused(SharedControlSpec, {part: data})
    assert loc[0] == part
    assert message in msg


def test_table_7_1_as_printed_is_the_tuned_default() -> None:
    assert ArbitrationSpec.model_validate({"type": "confidence", "tuned": True}).tuningTable == (
        "printed"
    )


def test_the_fields_simplex_constraint_is_a_parameter() -> None:
    spec = SharedControlSpec.model_validate(
        {"inference": {"type": "dynamic-field", "simplex": "clip-renormalise"}}
    )
    assert extra_parameters(spec.inference) == {"simplex": "clip-renormalise"}


def test_parameters_reach_the_scheme_in_either_case() -> None:
    spec = SharedControlSpec.model_validate(
        {"inference": {"type": "dynamic-field", "switchProbability": 0.1, "tau": 3}}
    )
    assert extra_parameters(spec.inference) == {"switchProbability": 0.1, "tau": 3}
    snake = SharedControlSpec.model_validate(
        {"inference": {"type": "dynamic-field", "switch_probability": 0.1}}
    )
    assert extra_parameters(snake.inference) == {"switch_probability": 0.1}


def test_turn_taking_options_are_refused_by_name() -> None:
    loc, msg = refused(SharedControlSpec, {"turnTaking": {"options": {"idleS2": 1}}})
    assert loc[0] == "turnTaking"
    assert "turn taking has no parameter 'idle_s2'" in msg


def test_a_trial_refuses_a_bad_shared_control_with_its_path() -> None:
    spec = REGISTRY["point-robot-modes"].spec
    loc, msg = refused(
        spec,
        {
            "stimulusType": "point-robot-modes",
            "goals": [{"x": 0.5, "y": 0.5}],
            "sharedControl": {"arbitration": {"rho": [0.7, 0.6, 0.5]}},
        },
    )
    assert loc == ("sharedControl", "arbitration")
    assert "rho1 < rho2" in msg


# -- assistance-tuning -----------------------------------------------------------------------------


def tuning(**overrides: Any) -> AssistanceTuningSpec:
    return AssistanceTuningSpec.model_validate({"stimulusType": "assistance-tuning", **overrides})


def test_tuning_responses_name_the_bad_cue() -> None:
    spec = tuning()
    assert spec.validate_response({"cues": ["more", "little_less"]}) == []
    assert spec.validate_response({"cues": []}) == []  # minCues 0 by default
    problems = spec.validate_response({"cues": ["more", "loads more", "less", 3]})
    assert [path for path, _ in problems] == ["response.cues[1]", "response.cues[3]"]
    assert "must be one of more, less, little_more, little_less" in problems[0][1]
    bad: Any
    for bad in ({}, {"cues": "more"}, ["more"], None):
        assert spec.validate_response(bad) == [("response.cues", "must be a list of cues")]


def test_tuning_responses_keep_to_the_trials_cues_and_their_count() -> None:
    spec = tuning(cues=["more", "less"], minCues=1, maxCues=2)
    assert spec.validate_response({"cues": ["less"]}) == []
    assert [p for p, _ in spec.validate_response({"cues": ["little_more"]})] == ["response.cues[0]"]
    assert spec.validate_response({"cues": []}) == [("response.cues", "needs 1 to 2 cues, got 0")]
    assert spec.validate_response({"cues": ["more"] * 3}) == [
        ("response.cues", "needs 1 to 2 cues, got 3")
    ]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"minCues": 3, "maxCues": 2}, "minCues (3) is above maxCues (2)"),
        ({"cues": ["more", "more"]}, "a cue appears twice in cues"),
        ({"cues": []}, "at least 1 item"),
        ({"cues": ["louder"]}, "'more', 'less', 'little_more' or 'little_less'"),
        ({"maxCues": 0}, "greater than or equal to 1"),
        ({"maxCues": 101}, "less than or equal to 100"),
    ],
)
def test_a_bad_tuning_trial_is_refused(overrides: dict[str, Any], message: str) -> None:
    with pytest.raises(ValidationError) as caught:
        tuning(**overrides)
    assert message in str(caught.value)


# -- interface-calibration -------------------------------------------------------------------------


def calibration(**overrides: Any) -> InterfaceCalibrationSpec:
    return InterfaceCalibrationSpec.model_validate(
        {"stimulusType": "interface-calibration", "protocol": "internal-model", **overrides}
    )


def test_calibration_responses_name_the_bad_prompt_and_response() -> None:
    spec = calibration()
    good = {
        "trials": [
            {"prompt": "move_pos", "response": "soft_puff", "rt_ms": 800},
            {"prompt": "mode_prev", "response": None, "rt_ms": 5000},  # a timeout
            {"prompt": "move_neg", "rt_ms": 5000},  # a timeout without the key
        ]
    }
    assert spec.validate_response(good) == []
    problems = spec.validate_response(
        {
            "trials": [
                {"prompt": "move_pos", "response": "soft_puff"},
                {"prompt": "fly", "response": "soft_puff"},
                {"prompt": "move_neg", "response": "left"},  # a head-array switch
                "soft_sip",
            ]
        }
    )
    assert [path for path, _ in problems] == [
        "response.trials[1].prompt",
        "response.trials[2].response",
        "response.trials[3]",
    ]
    assert "must be one of move_pos, move_neg, mode_next, mode_prev" in problems[0][1]
    phis = "soft_puff, soft_sip, hard_puff, hard_sip"
    assert problems[1][1] == f"must be null (timeout) or one of {phis}"
    assert problems[2][1] == "must be an object"
    bad: Any
    for bad in ({}, {"trials": {}}, [], None):
        assert spec.validate_response(bad) == [
            ("response.trials", "must be a list of prompted trials")
        ]


def test_input_distortion_prompts_are_the_devices_actions() -> None:
    spec = calibration(protocol="input-distortion", device="head-array")
    assert spec.prompts == ["left", "right", "back"]
    assert spec.validate_response({"trials": [{"prompt": "back", "response": "left"}]}) == []
    problems = spec.validate_response({"trials": [{"prompt": "move_pos", "response": "back"}]})
    assert problems == [("response.trials[0].prompt", "must be one of left, right, back")]


def test_calibration_refuses_more_trials_than_its_blocks_prompt() -> None:
    spec = calibration(blocks=2)
    # 2 blocks x 4 task-level actions of the sip-and-puff = 8 prompts.
    eight = {"trials": [{"prompt": "move_pos", "response": "soft_puff"}] * 8}
    assert spec.validate_response(eight) == []
    nine = {"trials": [{"prompt": "move_pos", "response": "soft_puff"}] * 9}
    assert spec.validate_response(nine) == [("response.trials", "has 9 trials; at most 8")]
    narrowed = calibration(blocks=2, prompts=["move_pos", "move_neg"])  # 2 x 2 = 4
    problems = narrowed.validate_response(
        {"trials": [{"prompt": "mode_next", "response": "hard_puff"}] * 5}
    )
    assert problems[0] == ("response.trials", "has 5 trials; at most 4")
    # Only the first four are checked further: mode_next is not one of the trial's prompts.
    assert [p for p, _ in problems[1:]] == [f"response.trials[{i}].prompt" for i in range(4)]


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"protocol": "survey"}, "'internal-model' or 'input-distortion'"),
        ({"device": "joystick"}, "'sip-and-puff' or 'head-array'"),
        ({"blocks": 0}, "greater than or equal to 1"),
        ({"timeLimit": 0}, "greater than 0"),
        ({"prompts": ["soft_puff"]}, "are not internal-model prompts"),
        ({"device": "head-array", "prompts": ["mode_prev"]}, "are not internal-model prompts"),
        ({"keys": {"x": "left"}}, "keys name actions the sip-and-puff does not have: ['left']"),
    ],
)
def test_a_bad_calibration_trial_is_refused(overrides: dict[str, Any], message: str) -> None:
    with pytest.raises(ValidationError) as caught:
        calibration(**overrides)
    assert message in str(caught.value)
