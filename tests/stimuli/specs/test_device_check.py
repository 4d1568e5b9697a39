"""The ``device-check`` trial: its ``input`` checked like a live trial's (errors at JSON paths),
the defaults served without a world, and its response validated strictly at JSON paths."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from stimuli.registry import REGISTRY
from stimuli.types.device_check.spec import DeviceCheckSpec

PRESSURE = {"device": "gamepad-pressure"}
JOYSTICK = {"device": "gamepad-joystick"}
THRESHOLDS: dict[str, Any] = {
    "puff": {"soft": 0.1, "softLimit": 0.3, "hard": 0.4},
    "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
    "release": 0.05,
}
GAMEPAD = {
    "id": "Xbox 360 Controller (STANDARD GAMEPAD)",
    "mapping": "standard",
    "axes": 4,
    "buttons": 17,
}


def check(device: dict[str, Any], **extra: Any) -> DeviceCheckSpec:
    raw = {"stimulusType": "device-check", "input": device, **extra}
    spec = REGISTRY["device-check"].spec.model_validate(raw)
    assert isinstance(spec, DeviceCheckSpec)
    return spec


def response(**overrides: Any) -> dict[str, Any]:
    """A pressure check's response: gamepad detected, thresholds adjusted, axis 1 picked."""
    base: dict[str, Any] = {
        "detected": True,
        "gamepad": dict(GAMEPAD),
        "settings": {"thresholds": copy.deepcopy(THRESHOLDS), "axis": 1},
        "restOffset": [0.0, 0.02, -0.01, 0.0],
        "samples": 412,
    }
    return {**base, **overrides}


def test_it_is_a_passive_trial_of_the_registry() -> None:
    entry = REGISTRY["device-check"]
    assert (entry.spec, entry.active, entry.world, entry.renderer) == (
        DeviceCheckSpec,
        False,
        None,
        "device-check",
    )


def test_an_experiment_file_names_the_json_path_of_a_bad_device_check_input() -> None:
    trials: list[dict[str, Any]] = [
        {
            "stimulusType": "device-check",
            "input": {**PRESSURE, "thresholds": {"sip": {"hard": 0.3}, "release": 0.2}},
        },
        {"stimulusType": "device-check", "input": {**JOYSTICK, "axes": [1, 1], "deadZone": 1}},
        {"stimulusType": "device-check", "input": {"device": "trackball"}},
        {"stimulusType": "device-check"},
        {"stimulusType": "device-check", "input": {"device": "buttons", "map": {"b0": "left"}}},
    ]
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment({"blocks": [{"trials": trials}]}, "check.json")
    assert caught.value.problems == [
        ("blocks[0].trials[0].input.thresholds.sip.hard", "must be at least softLimit (0.4)"),
        ("blocks[0].trials[1].input.deadZone", "must be less than 1, not 1"),
        (
            "blocks[0].trials[2].input.device",
            "must be one of gamepad-joystick, gamepad-pressure, buttons, keys, not 'trackball'",
        ),
        ("blocks[0].trials[3].input", "is missing (required)"),
        ("blocks[0].trials[4].input.map.b0", "is not button:<k> with k in 0..31"),
    ]


def test_a_release_above_the_soft_thresholds_is_refused_at_its_path() -> None:
    trial = {
        "stimulusType": "device-check",
        "input": {**PRESSURE, "thresholds": {"release": 0.2}},
    }
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment({"blocks": [{"trials": [trial]}]}, "check.json")
    assert caught.value.problems == [
        (
            "blocks[0].trials[0].input.thresholds.release",
            "must be at most the soft thresholds (0.1)",
        )
    ]


def _subset(served: dict[str, Any], expected: dict[str, Any]) -> dict[str, Any]:
    """The keys of ``served`` that ``expected`` names (a device may have options beside)."""
    return {key: served.get(key) for key in expected}


