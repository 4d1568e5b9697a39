"""The export's chapter 4 tables, from a real session: ``prompts.csv`` (every prompted trial of
the calibrations, practice and test, with whether it was right and whether it was fitted) and
``user_models.csv`` (the matrices the assisted trial ran with, one row per cell)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tests.server.services.live.live_fixtures import LiveClient, write_experiment
from tests.support import Participant, csv_rows, exported_files, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

SNP = ["soft_puff", "soft_sip", "hard_puff", "hard_sip"]


def _answered(pairs: list[tuple[str, str | None]]) -> list[dict[str, Any]]:
    return [{"prompt": prompt, "response": phi, "rt_ms": 800} for prompt, phi in pairs]


def test_the_calibration_prompts_and_the_fitted_matrices_are_tidy_tables(
    tmp_path: Path, database_url: str
) -> None:
    internal = {
        "stimulusType": "interface-calibration",
        "protocol": "internal-model",
        "blocks": 1,
        "trainingPrompts": 1,
        "proficiency": {"accuracy": 0.75, "maxAttempts": 2},
    }
    live = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.6, "theta": 0.0},
        "goals": [{"x": 0.6, "y": 0.62, "theta": 0.0, "name": "mug"}],
        "timeLimit": 0.5,  # nobody drives: the trial ends by its time limit
        "sharedControl": {
            "interface": {
                "device": "sip-and-puff",
                "internalModel": {"calibration": "internal-model"},
            },
            "arbitration": {"type": "none"},
        },
    }
    path = write_experiment(tmp_path, "tables", [internal, live])
    failed = _answered(
        [
            ("move_pos", "soft_sip"),
            ("move_neg", "soft_puff"),
            ("mode_next", "hard_puff"),
            ("mode_prev", None),
        ]
    )  # 1 of 4
    passed = _answered(
        [
            ("mode_prev", "hard_sip"),
            ("move_pos", "soft_puff"),
            ("move_neg", "soft_sip"),
            ("mode_next", "hard_sip"),
        ]
    )  # 3 of 4
    response = {
        "trials": passed,
        "attempts": [{"trials": failed, "accuracy": 0.25}, {"trials": passed, "accuracy": 0.75}],
        "training": [
            {"prompt": "move_pos", "response": "soft_puff", "rt_ms": 700, "attempt": 0},
            {"prompt": "mode_next", "response": None, "rt_ms": None, "attempt": 1},
        ],
    }
    with running_server([path], database_url) as server:
        p = Participant(server.url, "tables", {"PROLIFIC_PID": "tables"})
        p.start()
        p.post(p.state()["trial"], response).raise_for_status()
        client = LiveClient(server.url, p, 1)
        client.hello()
        assert client.until("done", timeout=10)["summary"]["timed_out"] is True
        files = exported_files(server.url, "tables")

    prompts = csv_rows(files["prompts.csv"])
    assert [(r["attempt"], r["phase"], r["position"]) for r in prompts] == [
        ("0", "training", "0"),
        *[("0", "test", str(i)) for i in range(4)],
        ("1", "training", "0"),
        *[("1", "test", str(i)) for i in range(4)],
    ]
    assert {(r["protocol"], r["device"]) for r in prompts} == {("internal-model", "sip-and-puff")}
    test = [r for r in prompts if r["phase"] == "test"]
    right = [r["correct"] == "true" for r in test]
    assert right == [False, False, True, False, True, True, True, False]
    assert [r["fitted"] for r in test] == ["false"] * 4 + ["true"] * 4
    assert all(r["fitted"] == "false" for r in prompts if r["phase"] == "training")
    timeout = next(r for r in prompts if r["phase"] == "training" and r["attempt"] == "1")
    assert (timeout["response"], timeout["correct"], timeout["rt_ms"]) == ("", "false", "")

    cells = csv_rows(files["user_models.csv"])
    assert {r["trial_index"] for r in cells} == {"1"}
    internal_cells = {(r["condition"], r["outcome"]): r for r in cells if r["model"] == "internal"}
    assert len(internal_cells) == 4 * 5  # a x (phi + none)
    assert {r["fitted"] for r in internal_cells.values()} == {"true"}
    assert {r["name"] for r in internal_cells.values()} == {"p(phi_i|a)"}
    # The final attempt only, smoothing 0.5 over five outcomes: one answer per row.
    assert float(internal_cells[("move_pos", "soft_puff")]["p"]) == pytest.approx(1.5 / 3.5)
    assert float(internal_cells[("mode_next", "hard_sip")]["p"]) == pytest.approx(1.5 / 3.5)
    assert float(internal_cells[("mode_next", "hard_puff")]["p"]) == pytest.approx(0.5 / 3.5)
    for a in ("move_pos", "move_neg", "mode_next", "mode_prev"):
        row = [float(internal_cells[(a, o)]["p"]) for o in [*SNP, "none"]]
        assert sum(row) == pytest.approx(1.0)
    distortion = [r for r in cells if r["model"] == "distortion"]
    assert distortion and {r["fitted"] for r in distortion} == {"false"}  # the spec's mixture
