"""A live trial whose world raises on a tick, in the app itself (its log records are the test's):
an ``error`` naming the trial without a traceback, close 1011, the steps so far stored, the
failure logged with the session and the trial, and another participant's trial ticking on. A
bug of the loop itself ends the connection the same way (``internal_error``) and keeps the
trial current, so a reconnect resumes it.
"""

from __future__ import annotations

import json
import logging
import sqlite3
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketTestSession
from starlette.websockets import WebSocketDisconnect

from server.app import create_app
from server.core.experiment_file import load_experiment
from server.core.settings import Settings
from server.services.live.ticks import InputState
from stimuli.registry import REGISTRY
from stimuli.worlds.base import Command, StepResult, World
from tests.server.services.live.live_fixtures import write_experiment
from tests.support import Participant, sqlite_url

GRID_MODES = {
    "stimulusType": "grid-world-modes",
    "width": 5,
    "height": 1,
    "goalLocationX": 4,
    "goalLocationY": 0,
    "humanAgent": {"x": 0, "y": 0},
    "numModes": 2,
    "currentMode": 1,
}
SECRET = 'File "/srv/remotehri/stimuli/worlds/grid.py", line 42, in step'


class Doom:
    """Makes every world that first steps after ``arm`` raise on its ``after + 1``-th step; the
    worlds that stepped before (another participant's) step on."""

    def __init__(self, world_class: type[World]) -> None:
        self.real = world_class.step
        self.spared: set[int] = set()
        self.counts: dict[int, int] = {}
        self.after: int | None = None

    def arm(self, after: int) -> None:
        self.after = after

    def step(self, world: World, command: Command, dt: float) -> StepResult:
        if self.after is None:
            self.spared.add(id(world))
        elif id(world) not in self.spared:
            n = self.counts[id(world)] = self.counts.get(id(world), 0) + 1
            if n > self.after:
                # A multi-line text, as a careless exception's: the participant gets one line.
                raise RuntimeError(f"the world broke\nTraceback (most recent call last):\n{SECRET}")
        return self.real(world, command, dt)


@pytest.fixture
def doom(monkeypatch: pytest.MonkeyPatch) -> Doom:
    """The grid world's step, made to fail on demand (after the file loaded: its smoke run
    steps the world)."""
    factory = REGISTRY["grid-world-modes"].world
    assert factory is not None
    world_class = type(factory(REGISTRY["grid-world-modes"].spec.model_validate(GRID_MODES)))
    doom = Doom(world_class)
    monkeypatch.setattr(world_class, "step", lambda world, c, dt: doom.step(world, c, dt))
    return doom


@pytest.fixture
def client(tmp_path: Path) -> Iterator[TestClient]:
    text = {"stimulusType": "text-display", "text": "go"}
    path = write_experiment(tmp_path, "grid", [text, GRID_MODES, {**text, "text": "next"}])
    settings = Settings(database_url=sqlite_url(tmp_path), live_clock="lockstep")
    with TestClient(create_app(settings, [load_experiment(path)])) as test_client:
        yield test_client


def _at_live_trial(client: TestClient, pid: str) -> Participant:
    p = Participant("http://testserver", "grid", {"PROLIFIC_PID": pid})
    p.http = client
    assert p.start().status_code == 200
    state = p.post(p.state()["trial"], {}).json()
    assert state["trial"]["active"] and state["trial"]["trial_index"] == 1
    p.url_params["trial_id"] = state["trial"]["trial_id"]  # the test's note, never sent again
    return p


def _hello(ws: WebSocketTestSession, p: Participant) -> dict[str, Any]:
    ws.send_json({"v": 1, "type": "hello", "token": p.token})
    message: dict[str, Any] = ws.receive_json()
    return message


