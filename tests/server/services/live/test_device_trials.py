"""Live trials driven through an assistive ``input`` device over the real websocket: a point
robot by a sip-and-puff's pressure signal, the 6-DoF arm by a 2-axis joystick and a mode
button, chapter 4's corrective layer fed by pressure; the steps table records the raw
samples, the classified actions and the modes."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from server.services.live.protocol import Input
from stimuli.specs.arm6 import Arm6DofSpec
from stimuli.specs.input_device import MAX_AXES, MAX_BUTTONS
from stimuli.worlds.arm_6dof import Arm6Dof
from tests.server.services.live.live_fixtures import (
    LiveClient,
    stored_steps,
    wait_for_steps,
    write_experiment,
)
from tests.support import Participant, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

SOFT = 0.25  # the middle of the default soft band [0.1, 0.4)
#: One hard breath on the pressure axis: rise, hold above hard (0.6), release below 0.05.
BREATH = (0.3, 0.8, 0.8, 0.8, 0.3, 0.0)


class DeviceClient(LiveClient):
    """A participant whose browser sends gamepad samples, as the Gamepad API reports them."""

    def sample(self, axes: list[float] | None = None, buttons: list[bool] | None = None) -> None:
        self.seq += 1
        message: dict[str, Any] = {"type": "input", "seq": self.seq, "t": time.monotonic() * 1000}
        if axes is not None:
            message["axes"] = axes
        if buttons is not None:
            message["buttons"] = buttons
        self.send(message)


def _experiment(folder: Path, trials: list[dict[str, Any]]) -> Path:
    return write_experiment(folder, "devices", trials)


def _drive(client: DeviceClient, step: Callable[[dict[str, Any]], bool], timeout: float) -> None:
    """Call ``step`` on each newest snapshot until the trial is done (or ``step`` says stop)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and not client.done():
        if not step(client.last["snapshot"]):
            return
    assert client.done(), f"not done after {timeout} s: {client.last}"


def test_the_protocol_carries_every_index_the_spec_allows() -> None:
    limits = {name: field.metadata for name, field in Input.model_fields.items()}
    assert any(getattr(m, "max_length", None) == MAX_AXES for m in limits["axes"])
    assert any(getattr(m, "max_length", None) == MAX_BUTTONS for m in limits["buttons"])


def test_an_experiment_file_names_the_json_path_of_a_misfit_device() -> None:
    trial = {
        "stimulusType": "robot-arm-6dof",
        "interface": "joystick-2axis",
        "goals": [{"position": [0.4, 0.1, 0.2]}],
        "input": {"device": "gamepad-joystick", "modeButtons": {"mode:0": 0, "mode:4": 1}},
    }
    with pytest.raises(ExperimentFileError) as caught:
        parse_experiment({"blocks": [{"trials": [trial]}]}, "devices.json")
    assert caught.value.problems == [
        (
            'blocks[0].trials[0].input.modeButtons["mode:4"]',
            "direct switching offers mode:0, mode:1, mode:2, mode:3, not 'mode:4'",
        ),
        ("blocks[0].trials[0].input.modeButtons", "no button for mode:1, mode:2, mode:3"),
    ]


