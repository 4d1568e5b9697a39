"""``remotehri simulate`` through assistive devices: bots act through a sip-and-puff's pressure
signal, a gamepad joystick, head-array buttons and remapped keys, with the delta-plus-uniform
distortion of Sec. 4.3.1, after a calibration whose fit the assistance then uses."""

from __future__ import annotations

import json
import random
from pathlib import Path
from typing import Any

import pytest

from server.core.db import Database
from server.device_bots import DeviceBot
from server.services.export import step_rows, trial_rows
from server.simulate import BotBehaviour, SimulationError, simulate
from stimuli.specs.arm6 import Arm6DofSpec
from stimuli.specs.point_robot import PointRobotModesSpec
from stimuli.types.bots import distorted
from stimuli.types.interface_calibration.bot import plausible_prompted_trials
from stimuli.worlds.arm_6dof import Arm6Dof
from tests.support import sqlite_url

SLUG = "devices-sim"


def _point_robot(**extra: Any) -> dict[str, Any]:
    return {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.3, "y": 0.4, "theta": 0.0},
        "goals": [{"x": 0.5, "y": 0.6, "theta": 0.0, "name": "mug"}],
        "targetGoal": 0,
        "positionThreshold": 0.03,
        "maxLinearSpeed": 0.2,
        "timeLimit": 60,
        **extra,
    }


def _arm() -> dict[str, Any]:
    spec = Arm6DofSpec.model_validate({"goals": [{"position": [0.4, 0.1, 0.2]}]})
    _, orientation = Arm6Dof(spec).hand_pose()
    return {
        "stimulusType": "robot-arm-6dof",
        "interface": "joystick-2axis",
        "goals": [
            {"name": "cup", "position": [0.40, 0.06, 0.34], "orientation": list(orientation)}
        ],
        "timeLimit": 60,
        "input": {"device": "gamepad-joystick"},
    }


TRIALS: list[dict[str, Any]] = [
    {"stimulusType": "interface-calibration", "protocol": "input-distortion", "blocks": 3},
    _point_robot(
        input={"device": "gamepad-pressure", "axis": 1},
        sharedControl={
            "interface": {
                "device": "sip-and-puff",
                "assistance": "corrective",
                "distortionModel": {"calibration": "input-distortion"},
            },
            "arbitration": {"type": "none"},
        },
    ),
    _arm(),
    _point_robot(modeSwitching="unidirectional-cyclic", input={"device": "buttons"}),
    _point_robot(
        input={"device": "keys", "keys": {"i": "soft_puff", "k": "soft_sip", "l": "hard_puff"}},
        modeSwitching="unidirectional-cyclic",
    ),
]


def _experiment(folder: Path) -> Path:
    path = folder / f"{SLUG}.json"
    document = {"experimentName": "Devices", "slug": SLUG, "blocks": [{"trials": TRIALS}]}
    path.write_text(json.dumps(document))
    return path


