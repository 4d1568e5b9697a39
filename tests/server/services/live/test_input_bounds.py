"""A participant's key flood is bounded: pending presses never grow past a few dozen, so a
tick's work does not grow with what one connection sends (issue 11)."""

from __future__ import annotations

import asyncio
import json
from collections import deque
from itertools import pairwise
from pathlib import Path
from typing import Any, cast

import pytest

from server.services.live.loop import LiveConnection
from server.services.live.protocol import MAX_EVENTS, MAX_PENDING_PRESSES, Input, KeyEvent
from server.services.live.ticks import InputState
from tests.server.services.live.live_fixtures import LiveClient, wait_for_steps
from tests.support import Participant, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")


def _presses(seq: int, keys: list[str]) -> Input:
    events = [KeyEvent(key=k, down=True, t=0.0) for k in keys]
    return Input(type="input", seq=seq, t=0.0, events=events)


def test_a_flood_of_presses_keeps_only_the_newest_few_dozen() -> None:
    state = InputState()
    for seq in range(200):
        state.apply(_presses(seq, ["ArrowRight"] * MAX_EVENTS), now=0.0)
    state.apply(_presses(200, ["ArrowUp"]), now=0.0)
    assert len(state.pressed) == MAX_PENDING_PRESSES
    taken = [state.take_pressed() for _ in range(MAX_PENDING_PRESSES + 3)]
    # One press of a key per tick (two quick presses make two moves), the newest kept, and
    # the last one (a different key) rides along with the last ArrowRight.
    assert taken[: MAX_PENDING_PRESSES - 2] == [["ArrowRight"]] * (MAX_PENDING_PRESSES - 2)
    assert taken[MAX_PENDING_PRESSES - 2] == ["ArrowRight", "ArrowUp"]
    assert taken[MAX_PENDING_PRESSES - 1 :] == [[]] * 4
    assert state.take_dropped() == 200 * MAX_EVENTS + 1 - MAX_PENDING_PRESSES
    assert state.take_dropped() == 0  # counted once, in the tick that logs it


def test_presses_a_person_makes_are_all_kept() -> None:
    state = InputState()
    state.apply(_presses(1, ["ArrowRight", "ArrowRight", "ArrowUp"]), now=0.0)
    state.apply(_presses(2, ["ArrowLeft"]), now=0.0)
    assert state.take_pressed() == ["ArrowRight"]
    assert state.take_pressed() == ["ArrowRight", "ArrowUp", "ArrowLeft"]
    assert state.take_pressed() == []
    assert state.take_dropped() == 0


class _BurstSocket:
    """A websocket whose messages have all arrived: like uvicorn's, ``receive`` then returns
    each one without yielding to the event loop."""

    def __init__(self, texts: list[str]) -> None:
        self.frames = deque({"type": "websocket.receive", "text": text} for text in texts)

    async def receive(self) -> dict[str, Any]:
        if self.frames:
            return self.frames.popleft()
        await asyncio.Event().wait()  # nothing more comes
        raise AssertionError


def test_a_burst_of_messages_is_taken_one_per_loop_turn() -> None:
    """A connection's receiver takes one message per loop turn, so a client that sends a
    burst never holds the event loop, and with it every other trial's ticks, until the whole
    burst is parsed."""
    events = [{"key": "ArrowUp", "down": True, "t": 0}] * MAX_EVENTS
    burst = [
        json.dumps({"v": 1, "type": "input", "seq": seq, "t": 0, "events": events})
        for seq in range(20)
    ]

    async def turns() -> list[int]:
        socket = _BurstSocket(burst)
        connection = LiveConnection(cast(Any, None), cast(Any, socket), "session", 0)
        receiver = asyncio.ensure_future(connection.receiver())
        seen = [connection.input.seq]
        for _ in range(2 * len(burst)):
            await asyncio.sleep(0)  # one turn of the loop for everybody else
            seen.append(connection.input.seq)
        receiver.cancel()
        return seen

    seen = asyncio.run(turns())
    assert seen[-1] == len(burst) - 1  # every message was taken
    assert all(later - earlier <= 1 for earlier, later in pairwise(seen)), seen


def _grid(folder: Path) -> Path:
    """A 100-cell corridor; in a folder of its own (the database may not lie among its media)."""
    folder.mkdir()
    path = folder / "grid.json"
    trial = {
        "stimulusType": "grid-world",
        "width": 100,
        "height": 1,
        "goalLocationX": 99,
        "goalLocationY": 0,
        "humanAgent": {"x": 0, "y": 0},
    }
    path.write_text(json.dumps({"slug": "live", "blocks": [{"trials": [trial]}]}))
    return path


def test_a_key_flood_moves_the_robot_at_most_the_pending_bound(tmp_path: Path) -> None:
    """200 messages of 64 key-downs (under the message rate) queue 32 moves, not 12,800: the
    robot stops after 32 ticks, and the first tick's log says how many presses were dropped."""
    with running_server(
        [_grid(tmp_path / "experiment")], f"sqlite:///{tmp_path / 'db.sqlite3'}", clock="lockstep"
    ) as server:
        participant = Participant(server.url, "live")
        participant.start()
        client = LiveClient(server.url, participant, 0)
        assert client.hello()["type"] == "welcome"
        for _ in range(200):
            client.hold([], ["ArrowRight"] * MAX_EVENTS)
        snapshot = client.step(MAX_PENDING_PRESSES + 20)
        assert snapshot["snapshot"]["human"]["x"] == MAX_PENDING_PRESSES
        client.close()
        steps = wait_for_steps(server.url, "live", participant.session_id, client.tick)
    assert steps[0]["input"]["dropped_presses"] == 200 * MAX_EVENTS - MAX_PENDING_PRESSES
    assert all("dropped_presses" not in s["input"] for s in steps[1:])
    moved = [s for s in steps if s["input"]["pressed"]]
    assert len(moved) == MAX_PENDING_PRESSES