def test_a_point_robot_driven_by_a_sip_and_puff_pressure_signal_reaches_the_goal(
    tmp_path: Path, database_url: str
) -> None:
    trial = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.3, "theta": 0.0},
        "goals": [{"x": 0.4, "y": 0.5, "theta": 0.0, "name": "mug"}],
        "positionThreshold": 0.03,
        "maxLinearSpeed": 0.2,
        "timeLimit": 30,
        "input": {"device": "gamepad-pressure", "axis": 1},
    }
    path = _experiment(tmp_path, [trial])
    breaths = 0
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "devices", {"PROLIFIC_PID": "dev-snp"})
        p.start()
        client = DeviceClient(server.url, p, 0)
        welcome = client.hello()
        assert welcome["control"]["keys"]["ArrowUp"] == "soft puff"  # the stand-in keys
        client.last = {"type": "snapshot", "snapshot": welcome["snapshot"]}

        def step(snapshot: dict[str, Any]) -> bool:
            nonlocal breaths
            pose, mode = snapshot["pose"], snapshot["mode"]
            error = {0: 0.4 - pose["x"], 1: 0.5 - pose["y"]}.get(mode, 0.0)
            if abs(error) > 0.008:
                client.sample(axes=[0.0, math.copysign(SOFT, error)])  # soft puff or sip
                client.pump(0.02)
                return True
            for pressure in BREATH:  # a hard puff: modeNext
                client.sample(axes=[0.0, pressure])
                client.pump(0.03)
            breaths += 1
            deadline = time.monotonic() + 2
            while client.last["snapshot"]["mode"] == mode and time.monotonic() < deadline:
                client.sample(axes=[0.0, 0.0])
                client.pump(0.05)
            return True

        _drive(client, step, 20.0)
        assert client.last["success"] is True, client.last
        assert client.last["summary"]["mode_switches"] == breaths == 1

        steps = stored_steps(server.url, "devices", p.session_id)
        inputs = [s["input"] for s in steps]
        assert all("axes" in i and "measured" in i for i in inputs[1:])
        hard = [i for i in inputs if i.get("classified") == "hard_puff"]
        assert len(hard) >= 3  # the breath held above the hard threshold for several ticks
        assert [i["measured"] for i in inputs].count("hard_puff") == 1  # one breath, one action
        assert {i["measured"] for i in inputs} == {"none", "soft_puff", "hard_puff"}
        switches = [e for s in steps for e in s["events"] if e["kind"] == "mode_switch"]
        assert [(e["action"], e["from"], e["to"]) for e in switches] == [("mode_next", 0, 1)]
        assert (steps[0]["mode"], steps[-1]["mode"]) == ("0", "1")
        puffs = [s for s in steps if s["input"]["measured"] == "soft_puff"]
        assert all(s["command"]["velocity"][int(s["mode"])] == 1.0 for s in puffs)


def _arm_trial() -> dict[str, Any]:
    home_position, home_orientation = Arm6Dof(
        Arm6DofSpec.model_validate({"goals": [{"position": [0.4, 0.1, 0.2]}]})
    ).hand_pose()
    goal = [0.40, 0.08, 0.33]
    assert math.dist(goal, home_position) > 0.09  # a reach in x, y and z
    return {
        "stimulusType": "robot-arm-6dof",
        "interface": "joystick-2axis",  # Fig. 5.5: {v_x, v_y}, {v_x, v_z}, ...; direct
        "goals": [{"name": "cup", "position": goal, "orientation": list(home_orientation)}],
        "timeLimit": 30,
        "input": {"device": "gamepad-joystick"},
    }


def test_an_arm_driven_by_a_two_axis_joystick_and_a_mode_button_reaches_the_goal(
    tmp_path: Path, database_url: str
) -> None:
    trial = _arm_trial()
    goal = trial["goals"][0]["position"]
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "devices", {"PROLIFIC_PID": "dev-joy"})
        p.start()
        client = DeviceClient(server.url, p, 0)
        welcome = client.hello()
        assert welcome["snapshot"]["mode_axes"] == ["x", "y"]
        client.last = {"type": "snapshot", "snapshot": welcome["snapshot"]}

        def step(snapshot: dict[str, Any]) -> bool:
            hand = snapshot["hand"]["position"]
            errors = dict(zip("xyz", (g - h for g, h in zip(goal, hand, strict=True)), strict=True))
            axes = snapshot["mode_axes"]
            wanted = [errors[a] / 0.04 for a in axes]
            norm = math.hypot(*wanted)
            if max(abs(errors[a]) for a in axes) > 0.004:
                # A proportional push, at least past the dead zone, at most full deflection;
                # the Gamepad API's y axis reads a forward push as negative.
                scale = min(1.0, max(norm, 0.4)) / norm
                stick = [wanted[0] * scale, -wanted[1] * scale if len(wanted) > 1 else 0.0]
                client.sample(axes=stick, buttons=[False, False])
                client.pump(0.03)
            elif snapshot["mode"] == 0:
                client.sample(axes=[0.0, 0.0], buttons=[False, True])  # mode 2 of Fig. 5.5
                client.pump(0.05)
                client.sample(axes=[0.0, 0.0], buttons=[False, False])
                client.pump(0.05)
            else:
                client.sample(axes=[0.0, 0.0], buttons=[False, False])
                client.pump(0.05)
            return True

        _drive(client, step, 20.0)
        assert client.last["success"] is True, client.last
        assert client.last["summary"]["mode_switches"] == 1

        steps = stored_steps(server.url, "devices", p.session_id)
        switches = [e for s in steps for e in s["events"] if e["kind"] == "mode_switch"]
        assert [(e["action"], e["from"], e["to"]) for e in switches] == [("mode:1", 0, 1)]
        assert [s["input"]["measured"] for s in steps].count("button:1") == 1
        assert {s["mode"] for s in steps} == {"0", "1"}
        moving = [s for s in steps if any(s["input"]["deflection"])]
        assert moving and all("axes" in s["input"] for s in moving)
        for s in moving:
            raw, deflection, velocity = (
                s["input"]["axes"],
                s["input"]["deflection"],
                s["command"]["velocity"],
            )
            assert math.hypot(*raw[:2]) > 0.15  # outside the dead zone
            # The radial dead zone keeps the direction; the y axis is inverted.
            assert deflection[0] * -raw[1] == pytest.approx(deflection[1] * raw[0], abs=1e-3)
            if s["mode"] == "0":  # {v_x, v_y}: axis 0 -> x, axis 1 (inverted) -> y
                assert velocity[:2] == pytest.approx(deflection, abs=1e-3)
                assert velocity[2:] == [0.0] * 4
            else:  # {v_x, v_z}
                assert (velocity[0], velocity[2]) == pytest.approx(tuple(deflection), abs=1e-3)
                assert velocity[1] == 0.0