def test_bots_drive_every_device_with_distortion_and_lose_nothing(tmp_path: Path) -> None:
    database_url = sqlite_url(tmp_path, "devices")
    report = simulate(
        _experiment(tmp_path),
        participants=2,
        concurrency=2,
        database=database_url,
        seed=5,
        behaviour=BotBehaviour(distortion=0.1),
    )
    assert report.problems == [], report.problems
    assert report.verification is not None and report.verification.ok, report.verification
    assert report.completed == 2 and sum(bot.live_trials for bot in report.bots) == 8

    database = Database(database_url)
    try:
        with database.reader() as db:
            steps = list(step_rows(db, SLUG))
            results = {(r["session_id"], r["trial_index"]): r for r in trial_rows(db, SLUG)}
    finally:
        database.dispose()
    by_trial: dict[int, list[dict[str, Any]]] = {}
    for step in steps:
        by_trial.setdefault(int(step["trial_index"]), []).append(step)
    assert sorted(by_trial) == [1, 2, 3, 4]

    pressure = [s["input"] for s in by_trial[1] if "classified" in s["input"]]
    assert {"soft_puff", "hard_puff"} <= {i["measured"] for i in pressure}
    assert all(len(i["axes"]) == 2 for i in pressure)  # the pressure on gamepad axis 1
    layers = [s["assistance"]["interface"] for s in by_trial[1]]
    assert any(t["phi_m"] != "none" for t in layers)
    joystick = [s["input"] for s in by_trial[2]]
    assert any(any(i.get("deflection", [])) for i in joystick)
    assert any(i.get("measured", "none").startswith("button:") for i in joystick)
    assert any(s["input"].get("measured") == "back" for s in by_trial[3])
    assert any(s["input"].get("measured") == "hard_puff" for s in by_trial[4])

    for (_, index), result in results.items():
        if index == 0:
            answers = [t["response"] for t in result["response"]["trials"]]
            prompts = [t["prompt"] for t in result["response"]["trials"]]
            # Mostly the prompted action itself: 1 - W + W / 4 of the time.
            assert sum(a == p for a, p in zip(answers, prompts, strict=True)) >= len(prompts) // 2
        if index == 1:
            fitted = result["response"]["assistance"]["interface"]["fitted"]
            assert fitted == {"internal": False, "distortion": True}


def _served(trial: dict[str, Any]) -> dict[str, Any]:
    model = PointRobotModesSpec if trial["stimulusType"] == "point-robot-modes" else Arm6DofSpec
    served: dict[str, Any] = model.model_validate(trial).model_dump(mode="json", exclude_none=True)
    return served


def _scene(trial: dict[str, Any]) -> dict[str, Any]:
    spec = _served(trial)
    modes = spec.get("modes") or [["x"], ["y"], ["theta"]]
    return {
        "modes": [{"axes": m["axes"] if isinstance(m, dict) else m} for m in modes],
        "mode_switching": spec.get("modeSwitching", "bidirectional-cyclic"),
    }


def test_a_pressure_bot_breathes_once_per_mode_switch() -> None:
    trial = _point_robot(input={"device": "gamepad-pressure", "axis": 2, "invert": True})
    bot = DeviceBot(_served(trial)["input"], _scene(trial), random.Random(0))
    (soft,) = bot.frames(["+x"], [], {"mode": 0})
    assert soft.axes == (0.0, 0.0, -0.25) and soft.hold_s is None  # inverted axis
    breath = bot.frames([], ["mode_next"], {"mode": 0})
    assert [f.axes[2] for f in breath if f.axes] == [-0.25, -0.8, -0.25, 0.0]
    assert [f.hold_s for f in breath] == [0.02, 0.12, 0.02, 0.06]
    assert bot.frames(["-y"], [], {"mode": 1})[0].axes == (0.0, 0.0, 0.25)  # a soft sip
    assert bot.frames(["+y"], [], {"mode": 0})[0].axes == (0.0, 0.0, 0.0)  # not this mode


def test_a_joystick_bot_presses_the_button_of_the_next_mode() -> None:
    arm = _arm()
    scene = {
        "modes": [{"axes": m} for m in (["x", "y"], ["x", "z"], ["yaw", "pitch"], ["roll"])],
        "mode_switching": "direct",
    }
    bot = DeviceBot(_served(arm)["input"], scene, random.Random(0))
    (push,) = bot.frames(["+x", "+y"], [], {"mode": 0})
    assert push.axes == (0.9, -0.9) and push.buttons == (False,) * 4  # y inverted
    press, release = bot.frames([], ["mode_next"], {"mode": 3})
    assert press.buttons == (True, False, False, False)  # mode:0, the next after the last
    assert release.buttons == (False,) * 4


