"""The participant benchmark's load generator (benchmarks/load/participants.mjs) against its bare
Node server: every participant runs RemoteHRI's client flow to the end on its own cookie."""

from __future__ import annotations

import json
import socket
import subprocess
import time
from collections.abc import Iterator

import pytest

from tests.support import REPO, free_port, remotehri_files

LOAD = REPO / "benchmarks" / "load"


def _listening(port: int) -> bool:
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) == 0


@pytest.fixture
def bare_server() -> Iterator[str]:
    experiment = next(p for p in remotehri_files() if p.name == "Experiment.json")
    port = free_port()
    process = subprocess.Popen(
        ["node", str(LOAD / "bare_server.mjs"), str(experiment)],
        env={"PORT": str(port), "PATH": "/usr/bin:/usr/local/bin:/bin"},
    )
    try:
        deadline = time.monotonic() + 10
        while not _listening(port):
            assert process.poll() is None, "bare_server.mjs exited"
            assert time.monotonic() < deadline, "bare_server.mjs is not listening after 10 s"
        yield f"http://127.0.0.1:{port}"
    finally:
        process.terminate()
        process.wait(10)


def _generate(config: dict[str, object]) -> dict[str, object]:
    done = subprocess.run(
        ["node", str(LOAD / "participants.mjs")],
        input=json.dumps(config),
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    report: dict[str, object] = json.loads(done.stdout)
    return report


@pytest.mark.parametrize("batches", [0, 2, 3])
def test_every_participant_runs_remotehris_client_flow_on_its_own_cookie(
    bare_server: str, batches: int
) -> None:
    # The bare server answers /getNextStimulus only for the cookie /startExperiment set, and
    # counts a position per cookie: a shared or lost jar would fail or skip trials.
    report = _generate(
        {
            "base_url": bare_server,
            "flow": "legacy",
            "concurrency": 3,
            "participants": 7,
            "source_addresses": True,
            "batches": batches,
        }
    )
    assert report["errors"] == {}
    assert report["participants"] == {
        "run": 7,
        "started": 7,
        "finished": 7,
        "ended": 7,
        "failed": 0,
        "answers": 7 * 6,  # Experiment.json: 6 trials
        "batches": 7 * 2 * batches,  # 2 continuous-world trials
    }
    endpoints = report["endpoints"]
    assert isinstance(endpoints, dict)
    counts = {name: summary["count"] for name, summary in endpoints.items()}
    expected = {"name": 7, "start": 7, "stimulus": 7, "answer": 42, "end": 7}
    assert counts == expected | ({"batch": 7 * 2 * batches} if batches else {})
    assert report["requests"] == sum(counts.values()) == report["requests_total"]


def test_a_refused_request_fails_its_participant_and_is_reported() -> None:
    # Nothing listens on the port: every participant fails at its first request.
    report = _generate(
        {
            "base_url": f"http://127.0.0.1:{free_port()}",
            "flow": "legacy",
            "concurrency": 2,
            "participants": 2,
        }
    )
    participants = report["participants"]
    assert isinstance(participants, dict)
    assert participants["failed"] == 2 and participants["finished"] == 0
    assert report["errors"] == {"name transport": 2}
