"""A point-robot experiment and a websocket participant for the live-trial tests."""

from __future__ import annotations

import contextlib
import json
import time
from pathlib import Path
from typing import Any

from websockets.exceptions import ConnectionClosed
from websockets.sync.client import ClientConnection, connect

from tests.support import Participant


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
    """A participant's websocket to one live trial."""

    def __init__(self, base_url: str, participant: Participant, trial_index: int) -> None:
        url = base_url.replace("http://", "ws://")
        self.ws: ClientConnection = connect(
            f"{url}/ws/sessions/{participant.session_id}/trials/{trial_index}", open_timeout=10
        )
        self.token = participant.token
        self.seq = 0

    def send(self, message: dict[str, Any] | str) -> None:
        """Send ``message``; after the server has ended the trial and closed the socket, input is
        dropped, as a browser's would be (the ``done`` before the close is still to be read)."""
        with contextlib.suppress(ConnectionClosed):
            self.ws.send(message if isinstance(message, str) else json.dumps({"v": 1, **message}))

    def recv(self, timeout: float = 5.0) -> dict[str, Any]:
        message: dict[str, Any] = json.loads(self.ws.recv(timeout=timeout))
        return message

    def hello(self) -> dict[str, Any]:
        self.send({"type": "hello", "token": self.token})
        return self.recv()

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

    def until(self, kind: str, timeout: float = 10.0) -> dict[str, Any]:
        """Skip messages until one of ``kind`` arrives."""
        deadline = time.monotonic() + timeout
        while True:
            message = self.recv(max(0.1, deadline - time.monotonic()))
            if message["type"] == kind:
                return message

    def drive(self, keys: list[str], seconds: float) -> dict[str, Any]:
        """Hold ``keys`` for ``seconds`` (re-sending input every 50 ms); return the last snapshot."""
        last: dict[str, Any] = {}
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.hold(keys)
            stop = time.monotonic() + 0.05
            while time.monotonic() < stop:
                try:
                    message = self.recv(timeout=0.05)
                except TimeoutError:
                    break
                if message["type"] in ("snapshot", "done"):
                    last = message
                if message["type"] == "done":
                    return last
        return last

    def close(self) -> None:
        self.ws.close()
