"""Shared control in a live trial: the back end a trial selects assists it, every tick's
internals are logged, and a tuned arbitration starts from the participant's cues."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from tests.server.services.live.live_fixtures import LiveClient, wait_for_steps, write_experiment
from tests.support import Participant, csv_rows, exported_files, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")


def _point_robot(shared_control: dict[str, Any]) -> dict[str, Any]:
    """Two goals to the right, the mug level with the start; the x mode first."""
    return {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.6, "theta": 0.0},
        "goals": [
            {"x": 0.6, "y": 0.62, "theta": 0.0, "name": "mug"},
            {"x": 0.6, "y": 0.2, "theta": 0.0, "name": "box"},
        ],
        "positionThreshold": 0.03,
        "maxLinearSpeed": 0.3,
        "timeLimit": 30,
        "sharedControl": shared_control,
    }


def _experiment(folder: Path, trials: list[dict[str, Any]]) -> Path:
    return write_experiment(folder, "assisted", trials)


def test_blending_assists_the_participant_and_logs_its_internals(
    tmp_path: Path, database_url: str
) -> None:
    trial = _point_robot(
        {"inference": {"type": "dynamic-field", "tau": 2}, "arbitration": {"preset": "chapter5"}}
    )
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-1"})
        p.start()
        client = LiveClient(server.url, p, 0)
        welcome = client.hello()
        arbitration = welcome["assistance"]["arbitration"]
        assert arbitration["rho"] == {"rho1": 0.6, "rho2": 0.7, "rho3": 0.7}  # 1.2/n_g, 1.4/n_g
        done = client.drive(["d"], 6.0)
        assert done["type"] == "done" and done["success"] is True, done
        assert done["summary"]["goal_name"] == "mug"
        assert done["summary"]["assistance"]["inference"]["tau"] == 2

        steps = csv_rows(exported_files(server.url, "assisted")["steps.csv"])
        internals = [json.loads(s["assistance"]) for s in steps]
        assert len(internals) == len(steps) and all(internals)
        for tick in internals:
            assert sum(tick["belief"]) == pytest.approx(1.0, abs=1e-5)
            assert 0.0 <= tick["alpha"] <= 0.7
        assert internals[-1]["inferred_goal"] == 0
        assert [int(s["inferred_goal"]) for s in steps][-1] == 0
        assert max(float(s["alpha"]) for s in steps) > 0.0
        # The participant moves x only (the x mode); the autonomy's share also moved y, towards
        # the mug, through the arbitrated command.
        assert any(json.loads(s["command"])["velocity"][1] > 0 for s in steps)
        assert all(t["u_h"][1] == 0.0 for t in internals)
        assert json.loads(steps[-1]["snapshot"])["pose"]["y"] > 0.6


@pytest.mark.parametrize(
    ("table", "theta1"),
    [
        # Table 7.1 as printed (the default): Little Less leaves theta1 unchanged
        ({}, 0.2),
        # the corrected table: Little Less raises theta1 with theta2
        ({"tuningTable": "corrected"}, 0.225),
    ],
)
def test_a_tuned_arbitration_starts_from_the_cues_given_before_it(
    tmp_path: Path, database_url: str, table: dict[str, str], theta1: float
) -> None:
    arbitration = {"type": "confidence", "preset": "mid", "tuned": True, **table}
    tuned = _point_robot({"arbitration": arbitration})
    path = _experiment(tmp_path, [{"stimulusType": "assistance-tuning"}, tuned])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-2"})
        p.start()
        refused = p.post(p.state()["trial"], {"cues": ["more", "loads more"]})
        assert refused.status_code == 422
        assert "response.cues[1]" in refused.text
        p.post(p.state()["trial"], {"cues": ["more", "more", "little_less"]}).raise_for_status()
        welcome = LiveClient(server.url, p, 1).hello()
        # mid (0.4, 0.7, 0.5); More twice: (0.2, 0.5, 0.7); Little Less reverses, so the step
        # halves to 0.05 and the little cue takes half of it: (theta1, 0.525, 0.675).
        theta = welcome["assistance"]["arbitration"]["theta"]
        assert theta == pytest.approx({"theta1": theta1, "theta2": 0.525, "theta3": 0.675})


def _interface_trial(interface: dict[str, Any], **shared: Any) -> dict[str, Any]:
    """The point robot with chapter 4's layer in front and no blending; only the mug counts."""
    trial = _point_robot({"interface": interface, "arbitration": {"type": "none"}, **shared})
    trial["targetGoal"] = 0
    return trial


