"""The ``input`` of a live trial: every problem at its JSON path, the fit of device and modes
(|m| <= d, Sec. 3.1.2), and the defaults filled in for the client."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import ValidationError

from stimuli.specs.arm6 import Arm6DofSpec
from stimuli.specs.input_device import (
    GamepadJoystick,
    GamepadPressure,
    KeyboardDevice,
    SwitchButtons,
)
from stimuli.specs.point_robot import PointRobotModesSpec

POINT: dict[str, Any] = {"stimulusType": "point-robot-modes", "goals": [{"x": 0.5, "y": 0.5}]}
ARM: dict[str, Any] = {"stimulusType": "robot-arm-6dof", "goals": [{"position": [0.4, 0.1, 0.2]}]}
JOYSTICK = {"device": "gamepad-joystick"}
PRESSURE = {"device": "gamepad-pressure"}


def problems(model: Any, data: dict[str, Any]) -> list[tuple[tuple[Any, ...], str]]:
    with pytest.raises(ValidationError) as caught:
        model.model_validate(data)
    return [(tuple(e["loc"]), str(e["msg"])) for e in caught.value.errors()]


@pytest.mark.parametrize(
    ("device", "trial", "loc", "message"),
    [
        ({"device": "trackball"}, {}, ("device",), "must be one of gamepad-joystick"),
        ({}, {}, ("device",), "not None"),
        ({**JOYSTICK, "deadzone": 0.1}, {}, ("deadzone",), "Extra inputs"),
        ({**JOYSTICK, "deadZone": 1.0}, {}, ("deadZone",), "less than 1"),
        ({**JOYSTICK, "axes": [0, 16]}, {}, ("axes", 1), "less than 16"),
        ({**JOYSTICK, "axes": [0, 1, 2, 3]}, {}, ("axes",), "at most 3 items"),
        ({**JOYSTICK, "axes": [2, 2]}, {}, ("axes", 1), "already joystick axis 0"),
        ({**JOYSTICK, "invert": [True]}, {}, ("invert",), "one entry per axis (2), not 1"),
        ({**JOYSTICK, "keys": {"x": "+2"}}, {}, ("keys", "x"), "axes 0..1"),
        ({**JOYSTICK, "keys": {"x": "fly"}}, {}, ("keys", "x"), "neither +/-<axis> nor"),
        (
            {**JOYSTICK, "modeButtons": {"mode_next": 32, "mode_prev": 1}},
            {},
            ("modeButtons", "mode_next"),
            "less than 32",
        ),
        (
            {**JOYSTICK, "modeButtons": {"mode_next": 0}},
            {},
            ("modeButtons",),
            "no button for mode_prev",
        ),
        (
            {**JOYSTICK, "modeButtons": {"mode_next": 0, "mode_prev": 0}},
            {},
            ("modeButtons", "mode_prev"),
            "button 0 is already mode_next's",
        ),
        (
            {**JOYSTICK, "modeButtons": {"mode:0": 0, "mode:1": 1, "mode:2": 2, "mode:3": 3}},
            {"modeSwitching": "direct"},
            ("modeButtons", "mode:3"),
            "direct switching offers mode:0, mode:1, mode:2, not 'mode:3'",
        ),
        (
            JOYSTICK,
            {"modes": [["x", "y", "theta"]]},
            ("axes",),
            "a 2-axis joystick moves at most 2 dimensions at once",
        ),
        (
            JOYSTICK,
            {"sharedControl": {"interface": {}}},
            ("device",),
            "a joystick measures no discrete interface-level actions",
        ),
        ({**PRESSURE, "axis": 16}, {}, ("axis",), "less than 16"),
        ({**PRESSURE, "invert": "maybe"}, {}, ("invert",), "valid boolean"),
        (
            {**PRESSURE, "thresholds": {"puff": {"hard": 1.5}}},
            {},
            ("thresholds", "puff", "hard"),
            "less than or equal to 1",
        ),
        (
            {**PRESSURE, "thresholds": {"sip": {"soft": 0.3, "softLimit": 0.2}}},
            {},
            ("thresholds", "sip", "softLimit"),
            "at least soft (0.3)",
        ),
        (
            {**PRESSURE, "thresholds": {"release": 0.2}},
            {},
            ("thresholds", "release"),
            "at most the soft thresholds (0.1)",
        ),
        ({**PRESSURE, "thresholds": {"rlease": 0.2}}, {}, ("thresholds", "rlease"), "Extra"),
        (
            PRESSURE,
            {"modes": [["x", "y"], ["theta"]]},
            ("device",),
            "a sip-and-puff moves one dimension at a time (d = 1, Sec. 3.1.2), but mode 0",
        ),
        (
            PRESSURE,
            {"modeSwitching": "direct"},
            ("device",),
            "a sip-and-puff has no actions for direct mode switching",
        ),
        (
            {**PRESSURE, "keys": {"j": "left"}},
            {},
            ("keys", "j"),
            "'left' is not an action of the sip-and-puff",
        ),
        (
            PRESSURE,
            {
                "modeSwitching": "unidirectional-cyclic",
                "sharedControl": {"interface": {"device": "head-array"}},
            },
            ("device",),
            "sharedControl.interface assists a head-array, not a sip-and-puff",
        ),
        (
            {"device": "buttons", "map": {"button:x": "left"}},
            {"modeSwitching": "unidirectional-cyclic"},
            ("map", "button:x"),
            "is not button:<k> with k in 0..31",
        ),
        (
            {"device": "buttons", "map": {"button:0": "soft_puff"}},
            {"modeSwitching": "unidirectional-cyclic"},
            ("map", "button:0"),
            "'soft_puff' is not an action of the head-array",
        ),
        (
            {"device": "buttons"},
            {},
            ("interface",),
            "a head array has no switch for bidirectional-cyclic mode switching",
        ),
        (
            {"device": "buttons", "map": {"button:0": "left", "button:1": "right"}},
            {"modeSwitching": "unidirectional-cyclic"},
            ("map",),
            "no button for back",
        ),
        (
            {"device": "keys", "keys": {"j": "soft_puff"}},
            {},
            ("keys",),
            "no key for soft_sip, hard_puff, hard_sip",
        ),
        ({"device": "keys", "interface": "joystick"}, {}, ("interface",), "'sip-and-puff'"),
    ],
)
def test_a_point_robot_input_is_refused_at_its_json_path(
    device: dict[str, Any], trial: dict[str, Any], loc: tuple[Any, ...], message: str
) -> None:
    found = problems(PointRobotModesSpec, {**POINT, **trial, "input": device})
    assert any(where == ("input", *loc) and message in msg for where, msg in found), found


@pytest.mark.parametrize(
    ("trial", "loc", "message"),
    [
        (
            {"interface": "joystick-3axis-3d", "input": JOYSTICK},
            ("input", "axes"),
            "mode 0 ['x', 'y', 'z'] has 3",
        ),
        (
            {"interface": "joystick-2axis", "input": PRESSURE},
            ("input", "device"),
            "moves one dimension at a time",
        ),
        (
            {
                "interface": "joystick-2axis",
                "input": {**JOYSTICK, "keys": {"Enter": "+0"}},
                "sharedControl": {"disambiguation": {}},
            },
            ("input", "keys", "Enter"),
            "is sharedControl.disambiguation's request key",
        ),
        (
            {"interface": "head-array", "input": {"device": "buttons"}, "modeSwitching": "direct"},
            ("input", "interface"),
            "a head array has no switch for direct mode switching",
        ),
    ],
)
def test_an_arm_input_must_fit_the_interfaces_modes(
    trial: dict[str, Any], loc: tuple[Any, ...], message: str
) -> None:
    found = problems(Arm6DofSpec, {**ARM, **trial})
    assert any(where == loc and message in msg for where, msg in found), found


def test_every_default_is_filled_in_for_the_client() -> None:
    stick = PointRobotModesSpec.model_validate({**POINT, "input": JOYSTICK}).input
    assert isinstance(stick, GamepadJoystick)
    assert (stick.deadZone, stick.axes, stick.invert) == (0.15, [0, 1], [False, True])
    assert stick.modeButtons == {"mode_next": 0, "mode_prev": 1}
    assert stick.keys is not None and stick.keys[" "] == "mode_next" and stick.keys["w"] == "+1"

    snp = PointRobotModesSpec.model_validate({**POINT, "input": PRESSURE}).input
    assert isinstance(snp, GamepadPressure) and (snp.axis, snp.invert) == (0, False)
    assert snp.thresholds.model_dump() == {
        "puff": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
        "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
        "release": 0.05,
    }
    assert snp.keys is not None and snp.keys["ArrowUp"] == "soft_puff"

    head = PointRobotModesSpec.model_validate(
        {**POINT, "modeSwitching": "unidirectional-cyclic", "input": {"device": "buttons"}}
    ).input
    assert isinstance(head, SwitchButtons) and head.interface == "head-array"
    assert head.map == {"button:0": "left", "button:1": "right", "button:2": "back"}

    keys = PointRobotModesSpec.model_validate({**POINT, "input": {"device": "keys"}}).input
    assert isinstance(keys, KeyboardDevice) and keys.interface == "sip-and-puff"


def test_the_arms_joystick_gets_one_button_per_mode_of_fig_5_5() -> None:
    arm = Arm6DofSpec.model_validate({**ARM, "interface": "joystick-2axis", "input": JOYSTICK})
    assert arm.mode_switching() == "direct"
    assert isinstance(arm.input, GamepadJoystick)
    assert arm.input.modeButtons == {f"mode:{k}": k for k in range(4)}
    assert arm.input.keys is not None and arm.input.keys["3"] == "mode:3"
    twist = Arm6DofSpec.model_validate(
        {**ARM, "interface": "joystick-3axis-3d", "input": {**JOYSTICK, "axes": [0, 1, 5]}}
    )
    assert isinstance(twist.input, GamepadJoystick) and twist.input.invert == [False, True, False]
    assert twist.input.keys is not None and twist.input.keys["q"] == "+2"
    head = Arm6DofSpec.model_validate(
        {**ARM, "interface": "head-array", "input": {"device": "buttons"}}
    )
    assert isinstance(head.input, SwitchButtons)  # unidirectional cyclic by default (Sec. 5.5)


@pytest.mark.parametrize(
    "trial",
    [
        {**POINT, "input": JOYSTICK, "modes": [["x", "y"], ["theta"]], "modeSwitching": "direct"},
        {**POINT, "input": {**PRESSURE, "axis": 3, "invert": True}},
        {**POINT, "input": {"device": "buttons"}, "modeSwitching": "unidirectional-cyclic"},
        {
            **POINT,
            "input": {
                "device": "keys",
                "keys": {"j": "soft_puff", "k": "soft_sip", "l": "hard_puff", ";": "hard_sip"},
            },
        },
        {**ARM, "interface": "joystick-3axis-2d", "input": {**JOYSTICK, "deadZone": 0.0}},
    ],
)
def test_the_served_spec_loads_again_unchanged(trial: dict[str, Any]) -> None:
    model = PointRobotModesSpec if trial["stimulusType"] == "point-robot-modes" else Arm6DofSpec
    first = model.model_validate(trial)
    served = first.model_dump(mode="json", exclude_none=True)  # what the client receives
    again = model.model_validate(served)
    assert again.model_dump(mode="json", exclude_none=True) == served
    assert served["input"]["device"] == trial["input"]["device"]


def test_a_trial_without_input_is_unchanged() -> None:
    assert PointRobotModesSpec.model_validate(POINT).input is None
    assert "input" not in Arm6DofSpec.model_validate(ARM).model_dump(exclude_none=True)
