"""The participant flow against a real server process, on SQLite and PostgreSQL."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import httpx
import pytest

from tests.server.flow_fixtures import write_experiment
from tests.support import Participant, csv_rows, exported_files, running_server, sqlite_url


def _answer(trial: dict[str, Any]) -> Any:
    kind = trial["trial_type"]
    if kind == "consent":
        return {"agreed": True}
    if kind == "survey":
        return {"answers": {"age": 33}}
    return {}


def _finish(p: Participant) -> dict[str, Any]:
    state = p.state()
    while state["status"] == "active":
        reply = p.post(state["trial"], _answer(state["trial"]))
        assert reply.status_code == 200, reply.text
        state = reply.json()
    return state


def test_a_participant_goes_through_and_every_answer_is_stored(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = Participant(
            server.url,
            "flow",
            {
                "PROLIFIC_PID": "pid-1",
                "STUDY_ID": "s1",
                "SESSION_ID": "x1",
                "utm_source": "not recorded",
            },
        )
        assert p.start().status_code == 200
        state = p.state()
        assert state["trial_index"] == 0 and state["trial_count"] == 6
        assert state["trial"]["trial_type"] == "consent"
        assert state["completion"] is None
        seen = []
        while state["status"] == "active":
            trial = state["trial"]
            seen.append(trial["trial_id"])
            if trial["trial_id"] == "blocks[0].trials[1]":
                assert trial["spec"]["custom"] == {"kept": True}
            assert state["completion"] is None  # never shown before the last result is stored
            state = p.post(trial, _answer(trial)).json()
        assert state["status"] == "completed"
        assert state["completion"] == {
            "code": "CODE-123",
            "redirect_url": "https://example.org/done",
            "message": "Thank you! Your answers have been saved.",
        }
        assert seen[:2] == ["preExperiment[0]", "blocks[0].preTrials[0]"]
        assert seen[-1] == "blocks[0].postTrials[0]"

        files = exported_files(server.url, "flow")
        trials = csv_rows(files["trials.csv"])
        assert [r["trial_id"] for r in trials] == seen
        assert [r["trial_index"] for r in trials] == [str(i) for i in range(6)]
        assert {r["prolific_pid"] for r in trials} == {"pid-1"}
        survey = next(r for r in trials if r["trial_type"] == "survey")
        assert json.loads(survey["response"]) == {"answers": {"age": 33}}
        assert float(survey["rt"]) == 500.0
        assert all(r["experiment_version"] == trials[0]["experiment_version"] for r in trials)
        elapsed = [float(r["time_elapsed"]) for r in trials]
        assert elapsed == sorted(elapsed)
        sessions = csv_rows(files["sessions.csv"])
        assert len(sessions) == 1 and sessions[0]["status"] == "completed"
        assert json.loads(sessions[0]["url_params"]) == {
            "PROLIFIC_PID": "pid-1",
            "STUDY_ID": "s1",
            "SESSION_ID": "x1",
        }
        assert sessions[0]["study_id"] == "s1" and sessions[0]["prolific_session_id"] == "x1"

        # The same person cannot start again.
        again = Participant(server.url, "flow", {"PROLIFIC_PID": "pid-1"}).start()
        assert again.status_code == 409
        assert again.json()["detail"]["code"] == "already_participated"


def test_results_are_idempotent_and_ordered(tmp_path: Path, database_url: str) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "flow")
        p.start()
        first = p.state()["trial"]
        after = p.post(first, {"agreed": True}).json()
        # A retried post of the same trial stores nothing and returns the current state.
        for _ in range(3):
            retry = p.post(first, {"agreed": True})
            assert retry.status_code == 200 and retry.json()["trial_index"] == 1
        ahead = dict(after["trial"], trial_index=3)
        reply = p.post(ahead, {})
        assert reply.status_code == 409 and reply.json()["detail"]["code"] == "out_of_order"
        wrong = dict(after["trial"], trial_id="blocks[0].trials[0]")
        reply = p.post(wrong, {})
        assert reply.status_code == 409
        assert reply.json()["detail"]["errors"][0]["path"] == "trial_id"
        files = exported_files(server.url, "flow")
        assert len(csv_rows(files["trials.csv"])) == 1


def test_invalid_responses_are_refused_with_paths_and_nothing_is_lost(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path, shuffleBlocks=False)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "flow")
        p.start()
        state = p.post(p.state()["trial"], {"agreed": True}).json()
        state = p.post(state["trial"], {}).json()
        while state["trial"]["trial_type"] != "survey":
            state = p.post(state["trial"], _answer(state["trial"])).json()
        reply = p.post(state["trial"], {"answers": {"age": 5, "colour": "red"}})
        assert reply.status_code == 422
        detail = reply.json()["detail"]
        assert detail["code"] == "invalid_response"
        assert [e["path"] for e in detail["errors"]] == [
            "response.answers.colour",
            "response.answers.age",
        ]
        assert p.state()["trial_index"] == state["trial_index"]
        bad_body = p.http.post(
            f"/api/sessions/{p.session_id}/results", headers=p.headers, json={"trial_index": "x"}
        )
        assert bad_body.status_code == 422
        assert {e["path"] for e in bad_body.json()["detail"]["errors"]} == {
            "body.trial_index",
            "body.trial_id",
        }
        assert (
            len(csv_rows(exported_files(server.url, "flow")["trials.csv"])) == state["trial_index"]
        )


def test_resume_after_reload_and_from_another_browser(tmp_path: Path, database_url: str) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "flow", {"PROLIFIC_PID": "pid-r"})
        p.start()
        state = p.post(p.state()["trial"], {"agreed": True}).json()
        state = p.post(state["trial"], {}).json()
        session_id, token = p.session_id, p.token
        # Reload: the client sends its stored credentials.
        reload = p.start(resume=True)
        assert reload.json() == {"session_id": session_id, "token": token, "resumed": True}
        assert p.state()["trial"] == state["trial"]
        # Another browser with the same Prolific id but without the credentials is refused:
        # an id alone never hands a session over (tests/security/test_sessions.py).
        other = Participant(server.url, "flow", {"PROLIFIC_PID": "pid-r"})
        reply = other.start()
        assert reply.status_code == 409
        assert reply.json()["detail"]["code"] == "started_elsewhere"
        assert p.state()["trial"] == state["trial"]  # the token still works
        # A second person on the same browser (stored credentials, another Prolific id) gets
        # their own session.
        shared = Participant(server.url, "flow", {"PROLIFIC_PID": "pid-other"})
        shared.session_id, shared.token = session_id, token
        fresh = shared.start(resume=True).json()
        assert fresh["session_id"] != session_id and not fresh["resumed"]


def test_restart_and_block_policies(tmp_path: Path, database_url: str) -> None:
    restart = write_experiment(tmp_path / "r", slug="restart", resumePolicy="restart")
    block = write_experiment(tmp_path / "b", slug="block", resumePolicy="block")
    with running_server([restart, block], database_url) as server:
        p = Participant(server.url, "restart", {"workerId": "w1"})
        p.start()
        p.post(p.state()["trial"], {"agreed": True})
        old = p.session_id
        again = p.start(resume=True)
        assert again.status_code == 200 and not again.json()["resumed"]
        assert p.session_id != old and p.state()["trial_index"] == 0
        sessions = csv_rows(exported_files(server.url, "restart")["sessions.csv"])
        assert sorted(s["status"] for s in sessions) == ["abandoned", "active"]
        assert sorted((s["attempt"], s["status"]) for s in sessions) == [
            ("1", "abandoned"),
            ("2", "active"),
        ]

        b = Participant(server.url, "block", {"workerId": "w1"})
        b.start()
        refused = b.start(resume=True)
        assert refused.status_code == 409 and refused.json()["detail"]["code"] == "resume_blocked"
        assert Participant(server.url, "block", {"workerId": "w1"}).start().status_code == 409


def test_declining_consent_ends_the_session(tmp_path: Path, database_url: str) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "flow")
        p.start()
        consent = p.state()["trial"]
        state = p.post(consent, {"agreed": False}).json()
        assert state["status"] == "declined" and state["trial"] is None
        assert state["completion"] == {
            "code": None,
            "redirect_url": None,
            "message": "Declined, thanks.",
        }
        assert p.post(consent, {"agreed": False}).status_code == 200  # retry is harmless
        nxt = p.post(dict(consent, trial_index=1, trial_id="blocks[0].preTrials[0]"), {})
        assert nxt.status_code == 409 and nxt.json()["detail"]["code"] == "session_ended"


def test_large_bodies_are_accepted_up_to_the_configured_limit(
    tmp_path: Path, database_url: str
) -> None:
    # The default (1 MiB) is far above a real answer; a study that logs more raises it.
    path = write_experiment(tmp_path)
    env = {"REMOTEHRI_MAX_BODY_BYTES": str(8 * 1024 * 1024)}
    with running_server([path], database_url, env=env) as server:
        p = Participant(server.url, "flow")
        p.start()
        state = p.post(p.state()["trial"], {"agreed": True}).json()
        log = [{"t": i, "key": "ArrowUp", "x": i * 0.5} for i in range(120_000)]  # about 4 MB
        reply = p.post(state["trial"], {"log": log})
        assert reply.status_code == 200, reply.text[:300]
        trials = csv_rows(exported_files(server.url, "flow")["trials.csv"])
        assert len(json.loads(trials[1]["response"])["log"]) == 120_000


def test_unknown_experiment_and_bad_tokens(tmp_path: Path) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path)) as server:
        http = httpx.Client(base_url=server.url)
        missing = http.post("/api/experiments/nope/sessions", json={})
        assert missing.status_code == 404 and missing.json()["detail"]["code"] == "not_found"
        assert http.get("/api/sessions/abc").status_code == 401
        assert http.get("/api/admin/experiments/flow/export").status_code == 401
        assert http.get("/api/nothing").status_code == 404


def test_each_order_is_the_recorded_seeds_order(tmp_path: Path, database_url: str) -> None:
    from server.core.experiment_file import load_experiment
    from server.services.ordering import build_order

    path = write_experiment(tmp_path, shuffleBlocks=True)
    experiment = load_experiment(path)
    with running_server([path], database_url) as server:
        served: dict[str, list[str]] = {}
        for i in range(12):
            p = Participant(server.url, "flow", {"PROLIFIC_PID": f"o{i}"})
            p.start()
            state, ids = p.state(), []
            while state["status"] == "active":
                ids.append(state["trial"]["trial_id"])
                state = p.post(state["trial"], _answer(state["trial"])).json()
            served[p.session_id] = ids
        sessions = csv_rows(exported_files(server.url, "flow")["sessions.csv"])
    for row in sessions:
        expected = [t["trial_id"] for t in build_order(experiment, int(row["seed"]), None)]
        assert served[row["session_id"]] == expected
    assert len({tuple(ids) for ids in served.values()}) > 1  # shuffled per participant


@pytest.mark.parametrize("count", [30])
def test_conditions_are_balanced(tmp_path: Path, count: int) -> None:
    path = write_experiment(tmp_path, conditions=["assist", "manual", "mixed"])
    with running_server([path], sqlite_url(tmp_path)) as server:
        for i in range(count):
            Participant(server.url, "flow", {"PROLIFIC_PID": f"c{i}"}).start()
        sessions = csv_rows(exported_files(server.url, "flow")["sessions.csv"])
        counts = {
            c: sum(s["condition"] == c for s in sessions) for c in ("assist", "manual", "mixed")
        }
        assert counts == {"assist": 10, "manual": 10, "mixed": 10}


def test_values_no_backend_can_store_are_refused_with_paths(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = Participant(server.url, "flow")
        p.start()
        trial = p.state()["trial"]
        url = f"/api/sessions/{p.session_id}/results"
        body = (
            '{"trial_index":0,"trial_id":"preExperiment[0]","response":{"agreed":true,'
            '"x":"a\\u0000b","y":[1,NaN]},"client":{"k":Infinity}}'
        )
        reply = p.http.post(
            url, headers={**p.headers, "content-type": "application/json"}, content=body
        )
        assert reply.status_code == 422, reply.text
        assert [e["path"] for e in reply.json()["detail"]["errors"]] == [
            "response.x",
            "response.y[1]",
            "client.k",
        ]
        huge = p.http.post(
            url,
            headers={**p.headers, "content-type": "application/json"},
            content='{"trial_index":0,"trial_id":"preExperiment[0]",'
            '"response":{"agreed":true},"rt_ms":1e309}',
        )
        assert (
            huge.status_code == 422 and huge.json()["detail"]["errors"][0]["path"] == "body.rt_ms"
        )
        start = p.http.post(
            "/api/experiments/flow/sessions", json={"url_params": {"PROLIFIC_PID": "a\x00"}}
        )
        assert start.status_code == 422
        assert start.json()["detail"]["errors"][0]["path"] == "url_params.PROLIFIC_PID"
        assert p.post(trial, {"agreed": True}).status_code == 200  # nothing was half-stored
