"""The command line: serving folders, exporting, settings that refuse unsafe defaults."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import httpx
import pytest
from pydantic import ValidationError

from server.core.settings import Settings
from tests.server.flow_fixtures import write_experiment
from tests.server.test_participant_flow import _answer, _finish
from tests.support import REPO, SHARED_EXPERIMENTS, Participant, running_server, sqlite_url


def test_serving_a_folder_serves_every_experiment_in_it(tmp_path: Path) -> None:
    with running_server([SHARED_EXPERIMENTS], f"sqlite:///{tmp_path / 'db.sqlite3'}") as server:
        listed = httpx.get(f"{server.url}/api/experiments").json()
        assert sorted(e["slug"] for e in listed) == sorted(
            [
                "remotehri-experiments",
                "experimentold",
                "experiment-contdyn",
                "experiment-contdyn-awt",
                "experiment-gw",
                "experiment-gwmodes",
                "experiment-gwse2modes",
                "oldexperiment",
            ]
        )
        detail = httpx.get(f"{server.url}/api/experiments/experiment-gw").json()
        assert detail["name"] == "Grid World Experiment" and detail["trial_count_hint"] == 13


def test_export_command_writes_every_format(tmp_path: Path) -> None:
    path = write_experiment(tmp_path)
    database = sqlite_url(tmp_path)
    with running_server([path], database) as server:
        for pid in ("a", "b"):
            p = Participant(server.url, "flow", {"PROLIFIC_PID": pid})
            p.start()
            _finish(p)
        half = Participant(server.url, "flow", {"PROLIFIC_PID": "c"})
        half.start()
        half.post(half.state()["trial"], _answer(half.state()["trial"]))
    for fmt in ("csv", "json", "remotehri"):
        out = tmp_path / fmt
        run = subprocess.run(
            [
                sys.executable,
                "-m",
                "server.cli",
                "export",
                str(path),
                "--database",
                database,
                "--format",
                fmt,
                "--out",
                str(out),
            ],
            capture_output=True,
            text=True,
            cwd=REPO,
        )
        assert run.returncode == 0, run.stderr
    with (tmp_path / "csv" / "trials.csv").open(encoding="utf-8-sig") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 13  # 6 + 6 + 1
    assert [r["prolific_pid"] for r in rows].count("c") == 1
    sessions = json.loads((tmp_path / "json" / "sessions.json").read_text())
    assert sorted(s["status"] for s in sessions) == ["active", "completed", "completed"]
    participants = sorted((tmp_path / "remotehri").glob("data-Flow_test_flow-P*.json"))
    assert len(participants) == 3
    first = json.loads(participants[0].read_text())
    assert first["ExperimentName"] == "Flow test flow" and len(first["Stimuli"]) == 6
    assert first["Stimuli"][0]["Answer"] == {"agreed": True}


def test_production_settings_need_an_admin_token() -> None:
    with pytest.raises(ValidationError, match="REMOTEHRI_ADMIN_TOKEN"):
        Settings(environment="production")
    with pytest.raises(ValidationError):
        Settings(environment="production", admin_token="short")
    assert Settings(environment="production", admin_token="x" * 24).admin_token


def test_a_lock_step_clock_is_for_bots_and_tests_not_production() -> None:
    # A lock-step client decides how fast its trial runs, so a participant could take the CPU
    # of everybody else's ticks.
    with pytest.raises(ValidationError, match="REMOTEHRI_LIVE_CLOCK=lockstep"):
        Settings(environment="production", admin_token="x" * 24, live_clock="lockstep")
    assert Settings(live_clock="lockstep").live_clock == "lockstep"
    assert Settings().live_clock == "wall"
