"""Live steps on their way to the database, through a real server process: a SIGKILL loses at
most half a second of a wall-clock trial's steps, and steps the database refuses end only
their own trial, which a reconnect resumes from its last stored step without a gap."""

from __future__ import annotations

from pathlib import Path

import pytest
from sqlalchemy import func, select
from websockets.exceptions import ConnectionClosed

from server.core.db import Database
from server.persistence.models import TrialStep
from tests.server.services.live.live_fixtures import (
    LiveClient,
    stored_steps,
    wait_for_steps,
    write_point_robot_experiment,
)
from tests.support import Participant, ServerProcess, new_postgres_database, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

#: The promise: a crash loses at most half a second of steps (30 ticks at 60 Hz).
LOST_AT_MOST = 30


def _at_live_trial(url: str, pid: str) -> Participant:
    p = Participant(url, "live", {"PROLIFIC_PID": pid})
    p.start()
    state = p.post(p.state()["trial"], {}).json()
    assert state["trial"]["active"] and state["trial"]["trial_index"] == 1
    return p


def test_a_sigkill_loses_at_most_half_a_second_of_a_wall_clock_trial(
    tmp_path: Path, database_url: str
) -> None:
    path = write_point_robot_experiment(tmp_path)
    server = ServerProcess([path], database_url).start()
    try:
        p = _at_live_trial(server.url, "sigkill")
        client = LiveClient(server.url, p, 1)
        assert client.hello()["clock"] == "wall"
        while client.tick < 100:  # a second and a half, several hand-overs to the writer
            client.hold([])
            client.recv()
        server.kill()
        seen = client.tick  # the server ticked at least this far
    finally:
        server.stop()
    database = Database(database_url)
    try:
        with database.reader() as db:
            stored = db.scalar(select(func.max(TrialStep.tick))) or 0
            count = db.scalar(select(func.count()).select_from(TrialStep))
    finally:
        database.dispose()
    assert stored >= seen - LOST_AT_MOST, (seen, stored)
    assert count == stored  # ticks 1..stored, each once


@pytest.mark.postgres
def test_steps_the_database_refuses_end_only_their_trial_and_a_reconnect_resumes(
    tmp_path: Path,
) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], new_postgres_database(), clock="lockstep") as server:
        p = _at_live_trial(server.url, "refused")
        bystander = LiveClient(server.url, _at_live_trial(server.url, "bystander"), 1)
        assert bystander.hello()["type"] == "welcome"
        client = LiveClient(server.url, p, 1)
        client.hello()
        client.drive(["d"], 0.5)
        wait_for_steps(server.url, "live", p.session_id, 30)
        # PostgreSQL's JSONB holds no NUL character: the rows logging this key are refused.
        client.hold(["\x00"])
        client.step(3)
        error = client.until("error")
        assert error["code"] == "storage_failed", error
        assert "could not be stored" in error["message"]
        with pytest.raises(ConnectionClosed) as closed:
            client.until("never")
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1011

        # The other trial of the process ticked on and kept its steps.
        assert bystander.drive(["d"], 0.5)["type"] == "snapshot"
        bystander.close()

        again = LiveClient(server.url, p, 1)
        welcome = again.hello()
        assert welcome["resumed"] and welcome["tick"] == 30
        done = again.drive(["d"], 3.0)
        assert done["type"] == "done" and done["success"], done
        ticks = [int(s["tick"]) for s in stored_steps(server.url, "live", p.session_id)]
        assert ticks == list(range(1, len(ticks) + 1))
