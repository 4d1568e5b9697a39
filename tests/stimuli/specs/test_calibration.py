"""``interface-calibration``: training, refresher, proficiency, the true mapping it serves, the
device it is answered with, and the response with every attempt (Sec. 4.4.2). The older
checks of prompts and trials are in ``test_shared_control_specs``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError

from server.core.experiment_file import load_experiment
from stimuli.interfaces.devices import default_mapping
from stimuli.interfaces.modes import ModeSwitching
from stimuli.specs.input_device import GamepadPressure, KeyboardDevice, SwitchButtons
from stimuli.types.interface_calibration.spec import MAX_SAMPLES, InterfaceCalibrationSpec

REPO = Path(__file__).resolve().parents[3]
SNP_TRUTH = {
    "move_pos": "soft_puff",
    "move_neg": "soft_sip",
    "mode_next": "hard_puff",
    "mode_prev": "hard_sip",
}


def spec(**overrides: Any) -> InterfaceCalibrationSpec:
    return InterfaceCalibrationSpec.model_validate(
        {"stimulusType": "interface-calibration", "protocol": "internal-model", **overrides}
    )


def errors(**overrides: Any) -> list[tuple[tuple[Any, ...], str]]:
    with pytest.raises(ValidationError) as caught:
        spec(**overrides)
    return [(tuple(e["loc"]), str(e["msg"])) for e in caught.value.errors()]


def served(calibration: InterfaceCalibrationSpec) -> dict[str, Any]:
    return calibration.model_dump(mode="json", exclude_none=True)


# -- the spec ------------------------------------------------------------------------------------


def test_defaults_one_pass_of_training_a_refresher_and_no_criterion() -> None:
    calibration = spec()
    assert calibration.modeSwitching == "bidirectional-cyclic"
    assert calibration.trainingPrompts == 4  # one pass over the four prompts
    assert calibration.refresher is True
    assert calibration.proficiency is None and calibration.max_attempts() == 1
    assert calibration.input is None
    assert calibration.truth == SNP_TRUTH
    narrowed = spec(prompts=["move_pos", "move_neg"])
    assert narrowed.trainingPrompts == 2
    assert spec(trainingPrompts=0).trainingPrompts == 0
    assert spec(trainingPrompts=9).trainingPrompts == 9
    assert spec(refresher=False).refresher is False
    proficient = spec(proficiency={"accuracy": 0.8, "maxAttempts": 3})
    assert proficient.max_attempts() == 3
    # What the client receives names everything, and validates again to the same spec.
    document = served(proficient)
    assert document["trainingPrompts"] == 4 and document["modeSwitching"] == "bidirectional-cyclic"
    assert document["proficiency"] == {"accuracy": 0.8, "maxAttempts": 3}
    assert document["truth"] == SNP_TRUTH
    assert served(InterfaceCalibrationSpec.model_validate(document)) == document


@pytest.mark.parametrize(
    ("device", "paradigm", "truth"),
    [
        ("sip-and-puff", None, SNP_TRUTH),
        ("sip-and-puff", "bidirectional-cyclic", SNP_TRUTH),
        (
            "sip-and-puff",
            "unidirectional-cyclic",
            {"move_pos": "soft_puff", "move_neg": "soft_sip", "mode_next": "hard_puff"},
        ),
        # Sec. 5.5: left and right move, back cycles the modes.
        ("head-array", None, {"move_pos": "left", "move_neg": "right", "mode_next": "back"}),
    ],
)
def test_truth_is_the_devices_f_under_the_paradigm(
    device: str, paradigm: str | None, truth: dict[str, str]
) -> None:
    calibration = spec(device=device, **({"modeSwitching": paradigm} if paradigm else {}))
    assert calibration.truth == truth
    used = calibration.modeSwitching
    assert used is not None
    assert calibration.truth == dict(default_mapping(device, ModeSwitching(3, used)).pairs)
    # The internal model prompts what f maps; the input distortion every phi of the device.
    assert calibration.prompts == list(truth)
    distortion = spec(protocol="input-distortion", device=device, modeSwitching=used)
    assert distortion.truth == truth
    assert distortion.prompts == distortion.choices


def test_truth_is_computed_not_authored() -> None:
    assert spec(truth={"move_pos": "hard_sip"}).truth == SNP_TRUTH


@pytest.mark.parametrize(
    ("overrides", "loc", "message"),
    [
        (
            {"device": "head-array", "modeSwitching": "bidirectional-cyclic"},
            ("modeSwitching",),
            "a head array has no switch for bidirectional-cyclic mode switching",
        ),
        (
            {"modeSwitching": "direct"},
            ("modeSwitching",),
            "a sip-and-puff has no actions for direct mode switching",
        ),
        ({"modeSwitching": "cyclic"}, ("modeSwitching",), "'direct', 'unidirectional-cyclic'"),
        ({"trainingPrompts": -1}, ("trainingPrompts",), "greater than or equal to 0"),
        ({"trainingPrompts": 101}, ("trainingPrompts",), "less than or equal to 100"),
        ({"refresher": "sometimes"}, ("refresher",), "valid boolean"),
        ({"proficiency": {"accuracy": 0, "maxAttempts": 2}}, ("proficiency", "accuracy"), "> 0"),
        ({"proficiency": {"accuracy": 1.1, "maxAttempts": 2}}, ("proficiency", "accuracy"), "<= 1"),
        ({"proficiency": {"accuracy": 0.8}}, ("proficiency", "maxAttempts"), "Field required"),
        (
            {"proficiency": {"accuracy": 0.8, "maxAttempts": 0}},
            ("proficiency", "maxAttempts"),
            "greater than or equal to 1",
        ),
        (
            {"proficiency": {"accuracy": 0.8, "maxAttempts": 2, "level": 1}},
            ("proficiency", "level"),
            "Extra inputs",
        ),
    ],
)
def test_bad_new_fields_are_refused_at_their_path(
    overrides: dict[str, Any], loc: tuple[Any, ...], message: str
) -> None:
    [(where, what)] = errors(**overrides)
    assert where == loc
    assert (
        message.replace("> 0", "greater than 0").replace("<= 1", "less than or equal to 1") in what
    )


# -- input ---------------------------------------------------------------------------------------


def test_input_defaults_name_the_exact_keys_buttons_and_thresholds() -> None:
    pressure = spec(protocol="input-distortion", input={"device": "gamepad-pressure"})
    assert isinstance(pressure.input, GamepadPressure)
    assert pressure.input.axis == 0 and pressure.input.invert is False
    thresholds = pressure.input.thresholds
    assert (thresholds.puff.soft, thresholds.puff.softLimit, thresholds.puff.hard) == (
        0.1,
        0.4,
        0.6,
    )
    assert thresholds.release == 0.05
    assert pressure.input.keys == pressure.keys  # the keyboard stand-ins, in both places
    assert pressure.keys[" "] == "hard_puff" and pressure.keys["n"] == "hard_sip"

    buttons = spec(device="head-array", input={"device": "buttons"})
    assert isinstance(buttons.input, SwitchButtons)
    assert buttons.input.map == {"button:0": "left", "button:1": "right", "button:2": "back"}
    # buttons/keys without an interface take the calibration's device.
    snp_buttons = spec(input={"device": "buttons"})
    assert isinstance(snp_buttons.input, SwitchButtons)
    assert snp_buttons.input.interface == "sip-and-puff"
    assert list(snp_buttons.input.map or {}) == [f"button:{k}" for k in range(4)]
    own = {"j": "left", "k": "right", "l": "back"}
    keys = spec(device="head-array", input={"device": "keys", "keys": own})
    assert isinstance(keys.input, KeyboardDevice) and keys.input.interface == "head-array"
    assert keys.keys == own
    # The served spec validates again to itself.
    document = served(pressure)
    assert served(InterfaceCalibrationSpec.model_validate(document)) == document


@pytest.mark.parametrize(
    ("overrides", "loc", "message"),
    [
        ({"input": {"device": "gamepad-joystick"}}, ("input", "device"), "not a joystick"),
        ({"input": {"device": "trackball"}}, ("input", "device"), "must be one of"),
        (
            {"device": "head-array", "input": {"device": "gamepad-pressure"}},
            ("input", "device"),
            "a gamepad-pressure here is a sip-and-puff; this calibration's device is a head-array",
        ),
        (
            {"input": {"device": "buttons", "interface": "head-array"}},
            ("input", "interface"),
            "this calibration's device is a sip-and-puff",
        ),
        (
            {"input": {"device": "keys", "keys": {"x": "soft_puff"}}},
            ("input", "keys"),
            "no key for soft_sip, hard_puff, hard_sip",
        ),
        (
            {"input": {"device": "buttons", "map": {"button:0": "soft_puff"}}},
            ("input", "map"),
            "no button for soft_sip, hard_puff, hard_sip",
        ),
        (
            {"input": {"device": "gamepad-pressure", "thresholds": {"sip": {"hard": 0.2}}}},
            ("input", "thresholds", "sip", "hard"),
            "must be at least softLimit",
        ),
        (
            {"keys": {"x": "soft_puff"}, "input": {"device": "gamepad-pressure"}},
            ("keys",),
            "with input, the keyboard stand-ins are input.keys",
        ),
    ],
)
def test_a_bad_input_is_refused_at_its_path(
    overrides: dict[str, Any], loc: tuple[Any, ...], message: str
) -> None:
    found = errors(**overrides)
    assert [where for where, _ in found] == [loc], found
    assert message in found[0][1]


def test_the_chapters_experiments_still_load() -> None:
    for slug in ("ch4-interface-aware", "ch6-turn-taking", "demo"):
        experiment = load_experiment(REPO / "experiments" / slug / "Experiment.json")
        for definition in experiment.trials.values():
            if isinstance(definition.spec, InterfaceCalibrationSpec):
                assert definition.spec.truth
                assert definition.spec.trainingPrompts == len(definition.spec.prompts)


# -- the response --------------------------------------------------------------------------------


def trial(prompt: str, response: str | None, rt_ms: float | None = 900.0) -> dict[str, Any]:
    return {"prompt": prompt, "response": response, "rt_ms": rt_ms}


#: Four of the sip-and-puff's prompts: three right, one timed out (accuracy 0.75).
THREE_RIGHT = [
    trial("move_pos", "soft_puff"),
    trial("move_neg", "soft_sip"),
    trial("mode_next", "hard_puff"),
    trial("mode_prev", None, 5000.0),
]
ALL_RIGHT = [trial(a, phi) for a, phi in SNP_TRUTH.items()]
#: One right of four: soft and hard swapped (accuracy 0.25).
ONE_RIGHT = [
    trial("move_pos", "hard_puff"),
    trial("move_neg", "soft_sip"),
    trial("mode_next", "soft_puff"),
    trial("mode_prev", "soft_sip"),
]


def test_accuracy_is_against_f_or_the_prompt() -> None:
    internal = spec()
    assert internal.accuracy(ALL_RIGHT) == 1.0
    assert internal.accuracy(THREE_RIGHT) == 0.75
    assert internal.accuracy(ONE_RIGHT) == 0.25
    assert internal.accuracy([]) == 0.0
    distortion = spec(protocol="input-distortion")
    produced = [trial("soft_puff", "soft_puff"), trial("hard_sip", "soft_sip"), trial("x", None)]
    assert distortion.accuracy(produced) == pytest.approx(1 / 3)


def test_the_old_shape_and_the_new_one_are_accepted() -> None:
    criterion = spec(blocks=1, proficiency={"accuracy": 0.7, "maxAttempts": 3})
    assert criterion.validate_response({"trials": THREE_RIGHT}) == []  # stored, older clients
    response = {
        "trials": THREE_RIGHT,
        "attempts": [
            {"trials": ONE_RIGHT, "accuracy": 0.25},
            {"trials": THREE_RIGHT, "accuracy": 0.75},
        ],
        "training": [
            *[{**t, "attempt": 0} for t in ONE_RIGHT],
            *[{**t, "attempt": 1} for t in ALL_RIGHT],
        ],
    }
    assert criterion.validate_response(response) == []
    # Without a criterion: one attempt, its accuracy stated all the same.
    plain = spec(blocks=1)
    assert (
        plain.validate_response(
            {"trials": ONE_RIGHT, "attempts": [{"trials": ONE_RIGHT, "accuracy": 0.25}]}
        )
        == []
    )
    # The last attempt below the criterion ends the trial once the attempts are used up.
    used_up = spec(blocks=1, proficiency={"accuracy": 0.9, "maxAttempts": 2})
    assert (
        used_up.validate_response(
            {
                "trials": THREE_RIGHT,
                "attempts": [
                    {"trials": ONE_RIGHT, "accuracy": 0.25},
                    {"trials": THREE_RIGHT, "accuracy": 0.75},
                ],
            }
        )
        == []
    )
    summary = used_up.proficiency_summary(
        {"trials": THREE_RIGHT, "attempts": [{"trials": ONE_RIGHT}, {"trials": THREE_RIGHT}]}
    )
    assert summary == {
        "attempts": 2,
        "accuracy": [0.25, 0.75],
        "final_accuracy": 0.75,
        "passed": False,
        "training_trials": 0,
    }
    assert plain.proficiency_summary({"trials": ALL_RIGHT})["passed"] is None
    assert criterion.proficiency_summary(response)["passed"] is True
    assert criterion.proficiency_summary(response)["training_trials"] == 8


def test_stated_accuracy_must_be_the_recomputed_one() -> None:
    criterion = spec(blocks=1, proficiency={"accuracy": 0.7, "maxAttempts": 3})
    close = {"trials": THREE_RIGHT, "attempts": [{"trials": THREE_RIGHT, "accuracy": 0.7500004}]}
    assert criterion.validate_response(close) == []
    wrong = {"trials": THREE_RIGHT, "attempts": [{"trials": THREE_RIGHT, "accuracy": 1.0}]}
    assert criterion.validate_response(wrong) == [
        ("response.attempts[0].accuracy", "is 1; the attempt's trials give 0.75")
    ]
    for bad in (None, "0.75", True, 1.5, -0.1):
        response = {"trials": THREE_RIGHT, "attempts": [{"trials": THREE_RIGHT, "accuracy": bad}]}
        assert criterion.validate_response(response) == [
            ("response.attempts[0].accuracy", "must be a number in [0, 1]")
        ]


def test_attempts_rules_name_their_path() -> None:
    criterion = spec(blocks=1, proficiency={"accuracy": 0.7, "maxAttempts": 2})

    def check(attempts: Any, trials: list[Any] = THREE_RIGHT) -> list[tuple[str, str]]:
        return criterion.validate_response({"trials": trials, "attempts": attempts})

    good = [{"trials": ONE_RIGHT, "accuracy": 0.25}, {"trials": THREE_RIGHT, "accuracy": 0.75}]
    assert check(good) == []
    # More attempts than maxAttempts.
    three = [{"trials": ONE_RIGHT, "accuracy": 0.25}, *good]
    assert check(three) == [("response.attempts", "has 3 attempts; at most 2")]
    assert spec(blocks=1).validate_response(
        {
            "trials": ALL_RIGHT,
            "attempts": [
                {"trials": ALL_RIGHT, "accuracy": 1.0},
                {"trials": ALL_RIGHT, "accuracy": 1.0},
            ],
        }
    ) == [("response.attempts", "has 2 attempts; at most 1 without a proficiency criterion")]
    # An earlier attempt that passed would not have been repeated.
    assert check([{"trials": ALL_RIGHT, "accuracy": 1.0}, good[1]]) == [
        (
            "response.attempts[0].accuracy",
            "1 reaches the proficiency criterion 0.7, yet the attempt was repeated",
        )
    ]
    # A final attempt below the criterion with attempts left would have been repeated.
    assert check([good[0]], ONE_RIGHT) == [
        (
            "response.attempts[0].accuracy",
            "0.25 is below the proficiency criterion 0.7 with 1 of 2 attempts left: the "
            "participant repeats",
        )
    ]
    # response.trials is the final attempt's.
    assert check(good, ALL_RIGHT) == [
        ("response.trials", "must equal response.attempts[1].trials, the final attempt's")
    ]
    # Each attempt holds at most blocks x prompts trials, checked like response.trials.
    long = [{"trials": ONE_RIGHT * 2, "accuracy": 0.25}, good[1]]
    assert check(long) == [("response.attempts[0].trials", "has 8 trials; at most 4")]
    fly = [{"trials": [trial("fly", "soft_puff")], "accuracy": 0.0}, good[1]]
    assert check(fly) == [
        (
            "response.attempts[0].trials[0].prompt",
            "must be one of move_pos, move_neg, mode_next, mode_prev",
        )
    ]
    assert check([]) == [("response.attempts", "must be a non-empty list of attempts")]
    assert check({"trials": []}) == [("response.attempts", "must be a non-empty list of attempts")]
    assert check(["x", good[1]]) == [("response.attempts[0]", "must be an object")]
    assert check([{"accuracy": 0.0}, good[1]]) == [
        ("response.attempts[0].trials", "must be a list of prompted trials")
    ]


def test_trial_timing_and_samples_are_checked() -> None:
    plain = spec(blocks=1)
    assert plain.validate_response({"trials": [trial("move_pos", "soft_puff", None)]}) == []
    rt: Any
    for rt in (-1, "900", True, float("inf")):
        timed = {**trial("move_pos", "soft_puff"), "rt_ms": rt}
        assert plain.validate_response({"trials": [timed]}) == [
            ("response.trials[0].rt_ms", "must be null or a number of ms >= 0")
        ]
    sampled = {**trial("move_pos", "soft_puff"), "samples": [0.0, 0.2, 0.3]}
    assert plain.validate_response({"trials": [sampled]}) == [
        ("response.trials[0].samples", "only a trial answered through input carries samples")
    ]
    pressure = spec(blocks=1, protocol="input-distortion", input={"device": "gamepad-pressure"})
    produced = {**trial("soft_puff", "soft_puff"), "samples": [0.0, 0.2, -0.05]}
    assert pressure.validate_response({"trials": [produced]}) == []
    too_many = {**produced, "samples": [0.1] * (MAX_SAMPLES + 1)}
    for sampled in (too_many, {**produced, "samples": [0.1, "x"]}, {**produced, "samples": 0.1}):
        assert pressure.validate_response({"trials": [sampled]}) == [
            (
                "response.trials[0].samples",
                f"must be a list of at most {MAX_SAMPLES} finite numbers",
            )
        ]


def test_training_trials_are_checked_per_attempt() -> None:
    criterion = spec(blocks=1, proficiency={"accuracy": 0.7, "maxAttempts": 2}, trainingPrompts=2)
    attempts = [{"trials": ONE_RIGHT, "accuracy": 0.25}, {"trials": THREE_RIGHT, "accuracy": 0.75}]

    def check(training: Any) -> list[tuple[str, str]]:
        return criterion.validate_response(
            {"trials": THREE_RIGHT, "attempts": attempts, "training": training}
        )

    practice = [trial("move_pos", "soft_puff"), trial("mode_prev", None, 5000.0)]
    good = [*({**t, "attempt": 0} for t in practice), *({**t, "attempt": 1} for t in practice)]
    assert check(good) == []
    assert check([]) == []
    assert check({"x": 1}) == [("response.training", "must be a list of practice trials")]
    assert check([*good, good[0]]) == [
        ("response.training", "has 5 practice trials; at most 4 (2 per attempt)")
    ]
    three_first = [*([good[0]] * 3), good[2]]
    assert check(three_first) == [
        ("response.training", "attempt 0 has 3 practice trials; at most 2")
    ]
    assert check([{**good[0], "attempt": 2}]) == [
        ("response.training[0].attempt", "must be the index of an attempt, 0..1")
    ]
    assert check([{**good[0], "attempt": None}]) == [
        ("response.training[0].attempt", "must be the index of an attempt, 0..1")
    ]
    assert check([{**good[0], "prompt": "fly", "response": "left"}]) == [
        ("response.training[0].prompt", "must be one of move_pos, move_neg, mode_next, mode_prev"),
        (
            "response.training[0].response",
            "must be null (timeout) or one of soft_puff, soft_sip, hard_puff, hard_sip",
        ),
    ]
    # The old shape has one attempt, index 0; no training allowed with trainingPrompts 0.
    assert criterion.validate_response({"trials": THREE_RIGHT, "training": good[:2]}) == []
    untrained = spec(blocks=1, trainingPrompts=0)
    assert untrained.validate_response({"trials": THREE_RIGHT, "training": good[:1]}) == [
        ("response.training", "has 1 practice trials; at most 0 (0 per attempt)")
    ]


def test_the_chapter_4_replica_calibrates_through_the_device_to_proficiency() -> None:
    # Sec. 4.4.2.1: the internal-model test is repeated until the participant is proficient;
    # both tests are answered with the sip-and-puff (or its keyboard stand-ins).
    document = json.loads(
        (REPO / "experiments" / "ch4-interface-aware" / "Experiment.json").read_text()
    )
    authored = [
        t for t in document["preExperiment"] if t["stimulusType"] == "interface-calibration"
    ]
    assert [t["protocol"] for t in authored] == ["internal-model", "input-distortion"]
    for raw in authored:
        calibration = InterfaceCalibrationSpec.model_validate(raw)
        assert calibration.truth == SNP_TRUTH and calibration.refresher is True
        assert calibration.input is not None and calibration.input.device == "gamepad-pressure"
        assert calibration.keys == calibration.input.keys  # the stand-ins answer too
    internal, distortion = (InterfaceCalibrationSpec.model_validate(raw) for raw in authored)
    assert internal.proficiency is not None
    assert (internal.proficiency.accuracy, internal.proficiency.maxAttempts) == (0.8, 3)
    assert distortion.proficiency is None  # the distortion is what it is: no repeating
