"""Live trials end to end: a real server process, a real websocket, the step log."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import pytest
from websockets.exceptions import ConnectionClosed

from server.services.live.protocol import Snapshot
from tests.server.services.live.live_fixtures import (
    LiveClient,
    wait_for_steps,
    write_point_robot_experiment,
)
from tests.support import Participant, csv_rows, exported_files, running_server, sqlite_url

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")


def _to_live_trial(server_url: str, pid: str) -> Participant:
    """A participant past the opening text, at the live trial (index 1)."""
    p = Participant(server_url, "live", {"PROLIFIC_PID": pid})
    p.start()
    state = p.post(p.state()["trial"], {}).json()
    assert state["trial"]["active"] and state["trial"]["trial_index"] == 1
    return p


def test_a_point_robot_trial_runs_live_and_every_tick_is_logged(
    tmp_path: Path, database_url: str
) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], database_url) as server:
        p = _to_live_trial(server.url, "live-1")
        client = LiveClient(server.url, p, 1)
        welcome = client.hello()
        assert welcome["type"] == "welcome" and not welcome["resumed"]
        assert welcome["tick_hz"] == 60 and welcome["control"]["axes"] == ["x", "y", "theta"]
        assert welcome["control"]["keys"]["d"] == "+x"
        assert welcome["clock"] == "wall"
        client.send({"type": "step", "ticks": 5})  # only a lock-step server takes steps
        assert "needs a lock-step server" in client.until("error")["message"]
        start = welcome["snapshot"]["pose"]
        # Holding the +y key in the x mode moves nothing (the mode restriction, through the loop).
        still = client.drive(["w"], 0.3)
        assert still["type"] == "snapshot" and still["snapshot"]["pose"] == start
        Snapshot.model_validate(still)  # frames keep the protocol's shape
        done = client.drive(["d"], 3.0)
        assert done["type"] == "done", done
        assert done["success"] is True
        assert done["summary"]["success"] is True and done["summary"]["goal_name"] == "mug"
        assert done["state"]["status"] == "completed"
        with pytest.raises(ConnectionClosed) as closed:
            client.recv()
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1000
        assert p.state()["status"] == "completed"

        files = exported_files(server.url, "live")
        trials = csv_rows(files["trials.csv"])
        live = next(r for r in trials if r["trial_type"] == "point-robot-modes")
        assert live["success"] == "true"
        assert 0.9 < float(live["time_s"]) < 3.5
        steps = csv_rows(files["steps.csv"])
        ticks = [int(s["tick"]) for s in steps]
        assert ticks == list(range(1, len(ticks) + 1))  # every tick, none lost or doubled
        assert float(steps[-1]["t"]) == pytest.approx(float(live["time_s"]), abs=1e-6)
        last = json.loads(steps[-1]["snapshot"])
        assert last["pose"]["x"] == pytest.approx(0.5, abs=0.03)
        assert json.loads(steps[-1]["events"])[-1]["kind"] == "goal"
        assert {"keys", "seq", "stale"} <= set(json.loads(steps[len(steps) // 2]["input"]))
        moving = [s for s in steps if json.loads(s["command"])["velocity"][0] == 1.0]
        assert moving, "the held key reached the world as a command"


def test_stale_input_and_hidden_tabs_stop_the_robot(tmp_path: Path) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = _to_live_trial(server.url, "stale")
        client = LiveClient(server.url, p, 1)
        client.hello()
        client.hold(["d"])  # one input, then silence
        client.pump(0.6)
        client.send({"type": "visibility", "hidden": True})
        client.drive(["d"], 0.3)  # hidden: held keys do nothing
        client.close()
        steps = wait_for_steps(server.url, "live", p.session_id, client.tick)
    moving = [s for s in steps if s["command"]["velocity"][0] != 0]
    # 250 ms of silence at 60 Hz: the robot moved for the first 15 ticks (0.25 s of trial
    # time) and then stopped; hidden, the held key did nothing either.
    assert [int(s["tick"]) for s in moving] == list(range(1, 16))
    assert all(s["input"]["stale"] for s in steps[15:])
    assert len(steps) == client.tick == 36 + 18


def test_a_reconnect_resumes_from_the_last_logged_tick(tmp_path: Path, database_url: str) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], database_url, clock="lockstep") as server:
        p = _to_live_trial(server.url, "resume")
        first = LiveClient(server.url, p, 1)
        first.hello()
        moved = first.drive(["d"], 0.4)
        first.close()
        wait_for_steps(server.url, "live", p.session_id, moved["tick"])
        second = LiveClient(server.url, p, 1)
        welcome = second.hello()
        assert welcome["resumed"] is True
        assert welcome["tick"] == moved["tick"] == 24
        assert welcome["snapshot"] == moved["snapshot"]
        done = second.drive(["d"], 3.0)
        assert done["type"] == "done" and done["success"]
        steps = csv_rows(exported_files(server.url, "live")["steps.csv"])
        ticks = [int(s["tick"]) for s in steps]
        assert ticks == list(range(1, len(ticks) + 1))


def test_protocol_errors_get_clear_answers_and_the_server_keeps_serving(tmp_path: Path) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = _to_live_trial(server.url, "errors")
        bystander = _to_live_trial(server.url, "bystander")
        other = LiveClient(server.url, bystander, 1)
        assert other.hello()["type"] == "welcome"

        wrong_token = LiveClient(server.url, p, 1)
        wrong_token.token = "nope"
        error = wrong_token.hello()
        assert error == {
            "v": 1,
            "type": "error",
            "code": "unauthorized",
            "message": "unknown session or wrong token",
            "path": None,
        }
        with pytest.raises(ConnectionClosed) as closed:
            wrong_token.recv()
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4401

        not_first = LiveClient(server.url, p, 1)
        not_first.send({"type": "ping", "t": 1})
        assert not_first.recv()["code"] == "unauthorized"

        wrong_trial = LiveClient(server.url, p, 0)
        assert wrong_trial.hello()["code"] == "not_current"
        with pytest.raises(ConnectionClosed) as closed:
            wrong_trial.recv()
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4404

        client = LiveClient(server.url, p, 1)
        assert client.hello()["type"] == "welcome"
        client.send("{not json")
        assert client.until("error")["message"] == "the message is not JSON"
        client.send({"type": "teleport"})
        assert "expected a message with type" in client.until("error")["message"]
        client.send({"type": "input", "seq": "one", "t": 0})
        bad = client.until("error")
        assert bad["path"] == "seq"
        # No device produces NaN or an infinity, and no backend stores them in JSON.
        client.send('{"v": 1, "type": "input", "seq": 1, "t": 0, "axes": [0.5, NaN]}')
        assert client.until("error")["path"] == "axes[1]"
        client.send('{"v": 1, "type": "input", "seq": 1, "t": 0, "pressure": -Infinity}')
        assert client.until("error")["path"] == "pressure"
        client.send({"type": "ping", "t": 5})
        assert client.until("pong")["t"] == 5  # still served after the errors

        client.send("x" * (70 * 1024))
        with pytest.raises(ConnectionClosed) as closed:
            client.until("never")
        assert closed.value.rcvd is not None and closed.value.rcvd.code in (1009, 4400)

        binary = LiveClient(server.url, p, 1)
        binary.hello()
        binary.ws.send(b"\x00\x01")
        assert "not binary" in binary.until("error")["message"]
        with pytest.raises(ConnectionClosed) as closed:
            binary.until("never")
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 1003

        flooder = LiveClient(server.url, p, 1)
        flooder.hello()
        with pytest.raises(ConnectionClosed) as closed:
            for i in range(2000):
                flooder.send({"type": "ping", "t": i})
            flooder.until("never")
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4429

        # The bystander's trial ran through all of it.
        assert other.drive(["d"], 3.0)["type"] == "done"


def test_a_second_window_takes_the_trial_over(tmp_path: Path) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = _to_live_trial(server.url, "two-windows")
        old = LiveClient(server.url, p, 1)
        old.hello()
        new = LiveClient(server.url, p, 1)
        assert new.hello()["type"] == "welcome"
        with pytest.raises(ConnectionClosed) as closed:
            old.drive(["d"], 2.0)
            old.until("never", timeout=3)
        assert closed.value.rcvd is not None and closed.value.rcvd.code == 4409
        assert new.drive(["d"], 3.0)["type"] == "done"
        steps = list(
            csv.DictReader(
                io.StringIO(exported_files(server.url, "live")["steps.csv"].lstrip("\ufeff"))
            )
        )
        ticks = [int(s["tick"]) for s in steps]
        assert len(ticks) == len(set(ticks))


def test_a_live_trial_cannot_be_skipped_over_http(tmp_path: Path) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path)) as server:
        p = _to_live_trial(server.url, "skipper")
        reply = p.post(p.state()["trial"], {"skipped": True})
        assert reply.status_code == 409 and reply.json()["detail"]["code"] == "live_trial"
        assert f"/ws/sessions/{p.session_id}/trials/1" in reply.json()["detail"]["message"]


def test_quick_presses_are_queued_not_merged(tmp_path: Path) -> None:
    path = tmp_path / "grid.json"
    path.write_text(
        json.dumps(
            {
                "slug": "live",
                "blocks": [
                    {
                        "trials": [
                            {"stimulusType": "text-display", "text": "go"},
                            {
                                "stimulusType": "grid-world",
                                "width": 6,
                                "height": 1,
                                "goalLocationX": 5,
                                "goalLocationY": 0,
                                "humanAgent": {"x": 0, "y": 0},
                            },
                        ]
                    }
                ],
            }
        )
    )
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = _to_live_trial(server.url, "presses")
        client = LiveClient(server.url, p, 1)
        welcome = client.hello()
        assert welcome["t"] == 0.0
        client.hold([], ["ArrowRight"] * 5)  # five presses in one message: five moves
        done = client.until("done", timeout=5)
        assert done["success"] and done["summary"]["moves"] == 5
