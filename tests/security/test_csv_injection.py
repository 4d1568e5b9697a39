"""CSV injection: participant-controlled text that a spreadsheet would run as a formula is
written behind a ``'`` in every CSV table, numbers stay numbers, and the JSON export is exact."""

from __future__ import annotations

import csv
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import httpx

from server.services.export import FORMULA_STARTS, csv_cell
from tests.server.flow_fixtures import write_experiment
from tests.support import ADMIN_HEADERS, remotehri_files, running_server, sqlite_url

FORMULAS = {
    "PROLIFIC_PID": '=HYPERLINK("http://evil.example/?"&A1,"click")',
    "STUDY_ID": "+1+cmd|' /C calc'!A0",
    "SESSION_ID": "-2+3",
    "workerId": "@SUM(1+1)",
    "assignmentId": "\t=1+1",
    "hitId": "\r=1+1",
}


def _export(base_url: str, slug: str, fmt: str) -> dict[str, str]:
    reply = httpx.get(
        f"{base_url}/api/admin/experiments/{slug}/export",
        params={"format": fmt},
        headers=ADMIN_HEADERS,
        timeout=30,
    )
    assert reply.status_code == 200, reply.text
    archive = zipfile.ZipFile(io.BytesIO(reply.content))
    return {name: archive.read(name).decode("utf-8") for name in archive.namelist()}


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text.removeprefix("\ufeff"))))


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
        files = _export(server.url, "flow", "csv")
        (session,) = _rows(files["sessions.csv"])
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

        (exact,) = json.loads(_export(server.url, "flow", "json")["sessions.json"])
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
        files = _export(server.url, "experimentold", "csv")
        trials = _rows(files["trials.csv"])
        assert [t["response"] for t in trials] == ["'=1+1", "-5"]
        events = [e for e in _rows(files["events.csv"]) if e["kind"] == "keypresses"]
        assert [e["payload"] for e in events] == ["'@key"]
        for cell in _cells(files):
            assert cell == "-5" or not cell.startswith(FORMULA_STARTS), cell

        exact = json.loads(_export(server.url, "experimentold", "json")["trials.json"])
        assert [t["response"] for t in exact] == ["=1+1", -5]
        (document,) = _export(server.url, "experimentold", "remotehri").values()
        assert json.loads(document)["Age"] == "=1+1"  # RemoteHRI's layout is JSON: exact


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