def test_the_served_spec_has_every_default_that_needs_no_world() -> None:
    pressure = check(PRESSURE).model_dump(mode="json", exclude_none=True)
    assert pressure["adjustable"] is True and pressure["requireDevice"] is True
    expected: dict[str, Any] = {
        "device": "gamepad-pressure",
        "useDeviceCheck": True,
        "axis": 0,
        "invert": False,
        "thresholds": {
            "puff": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
            "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
            "release": 0.05,
        },
        "keys": {
            "ArrowUp": "soft_puff",
            "w": "soft_puff",
            "ArrowDown": "soft_sip",
            "s": "soft_sip",
            " ": "hard_puff",
            "PageUp": "hard_puff",
            "n": "hard_sip",
            "PageDown": "hard_sip",
        },
    }
    assert _subset(pressure["input"], expected) == expected
    # The joystick's mode buttons and mode keys need a trial's paradigm: only its axes' keys.
    joystick = check({**JOYSTICK, "axes": [0, 1, 3]}).model_dump(mode="json", exclude_none=True)
    expected = {
        "device": "gamepad-joystick",
        "useDeviceCheck": True,
        "deadZone": 0.15,
        "axes": [0, 1, 3],
        "invert": [False, True, False],
        "keys": {
            "ArrowRight": "+0",
            "d": "+0",
            "ArrowLeft": "-0",
            "a": "-0",
            "ArrowUp": "+1",
            "w": "+1",
            "ArrowDown": "-1",
            "s": "-1",
            "q": "+2",
            "e": "-2",
        },
    }
    assert _subset(joystick["input"], expected) == expected
    assert "modeButtons" not in joystick["input"]
    given = check({**JOYSTICK, "modeButtons": {"mode_next": 3}, "keys": {"j": "+0"}})
    assert (given.input.model_dump()["modeButtons"], given.input.keys) == (
        {"mode_next": 3},
        {"j": "+0"},
    )
    buttons = check({"device": "buttons"}).input.model_dump()
    assert buttons["map"] == {"button:0": "left", "button:1": "right", "button:2": "back"}
    assert buttons["keys"]["ArrowLeft"] == "left"
    keys = check({"device": "keys", "keys": {"i": "soft_puff"}}).input.model_dump()
    assert (keys["interface"], keys["keys"]) == ("sip-and-puff", {"i": "soft_puff"})


def test_good_responses_pass_for_every_device() -> None:
    assert check(PRESSURE).validate_response(response()) == []
    assert (
        check(PRESSURE).validate_response(
            response(settings={"thresholds": THRESHOLDS, "axis": 3, "invert": True})
        )
        == []
    )
    assert check(PRESSURE).validate_response(response(settings={"thresholds": THRESHOLDS})) == []
    assert check(JOYSTICK).validate_response(response(settings={"deadZone": 0})) == []
    assert check({"device": "buttons"}).validate_response(response(settings={})) == []
    keyboard = response(detected=False, gamepad=None, settings={}, restOffset=[], samples=0)
    assert check({"device": "keys"}).validate_response(keyboard) == []  # never needs a gamepad
    assert check({"device": "keys"}).validate_response(response(settings={})) == []
    # Without requireDevice the participant may go on with the keyboard.
    loose = check(PRESSURE, requireDevice=False)
    assert loose.validate_response({**keyboard, "settings": {"thresholds": THRESHOLDS}}) == []
    assert loose.validate_response(keyboard) == []  # nothing measured, nothing to send
    fixed = check(JOYSTICK, adjustable=False)
    assert fixed.validate_response(response(settings={})) == []