def _internals(steps: list[dict[str, str]]) -> list[dict[str, Any]]:
    return [json.loads(s["assistance"]) for s in steps]


def test_corrective_assistance_turns_every_slipped_sip_into_a_puff(
    tmp_path: Path, database_url: str
) -> None:
    trial = _interface_trial(
        {
            "device": "sip-and-puff",
            "assistance": "corrective",
            "internalModel": {"wUniform": 0.05},
            "distortionModel": {"wUniform": 0.6},
            "policyRationality": 0.95,
        }
    )
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-3"})
        p.start()
        client = LiveClient(server.url, p, 0)
        welcome = client.hello()
        keys = welcome["control"]["keys"]
        assert keys["ArrowDown"] == "soft sip" and keys["ArrowUp"] == "soft puff"
        assert keys[" "] == "hard puff" and "d" not in keys  # the device, not the keyboard
        layer = welcome["assistance"]["interface"]
        assert layer["device"] == "sip-and-puff" and layer["assistance"] == "corrective"
        assert layer["fitted"] == {"internal": False, "distortion": False}
        # The mug is 0.4 m to +x; ArrowDown is a soft sip, moveNeg: away from it, unless the
        # assistance corrects it (0.4 m at 0.3 m/s is 1.3 s).
        done = client.drive(["ArrowDown"], 4.0)
        assert done["type"] == "done" and done["success"] is True, done
        assert done["summary"]["goal_name"] == "mug"

        steps = csv_rows(exported_files(server.url, "assisted")["steps.csv"])
        layers = [tick["interface"] for tick in _internals(steps)]
        sipped = [t for t in layers if t["phi_m"] == "soft_sip"]
        assert len(sipped) > 60  # over a second of held key at 60 Hz
        assert all(t["reason"] == "corrected" and t["phi_out"] == "soft_puff" for t in sipped)
        assert all(t["phi_out"] != "soft_sip" for t in layers)
        assert all(json.loads(s["command"])["velocity"][0] >= 0.0 for s in steps)
        assert {t["phi_m"] for t in layers} <= {"soft_sip", "none"}