def _step(ws: WebSocketTestSession, ticks: int) -> dict[str, Any]:
    """Grant ``ticks`` ticks; the last one's snapshot, or the error that ended the trial."""
    ws.send_json({"v": 1, "type": "step", "ticks": ticks})
    while True:
        message: dict[str, Any] = ws.receive_json()
        if message["type"] == "error" or message["tick"] >= ticks:
            return message


def _close_code(ws: WebSocketTestSession) -> int:
    with pytest.raises(WebSocketDisconnect) as closed:
        ws.receive_json()
    return closed.value.code


class Stored:
    """Tells the test when the app's step writer has stored a batch (in its thread, after the
    transaction), so a test waits for the rows it expects instead of polling for them."""

    def __init__(self, client: TestClient, monkeypatch: pytest.MonkeyPatch) -> None:
        self.url: str = client.app.state.settings.database_url  # type: ignore[attr-defined]
        self.changed = threading.Condition()
        writer = client.app.state.live.writer  # type: ignore[attr-defined]
        store = writer._store

        def stored(grouped: Any) -> Any:
            try:
                return store(grouped)
            finally:
                with self.changed:
                    self.changed.notify_all()

        monkeypatch.setattr(writer, "_store", stored)

    def ticks(self, p: Participant) -> list[int]:
        """The ticks stored for ``p``'s live trial."""
        with sqlite3.connect(self.url.removeprefix("sqlite:///")) as db:
            rows = db.execute(
                "SELECT t.tick FROM trial_steps t JOIN participant_sessions s"
                " ON s.pk = t.session_pk WHERE s.id = ? AND t.trial_index = 1 ORDER BY t.tick",
                (p.session_id,),
            ).fetchall()
        return [tick for (tick,) in rows]

    def up_to(self, p: Participant, tick: int, timeout: float = 10.0) -> list[int]:
        """``p``'s stored ticks once the last is ``tick`` (or what is stored at the deadline)."""
        deadline = time.monotonic() + timeout
        with self.changed:
            while (ticks := self.ticks(p))[-1:] != [tick]:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return ticks
                self.changed.wait(remaining)
        return ticks


@pytest.fixture
def stored(client: TestClient, monkeypatch: pytest.MonkeyPatch) -> Stored:
    return Stored(client, monkeypatch)


def _leave(ws: WebSocketTestSession, stored: Stored, p: Participant, tick: int) -> None:
    """Close ``ws`` and wait until the server has stored ``p``'s steps up to ``tick``: the
    test client cancels the app's task right after it closes, mid-store (a real server lets
    the handler finish), and that cancellation escaped the test client as CancelledError in
    loaded runs."""
    ws.close(1000)
    stored.up_to(p, tick)


def _failed_response(client: TestClient, p: Participant) -> dict[str, Any]:
    url = client.app.state.settings.database_url  # type: ignore[attr-defined]
    with sqlite3.connect(url.removeprefix("sqlite:///")) as db:
        (text,) = db.execute(
            "SELECT r.response FROM trial_results r JOIN participant_sessions s"
            " ON s.pk = r.session_pk WHERE s.id = ? AND r.trial_index = 1",
            (p.session_id,),
        ).fetchone()
    response: dict[str, Any] = json.loads(text)
    return response