@pytest.mark.parametrize(
    ("device", "extra", "answer", "expected"),
    [
        (PRESSURE, {}, [], [("response", "must be a JSON object")]),
        (
            PRESSURE,
            {},
            {"detected": True},
            [
                ("response.gamepad", "is missing"),
                ("response.settings", "is missing"),
                ("response.restOffset", "is missing"),
                ("response.samples", "is missing"),
            ],
        ),
        (PRESSURE, {}, response(extra=1), [("response.extra", "unknown key")]),
        (
            PRESSURE,
            {},
            response(detected=1),
            [("response.detected", "Input should be a valid boolean")],
        ),
        (
            PRESSURE,
            {},
            response(gamepad={**GAMEPAD, "id": "x" * 201, "axes": True, "vendor": 1}),
            [
                ("response.gamepad.id", "String should have at most 200 characters"),
                ("response.gamepad.axes", "Input should be a valid integer"),
                ("response.gamepad.vendor", "unknown key"),
            ],
        ),
        (
            PRESSURE,
            {},
            response(restOffset=[0.0, 1.5, float("nan"), "0"], samples=-1),
            [
                ("response.restOffset[1]", "Input should be less than or equal to 1"),
                ("response.restOffset[2]", "Input should be a finite number"),
                ("response.restOffset[3]", "Input should be a valid number"),
                ("response.samples", "Input should be greater than or equal to 0"),
            ],
        ),
        (
            PRESSURE,
            {},
            response(restOffset=[0.0] * 17),
            [("response.restOffset", "List should have at most 16 items after validation, not 17")],
        ),
        (
            PRESSURE,
            {},
            response(restOffset=[0.0] * 5),
            [("response.restOffset", "has 5 entries; the gamepad has 4 axes")],
        ),
        (
            PRESSURE,
            {},
            response(detected=False, gamepad=None, restOffset=[]),
            [
                (
                    "response.detected",
                    "this check of a gamepad-pressure needs a gamepad (requireDevice)",
                )
            ],
        ),
        (
            {"device": "buttons"},
            {},
            response(detected=False, gamepad=None, restOffset=[], settings={}),
            [("response.detected", "this check of a buttons needs a gamepad (requireDevice)")],
        ),
        (
            PRESSURE,
            {"requireDevice": False},
            response(detected=False),
            [("response.gamepad", "must be null: no gamepad was detected")],
        ),
        (
            PRESSURE,
            {},
            response(gamepad=None),
            [
                ("response.gamepad", "must describe the detected gamepad"),
                ("response.restOffset", "has 4 entries; the gamepad has 0 axes"),
            ],
        ),
        (
            PRESSURE,
            {},
            response(
                settings={
                    "thresholds": {
                        "puff": {"soft": 0.1, "softLimit": 0.5, "hard": 0.4},
                        "sip": {"soft": 0.2, "softLimit": 0.4, "hard": 0.3},
                        "release": 0.05,
                    }
                }
            ),
            [
                ("response.settings.thresholds.puff.hard", "must be at least softLimit (0.5)"),
                ("response.settings.thresholds.sip.hard", "must be at least softLimit (0.4)"),
            ],
        ),
        (
            PRESSURE,
            {},
            response(settings={"thresholds": {**THRESHOLDS, "release": 0.2}}),
            [("response.settings.thresholds.release", "must be at most the soft thresholds (0.1)")],
        ),
        (
            PRESSURE,
            {},
            response(
                settings={
                    "thresholds": {
                        **THRESHOLDS,
                        "sip": {"soft": "0.1", "softLimit": 0.4, "hard": 2},
                    },
                    "axis": 1.0,
                    "invert": "yes",
                }
            ),
            [
                ("response.settings.axis", "Input should be a valid integer"),
                ("response.settings.invert", "Input should be a valid boolean"),
                ("response.settings.thresholds.sip.soft", "Input should be a valid number"),
                (
                    "response.settings.thresholds.sip.hard",
                    "Input should be less than or equal to 1",
                ),
            ],
        ),
        (
            PRESSURE,
            {},
            response(settings={"thresholds": {"puff": {"soft": 0.1}, "release": 0.05}}),
            [
                ("response.settings.thresholds.puff.softLimit", "is missing"),
                ("response.settings.thresholds.puff.hard", "is missing"),
                ("response.settings.thresholds.sip", "is missing"),
            ],
        ),
        (
            PRESSURE,
            {},
            response(
                settings={"thresholds": {**THRESHOLDS, "puff": {**THRESHOLDS["puff"], "x": 1}}}
            ),
            [("response.settings.thresholds.puff.x", "unknown key")],
        ),
        (
            PRESSURE,
            {},
            response(settings={"axis": 1}),
            [("response.settings.thresholds", "is missing")],
        ),
        (
            PRESSURE,
            {},
            response(settings={"thresholds": THRESHOLDS, "axis": 4}),
            [("response.settings.axis", "the gamepad has 4 axes")],
        ),
        (
            PRESSURE,
            {},
            response(settings={"thresholds": THRESHOLDS, "deadZone": 0.2}),
            [
                (
                    "response.settings.deadZone",
                    "is not an adjustable setting of a gamepad-pressure (thresholds, axis, invert)",
                )
            ],
        ),
        (
            PRESSURE,
            {"adjustable": False},
            response(settings={"thresholds": THRESHOLDS}),
            [
                (
                    "response.settings.thresholds",
                    "cannot be adjusted in this check (adjustable is false)",
                )
            ],
        ),
        (
            JOYSTICK,
            {},
            response(settings={"deadZone": 1.0, "axes": [2, 3]}),
            [
                (
                    "response.settings.axes",
                    "is not an adjustable setting of a gamepad-joystick (deadZone)",
                ),
                ("response.settings.deadZone", "Input should be less than 1"),
            ],
        ),
        (JOYSTICK, {}, response(settings={}), [("response.settings.deadZone", "is missing")]),
        (
            JOYSTICK,
            {},
            response(settings={"deadZone": "0.2"}),
            [("response.settings.deadZone", "Input should be a valid number")],
        ),
        (
            {"device": "keys"},
            {},
            response(settings={"keys": {"x": "soft_puff"}}),
            [("response.settings.keys", "a keys has no adjustable settings")],
        ),
        (
            PRESSURE,
            {},
            response(settings=[]),
            [("response.settings", "Input should be a valid dictionary")],
        ),
    ],
)
def test_bad_responses_are_refused_at_their_json_paths(
    device: dict[str, Any],
    extra: dict[str, Any],
    answer: Any,
    expected: list[tuple[str, str]],
) -> None:
    assert check(device, **extra).validate_response(answer) == expected


def test_settings_are_checked_even_when_the_rest_of_the_response_is_wrong() -> None:
    answer = response(samples="many", settings={"thresholds": {**THRESHOLDS, "release": 0.5}})
    assert check(PRESSURE).validate_response(answer) == [
        ("response.samples", "Input should be a valid integer"),
        ("response.settings.thresholds.release", "must be at most the soft thresholds (0.1)"),
    ]