def test_a_calibrated_internal_model_is_fitted_from_the_sessions_prompted_trials(
    tmp_path: Path, database_url: str
) -> None:
    calibration = {"stimulusType": "interface-calibration", "protocol": "internal-model"}
    live = _interface_trial(
        {"device": "sip-and-puff", "internalModel": {"calibration": "internal-model"}}
    )
    path = _experiment(tmp_path, [calibration, live])
    answers = [
        *[{"prompt": "move_pos", "response": "soft_puff", "rt_ms": 900}] * 5,
        {"prompt": "move_pos", "response": "soft_sip", "rt_ms": 1200},
        *[{"prompt": "move_neg", "response": "soft_sip", "rt_ms": 700}] * 6,
        {"prompt": "mode_next", "response": None, "rt_ms": 5000},  # a timeout
    ]
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-4"})
        p.start()
        bad = p.post(p.state()["trial"], {"trials": [{"prompt": "fly", "response": "soft_puff"}]})
        assert bad.status_code == 422 and "response.trials[0].prompt" in bad.text
        p.post(p.state()["trial"], {"trials": answers}).raise_for_status()
        assert p.state()["trial"]["trial_index"] == 1

        client = LiveClient(server.url, p, 1)
        welcome = client.hello()
        layer = welcome["assistance"]["interface"]
        assert layer["fitted"] == {"internal": True, "distortion": False}
        internal = layer["user"]["internal"]
        assert internal["outcomes"] == ["soft_puff", "soft_sip", "hard_puff", "hard_sip", "none"]
        row = dict(
            zip(
                internal["outcomes"],
                internal["matrix"][internal["conditions"].index("move_pos")],
                strict=True,
            )
        )
        # 5 of 6 soft puffs, smoothing 0.5 over 5 outcomes (none included): (5 + 0.5) / (6 +
        # 2.5); the one soft sip (1 + 0.5) / 8.5; the unchosen 0.5 / 8.5.
        assert row["soft_puff"] == pytest.approx(5.5 / 8.5)
        assert row["soft_sip"] == pytest.approx(1.5 / 8.5)
        assert row["hard_puff"] == row["none"] == pytest.approx(0.5 / 8.5)
        mode_next = internal["matrix"][internal["conditions"].index("mode_next")]
        # The timeout: (1 + 0.5) / (1 + 2.5) on "none".
        assert mode_next[internal["outcomes"].index("none")] == pytest.approx(1.5 / 3.5)
        # The calibrated trial runs: a held soft puff moves towards the mug.
        moved = client.drive(["ArrowUp"], 0.4)
        assert moved["snapshot"]["pose"]["x"] > 0.22


def _row(model: dict[str, Any], condition: str) -> dict[str, float]:
    matrix = model["matrix"][model["conditions"].index(condition)]
    return dict(zip(model["outcomes"], matrix, strict=True))


