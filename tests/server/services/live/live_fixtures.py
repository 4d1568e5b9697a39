"""A point-robot experiment and a websocket participant for the live-trial tests."""

from __future__ import annotations

import contextlib
import json
import time
from pathlib import Path
from typing import Any

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from tests.support import Participant, csv_rows, exported_files


def write_experiment(folder: Path, slug: str, trials: list[dict[str, Any]]) -> Path:
    """An experiment of one block holding ``trials``, written to ``folder/<slug>.json``."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{slug}.json"
    name = slug.capitalize()
    path.write_text(
        json.dumps({"experimentName": name, "slug": slug, "blocks": [{"trials": trials}]})
    )
    return path


def write_point_robot_experiment(folder: Path, slug: str = "live") -> Path:
    """One text trial, one point-robot trial (start 0.2 m left of the goal, x mode first)."""
    document = {
        "experimentName": "Live test",
        "slug": slug,
        "blocks": [
            {
                "blockName": "live",
                "trials": [
                    {"stimulusType": "text-display", "text": "go"},
                    {
                        "stimulusType": "point-robot-modes",
                        "workspaceWidth": 1.0,
                        "workspaceHeight": 1.0,
                        "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
                        "goals": [{"x": 0.5, "y": 0.5, "theta": 0.0, "name": "mug"}],
                        "positionThreshold": 0.03,
                        "maxLinearSpeed": 0.3,
                        "timeLimit": 30,
                    },
                ],
            }
        ],
    }
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{slug}.json"
    path.write_text(json.dumps(document))
    return path


class LiveClient:
    """A participant's websocket to one live trial, on either clock.

    On a lock-step server (``welcome.clock``) every wait is in ticks the client grants: ``pump``
    and ``drive`` step the trial for their duration in trial time and ``until`` steps until
    the message comes, so nothing waits on the wall clock; on a wall-clock server they read for
    that long in real time, as a browser would.
    """

    def __init__(self, base_url: str, participant: Participant, trial_index: int) -> None:
        url = base_url.replace("http://", "ws://")
        self.ws: ClientConnection = connect(
            f"{url}/ws/sessions/{participant.session_id}/trials/{trial_index}", open_timeout=10
        )
        self.token = participant.token
        self.seq = 0
        self.lockstep = False
        self.tick_hz = 60.0
        self.tick = 0
        #: The newest snapshot or done.
        self.last: dict[str, Any] = {}

    def send(self, message: dict[str, Any] | str) -> None:
        """Send ``message``; after the server has ended the trial and closed the socket, input is
        dropped, as a browser's would be (the ``done`` before the close is still to be read)."""
        with contextlib.suppress(ConnectionClosed):
            self.ws.send(message if isinstance(message, str) else json.dumps({"v": 1, **message}))

    def recv(self, timeout: float = 5.0) -> dict[str, Any]:
        message: dict[str, Any] = json.loads(self.ws.recv(timeout=timeout))
        if message["type"] in ("snapshot", "done"):
            self.last = message
            self.tick = int(message.get("tick", self.tick))
        return message

    def hello(self) -> dict[str, Any]:
        self.send({"type": "hello", "token": self.token})
        welcome = self.recv()
        if welcome["type"] == "welcome":
            self.lockstep = welcome["clock"] == "lockstep"
            self.tick_hz, self.tick = float(welcome["tick_hz"]), int(welcome["tick"])
        return welcome

    def hold(self, keys: list[str], pressed: list[str] | None = None) -> None:
        self.seq += 1
        events = [{"key": k, "down": True, "t": time.monotonic() * 1000} for k in pressed or []]
        self.send(
            {
                "type": "input",
                "seq": self.seq,
                "t": time.monotonic() * 1000,
                "keys": keys,
                "events": events,
            }
        )

    def step(self, ticks: int) -> dict[str, Any]:
        """Lock-step: grant ``ticks`` ticks; the snapshot of the last of them, or done (or the
        error the server answered the step with)."""
        assert self.lockstep, "step needs a lock-step server (running_server(clock='lockstep'))"
        target = self.tick + ticks
        self.send({"type": "step", "ticks": ticks})
        while True:
            message = self.recv()
            if message["type"] == "done" or message["type"] == "error":
                return message
            if message["type"] == "snapshot" and self.tick >= target:
                return message

    def ticks(self, seconds: float) -> int:
        return max(1, round(seconds * self.tick_hz))

    def until(self, kind: str, timeout: float = 10.0) -> dict[str, Any]:
        """Skip messages until one of ``kind`` arrives (in lock-step, granting ticks one at a
        time while waiting for a snapshot or done)."""
        deadline = time.monotonic() + timeout
        while True:
            if self.lockstep and kind in ("snapshot", "done") and self.last.get("type") != "done":
                message = self.step(1)
            else:
                message = self.recv(max(0.1, deadline - time.monotonic()))
            if message["type"] == kind:
                return message
            assert time.monotonic() < deadline, f"no {kind} in {timeout} s (last: {message})"

    def pump(self, seconds: float) -> dict[str, Any]:
        """Let the trial run for ``seconds`` (less if it ends); the last snapshot or done."""
        if self.lockstep:
            if self.last.get("type") != "done":
                self.step(self.ticks(seconds))
            return self.last
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0 and self.last.get("type") != "done":
            try:
                self.recv(timeout=left)
            except (TimeoutError, ConnectionClosed):
                break
        return self.last

    def drive(self, keys: list[str], seconds: float) -> dict[str, Any]:
        """Hold ``keys`` for ``seconds`` (re-sending input every 50 ms, 3 ticks); the last
        snapshot or done."""
        if self.lockstep:
            end = self.tick + self.ticks(seconds)
            while self.tick < end and not self.done():
                self.hold(keys)
                self.step(min(3, end - self.tick))
            return self.last
        end_t = time.monotonic() + seconds
        while (left := end_t - time.monotonic()) > 0 and not self.done():
            self.hold(keys)
            self.pump(min(0.05, left))
        return self.last

    def done(self) -> bool:
        return self.last.get("type") == "done"

    def close(self) -> None:
        self.ws.close()


def stored_steps(base_url: str, slug: str, session_id: str) -> list[dict[str, Any]]:
    """The session's rows of the export's steps.csv, JSON columns decoded."""
    rows: list[dict[str, Any]] = [
        r
        for r in csv_rows(exported_files(base_url, slug)["steps.csv"])
        if r["session_id"] == session_id
    ]
    for row in rows:
        for column in ("input", "command", "events", "snapshot", "assistance"):
            row[column] = json.loads(row[column]) if row[column] else None
    return rows


def wait_for_steps(
    base_url: str, slug: str, session_id: str, tick: int, timeout: float = 20.0
) -> list[dict[str, Any]]:
    """Poll the export until the session's steps reach ``tick`` (the server stores the last
    ones when the connection ends, off the event loop); those steps."""
    deadline = time.monotonic() + timeout
    while True:
        rows = stored_steps(base_url, slug, session_id)
        if rows and max(int(r["tick"]) for r in rows) >= tick:
            return rows
        # Each export takes a round trip to the server: the poll paces itself.
        assert time.monotonic() < deadline, f"steps up to tick {tick} not stored in {timeout} s"
