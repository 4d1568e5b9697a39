"""Sessions cannot be taken over by whoever knows a participant id: only the stored
credentials resume one; another device gets a 409, or a flagged new attempt where the
experiment allows it. On SQLite and PostgreSQL, over the REST API and RemoteHRI's routes."""

from __future__ import annotations

import json
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import httpx
import pytest
from alembic import command
from sqlalchemy import text

from server.core.db import Database
from server.persistence.schema import alembic_config, upgrade
from tests.server.flow_fixtures import write_experiment
from tests.support import Participant, csv_rows, exported_files, remotehri_files, running_server

PID = {"PROLIFIC_PID": "victim-pid"}


def _refused(reply: httpx.Response, code: str) -> None:
    assert reply.status_code == 409, reply.text
    assert reply.json()["detail"]["code"] == code
    assert reply.json()["detail"]["message"]


def _victim(base_url: str, slug: str) -> tuple[Participant, dict[str, Any]]:
    """A participant with a PROLIFIC_PID who has answered the consent trial."""
    victim = Participant(base_url, slug, dict(PID))
    assert victim.start().status_code == 200
    state = victim.post(victim.state()["trial"], {"agreed": True}).json()
    return victim, state


@pytest.mark.parametrize("policy", ["resume", "restart"])
def test_a_participant_id_alone_never_takes_a_session_over(
    tmp_path: Path, database_url: str, policy: str
) -> None:
    path = write_experiment(tmp_path / "e", slug="flow", resumePolicy=policy)
    with running_server([path], database_url) as server:
        victim, state = _victim(server.url, "flow")

        # The id alone, a wrong token, and the victim's id with someone else's session.
        attacker = Participant(server.url, "flow", dict(PID))
        _refused(attacker.start(), "started_elsewhere")
        attacker.session_id, attacker.token = victim.session_id, "guessed"
        _refused(attacker.start(resume=True), "started_elsewhere")
        other = Participant(server.url, "flow", {"PROLIFIC_PID": "attacker"})
        assert other.start().status_code == 200
        attacker.session_id, attacker.token = other.session_id, other.token
        _refused(attacker.start(resume=True), "started_elsewhere")
        # RemoteHRI's start, without a cookie and with a forged one.
        legacy = httpx.Client(base_url=server.url, timeout=30)
        _refused(legacy.get("/startExperiment", params=PID), "started_elsewhere")
        legacy.cookies.set("remotehri_session", f"{victim.session_id}.guessed")
        _refused(legacy.get("/startExperiment", params=PID), "started_elsewhere")

        # The victim's token still works, and so does their reload.
        assert victim.state()["trial"] == state["trial"]
        token = victim.token
        reload = victim.start(resume=True)
        assert reload.status_code == 200
        if policy == "resume":
            assert reload.json() == {
                "session_id": victim.session_id,
                "token": token,
                "resumed": True,
            }
        sessions = csv_rows(exported_files(server.url, "flow")["sessions.csv"])
        mine = [s for s in sessions if s["external_id"] == PID["PROLIFIC_PID"]]
        expected = ["active"] if policy == "resume" else ["abandoned", "active"]
        assert [s["status"] for s in mine] == expected


