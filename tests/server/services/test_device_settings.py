"""A device check's settings carry over to the session's later live trials of the same device:
the spec served to the participant and the server's reader of the device (the steps table)
use the same numbers; ``useDeviceCheck: false`` keeps a trial's own, a check of another device
or one that detected no gamepad changes nothing."""

from __future__ import annotations

import copy
import json
import time
from pathlib import Path
from typing import Any

import pytest

from tests.server.services.live.live_fixtures import write_experiment
from tests.server.services.live.test_device_trials import DeviceClient
from tests.support import Participant, csv_rows, exported_files, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

DEFAULT_THRESHOLDS: dict[str, Any] = {
    "puff": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
    "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
    "release": 0.05,
}
#: What the participant sets in the second check: a weak puff of 0.45 is now a hard puff.
ADJUSTED: dict[str, Any] = {
    **DEFAULT_THRESHOLDS,
    "puff": {"soft": 0.1, "softLimit": 0.3, "hard": 0.4},
}
PRESSURE = 0.45  # soft (hysteresis band from neutral) by default, hard after the check
GAMEPAD = {"id": "Test pad (STANDARD GAMEPAD)", "mapping": "standard", "axes": 4, "buttons": 17}


def _check(device: str, **extra: Any) -> dict[str, Any]:
    return {"stimulusType": "device-check", "input": {"device": device}, **extra}


def _point_robot(device: dict[str, Any]) -> dict[str, Any]:
    return {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
        "goals": [{"x": 0.9, "y": 0.9, "theta": 0.0, "name": "far"}],
        "maxLinearSpeed": 0.1,
        "timeLimit": 1.5,
        "input": device,
    }


def _result(settings: dict[str, Any], detected: bool = True) -> dict[str, Any]:
    return {
        "detected": detected,
        "gamepad": dict(GAMEPAD) if detected else None,
        "settings": settings,
        "restOffset": [0.0, 0.01, 0.0, -0.02] if detected else [],
        "samples": 250 if detected else 0,
    }


def _steps(base_url: str, slug: str, trial_index: int) -> list[dict[str, Any]]:
    rows = csv_rows(exported_files(base_url, slug)["steps.csv"])
    out: list[dict[str, Any]] = []
    for row in rows:
        if int(row["trial_index"]) == trial_index:
            step: dict[str, Any] = dict(row)
            for column in ("input", "events"):
                step[column] = json.loads(row[column]) if row[column] else None
            out.append(step)
    assert out, f"no steps of trial {trial_index}"
    return out


def _breathe(base_url: str, p: Participant, trial_index: int, axes: list[float]) -> None:
    """Hold ``axes`` on the gamepad for half a second, then rest until the time limit."""
    client = DeviceClient(base_url, p, trial_index)
    welcome = client.hello()
    assert welcome["type"] == "welcome", welcome
    client.last = {"type": "snapshot", "snapshot": welcome["snapshot"]}
    end = time.monotonic() + 0.5
    while time.monotonic() < end:
        client.sample(axes=axes)
        client.pump(0.03)
    deadline = time.monotonic() + 10
    while not client.done() and time.monotonic() < deadline:
        client.sample(axes=[0.0] * len(axes))
        client.pump(0.05)
    assert client.done(), client.last
    client.close()


