"""A live trial whose world fails: a clear error, close 1011, the steps kept, the trial stored as
failed and the session moved on, so a reconnect does not meet the same failure forever.

The files validate (every live trial is smoke-run when it loads), so the failures come where a
deployment meets them: a stored snapshot that the world's current code cannot restore, or that
restores into a state its next tick cannot step, or that holds an infinity (SQLite's JSON
keeps one), e.g. after the world changed between two versions of the server.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from websockets.exceptions import ConnectionClosed

from tests.server.services.live.live_fixtures import (
    LiveClient,
    stored_steps,
    wait_for_steps,
    write_experiment,
    write_point_robot_experiment,
)
from tests.support import Participant, csv_rows, exported_files, running_server, sqlite_url

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

GRID_MODES = {
    "stimulusType": "grid-world-modes",
    "width": 5,
    "height": 1,
    "goalLocationX": 4,
    "goalLocationY": 0,
    "humanAgent": {"x": 0, "y": 0},
    "numModes": 2,
    "currentMode": 1,
    "tickTime": 600,
}


def _grid_experiment(folder: Path) -> Path:
    """A text, the grid trial (index 1), and a text to move on to."""
    text = {"stimulusType": "text-display", "text": "go"}
    return write_experiment(folder, "grid", [text, GRID_MODES, {**text, "text": "next"}])


def _at_live_trial(url: str, slug: str, pid: str) -> Participant:
    p = Participant(url, slug, {"PROLIFIC_PID": pid})
    p.start()
    state = p.post(p.state()["trial"], {}).json()
    assert state["trial"]["active"] and state["trial"]["trial_index"] == 1
    return p


def _tamper_last_step(database_url: str, p: Participant, change: Callable[[Any], Any]) -> None:
    """Rewrite the snapshot of the session's last stored step with ``change`` (as a server of
    another version might have stored it)."""
    with sqlite3.connect(database_url.removeprefix("sqlite:///")) as db:
        pk, tick, text = db.execute(
            "SELECT s.pk, t.tick, t.snapshot FROM trial_steps t JOIN participant_sessions s"
            " ON s.pk = t.session_pk WHERE s.id = ? ORDER BY t.tick DESC LIMIT 1",
            (p.session_id,),
        ).fetchone()
        snapshot = change(json.loads(text))
        db.execute(
            "UPDATE trial_steps SET snapshot = ? WHERE session_pk = ? AND tick = ?",
            (json.dumps(snapshot), pk, tick),
        )


def _closed_with(client: LiveClient) -> int:
    with pytest.raises(ConnectionClosed) as closed:
        while True:
            client.recv()
    assert closed.value.rcvd is not None
    return closed.value.rcvd.code


def _failed_result(url: str, slug: str, p: Participant) -> dict[str, Any]:
    files = exported_files(url, slug)
    rows = [r for r in csv_rows(files["trials.csv"]) if r["session_id"] == p.session_id]
    live = next(r for r in rows if r["trial_index"] == "1")
    events = [r for r in csv_rows(files["events.csv"]) if r["session_id"] == p.session_id]
    assert [e["trial_index"] for e in events if e["kind"] == "live_trial_failed"] == ["1"]
    response: dict[str, Any] = json.loads(live["response"])
    return response


def _reconnect_is_not_current(url: str, p: Participant) -> None:
    again = LiveClient(url, p, 1)
    assert again.hello()["code"] == "not_current"
    assert _closed_with(again) == 4404


def test_a_tick_that_raises_ends_the_trial_and_the_session_moves_on(tmp_path: Path) -> None:
    database_url = sqlite_url(tmp_path)
    path = _grid_experiment(tmp_path)
    with running_server([path], database_url, clock="lockstep") as server:
        p = _at_live_trial(server.url, "grid", "tick-fails")
        bystander = LiveClient(server.url, _at_live_trial(server.url, "grid", "bystander"), 1)
        assert bystander.hello()["type"] == "welcome"
        first = LiveClient(server.url, p, 1)
        first.hello()
        first.pump(0.5)
        first.close()
        wait_for_steps(server.url, "grid", p.session_id, 30)
        # Mode 7 of a two-mode world: it restores, and the first move it tries raises.
        _tamper_last_step(database_url, p, lambda s: {**s, "mode": 7})

        second = LiveClient(server.url, p, 1)
        welcome = second.hello()
        assert welcome["type"] == "welcome" and welcome["resumed"] and welcome["tick"] == 30
        second.pump(0.2)  # ticks without a move run
        second.hold([], pressed=["ArrowRight"])
        error = second.step(1)
        assert error["type"] == "error" and error["code"] == "trial_failed", error
        assert error["message"].startswith("tick 43 failed: IndexError"), error
        assert _closed_with(second) == 1011

        # The session moved on, and another connection's trial ticks on.
        state = p.state()
        assert state["status"] == "active" and state["trial_index"] == 2
        assert bystander.step(5)["type"] == "snapshot"
        _reconnect_is_not_current(server.url, p)

        # Every step before the failure is kept, this connection's too; the result says why.
        steps = stored_steps(server.url, "grid", p.session_id)
        assert [int(s["tick"]) for s in steps] == list(range(1, 43))
        response = _failed_result(server.url, "grid", p)
        assert response["success"] is False and response["failed"] is True
        assert response["error"] == {"code": "trial_failed", "message": error["message"]}
        assert response["ticks"] == 42


def test_a_trial_failing_on_its_first_tick_after_a_resume_stores_the_time_it_failed_at(
    tmp_path: Path,
) -> None:
    database_url = sqlite_url(tmp_path)
    path = _grid_experiment(tmp_path)
    with running_server([path], database_url, clock="lockstep") as server:
        p = _at_live_trial(server.url, "grid", "fails-at-once")
        first = LiveClient(server.url, p, 1)
        first.hello()
        first.pump(0.5)
        first.close()
        wait_for_steps(server.url, "grid", p.session_id, 30)
        _tamper_last_step(database_url, p, lambda s: {**s, "mode": 7})

        second = LiveClient(server.url, p, 1)
        assert second.hello()["tick"] == 30
        second.hold([], pressed=["ArrowRight"])
        error = second.step(1)  # no tick of this connection got through
        assert error["message"].startswith("tick 31 failed"), error
        response = _failed_result(server.url, "grid", p)
        assert response["ticks"] == 30
        assert response["time_s"] == pytest.approx(0.5)  # the resumed trial's time, not 0


@pytest.mark.parametrize(
    ("experiment", "tamper", "said"),
    [
        # A snapshot the world refuses to restore (its mode names no mode of the trial).
        ("point-robot", lambda s: {**s, "mode": 99}, "snapshot mode 99 does not name"),
        # A snapshot that restores into a world whose state is not finite.
        ("grid", lambda s: {**s, "time": float("inf")}, "NaN or infinity at time"),
    ],
)
def test_a_trial_that_cannot_be_resumed_is_stored_as_failed_not_retried_forever(
    tmp_path: Path, experiment: str, tamper: Callable[[Any], Any], said: str
) -> None:
    database_url = sqlite_url(tmp_path)
    if experiment == "grid":
        path = _grid_experiment(tmp_path)
    else:
        path = write_point_robot_experiment(tmp_path, experiment)
    with running_server([path], database_url, clock="lockstep") as server:
        p = _at_live_trial(server.url, experiment, "open-fails")
        first = LiveClient(server.url, p, 1)
        first.hello()
        first.pump(0.3)
        first.close()
        wait_for_steps(server.url, experiment, p.session_id, 18)
        _tamper_last_step(database_url, p, tamper)

        second = LiveClient(server.url, p, 1)
        error = second.hello()
        assert error["type"] == "error" and error["code"] == "trial_failed", error
        assert error["message"].startswith("the trial could not start: "), error
        assert said in error["message"], error
        assert _closed_with(second) == 1011

        state = p.state()
        if experiment == "grid":
            assert state["status"] == "active" and state["trial_index"] == 2
        else:  # the point-robot trial was the last one
            assert state["status"] == "completed"
        _reconnect_is_not_current(server.url, p)
        steps = stored_steps(server.url, experiment, p.session_id)
        assert [int(s["tick"]) for s in steps] == list(range(1, 19))
        response = _failed_result(server.url, experiment, p)
        assert response["failed"] is True and response["error"]["message"] == error["message"]
