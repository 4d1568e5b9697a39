"""``GET /showSessionData``: RemoteHRI's view of a session's data so far, here only with the
admin token (RemoteHRI showed it to anyone holding the session cookie)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.core.experiment_file import load_experiment
from server.core.settings import Settings
from tests.support import ADMIN_HEADERS, remotehri_files, sqlite_url

TOKEN = ADMIN_HEADERS["Authorization"].removeprefix("Bearer ")


def _client(tmp_path: Path, admin_token: str | None) -> TestClient:
    source = next(p for p in remotehri_files() if p.name == "ExperimentOld.json")
    settings = Settings(database_url=sqlite_url(tmp_path), admin_token=admin_token)
    return TestClient(create_app(settings, [load_experiment(source)]))


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    """A RemoteHRI participant who has answered the first trial."""
    with _client(tmp_path, TOKEN) as client:
        assert client.get("/startExperiment?a=30&s=f&h=right&r=").status_code == 200
        first = client.post("/getNextStimulus", json={}).json()["data"]
        answer = {"start": 0, "end": 1500, "i": first["trialIndex"]}
        reply = client.post(
            "/getNextStimulus",
            json={"answer": answer, "clockTime": "2021-01-01T00:00:00Z", "latency": 1.5},
        )
        assert reply.status_code == 200
        yield client


def _error(reply: Any, status: int, code: str) -> dict[str, Any]:
    """The error body every route sends (``ErrorResponse``)."""
    assert reply.status_code == status, reply.text
    body: dict[str, Any] = reply.json()
    assert set(body) == {"detail"}
    assert set(body["detail"]) == {"code", "message", "errors"}
    assert body["detail"]["code"] == code
    return body


def test_without_the_admin_token_the_cookie_alone_shows_nothing(client: TestClient) -> None:
    reply = client.get("/showSessionData")
    _error(reply, 401, "unauthorized")
    assert "Stimuli" not in reply.text


def test_a_wrong_admin_token_is_refused(client: TestClient) -> None:
    reply = client.get("/showSessionData", headers={"Authorization": "Bearer not-the-token"})
    _error(reply, 401, "unauthorized")


def test_with_the_admin_token_the_cookies_session_data(client: TestClient) -> None:
    reply = client.get("/showSessionData", headers=ADMIN_HEADERS)
    assert reply.status_code == 200
    data = reply.json()
    # RemoteHRI's sessdata: its header, participant, form answers, position and stimuli.
    assert data["ExperimentInformationHeader"] == "ExperimentInformation"
    assert data["ParticipantID"] == "P1"
    assert data["ExperimentName"] == "ExperimentOld"
    assert (data["Age"], data["Sex"], data["Hand"]) == ("30", "f", "right")
    assert data["CurrentStimulus"] == 1
    first, second = data["Stimuli"][:2]
    assert first["trialIndex"] == 0 and first["TrialNumber"] == 1
    assert first["Answer"]["end"] == 1500 and first["Latency"] == 1.5
    assert "Answer" not in second
    # The same document by the session's id, for a researcher without the participant's cookie.
    client.cookies.clear()
    named = client.get(
        "/showSessionData", params={"session": data["SessionID"]}, headers=ADMIN_HEADERS
    )
    assert named.json() == data


def test_with_the_admin_token_but_no_session(client: TestClient) -> None:
    client.cookies.clear()
    _error(client.get("/showSessionData", headers=ADMIN_HEADERS), 401, "unauthorized")


def test_an_unknown_session_is_404(client: TestClient) -> None:
    reply = client.get("/showSessionData", params={"session": "nope"}, headers=ADMIN_HEADERS)
    body = _error(reply, 404, "not_found")
    assert body["detail"]["errors"] == [
        {"path": "session", "message": "is not the id of a session"}
    ]


def test_a_forged_cookie_is_refused(client: TestClient) -> None:
    client.cookies.set("remotehri_session", "nope.wrong")
    _error(client.get("/showSessionData", headers=ADMIN_HEADERS), 401, "unauthorized")


def test_off_without_an_admin_token_on_the_server(tmp_path: Path) -> None:
    with _client(tmp_path, None) as client:
        client.get("/startExperiment")
        _error(client.get("/showSessionData", headers=ADMIN_HEADERS), 403, "unauthorized")


def test_documented_with_its_error_shapes(client: TestClient) -> None:
    operation = client.get("/openapi.json").json()["paths"]["/showSessionData"]["get"]
    responses = operation["responses"]
    for status in ("401", "403", "404", "422", "429"):
        schema = responses[status]["content"]["application/json"]["schema"]
        assert schema == {"$ref": "#/components/schemas/ErrorResponse"}
    assert {p["name"] for p in operation["parameters"]} >= {"session", "authorization"}
