"""RemoteHRI parity of the export (issue 13), driven through RemoteHRI's own endpoints on a
running server: the client's ClockTime with the server's time beside it, key-press batches
kept apart by attempt after a resume, stimuli exported as the file writes them, the codebook
in the RemoteHRI zip, survey answers one column per question, RemoteHRI's demographics
fields from the demographics questionnaire."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.server.services.live.live_fixtures import (
    LiveClient,
    stored_steps,
    wait_for_steps,
    write_point_robot_experiment,
)
from tests.support import Participant, csv_rows, exported_files, running_server, sqlite_url

ROOT = Path(__file__).resolve().parents[3]
DEMOGRAPHICS = json.loads((ROOT / "experiments/questionnaires/demographics.json").read_text())
CLIENT_CLOCK = "2021-03-04T05:06:07.890Z"
GRID = {
    "stimulusType": "grid-world",
    "width": 5,
    "height": 4,
    "goalLocationX": 3,
    "goalLocationY": 0,
    "humanAgent": {"x": 0, "y": 0},
}
TEXT = {"stimulusType": "text-display", "text": "Welcome"}


def _experiment(folder: Path) -> Path:
    document = {
        "experimentName": "Parity",
        "slug": "parity",
        "blocks": [{"blockName": "main", "trials": [DEMOGRAPHICS, TEXT, GRID]}],
    }
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "parity.json"
    path.write_text(json.dumps(document))
    return path


def _answer(http: httpx.Client, answer: Any) -> dict[str, Any]:
    body = {"answer": answer, "clockTime": CLIENT_CLOCK, "latency": 1.25}
    reply: dict[str, Any] = http.post("/getNextStimulus", json=body).json()
    return reply


def test_remotehris_endpoints_serve_each_trial_as_the_file_writes_it(tmp_path: Path) -> None:
    """No defaults filled in (continueWith, a humanAgent's deltaX): the file's trial and the
    keys RemoteHRI's server added, as it served them."""
    path = _experiment(tmp_path / "e")
    with running_server([path], sqlite_url(tmp_path)) as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        http.get("/startExperiment")
        served = [http.post("/getNextStimulus", json={}).json()["data"]]
        served.append(_answer(http, {"answers": {"Age": 20}})["data"])
        served.append(_answer(http, {"ok": True})["data"])
    added = {"blockName", "trialIndex", "trialId", "ParticipantID", "TrialHeader"}
    for index, (stimulus, written) in enumerate(
        zip(served, [DEMOGRAPHICS, TEXT, GRID], strict=True)
    ):
        assert {k: v for k, v in stimulus.items() if k not in added} == written, index
        assert stimulus["trialIndex"] == index and stimulus["blockName"] == "main"


def _run(http: httpx.Client) -> None:
    """A participant: demographics, the text, then the grid world in two attempts (a reload
    between them resumes the session), then the grid world's answer."""
    http.get("/startExperiment")
    answers = {"Age": 34, "Sex": "Female", "Race": "Asian", "Hand": "Left"}
    _answer(http, {"answers": answers})
    _answer(http, {"ok": True})
    batch = {"dumpQuery": True, "trialIndex": 2, "answer": [{"key": "w", "run": 1}]}
    assert http.post("/getNextStimulus", json=batch).status_code == 200
    http.get("/startExperiment")  # a reload: the cookie's session is resumed at the grid
    for run in (2, 2):
        batch = {"dumpQuery": True, "trialIndex": 2, "answer": [{"key": "d", "run": run}]}
        assert http.post("/getNextStimulus", json=batch).status_code == 200
    assert _answer(http, {"success": True})["data"] == {"Data": "Done"}
    http.get("/endExperiment")


def test_remotehri_layout_and_tables_explain_the_run(tmp_path: Path) -> None:
    path = _experiment(tmp_path / "e")
    with running_server([path], sqlite_url(tmp_path)) as server:
        _run(httpx.Client(base_url=server.url, timeout=30))
        remotehri = exported_files(server.url, "parity", "remotehri")
        csv = exported_files(server.url, "parity", "csv")
        tidy = {n: json.loads(t) for n, t in exported_files(server.url, "parity", "json").items()}

    # 4. The RemoteHRI zip has its codebook first, describing the keys below.
    book_name, name = remotehri
    assert book_name == "codebook.json" and name.startswith("data-Parity-P1-")
    book = {row["column"]: row for row in json.loads(remotehri[book_name])}
    for key in ("Stimuli[].ClockTime", "Stimuli[].ServerEndTime", "Age", "Sex", "Race", "Hand"):
        assert book[key]["meaning"], key
    assert book["Stimuli[].KeypressAttempt"]["type"] == "integer"
    document = json.loads(remotehri[name])
    demographics, text, grid = document["Stimuli"]

    # 1. ClockTime is the client's, as RemoteHRI stores it; the server's time beside it.
    for stimulus in (demographics, text, grid):
        assert stimulus["ClockTime"] == CLIENT_CLOCK
        assert stimulus["ServerEndTime"].endswith("Z")
        assert stimulus["ServerEndTime"] != CLIENT_CLOCK
    trials = csv_rows(csv["trials.csv"])
    assert [t["client_clock_time"] for t in trials] == [CLIENT_CLOCK] * 3
    assert all(t["ended_at"] != CLIENT_CLOCK for t in trials)

    # 2. The batches of the attempt before the resume are kept apart from the answered one.
    assert grid["Answer"]["keypresses"] == [[{"key": "d", "run": 2}]] * 2
    assert grid["KeypressAttempt"] == 2
    assert grid["EarlierAttemptKeypresses"] == [
        {"attempt": 1, "keypresses": [[{"key": "w", "run": 1}]]}
    ]
    presses = [e for e in tidy["events.json"] if e["kind"] == "keypresses"]
    assert [(e["attempt"], e["payload"][0]["run"]) for e in presses] == [(1, 1), (2, 2), (2, 2)]
    assert {e["attempt"] for e in tidy["events.json"] if e["kind"] != "keypresses"} == {None}

    # 3. Each stimulus is the trial as written in the file: no defaults filled in.
    assert {k: text[k] for k in TEXT} == TEXT and "continueWith" not in text
    assert {k: grid[k] for k in GRID} == GRID
    assert "deltaX" not in grid["humanAgent"] and "continueWith" not in grid
    assert demographics["questions"] == DEMOGRAPHICS["questions"]

    # 7. The demographics questionnaire's answers are RemoteHRI's demographics fields, as text.
    assert (document["Age"], document["Sex"], document["Race"], document["Hand"]) == (
        "34",
        "Female",
        "Asian",
        "Left",
    )

    # 5. The wide trials table: one row per trial, one column per question, described.
    wide = csv_rows(csv["trials_wide.csv"])
    assert [w["trial_index"] for w in wide] == ["0", "1", "2"]
    ids = [q["id"] for q in DEMOGRAPHICS["questions"]]
    assert [wide[0][f"answer.{i}"] for i in ids] == ["34", "Female", "Asian", "Left"]
    assert all(w[f"answer.{i}"] == "" for w in wide[1:] for i in ids)
    exact = tidy["trials_wide.json"]
    assert exact[0]["answer.Age"] == 34 and exact[1]["answer.Age"] is None
    codebook = {(r["file"], r["column"]): r for r in csv_rows(csv["codebook.csv"])}
    assert codebook[("trials_wide.csv", "answer.Age")]["type"] == "number"
    assert codebook[("trials_wide.csv", "answer.Sex")]["type"] == "string"
    assert "Gender" in codebook[("trials_wide.csv", "answer.Sex")]["meaning"]
    assert codebook[("trials.csv", "client_clock_time")]["meaning"]
    assert codebook[("events.csv", "attempt")]["type"] == "integer"


def test_remotehri_form_parameters_win_over_the_questionnaire(tmp_path: Path) -> None:
    """RemoteHRI's own form (the start URL's a, s, r, h) is what its server stored: it is
    kept over the questionnaire's answers."""
    path = _experiment(tmp_path / "e")
    with running_server([path], sqlite_url(tmp_path)) as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        http.get("/startExperiment", params={"a": "41", "s": "m"})
        _answer(http, {"answers": {"Age": 34, "Hand": "Right"}})
        remotehri = exported_files(server.url, "parity", "remotehri")
    (document,) = [json.loads(t) for n, t in remotehri.items() if n != "codebook.json"]
    assert (document["Age"], document["Sex"], document["Hand"]) == ("41", "m", "Right")
    assert "Race" not in document
    # Not answered yet: ClockTime is the session's start, as RemoteHRI's extendJSON set it.
    assert document["Stimuli"][1]["ClockTime"] == document["StartTime"]
    assert "ServerEndTime" not in document["Stimuli"][1]


@pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")
def test_a_live_trials_steps_carry_their_attempt_at_the_trial(tmp_path: Path) -> None:
    """steps.csv keeps a resumed session's runs of a live trial apart: the ticks before the
    resume are attempt 1, those after it attempt 2 (a reconnect alone is no new attempt)."""
    path = write_point_robot_experiment(tmp_path / "e")
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = Participant(server.url, "live", {"PROLIFIC_PID": "attempts"})
        p.start()
        p.post(p.state()["trial"], {})
        first = LiveClient(server.url, p, 1)
        first.hello()
        moved = first.drive(["d"], 0.2)
        first.close()
        wait_for_steps(server.url, "live", p.session_id, moved["tick"])
        again = LiveClient(server.url, p, 1)  # a reconnect: the same attempt
        again.hello()
        moved = again.drive(["d"], 0.2)
        again.close()
        wait_for_steps(server.url, "live", p.session_id, moved["tick"])
        assert p.start(resume=True).status_code == 200  # a reload resumes the session
        second = LiveClient(server.url, p, 1)
        assert second.hello()["resumed"] is True
        done = second.drive(["d"], 3.0)
        assert done["type"] == "done"
        steps = stored_steps(server.url, "live", p.session_id)  # done: all stored
        exact = json.loads(exported_files(server.url, "live", "json")["steps.json"])
    attempts = [(int(s["tick"]), int(s["attempt"])) for s in steps]
    assert [a for _, a in attempts] == sorted(a for _, a in attempts)  # in tick order
    assert attempts[0][1] == 1 and attempts[-1][1] == 2
    assert {a for t, a in attempts if t <= moved["tick"]} == {1}
    assert {a for t, a in attempts if t > moved["tick"]} == {2}
    assert [s["attempt"] for s in exact] == [a for _, a in attempts]