def test_repeated_calibrations_fit_the_live_trial_from_their_final_attempts_only(
    tmp_path: Path, database_url: str
) -> None:
    proficiency = {"accuracy": 0.75, "maxAttempts": 2}
    internal = {
        "stimulusType": "interface-calibration",
        "protocol": "internal-model",
        "blocks": 1,
        "proficiency": proficiency,
    }
    distortion = {
        **internal,
        "protocol": "input-distortion",
        "input": {"device": "gamepad-pressure"},
    }
    live = _interface_trial(
        {
            "device": "sip-and-puff",
            "internalModel": {"calibration": "internal-model"},
            "distortionModel": {"calibration": "input-distortion"},
        }
    )
    path = _experiment(tmp_path, [internal, distortion, live])

    def answered(pairs: list[tuple[str, str | None]]) -> list[dict[str, Any]]:
        return [{"prompt": a, "response": phi, "rt_ms": 900} for a, phi in pairs]

    # Internal model: every answer wrong (accuracy 0), then three right and a timeout (0.75).
    swapped = answered(
        [
            ("move_pos", "soft_sip"),
            ("move_neg", "soft_puff"),
            ("mode_next", "hard_sip"),
            ("mode_prev", "hard_puff"),
        ]
    )
    learnt = answered(
        [
            ("move_pos", "soft_puff"),
            ("move_neg", "soft_sip"),
            ("mode_next", "hard_puff"),
            ("mode_prev", None),
        ]
    )
    practice = [{**t, "attempt": 0} for t in answered([("move_pos", "hard_puff")])]
    internal_response = {
        "trials": learnt,
        "attempts": [{"trials": swapped, "accuracy": 0.0}, {"trials": learnt, "accuracy": 0.75}],
        "training": practice,
    }
    # Input distortion through the pressure sensor: all wrong, then all right.
    phis = ["soft_puff", "soft_sip", "hard_puff", "hard_sip"]
    slipped = answered([(phi, "soft_sip" if phi == "soft_puff" else "soft_puff") for phi in phis])
    produced = [
        {**t, "samples": [0.0, 0.25, 0.3, 0.0]} for t in answered([(phi, phi) for phi in phis])
    ]
    distortion_response = {
        "trials": produced,
        "attempts": [
            {"trials": slipped, "accuracy": 0.0},
            {"trials": produced, "accuracy": 1.0},
        ],
        "training": [{**t, "attempt": 1} for t in answered([("soft_puff", "hard_sip")])],
    }
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-cal2"})
        p.start()
        trial = p.state()["trial"]
        assert trial["spec"]["truth"] == {
            "move_pos": "soft_puff",
            "move_neg": "soft_sip",
            "mode_next": "hard_puff",
            "mode_prev": "hard_sip",
        }
        assert trial["spec"]["trainingPrompts"] == 4 and trial["spec"]["refresher"] is True
        stated = {**internal_response, "attempts": [{"trials": swapped, "accuracy": 0.5}]}
        bad = p.post(trial, {**stated, "trials": swapped})
        assert bad.status_code == 422 and "response.attempts[0].accuracy" in bad.text
        p.post(trial, internal_response).raise_for_status()
        trial = p.state()["trial"]
        assert trial["spec"]["input"]["thresholds"]["puff"]["hard"] == 0.6
        p.post(trial, distortion_response).raise_for_status()
        assert p.state()["trial"]["trial_index"] == 2

        welcome = LiveClient(server.url, p, 2).hello()
        layer = welcome["assistance"]["interface"]
        assert layer["fitted"] == {"internal": True, "distortion": True}
        # One final-attempt trial per prompt, smoothing 0.5 over five outcomes: 1.5 / 3.5 on
        # the answer, 0.5 / 3.5 elsewhere. The first attempt (soft sip) and the practice
        # trial (hard puff) would have put mass on other answers.
        move_pos = _row(layer["user"]["internal"], "move_pos")
        assert move_pos["soft_puff"] == pytest.approx(1.5 / 3.5)
        assert move_pos["soft_sip"] == move_pos["hard_puff"] == pytest.approx(0.5 / 3.5)
        assert _row(layer["user"]["internal"], "mode_prev")["none"] == pytest.approx(1.5 / 3.5)
        soft_puff = _row(layer["user"]["distortion"], "soft_puff")
        assert soft_puff["soft_puff"] == pytest.approx(1.5 / 3.5)
        assert soft_puff["soft_sip"] == soft_puff["hard_sip"] == pytest.approx(0.5 / 3.5)

        results = csv_rows(exported_files(server.url, "assisted")["trials.csv"])
        stored = [
            json.loads(r["response"]) for r in results if r["trial_type"] == "interface-calibration"
        ]
        assert [len(r["attempts"]) for r in stored] == [2, 2]
        assert stored[1]["trials"][0]["samples"] == [0.0, 0.25, 0.3, 0.0]


def test_a_resumed_trial_continues_from_the_last_logged_belief(
    tmp_path: Path, database_url: str
) -> None:
    trial = _point_robot({"inference": {"type": "dynamic-field", "tau": 1}})
    trial["goals"][1] = {"x": 0.2, "y": 0.2, "theta": 0.0, "name": "box"}  # straight below
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-5"})
        p.start()
        first = LiveClient(server.url, p, 0)
        assert first.hello()["resumed"] is False
        moved = first.drive(["d"], 0.6)
        before = moved["assistance"]["belief"]
        assert before[0] > 0.7  # pushing +x, level with the mug: away from the uniform 0.5
        first.close()
        wait_for_steps(server.url, "assisted", p.session_id, moved["tick"])
        second = LiveClient(server.url, p, 0)
        welcome = second.hello()
        assert welcome["resumed"] is True
        snapshot = second.until("snapshot")
        assert welcome["tick"] < snapshot["tick"] <= welcome["tick"] + 3
        # A tick or two without input from the restored belief: the field relaxes towards its
        # rest state with tau = 1 s, by about 0.004 a tick at 60 Hz (a fresh trial: 0.5).
        resumed = snapshot["assistance"]["belief"]
        assert resumed[0] > 0.7
        second.close()
        steps = wait_for_steps(server.url, "assisted", p.session_id, snapshot["tick"])
        logged = {int(s["tick"]): s["assistance"]["belief"] for s in steps}
        assert resumed == pytest.approx(logged[welcome["tick"]], abs=0.01)
        assert logged[welcome["tick"]][0] == pytest.approx(before[0], abs=0.02)