def test_another_device_gets_a_flagged_new_attempt_when_the_experiment_allows_it(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path / "e", slug="flow", crossDeviceStart="new-attempt")
    with running_server([path], database_url) as server:
        victim, state = _victim(server.url, "flow")
        second = Participant(server.url, "flow", dict(PID))
        started = second.start()
        assert started.status_code == 200 and started.json()["resumed"] is False
        assert second.session_id != victim.session_id
        assert second.state()["trial_index"] == 0
        third = httpx.Client(base_url=server.url, timeout=30)
        assert third.get("/startExperiment", params=PID).status_code == 200
        # Nobody's token was replaced.
        assert victim.state()["trial"] == state["trial"]
        assert second.post(second.state()["trial"], {"agreed": True}).status_code == 200

        files = exported_files(server.url, "flow")
        sessions = {s["session_id"]: s for s in csv_rows(files["sessions.csv"])}
        first, repeat = sessions[victim.session_id], sessions[second.session_id]
        assert (first["attempt"], first["repeat_of"]) == ("1", "")
        assert (repeat["attempt"], repeat["repeat_of"]) == ("2", victim.session_id)
        assert {s["attempt"] for s in sessions.values()} == {"1", "2", "3"}
        assert all(s["status"] == "active" for s in sessions.values())
        events = csv_rows(files["events.csv"])
        flagged = [e for e in events if e["kind"] == "repeated_attempt"]
        assert flagged[0]["session_id"] == second.session_id
        assert json.loads(flagged[0]["payload"])["repeat_of"] == victim.session_id
        assert any(
            e["kind"] == "repeated_elsewhere" and e["session_id"] == victim.session_id
            for e in events
        )
        trials = csv_rows(files["trials.csv"])
        assert sorted((t["session_id"], t["attempt"]) for t in trials) == sorted(
            [(victim.session_id, "1"), (second.session_id, "2")]
        )
        (document,) = [
            json.loads(d)
            for n, d in exported_files(server.url, "flow", "remotehri").items()
            if n != "codebook.json" and json.loads(d)["SessionID"] == second.session_id
        ]
        assert (document["Attempt"], document["RepeatOf"]) == (2, victim.session_id)

        # Once one attempt is finished, the id has taken part: no further start or resume.
        while (current := victim.state())["status"] == "active":
            trial = current["trial"]
            answer = {"answers": {"age": 30}} if trial["trial_type"] == "survey" else {}
            assert victim.post(trial, answer).status_code == 200
        _refused(Participant(server.url, "flow", dict(PID)).start(), "already_participated")
        _refused(second.start(resume=True), "already_participated")
        assert victim.start(resume=True).json()["resumed"] is True  # shows their completion


def test_hostile_session_ids_and_tokens_are_401_not_500(tmp_path: Path, database_url: str) -> None:
    source = next(p for p in remotehri_files() if p.name == "Experiment_GW.json")
    with running_server([source], database_url) as server:
        http = httpx.Client(base_url=server.url, timeout=30, headers={"Connection": "close"})
        for session_id in ("%00", "a%00b", "%C3%A9", "x" * 500):
            reply = http.get(f"/api/sessions/{session_id}", headers={"Authorization": "Bearer t"})
            assert reply.status_code in (400, 401), reply.text  # a NUL may be refused earlier
        for resume, status in [
            ('{"session_id": "a\\u0000", "token": "t"}', 200),
            ('{"session_id": "a", "token": "\\u0000"}', 200),
            ('{"session_id": "a", "token": "\\ud800"}', 422),
        ]:
            start = http.post(
                "/api/experiments/experiment-gw/sessions",
                content='{"url_params": {}, "resume": ' + resume + "}",
                headers={"content-type": "application/json"},
            )
            assert start.status_code == status, start.text
        # A quoted cookie value is unescaped: "\\000" is a NUL.
        cookie = {"Cookie": 'remotehri_session="\\000a.b"'}
        for reply in (
            http.post("/getNextStimulus", json={}, headers=cookie),
            http.get("/startExperiment", headers=cookie),
        ):
            assert reply.status_code in (200, 401), reply.text


