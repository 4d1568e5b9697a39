"""CSV injection: participant-controlled text that a spreadsheet would run as a formula is
written behind a ``'`` in every CSV table, numbers stay numbers, and the JSON export is exact."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import httpx

from server.services.export import FORMULA_STARTS, csv_cell
from tests.server.flow_fixtures import write_experiment
from tests.support import csv_rows, exported_files, remotehri_files, running_server, sqlite_url

FORMULAS = {
    "PROLIFIC_PID": '=HYPERLINK("http://evil.example/?"&A1,"click")',
    "STUDY_ID": "+1+cmd|' /C calc'!A0",
    "SESSION_ID": "-2+3",
    "workerId": "@SUM(1+1)",
    "assignmentId": "\t=1+1",
    "hitId": "\r=1+1",
}


def _cells(files: dict[str, str]) -> list[str]:
    return [
        cell
        for name, text in files.items()
        for row in csv.reader(io.StringIO(text.removeprefix("\ufeff")))
        for cell in row
    ]


def test_formula_cells_are_neutralised_in_csv_and_exact_in_json(tmp_path: Path) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path)) as server:
        start = httpx.post(
            f"{server.url}/api/experiments/flow/sessions",
            json={"url_params": FORMULAS},
            headers={"User-Agent": "=cmd|' /C notepad'!A1"},
        )
        assert start.status_code == 200, start.text
        files = exported_files(server.url, "flow", "csv")
        (session,) = csv_rows(files["sessions.csv"])
        assert session["prolific_pid"] == "'" + FORMULAS["PROLIFIC_PID"]
        assert session["external_id"] == "'" + FORMULAS["PROLIFIC_PID"]
        assert session["study_id"] == "'" + FORMULAS["STUDY_ID"]
        assert session["prolific_session_id"] == "'-2+3"
        assert session["worker_id"] == "'@SUM(1+1)"
        assert session["assignment_id"] == "'\t=1+1"
        assert session["hit_id"] == "'\r=1+1"
        assert session["user_agent"] == "'=cmd|' /C notepad'!A1"
        assert json.loads(session["url_params"]) == FORMULAS  # a JSON cell starts with "{"
        for cell in _cells(files):
            assert not cell.startswith(FORMULA_STARTS), cell

        (exact,) = json.loads(exported_files(server.url, "flow", "json")["sessions.json"])
        assert exact["prolific_pid"] == FORMULAS["PROLIFIC_PID"]
        assert exact["user_agent"] == "=cmd|' /C notepad'!A1"


def test_legacy_answers_that_look_like_formulas_and_negative_numbers(tmp_path: Path) -> None:
    source = next(p for p in remotehri_files() if p.name == "ExperimentOld.json")
    with running_server([source], sqlite_url(tmp_path)) as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        http.get("/startExperiment", params={"a": "=1+1", "s": "-f"})
        assert http.post("/getNextStimulus", json={"answer": "=1+1"}).status_code == 200
        http.post("/getNextStimulus", json={"dumpQuery": True, "answer": "@key"})
        assert http.post("/getNextStimulus", json={"answer": -5}).status_code == 200
        files = exported_files(server.url, "experimentold", "csv")
        trials = csv_rows(files["trials.csv"])
        assert [t["response"] for t in trials] == ["'=1+1", "-5"]
        events = [e for e in csv_rows(files["events.csv"]) if e["kind"] == "keypresses"]
        assert [e["payload"] for e in events] == ["'@key"]
        for cell in _cells(files):
            assert cell == "-5" or not cell.startswith(FORMULA_STARTS), cell

        exact = json.loads(exported_files(server.url, "experimentold", "json")["trials.json"])
        assert [t["response"] for t in exact] == ["=1+1", -5]
        remotehri = exported_files(server.url, "experimentold", "remotehri")
        book, name = remotehri  # the codebook, then the one participant's file
        assert book == "codebook.json" and name.startswith("data-")
        assert json.loads(remotehri[name])["Age"] == "=1+1"  # RemoteHRI's layout is JSON: exact


def test_cells() -> None:
    cases: list[tuple[Any, Any]] = [
        ("=1", "'=1"),
        ("+1", "'+1"),
        ("-1", "'-1"),
        ("@a", "'@a"),
        ("\tx", "'\tx"),
        ("\rx", "'\rx"),
        ("a=1", "a=1"),
        (" =1", " =1"),
        (-1, -1),
        (-0.5, -0.5),
        (None, ""),
        (True, "true"),
        (["=1"], '["=1"]'),
        ({"k": "=1"}, '{"k":"=1"}'),
    ]
    for value, cell in cases:
        assert csv_cell(value) == cell, value