def test_a_device_check_sets_the_thresholds_and_axis_of_later_pressure_trials(
    tmp_path: Path, database_url: str
) -> None:
    trials = [
        _check("gamepad-joystick"),  # another device: its dead zone goes to joysticks only
        _check("gamepad-pressure"),
        _check("gamepad-pressure"),  # the newest check wins
        _point_robot({"device": "gamepad-pressure"}),
        _point_robot({"device": "gamepad-pressure", "useDeviceCheck": False}),
        _point_robot({"device": "gamepad-joystick", "deadZone": 0.2}),
    ]
    path = write_experiment(tmp_path, "checked", trials)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "checked", {"PROLIFIC_PID": "check-1"})
        p.start()
        state = p.state()
        served = state["trial"]["spec"]
        assert state["trial"]["trial_type"] == "device-check" and not state["trial"]["active"]
        assert served["input"]["deadZone"] == 0.15 and served["adjustable"] is True

        # A response that breaks the threshold order is refused at its JSON path.
        state = p.post(state["trial"], _result({"deadZone": 0.3})).json()
        bad = copy.deepcopy(ADJUSTED)
        bad["sip"]["hard"] = 0.3
        reply = p.post(state["trial"], _result({"thresholds": bad}))
        assert reply.status_code == 422
        detail = reply.json()["detail"]
        assert detail["code"] == "invalid_response"
        assert [(e["path"], e["message"]) for e in detail["errors"]] == [
            ("response.settings.thresholds.sip.hard", "must be at least softLimit (0.4)")
        ]
        assert p.state()["trial_index"] == 1

        first = copy.deepcopy(DEFAULT_THRESHOLDS)
        first["puff"]["hard"] = 0.5
        state = p.post(state["trial"], _result({"thresholds": first})).json()
        state = p.post(state["trial"], _result({"thresholds": ADJUSTED, "axis": 1})).json()

        # The next trial is served with the newest pressure check's settings, on posting and
        # on reloading alike; the joystick check changes nothing here.
        for view in (state["trial"], p.state()["trial"]):
            assert view["trial_index"] == 3 and view["trial_type"] == "point-robot-modes"
            device = view["spec"]["input"]
            assert device["thresholds"] == ADJUSTED and device["axis"] == 1
            assert device["useDeviceCheck"] is True
            assert device["keys"]["ArrowUp"] == "soft_puff"  # the rest as the file has it

        # The server reads axis 1 with the adjusted thresholds: 0.45 is a hard puff, one mode
        # switch (axis 0, which the file named, stays at rest).
        _breathe(server.url, p, 3, [0.0, PRESSURE])
        steps = _steps(server.url, "checked", 3)
        inputs = [s["input"] for s in steps]
        # A tick without a pressure sample (before the first one arrives, or stale because a
        # busy machine kept the client 0.25 s behind) classifies nothing.
        assert {i["classified"] for i in inputs if "classified" in i} == {"none", "hard_puff"}
        assert [i["measured"] for i in inputs].count("hard_puff") == 1
        switches = [e for s in steps for e in s["events"] if e["kind"] == "mode_switch"]
        assert [(e["action"], e["from"], e["to"]) for e in switches] == [("mode_next", 0, 1)]

        # useDeviceCheck: false keeps the file's own: axis 0, where 0.45 is a soft puff.
        state = p.state()
        device = state["trial"]["spec"]["input"]
        assert state["trial_index"] == 4
        assert (device["thresholds"], device["axis"], device["useDeviceCheck"]) == (
            DEFAULT_THRESHOLDS,
            0,
            False,
        )
        _breathe(server.url, p, 4, [PRESSURE, 0.0])
        steps = _steps(server.url, "checked", 4)
        inputs = [s["input"] for s in steps]
        assert {i["classified"] for i in inputs if "classified" in i} == {"none", "soft_puff"}
        assert {i["measured"] for i in inputs} == {"none", "soft_puff"}
        assert all(e["kind"] != "mode_switch" for s in steps for e in s["events"])

        # The joystick trial takes the joystick check's dead zone over its own 0.2.
        state = p.state()
        assert state["trial_index"] == 5
        assert state["trial"]["spec"]["input"]["deadZone"] == 0.3

        trials_csv = csv_rows(exported_files(server.url, "checked")["trials.csv"])
        stored = {int(r["trial_index"]): r for r in trials_csv}
        assert json.loads(stored[2]["response"])["settings"] == {"thresholds": ADJUSTED, "axis": 1}


def test_a_check_of_another_device_or_without_a_gamepad_changes_nothing(
    tmp_path: Path, database_url: str
) -> None:
    trials = [
        _check("gamepad-pressure"),
        _check("gamepad-joystick", requireDevice=False),
        _check("gamepad-joystick", adjustable=False),
        _point_robot({"device": "gamepad-joystick", "deadZone": 0.2}),
        _point_robot({"device": "gamepad-pressure", "thresholds": ADJUSTED}),
    ]
    path = write_experiment(tmp_path, "unchecked", trials)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "unchecked", {"PROLIFIC_PID": "check-2"})
        p.start()
        state = p.state()
        loose = copy.deepcopy(DEFAULT_THRESHOLDS)
        loose["sip"]["hard"] = 0.9
        state = p.post(state["trial"], _result({"thresholds": loose})).json()
        # No gamepad: the participant went on with the keyboard; the check measured nothing.
        assert state["trial"]["spec"]["requireDevice"] is False
        state = p.post(state["trial"], _result({"deadZone": 0.5}, detected=False)).json()
        # A check that only shows the signal sends no settings, and may not.
        reply = p.post(state["trial"], _result({"deadZone": 0.4}))
        assert reply.status_code == 422
        assert [e["path"] for e in reply.json()["detail"]["errors"]] == [
            "response.settings.deadZone"
        ]
        state = p.post(state["trial"], _result({})).json()

        view = state["trial"]
        assert view["trial_index"] == 3
        assert view["spec"]["input"]["deadZone"] == 0.2  # its own
        assert "thresholds" not in view["spec"]["input"]
        # The pressure trial after it takes the pressure check's thresholds over the file's,
        # across the joystick checks in between.
        _breathe(server.url, p, 3, [0.0, 0.0])
        device = p.state()["trial"]["spec"]["input"]
        assert device["thresholds"] == loose
