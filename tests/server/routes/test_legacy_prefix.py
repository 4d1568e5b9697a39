"""RemoteHRI's endpoints with several experiments served: ``/x/<slug>/<endpoint>`` (or
``?experiment=<slug>``) chooses one, and a cookie session stays bound to the experiment it
started in."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.core.experiment_file import load_experiment
from server.core.settings import Settings
from server.routes.legacy import EXPERIMENT_COOKIE
from tests.support import ADMIN_HEADERS, remotehri_files, sqlite_url

FIRST, SECOND = "experimentold", "experiment-gw"
NAMES = {FIRST: "ExperimentOld", SECOND: "Grid World Experiment"}


def _settings(tmp_path: Path, **extra: Any) -> Settings:
    return Settings(
        database_url=sqlite_url(tmp_path), admin_token=ADMIN_HEADERS["Authorization"][7:], **extra
    )


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    files = {p.name: p for p in remotehri_files()}
    served = [load_experiment(files[n]) for n in ("ExperimentOld.json", "Experiment_GW.json")]
    with TestClient(create_app(_settings(tmp_path), served)) as client:
        yield client


def _error(reply: httpx.Response, status: int, code: str) -> dict[str, Any]:
    assert reply.status_code == status, reply.text
    detail: dict[str, Any] = reply.json()["detail"]
    assert set(detail) == {"code", "message", "errors"} and detail["code"] == code, detail
    return detail


def _trial_names(client: TestClient, prefix: str) -> str:
    first = client.post(f"{prefix}/getNextStimulus", json={})
    assert first.status_code == 200, first.text
    return str(first.json()["data"]["trialId"])


def test_every_endpoint_runs_the_experiment_its_prefix_names(client: TestClient) -> None:
    assert client.get(f"/x/{SECOND}/getExperimentName").json() == {"name": NAMES[SECOND]}
    assert client.get("/getExperimentName").json() == {"name": NAMES[FIRST]}  # as before
    started = client.get(f"/x/{SECOND}/startExperiment?a=30&s=f&h=right&r=")
    assert started.json()["Experiment"] == NAMES[SECOND]
    # The session is the second experiment's, under the prefix and without it.
    state = client.post(f"/x/{SECOND}/getNextStimulus", json={}).json()["data"]
    assert client.post("/getNextStimulus", json={}).json()["data"] == state
    answered = client.post(
        f"/x/{SECOND}/getNextStimulus", json={"answer": {"ok": 1}, "latency": 1.0}
    ).json()["data"]
    assert answered["trialIndex"] == state["trialIndex"] + 1
    shown = client.get(f"/x/{SECOND}/showSessionData", headers=ADMIN_HEADERS).json()
    assert shown["ExperimentName"] == NAMES[SECOND]
    ended = client.get(f"/x/{SECOND}/endExperiment").json()
    assert ended["Experiment"] == NAMES[SECOND]
    export = client.get(
        f"/api/admin/experiments/{SECOND}/export", params={"format": "json"}, headers=ADMIN_HEADERS
    )
    assert export.status_code == 200


def test_the_query_parameter_chooses_too(client: TestClient) -> None:
    assert (
        client.get("/getExperimentName", params={"experiment": SECOND}).json()["name"]
        == (NAMES[SECOND])
    )
    client.get("/startExperiment", params={"experiment": SECOND})
    assert client.post("/getNextStimulus", params={"experiment": SECOND}, json={}).status_code == (
        200
    )
    _error(
        client.post("/getNextStimulus", params={"experiment": FIRST}, json={}),
        409,
        "wrong_experiment",
    )


def test_a_session_is_never_answered_by_another_experiment(client: TestClient) -> None:
    client.get(f"/x/{FIRST}/startExperiment")
    before = _trial_names(client, f"/x/{FIRST}")
    detail = _error(
        client.post(f"/x/{SECOND}/getNextStimulus", json={"answer": {"ok": 1}}),
        409,
        "wrong_experiment",
    )
    assert FIRST in detail["message"] and SECOND in detail["message"]
    # Nothing was stored: the first experiment's session is where it was.
    assert _trial_names(client, f"/x/{FIRST}") == before
    _error(client.get(f"/x/{SECOND}/endExperiment"), 409, "wrong_experiment")
    _error(
        client.get(f"/x/{SECOND}/showSessionData", headers=ADMIN_HEADERS), 409, "wrong_experiment"
    )
    # Starting under the other prefix starts that experiment's own session.
    client.get(f"/x/{SECOND}/startExperiment")
    assert client.post("/getNextStimulus", json={}).json()["data"]["trialIndex"] == 0
    _error(client.post(f"/x/{FIRST}/getNextStimulus", json={}), 409, "wrong_experiment")


def test_an_unknown_slug_is_a_404_naming_it(client: TestClient) -> None:
    for method, endpoint in [
        ("GET", "getExperimentName"),
        ("GET", "startExperiment"),
        ("POST", "getNextStimulus"),
        ("GET", "endExperiment"),
    ]:
        reply = client.request(method, f"/x/nope/{endpoint}", json={} if method == "POST" else None)
        detail = _error(reply, 404, "not_found")
        assert "'nope'" in detail["message"], (endpoint, detail)
    detail = _error(
        client.get("/getExperimentName", params={"experiment": "nope"}), 404, "not_found"
    )
    assert "'nope'" in detail["message"]
    # No session was made by any of them.
    _error(client.post("/getNextStimulus", json={}), 401, "unauthorized")
    _error(client.get("/x/nope/"), 404, "not_found")


def test_remotehris_unmodified_client_works_when_its_page_is_under_the_prefix(
    tmp_path: Path,
) -> None:
    """RemoteHRI's client asks for ``/startExperiment`` etc. at the root (absolute URLs) and its
    media relative to its page: the page under ``/x/<slug>/`` remembers the slug for the root
    endpoints, and the page's media come from that experiment's folder."""
    dist = tmp_path / "remotehri-build"
    dist.mkdir()
    (dist / "index.html").write_text("<div id=root></div>")
    files = {p.name: p for p in remotehri_files()}
    served = [load_experiment(files[n]) for n in ("ExperimentOld.json", "Experiment_GW.json")]
    with TestClient(create_app(_settings(tmp_path, client_dist=dist), served)) as client:
        page = client.get(f"/x/{SECOND}/")
        assert page.status_code == 200 and "root" in page.text
        assert client.cookies.get(EXPERIMENT_COOKIE) == SECOND
        assert client.get("/getExperimentName").json()["name"] == NAMES[SECOND]
        assert client.get("/startExperiment").json()["Experiment"] == NAMES[SECOND]
        assert client.post("/getNextStimulus", json={}).json()["data"]["trialIndex"] == 0
        assert client.get("/endExperiment").json()["Experiment"] == NAMES[SECOND]
        # A page of the other experiment chooses it from then on.
        client.get(f"/x/{FIRST}")
        assert client.get("/getExperimentName").json()["name"] == NAMES[FIRST]


def test_media_under_the_prefix_come_from_that_experiments_folder(tmp_path: Path) -> None:
    served = []
    for slug in ("a", "b"):
        folder = tmp_path / slug
        (folder / "media").mkdir(parents=True)
        (folder / "media" / "pic.png").write_bytes(f"picture of {slug}".encode())
        document = {
            "experimentName": slug.upper(),
            "slug": slug,
            "blocks": [{"trials": [{"stimulusType": "text-display", "text": "<p>hi</p>"}]}],
        }
        (folder / "Experiment.json").write_text(json.dumps(document))
        served.append(load_experiment(folder / "Experiment.json"))
    with TestClient(create_app(_settings(tmp_path), served)) as client:
        assert client.get("/x/b/media/pic.png").content == b"picture of b"
        assert client.get("/x/a/media/pic.png").content == b"picture of a"
        assert client.get("/media/pic.png").content == b"picture of a"  # the first, as before
        _error(client.get("/x/b/media/none.png"), 404, "not_found")
        assert "'nope'" in _error(client.get("/x/nope/media/pic.png"), 404, "not_found")["message"]
        _error(client.get("/x/b/Experiment.json"), 404, "not_found")


def test_a_prefix_and_a_parameter_that_disagree_are_refused(client: TestClient) -> None:
    reply = client.get(f"/x/{SECOND}/getExperimentName", params={"experiment": FIRST})
    detail = _error(reply, 409, "wrong_experiment")
    assert FIRST in detail["message"] and SECOND in detail["message"]
    same = client.get(f"/x/{SECOND}/getExperimentName", params={"experiment": SECOND})
    assert same.json() == {"name": NAMES[SECOND]}


def test_a_whole_number_written_with_a_point_is_a_trial_index(client: TestClient) -> None:
    """JSON Schema's "integer" (the documented body) takes 0.0; so does the server."""
    client.get(f"/x/{FIRST}/startExperiment")
    reply = client.post(
        f"/x/{FIRST}/getNextStimulus", json={"answer": {"ok": 1}, "trialIndex": 0.0}
    )
    assert reply.status_code == 200, reply.text
    assert reply.json()["data"]["trialIndex"] == 1
    _error(
        client.post("/getNextStimulus", json={"answer": 1, "trialIndex": 0.5}),
        400,
        "invalid_request",
    )