def test_stale_device_input_stops_the_robot(tmp_path: Path, database_url: str) -> None:
    trial = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
        "goals": [{"x": 0.9, "y": 0.9, "theta": 0.0}],
        "modes": [["x", "y"], ["theta"]],
        "input": {"device": "gamepad-joystick"},
    }
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "devices", {"PROLIFIC_PID": "dev-stale"})
        p.start()
        client = DeviceClient(server.url, p, 0)
        client.hello()
        client.sample(axes=[1.0, 0.0])  # one message, then silence
        moved = client.pump(0.5)["snapshot"]["pose"]["x"]
        assert moved > 0.2
        assert client.pump(0.4)["snapshot"]["pose"]["x"] == moved
        client.close()
        steps = wait_for_steps(server.url, "devices", p.session_id, client.tick)
        stale = [s for s in steps if s["input"]["stale"]]
        assert stale and all(s["command"]["velocity"] == [0.0, 0.0, 0.0] for s in stale)
        assert all(s["input"]["deflection"] == [0.0, 0.0] for s in stale)
        assert all(s["input"]["axes"] == [1.0, 0.0] for s in steps)  # the raw sample, logged


def test_corrective_assistance_is_fed_by_the_sip_and_puff_pressure(
    tmp_path: Path, database_url: str
) -> None:
    trial = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.6, "theta": 0.0},
        "goals": [
            {"x": 0.6, "y": 0.62, "theta": 0.0, "name": "mug"},
            {"x": 0.6, "y": 0.2, "theta": 0.0, "name": "box"},
        ],
        "targetGoal": 0,
        "positionThreshold": 0.03,
        "maxLinearSpeed": 0.3,
        "timeLimit": 30,
        "input": {"device": "gamepad-pressure", "keys": {"j": "soft_puff"}},
        "sharedControl": {
            "interface": {
                "device": "sip-and-puff",
                "assistance": "corrective",
                "internalModel": {"wUniform": 0.05},
                "distortionModel": {"wUniform": 0.6},
                "policyRationality": 0.95,
            },
            "arbitration": {"type": "none"},
        },
    }
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "devices", {"PROLIFIC_PID": "dev-corr"})
        p.start()
        client = DeviceClient(server.url, p, 0)
        welcome = client.hello()
        assert welcome["control"]["keys"] == {"j": "soft puff"}  # the device's, remapped
        assert welcome["assistance"]["interface"]["assistance"] == "corrective"
        # The mug is 0.4 m to +x; a soft sip is moveNeg, away from it, unless corrected.
        end = time.monotonic() + 5
        while time.monotonic() < end and not client.done():
            client.sample(axes=[-SOFT])
            client.pump(0.04)
        assert client.done() and client.last["success"] is True, client.last
        assert client.last["summary"]["goal_name"] == "mug"

        steps = stored_steps(server.url, "devices", p.session_id)
        sipped = [s for s in steps if s["input"]["measured"] == "soft_sip"]
        assert len(sipped) > 60  # over a second of sipping at 60 Hz
        for s in sipped:
            layer = s["assistance"]["interface"]
            assert s["input"]["classified"] == "soft_sip" and s["input"]["axes"] == [-SOFT]
            assert layer["phi_m"] == "soft_sip" and layer["reason"] == "corrected"
            assert layer["phi_out"] == "soft_puff" and s["command"]["velocity"][0] > 0.0