def test_the_migration_numbers_the_attempts_of_restarted_sessions(database_url: str) -> None:
    database = Database(database_url)
    config = alembic_config(database)
    with database.engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, "0003")
        connection.execute(
            text(
                "INSERT INTO experiment_versions (version, slug, name, document, first_loaded_at)"
                " VALUES ('v', 'flow', 'Flow', '{}', CURRENT_TIMESTAMP)"
            )
        )
        for pk, external_id, status in [
            (1, "w1", "abandoned"),
            (2, "w2", "active"),
            (3, "w1", "abandoned"),
            (4, None, "active"),
            (5, "w1", "active"),
        ]:
            connection.execute(
                text(
                    "INSERT INTO participant_sessions (pk, id, token_hash, experiment_slug,"
                    " experiment_version, seed, trial_order, current_index, current_started_at,"
                    " status, external_id, url_params, via, started_at, updated_at) VALUES"
                    " (:pk, :id, 'h', 'flow', 'v', 1, '[]', 0, CURRENT_TIMESTAMP, :status,"
                    " :external_id, '{}', 'api', CURRENT_TIMESTAMP, CURRENT_TIMESTAMP)"
                ),
                {"pk": pk, "id": f"s{pk}", "status": status, "external_id": external_id},
            )
    upgrade(database)
    with database.engine.connect() as connection:
        rows = connection.execute(
            text("SELECT id, attempt, repeat_of FROM participant_sessions ORDER BY pk")
        ).all()
    database.dispose()
    assert [tuple(r) for r in rows] == [
        ("s1", 1, None),
        ("s2", 1, None),
        ("s3", 2, "s1"),
        ("s4", 1, None),
        ("s5", 3, "s3"),
    ]


@pytest.mark.parametrize("cross_device", ["refuse", "new-attempt"])
def test_concurrent_starts_of_one_id_take_turns(
    tmp_path: Path, database_url: str, cross_device: str
) -> None:
    path = write_experiment(tmp_path / "e", slug="flow", crossDeviceStart=cross_device)
    with running_server([path], database_url) as server:

        def start(_: int) -> httpx.Response:
            return httpx.post(
                f"{server.url}/api/experiments/flow/sessions",
                json={"url_params": dict(PID)},
                timeout=30,
            )

        with ThreadPoolExecutor(8) as pool:
            replies = list(pool.map(start, range(8)))
        statuses = sorted(r.status_code for r in replies)
        sessions = csv_rows(exported_files(server.url, "flow")["sessions.csv"])
        if cross_device == "refuse":
            assert statuses == [200] + [409] * 7, [r.text for r in replies]
            assert len(sessions) == 1
        else:
            assert statuses == [200] * 8, [r.text for r in replies]
            assert sorted(int(s["attempt"]) for s in sessions) == list(range(1, 9))


@pytest.mark.parametrize("policy", ["resume", "block"])
def test_a_retried_start_with_its_start_key_gets_the_session_it_made(
    tmp_path: Path, database_url: str, policy: str
) -> None:
    path = write_experiment(tmp_path / "e", slug="flow", resumePolicy=policy)
    with running_server([path], database_url) as server:
        url = f"{server.url}/api/experiments/flow/sessions"
        key = "k" * 16 + "-retry_0"

        def start(params: dict[str, str], start_key: str | None) -> httpx.Response:
            return httpx.post(url, json={"url_params": params, "start_key": start_key})

        lost = start(PID, key).json()  # its answer never reached the participant
        retry = start(PID, key)
        assert retry.status_code == 200, retry.text
        assert retry.json()["session_id"] == lost["session_id"] and retry.json()["resumed"]
        headers = {"Authorization": f"Bearer {retry.json()['token']}"}
        state = httpx.get(f"{server.url}/api/sessions/{lost['session_id']}", headers=headers)
        assert state.status_code == 200 and state.json()["trial_index"] == 0
        # The key is no credential for anybody else: another key, no key, another person.
        code = "resume_blocked" if policy == "block" else "started_elsewhere"
        _refused(start(PID, "x" * 16), code)
        _refused(start(PID, None), code)
        other = start({"PROLIFIC_PID": "someone-else"}, key)
        assert other.status_code == 200 and other.json()["session_id"] != lost["session_id"]
        assert start(PID, key).json()["session_id"] == lost["session_id"]
        anonymous = start({}, "a" * 20).json()
        assert start({}, "a" * 20).json()["session_id"] == anonymous["session_id"]
        for bad in ("short", "x" * 129, "not a key!" * 2):
            reply = start(PID, bad)
            assert reply.status_code == 422 and reply.json()["detail"]["errors"][0]["path"] == (
                "body.start_key"
            )
        sessions = csv_rows(exported_files(server.url, "flow")["sessions.csv"])
        assert [s["status"] for s in sessions if s["external_id"] == "victim-pid"] == ["active"]
