"""The hot paths (server.routes.hot_paths) answer exactly as the FastAPI routes they stand in
for: the same requests, to a server with and one without them, get the same answers."""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient

from server.app import create_app
from server.core.settings import Settings
from server.routes.hot_paths import HotPaths
from tests.server.flow_fixtures import write_experiment
from tests.support import sqlite_url

_IDS = re.compile(r"[0-9a-f]{32}|P\d+|\d{4}-\d\d-\d\dT[0-9:.+]+")


def _app(tmp_path: Path, name: str, hot: bool) -> FastAPI:
    # The same trials in the same order on both servers (no shuffling).
    path = write_experiment(tmp_path / name)
    document = json.loads(path.read_text())
    document["blocks"][0]["shuffleTrials"] = False
    path.write_text(json.dumps(document))
    settings = Settings(database_url=sqlite_url(tmp_path, name), experiments=[path])
    app = create_app(settings)
    if not hot:
        kept = [m for m in app.user_middleware if m.cls is not HotPaths]  # type: ignore[comparison-overlap]
        app.user_middleware = kept
    return app


def _answers(client: TestClient) -> Iterator[tuple[int, Any]]:
    """A participant's requests, some of them wrong; each answer with its ids masked."""

    def seen(response: Any) -> tuple[int, Any]:
        text = _IDS.sub("<id>", response.text)
        return response.status_code, json.loads(text) if text else None

    started = client.post("/api/experiments/flow/sessions", json={"url_params": {}}).json()
    sid, auth = started["session_id"], {"Authorization": f"Bearer {started['token']}"}
    state = client.get(f"/api/sessions/{sid}", headers=auth)
    yield seen(state)
    yield seen(client.get(f"/api/sessions/{sid}"))  # no token
    yield seen(client.get(f"/api/sessions/{sid}", headers={"Authorization": "Bearer wrong"}))
    non_ascii = {"Authorization": "Bearer \xfc".encode("latin-1")}
    yield seen(client.get(f"/api/sessions/{sid}", headers=non_ascii))
    yield seen(client.get("/api/sessions/not-hex", headers=auth))
    trial = state.json()["trial"]
    results = f"/api/sessions/{sid}/results"
    wrong_bodies: list[dict[str, Any]] = [
        {"content": b"{not json", "headers": {"Content-Type": "application/json"}},
        {"content": b'{"trial_index": 0}', "headers": {"Content-Type": "text/plain"}},
        {"json": {"trial_index": -1, "trial_id": trial["trial_id"]}},
        {"json": {"trial_index": 0, "trial_id": trial["trial_id"], "rt_ms": "fast"}},
        {"json": {"trial_index": 0, "trial_id": trial["trial_id"], "response": {"x": 1}}},
        {"json": {"trial_index": 5, "trial_id": trial["trial_id"], "response": {}}},
    ]
    for body in wrong_bodies:
        yield seen(client.post(results, headers={**auth, **body.pop("headers", {})}, **body))
    good = {"trial_index": 0, "trial_id": trial["trial_id"], "response": {"agreed": True}}
    yield seen(client.post(results, json=good))  # no token
    yield seen(client.post(results, headers=auth, json=good))
    yield seen(client.post(results, headers=auth, json=good))  # a retry

    client.cookies.clear()
    yield seen(client.post("/getNextStimulus", json={}))  # no session cookie
    assert client.get("/startExperiment?PROLIFIC_PID=legacy").status_code == 200
    yield seen(client.post("/getNextStimulus", json={}))
    yield seen(client.post("/getNextStimulus", content=b"[1]"))
    yield seen(client.post("/getNextStimulus", json={"trialIndex": -1, "answer": 1}))
    yield seen(client.post("/getNextStimulus", json={"dumpQuery": True, "answer": [{"k": 1}]}))
    for index in range(3):
        body = {"answer": {"success": True}, "trialIndex": index, "latency": 0.5}
        yield seen(client.post("/getNextStimulus", json=body))
    yield seen(client.post("/getNextStimulus", json={"answer": {"again": 1}, "trialIndex": 0}))


@pytest.fixture
def answers_without_hot_paths(tmp_path: Path) -> list[tuple[int, Any]]:
    with TestClient(_app(tmp_path, "plain", hot=False)) as client:
        return list(_answers(client))


def test_the_hot_paths_answer_as_the_routes_do(
    tmp_path: Path, answers_without_hot_paths: list[tuple[int, Any]]
) -> None:
    with TestClient(_app(tmp_path, "hot", hot=True)) as client:
        answers = list(_answers(client))
    assert [status for status, _ in answers] == [s for s, _ in answers_without_hot_paths]
    assert answers == answers_without_hot_paths
    assert {status for status, _ in answers} >= {200, 400, 401, 409, 422}
