"""Hostile live-trial messages: every one is answered with an ``error`` naming what was
expected, or applied; the connection stays up, the trial keeps ticking with finite snapshots,
and the next connection is served as well as the first."""

from __future__ import annotations

import json
import math
from collections.abc import Iterator
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from server.services.live.protocol import MAX_MESSAGE_BYTES
from tests.server.services.live.live_fixtures import LiveClient, write_point_robot_experiment
from tests.support import Participant, ServerProcess

MESSAGE_TYPES = ["hello", "input", "visibility", "ping", "step", "welcome", "", "INPUT"]
FIELDS = ["v", "seq", "t", "keys", "events", "axes", "buttons", "pressure", "hidden", "ticks"]

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([10**400, -(10**400), 2**63, -1, 0, 601, 10**6]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=40),
    st.sampled_from(["\u0000", "\ud800", "a" * 5000, "ArrowUp", "mode:1"]),
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=70) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=80,
)
shaped = st.fixed_dictionaries(
    {"type": st.sampled_from(MESSAGE_TYPES)},
    optional={name: values for name in FIELDS},
)
#: A text frame: a message shaped like the protocol's with hostile fields, any JSON, or no JSON;
#: within the frame size (a bigger one ends the connection with 1009, as tests/security/
#: test_limits.py checks).
frames = st.one_of(
    shaped.map(json.dumps),
    values.map(json.dumps),
    st.text(max_size=200),
    st.just("{" * 5000 + "}" * 5000),
    st.just('{"type": "input", "seq": 1, "t": 0, "keys": ["a", "a"], "seq": 2}'),
).filter(lambda frame: len(frame.encode("utf-8", "surrogatepass")) <= MAX_MESSAGE_BYTES)


@pytest.fixture(scope="module")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    experiment = write_point_robot_experiment(tmp_path_factory.mktemp("wsfuzz"))
    database = tmp_path_factory.mktemp("wsfuzz-db") / "fuzz.sqlite3"
    process = ServerProcess([experiment], f"sqlite:///{database}", clock="lockstep").start()
    yield process
    process.stop()


def _finite(value: Any) -> bool:
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(_finite(v) for v in value.values())
    if isinstance(value, list):
        return all(_finite(v) for v in value)
    return True


def _refuse_constants(token: str) -> float:
    raise AssertionError(f"the server sent {token}: not JSON")


@settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(batch=st.lists(frames, min_size=1, max_size=15))
def test_hostile_frames_get_errors_and_the_trial_goes_on(
    server: ServerProcess, batch: list[str]
) -> None:
    participant = Participant(server.url, "live")
    assert participant.start().status_code == 200
    participant.answer_current()  # the text trial; trial 1 is the point robot
    client = LiveClient(server.url, participant, 1)
    try:
        assert client.hello()["type"] == "welcome"
        for frame in batch:
            client.ws.send(frame)
        # One valid step after the batch: every frame before it has been read by then.
        client.send({"type": "step", "ticks": 1})
        while True:
            raw = client.ws.recv(timeout=10)
            assert isinstance(raw, str)
            message = json.loads(raw, parse_constant=_refuse_constants)
            if message["type"] == "error":
                assert message["code"] and message["message"], message
                continue
            assert message["type"] in ("snapshot", "pong", "done"), message
            assert _finite(message), message
            if message["type"] in ("snapshot", "done"):
                break
    finally:
        client.close()