def test_switch_and_key_bots_hold_for_motion_and_press_for_switches() -> None:
    head = _point_robot(modeSwitching="unidirectional-cyclic", input={"device": "buttons"})
    bot = DeviceBot(_served(head)["input"], _scene(head), random.Random(0))
    assert bot.frames(["-x"], [], {"mode": 0})[0].buttons == (False, True, False)
    back, rest = bot.frames([], ["mode_next"], {"mode": 0})
    assert back.buttons == (False, False, True) and rest.buttons == (False,) * 3
    keys = _point_robot(
        input={
            "device": "keys",
            "keys": {"i": "soft_puff", "k": "soft_sip", "l": "hard_puff", "j": "hard_sip"},
        }
    )
    typist = DeviceBot(_served(keys)["input"], _scene(keys), random.Random(0))
    assert typist.frames(["+y"], [], {"mode": 1})[0].keys == ("i",)
    switch, rest = typist.frames([], ["mode_prev"], {"mode": 1})
    assert switch.pressed == ("j",) and rest.keys == rest.pressed == ()


def test_distortion_replaces_a_share_w_of_the_actions_uniformly() -> None:
    rng = random.Random(1)
    phis = ["soft_puff", "soft_sip", "hard_puff", "hard_sip"]
    draws = [distorted("soft_puff", phis, 0.2, rng) for _ in range(20_000)]
    for phi in phis[1:]:  # each other action W / 4 of the time
        assert draws.count(phi) / len(draws) == pytest.approx(0.05, abs=0.01)
    assert draws.count("soft_puff") / len(draws) == pytest.approx(0.85, abs=0.01)
    assert {distorted("soft_puff", phis, 0.0, rng) for _ in range(100)} == {"soft_puff"}
    spec = {"protocol": "input-distortion", "prompts": phis, "choices": phis, "blocks": 50}
    answers = plausible_prompted_trials(spec, random.Random(2), distortion=0.0)
    assert all(t["response"] == t["prompt"] for t in answers)
    internal = {
        "protocol": "internal-model",
        "device": "head-array",
        "prompts": ["move_pos", "move_neg", "mode_next"],
        "choices": ["left", "right", "back"],
    }
    assert {t["prompt"]: t["response"] for t in plausible_prompted_trials(internal, rng, 0.0)} == {
        "move_pos": "left",
        "move_neg": "right",
        "mode_next": "back",
    }


def test_a_distortion_outside_zero_to_one_is_refused(tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match="distortion must be between 0 and 1"):
        simulate(
            _experiment(tmp_path),
            participants=1,
            database=sqlite_url(tmp_path, "x"),
            behaviour=BotBehaviour(distortion=1.5),
        )


def test_a_device_bot_whose_held_input_moves_nothing_switches_mode(tmp_path: Path) -> None:
    # ch4's filtered assistance with the heading 0.197 rad off the goal's, inside its 0.2 rad
    # threshold but outside the bot's 0.4 x threshold: Algorithm 2 takes the bot's soft sip
    # for a mis-executed hard puff (the heading is done) and filters it, every time. A key bot
    # then tries another mode after STUCK_S; a device bot held its breath to the time limit.
    trial = _point_robot(
        start={"x": 0.5075, "y": 0.85, "theta": 0.197},
        goals=[{"x": 0.85, "y": 0.85, "theta": 0.0, "name": "goal"}],
        initialMode=2,
        positionThreshold=0.04,
        angleThreshold=0.2,
        maxLinearSpeed=0.15,
        timeLimit=20,
        input={"device": "gamepad-pressure"},
        sharedControl={
            "interface": {
                "device": "sip-and-puff",
                "assistance": "filtered",
                # About what ch4's calibration fits from a bot's few prompted trials.
                "internalModel": {"wUniform": 0.3},
                "distortionModel": {"wUniform": 0.3},
            },
            "arbitration": {"type": "none"},
        },
    )
    path = tmp_path / f"{SLUG}.json"
    path.write_text(json.dumps({"slug": SLUG, "blocks": [{"trials": [trial]}]}))
    database_url = sqlite_url(tmp_path, "stuck")
    report = simulate(path, participants=1, concurrency=1, database=database_url, seed=2)
    assert report.problems == [], report.problems
    database = Database(database_url)
    try:
        with database.reader() as db:
            (result,) = trial_rows(db, SLUG)
    finally:
        database.dispose()
    assert result["response"]["success"], result["response"]
    assert result["response"]["time_s"] < 10.0
