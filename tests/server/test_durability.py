"""Crashes and scale-out: SIGKILL loses no accepted result; two servers share one PostgreSQL."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.server.flow_fixtures import write_experiment
from tests.server.test_participant_flow import _answer, _export, _rows
from tests.support import Participant, ServerProcess, new_postgres_database


def test_sigkill_mid_experiment_loses_nothing_and_the_participant_resumes(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path)
    server = ServerProcess([path], database_url).start()
    try:
        p = Participant(server.url, "flow", {"PROLIFIC_PID": "crash"})
        p.start()
        answered = []
        state = p.state()
        for _ in range(3):
            answered.append(state["trial"]["trial_id"])
            reply = p.post(state["trial"], _answer(state["trial"]))
            assert reply.status_code == 200  # accepted: it must survive the crash
            state = reply.json()
        server.kill()
    finally:
        server.stop()

    restarted = ServerProcess([path], database_url, port=server.port).start()
    try:
        p.http = type(p.http)(base_url=restarted.url, timeout=30)
        assert p.start(resume=True).json()["resumed"]
        resumed = p.state()
        assert resumed["trial_index"] == 3 and resumed["trial"] == state["trial"]
        rows = _rows(_export(restarted.url, "flow")["trials.csv"])
        assert [r["trial_id"] for r in rows] == answered
        while resumed["status"] == "active":
            resumed = p.post(resumed["trial"], _answer(resumed["trial"])).json()
        assert len(_rows(_export(restarted.url, "flow")["trials.csv"])) == 6
    finally:
        restarted.stop()


@pytest.mark.postgres
def test_two_server_processes_on_one_postgres_start_on_one_finish_on_the_other(
    tmp_path: Path,
) -> None:
    path = write_experiment(tmp_path)
    url = new_postgres_database()
    a = ServerProcess([path], url).start()
    b = ServerProcess([path], url).start()
    try:
        on_a = Participant(a.url, "flow", {"PROLIFIC_PID": "scale"})
        on_a.start()
        state = on_a.state()
        for _ in range(2):
            state = on_a.post(state["trial"], _answer(state["trial"])).json()
        on_b = Participant(b.url, "flow", {"PROLIFIC_PID": "scale"})
        on_b.session_id, on_b.token = on_a.session_id, on_a.token
        assert on_b.start(resume=True).json()["resumed"]
        state_b = on_b.state()
        assert state_b["trial"] == state["trial"]
        # Alternate between the two servers to the end; each post goes to a different process.
        clients = [on_b, on_a]
        i = 0
        while state_b["status"] == "active":
            state_b = clients[i % 2].post(state_b["trial"], _answer(state_b["trial"])).json()
            i += 1
        assert state_b["status"] == "completed"
        for server in (a, b):
            rows = _rows(_export(server.url, "flow")["trials.csv"])
            assert [int(r["trial_index"]) for r in rows] == list(range(6))
    finally:
        a.stop()
        b.stop()
