"""Shared control in a live trial: the back end a trial selects assists it, every tick's
internals are logged, and a tuned arbitration starts from the participant's cues."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from tests.server.services.live.live_fixtures import LiveClient
from tests.server.test_participant_flow import _export, _rows
from tests.support import Participant, running_server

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
    path = folder / "assisted.json"
    path.write_text(
        json.dumps(
            {"experimentName": "Assisted", "slug": "assisted", "blocks": [{"trials": trials}]}
        )
    )
    return path


def test_blending_assists_the_participant_and_logs_its_internals(
    tmp_path: Path, database_url: str
) -> None:
    trial = _point_robot(
        {"inference": {"type": "dynamic-field", "tau": 2}, "arbitration": {"preset": "chapter5"}}
    )
    path = _experiment(tmp_path, [trial])
    with running_server([path], database_url) as server:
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

        steps = _rows(_export(server.url, "assisted")["steps.csv"])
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


def test_a_tuned_arbitration_starts_from_the_cues_given_before_it(
    tmp_path: Path, database_url: str
) -> None:
    tuned = _point_robot({"arbitration": {"type": "confidence", "preset": "mid", "tuned": True}})
    path = _experiment(tmp_path, [{"stimulusType": "assistance-tuning"}, tuned])
    with running_server([path], database_url) as server:
        p = Participant(server.url, "assisted", {"PROLIFIC_PID": "sc-2"})
        p.start()
        refused = p.post(p.state()["trial"], {"cues": ["more", "loads more"]})
        assert refused.status_code == 422
        assert "response.cues[1]" in refused.text
        p.post(p.state()["trial"], {"cues": ["more", "more", "little_less"]}).raise_for_status()
        welcome = LiveClient(server.url, p, 1).hello()
        # mid (0.4, 0.7, 0.5); More twice: (0.2, 0.5, 0.7); Little Less reverses, so the step
        # halves to 0.05 and the little cue takes half of it: (0.225, 0.525, 0.675).
        theta = welcome["assistance"]["arbitration"]["theta"]
        assert theta == pytest.approx({"theta1": 0.225, "theta2": 0.525, "theta3": 0.675})