def test_a_world_that_raises_on_a_tick_ends_its_trial_with_an_error_and_1011(
    client: TestClient, doom: Doom, stored: Stored, caplog: pytest.LogCaptureFixture
) -> None:
    caplog.set_level(logging.ERROR)
    bystander = _at_live_trial(client, "bystander")
    p = _at_live_trial(client, "doomed")
    url = f"/ws/sessions/{bystander.session_id}/trials/1"
    with client.websocket_connect(url) as other:
        assert _hello(other, bystander)["type"] == "welcome"
        assert _step(other, 5)["tick"] == 5
        doom.arm(after=12)

        with client.websocket_connect(f"/ws/sessions/{p.session_id}/trials/1") as ws:
            welcome = _hello(ws, p)
            assert welcome["type"] == "welcome" and welcome["tick"] == 0
            error = _step(ws, 30)
            assert error["type"] == "error" and error["code"] == "trial_failed", error
            named = {
                "index": 1,
                "id": p.url_params["trial_id"],
                "stimulus_type": "grid-world-modes",
            }
            assert error["trial"] == named
            # One line: the exception's type and text, its line breaks gone.
            assert error["message"] == (
                "tick 13 failed: RuntimeError: the world broke Traceback (most recent call "
                f"last): {SECRET}"
            )
            assert _close_code(ws) == 1011

        # The other participant's trial ticks on.
        assert _step(other, 10)["tick"] == 15
        _leave(other, stored, bystander, 15)

    # The steps before the failure are stored, and the trial is stored as failed.
    assert stored.up_to(p, 12) == list(range(1, 13))
    response = _failed_response(client, p)
    assert response["failed"] is True and response["ticks"] == 12
    assert response["error"] == {"code": "trial_failed", "message": error["message"]}

    # The server's log names the session and the trial, with the traceback.
    [record] = [r for r in caplog.records if r.name == "server.services.live.trials"]
    assert record.levelno == logging.ERROR
    assert f"session={p.session_id} trial_index=1" in record.getMessage()
    assert "stimulus_type=grid-world-modes code=trial_failed" in record.getMessage()
    fields = {k: getattr(record, k) for k in ("session_id", "trial_index", "stimulus_type")}
    assert fields == {
        "session_id": p.session_id,
        "trial_index": 1,
        "stimulus_type": "grid-world-modes",
    }
    assert isinstance(record.exc_info, tuple) and record.exc_info[0] is RuntimeError

    # A reconnect does not meet the failure again: the session moved on.
    assert p.state()["trial_index"] == 2
    with client.websocket_connect(f"/ws/sessions/{p.session_id}/trials/1") as again:
        assert _hello(again, p)["code"] == "not_current"
        assert _close_code(again) == 4404


def test_a_bug_of_the_loop_ends_the_connection_with_1011_and_a_reconnect_resumes(
    client: TestClient,
    monkeypatch: pytest.MonkeyPatch,
    stored: Stored,
    caplog: pytest.LogCaptureFixture,
) -> None:
    caplog.set_level(logging.ERROR)
    p = _at_live_trial(client, "loop-bug")
    real_apply = InputState.apply

    def apply(self: InputState, message: Any, now: float) -> None:
        raise KeyError("seq")

    with client.websocket_connect(f"/ws/sessions/{p.session_id}/trials/1") as ws:
        assert _hello(ws, p)["type"] == "welcome"
        assert _step(ws, 20)["tick"] == 20
        monkeypatch.setattr(InputState, "apply", apply)
        ws.send_json({"v": 1, "type": "input", "seq": 1, "t": 0.0, "keys": [], "events": []})
        error: dict[str, Any] = ws.receive_json()
        assert error["code"] == "internal_error", error
        assert error["message"] == "the live trial stopped at tick 20: KeyError: 'seq'"
        assert (
            error["trial"]["index"] == 1 and error["trial"]["stimulus_type"] == "grid-world-modes"
        )
        assert _close_code(ws) == 1011
    assert stored.up_to(p, 20) == list(range(1, 21))
    [record] = [r for r in caplog.records if r.name == "server.services.live.trials"]
    assert f"session={p.session_id} trial_index=1" in record.getMessage()
    assert "code=internal_error" in record.getMessage()

    # The trial is still the session's: a reconnect resumes it where it stopped.
    monkeypatch.setattr(InputState, "apply", real_apply)
    assert p.state()["trial_index"] == 1
    with client.websocket_connect(f"/ws/sessions/{p.session_id}/trials/1") as again:
        welcome = _hello(again, p)
        assert welcome["type"] == "welcome" and welcome["resumed"] and welcome["tick"] == 20
        assert _step(again, 1)["tick"] == 21
        _leave(again, stored, p, 21)