def test_a_disambiguation_request_switches_to_the_mode_that_tells_the_goals_apart(
    tmp_path: Path, database_url: str
) -> None:
    # Two goals left and right of the hand (they differ in y only): Algorithm 3 ranks the
    # v_y mode (head array mode 2, index 1) first; the trial starts in the v_z mode.
    arm = {
        "stimulusType": "robot-arm-6dof",
        "interface": "head-array",
        "initialMode": 2,
        "goals": [{"position": [0.4, 0.25, 0.2]}, {"position": [0.4, -0.25, 0.2]}],
        "sharedControl": {"disambiguation": {"requestKey": "Enter"}},
    }
    path = _experiment(tmp_path, [arm])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-ch5"})
        p.start()
        client = LiveClient(server.url, p, 0)
        welcome = client.hello()
        assert welcome["control"]["keys"]["Enter"] == "disambiguate"
        assert welcome["snapshot"]["mode"] == 2
        client.hold([], pressed=["Enter"])
        switched = None
        for _ in range(60):
            frame = client.until("snapshot")
            if frame["snapshot"]["mode"] == 1:
                switched = frame
                break
        assert switched is not None, "the request switched the mode"
        client.close()
        steps = wait_for_steps(server.url, "assisted", p.session_id, switched["tick"])
        requests = [
            s["assistance"]["disambiguation"] for s in steps if "disambiguation" in s["assistance"]
        ]
        assert len(requests) == 1
        (request,) = requests
        assert request["mode"] == 1 and request["dimension"] == 1
        assert request["d_m"][1] == max(request["d_m"]) > 0.0
        assert any("mode:1" in s["command"]["actions"] for s in steps)


def test_turn_taking_hands_over_after_the_participant_idles_and_back_after_the_nudge(
    tmp_path: Path, database_url: str
) -> None:
    robot = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.15, "y": 0.5, "theta": 0.0},
        "goals": [
            {"x": 0.85, "y": 0.85, "theta": 0.0, "name": "A"},
            {"x": 0.85, "y": 0.5, "theta": 0.0, "name": "B"},
            {"x": 0.85, "y": 0.15, "theta": 0.0, "name": "C"},
        ],
        "targetGoal": 1,
        "timeLimit": 60,
        "sharedControl": {"turnTaking": {"idleS": 0.5, "countdownS": 0.5}},
    }
    path = _experiment(tmp_path, [robot])
    with running_server([path], database_url, clock="lockstep") as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-ch6"})
        p.start()
        client = LiveClient(server.url, p, 0)
        welcome = client.hello()
        assert welcome["assistance"]["kind"] == "turn-taking"
        client.drive(["d"], 0.6)  # the human's turn: +x for a moment
        turns: list[str] = []
        end = client.tick + 8 * 60
        while client.tick < end:
            client.hold([])  # present but idle
            frame = client.until("snapshot")
            turn = frame["assistance"]["turn"]
            if not turns or turns[-1] != turn:
                turns.append(turn)
            if turns[-2:] == ["autonomy", "human"]:
                break
        assert turns[:1] == ["human"] and "countdown" in turns and "autonomy" in turns, turns
        client.close()
        logged = [
            s["assistance"]
            for s in wait_for_steps(server.url, "assisted", p.session_id, client.tick)
        ]
        assert {t["turn"] for t in logged} >= {"human", "countdown", "autonomy"}
        nudges = [t["nudge"] for t in logged if t.get("nudge")]
        assert nudges and nudges[0]["strategy"] in ("disambiguate", "goal")
        frozen = [t["belief"] for t in logged if t["turn"] == "autonomy"]
        assert all(b == frozen[0] for b in frozen), "the belief is frozen in the autonomy's turn"
