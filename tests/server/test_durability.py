"""Crashes and scale-out: SIGKILL loses no accepted result, and ``remotehri simulate``'s bots
ride out the crash and the restart; two servers share one PostgreSQL."""

from __future__ import annotations

import json
import os
import socketserver
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, cast

import pytest
from sqlalchemy import func, select

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import ParticipantSession, TrialResult, TrialStep
from server.services.export import step_rows, trial_rows
from stimuli.registry import REGISTRY
from tests.server.flow_fixtures import write_experiment
from tests.server.test_participant_flow import _answer
from tests.support import (
    ADMIN_HEADERS,
    REPO,
    Participant,
    ServerProcess,
    csv_rows,
    exported_files,
    new_postgres_database,
    passive_demo,
)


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
        rows = csv_rows(exported_files(restarted.url, "flow")["trials.csv"])
        assert [r["trial_id"] for r in rows] == answered
        while resumed["status"] == "active":
            resumed = p.post(resumed["trial"], _answer(resumed["trial"])).json()
        assert len(csv_rows(exported_files(restarted.url, "flow")["trials.csv"])) == 6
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
            rows = csv_rows(exported_files(server.url, "flow")["trials.csv"])
            assert [int(r["trial_index"]) for r in rows] == list(range(6))
    finally:
        a.stop()
        b.stop()


# -- simulate through a SIGKILL -------------------------------------------------------------

SLUG = "durable"
BOTS = 3
#: The live trial runs to its time limit: 8 s, 480 ticks. A crash before this many stored
#: steps hits it well before its end.
EARLY = 300
#: How long the test waits for simulate (seconds) before it calls the run stuck.
DEADLINE_S = 240


def _durable_experiment(folder: Path) -> Path:
    """The passive demo with one live point-robot trial after its two opening pages, one that
    runs to its time limit (0.9 m at 0.02 m/s takes 45 s), so every bot is in it for 480
    ticks, then at the pages that follow."""
    folder.mkdir()
    document = json.loads(passive_demo(folder).read_text())
    document["slug"] = SLUG
    robot = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
        "goals": [{"x": 0.8, "y": 0.8, "theta": 0.0, "name": "mug"}],
        "maxLinearSpeed": 0.02,
        "timeLimit": 8,
    }
    document["blocks"].insert(0, {"blockName": "Live", "trials": [robot]})
    path = folder / "durable.json"
    path.write_text(json.dumps(document))
    return path


class _Unavailable(socketserver.StreamRequestHandler):
    """Reads one request's head and answers 503 with ``Retry-After: 0``."""

    def handle(self) -> None:
        self.connection.settimeout(5)
        try:
            while self.rfile.readline() not in (b"\r\n", b"\n", b""):
                pass
            self.wfile.write(
                b"HTTP/1.1 503 Service Unavailable\r\nRetry-After: 0\r\n"
                b"Content-Length: 0\r\nConnection: close\r\n\r\n"
            )
        except OSError:
            return
        stand_in = cast(StandIn, self.server)
        with stand_in.lock:
            stand_in.knocks += 1
            if stand_in.knocks >= stand_in.wanted:
                stand_in.enough.set()


class StandIn(socketserver.ThreadingTCPServer):
    """Holds a dead server's port and answers every request 503, as a proxy in front of a
    restarting server does; ``enough`` is set after ``wanted`` requests."""

    allow_reuse_address = True
    daemon_threads = True

    def __init__(self, port: int, wanted: int) -> None:
        super().__init__(("127.0.0.1", port), _Unavailable)
        self.wanted = wanted
        self.knocks = 0
        self.lock = threading.Lock()
        self.enough = threading.Event()


@contextmanager
def standing_in(port: int, wanted: int) -> Iterator[StandIn]:
    with StandIn(port, wanted) as stand_in:
        thread = threading.Thread(target=stand_in.serve_forever, args=(0.02,), daemon=True)
        thread.start()
        try:
            yield stand_in
        finally:
            stand_in.shutdown()
            thread.join(10)


@dataclass
class _Simulation:
    """``remotehri simulate`` running against ``server``, its output in ``output``."""

    server: ServerProcess
    run: subprocess.Popen[bytes]
    output: Path
    database: Database

    def log(self) -> str:
        """What simulate printed: its report, then the end of its stderr."""
        err = self.output.with_suffix(".err").read_text(errors="replace")[-3000:]
        return self.output.read_text(errors="replace") + "\n--- stderr ---\n" + err

    def until(self, condition: Callable[[], bool], what: str) -> None:
        """Poll ``condition`` while simulate runs (each wait: until simulate ends or 20 ms
        pass), for at most ``DEADLINE_S``."""
        deadline = time.monotonic() + DEADLINE_S
        while not condition():
            try:
                self.run.wait(timeout=0.02)
            except subprocess.TimeoutExpired:
                assert time.monotonic() < deadline, f"no {what} in {DEADLINE_S} s"
                continue
            pytest.fail(f"simulate ended (code {self.run.returncode}) before {what}:\n{self.log()}")

    def crash(self) -> tuple[dict[Any, Any], dict[Any, Any]]:
        """SIGKILL the server; hold its port (``StandIn``) until the bots still at work have
        knocked more often than the old bots' 4 attempts each allowed; start it again on the
        same port and database. What the crash left stored (``_stored``)."""
        self.server.kill()
        # The old bots tried a request 4 times (in 0.75 s) and a live trial once.
        knocks = 4 * sum(session.status == "active" for session in self.sessions()) + 1
        with standing_in(self.server.port, knocks) as stand_in:
            stored = _stored(self.database)
            self.until(stand_in.enough.is_set, f"{knocks} requests to the stand-in")
        old = self.server
        self.server = ServerProcess(old.experiments, old.database_url, old.port, clock=old.clock)
        old.stop()
        self.server.start()
        return stored

    def sessions(self) -> list[Any]:
        """(pk, status, current index, trial order) of every session."""
        with self.database.reader() as db:
            return list(
                db.execute(
                    select(
                        ParticipantSession.pk,
                        ParticipantSession.status,
                        ParticipantSession.current_index,
                        ParticipantSession.trial_order,
                    )
                )
            )


def _early_in_a_live_trial(database: Database) -> bool:
    """Whether some live trial has stored steps, fewer than ``EARLY``, and no result."""
    with database.reader() as db:
        stepped = db.execute(
            select(TrialStep.session_pk, TrialStep.trial_index, func.count()).group_by(
                TrialStep.session_pk, TrialStep.trial_index
            )
        ).all()
        done = set(db.execute(select(TrialResult.session_pk, TrialResult.trial_index)))
    return any((pk, index) not in done and count < EARLY for pk, index, count in stepped)


def _at_the_pages_after(simulation: _Simulation, live_ids: set[str]) -> bool:
    """Whether some bot is at a page after its live trial with three pages still to go."""
    return any(
        status == "active"
        and order[index]["trial_id"] not in live_ids
        and any(entry["trial_id"] in live_ids for entry in order[:index])
        and index + 3 <= len(order)
        for _pk, status, index, order in simulation.sessions()
    )


def _stored(database: Database) -> tuple[dict[Any, Any], dict[Any, Any]]:
    """(results by (session, trial index), steps by (session, trial index, tick)) as stored."""
    with database.reader() as db:
        results = {
            (r["session_id"], r["trial_index"]): (r["trial_id"], r["response"])
            for r in trial_rows(db, SLUG)
        }
        steps = {
            (s["session_id"], s["trial_index"], s["tick"]): (s["snapshot"], s["input"])
            for s in step_rows(db, SLUG)
        }
    return results, steps


def test_simulate_rides_out_sigkills_and_restarts_losing_and_duplicating_nothing(
    tmp_path: Path, database_url: str
) -> None:
    path = _durable_experiment(tmp_path / "experiment")
    live_ids = {
        trial_id
        for trial_id, definition in load_experiment(path).trials.items()
        if REGISTRY[definition.trial_type].world is not None
    }
    server = ServerProcess([path], database_url, clock="lockstep").start()
    output = tmp_path / "simulate.out"
    token = ADMIN_HEADERS["Authorization"].removeprefix("Bearer ")
    command = [sys.executable, "-m", "server.cli", "simulate", str(path), "--server", server.url]
    command += ["--participants", str(BOTS), "--seed", "3", "--retry-for", "60"]
    with output.open("wb") as out, output.with_suffix(".err").open("wb") as err:
        run = subprocess.Popen(
            command,
            cwd=REPO,
            stdout=out,
            stderr=err,
            env={**os.environ, "REMOTEHRI_ADMIN_TOKEN": token},
        )
    simulation = _Simulation(server, run, output, Database(database_url))
    try:
        # Once inside the live trial (its websocket drops), once at the pages (requests).
        simulation.until(lambda: _early_in_a_live_trial(simulation.database), "live trial")
        crashes = [simulation.crash()]
        simulation.until(lambda: _at_the_pages_after(simulation, live_ids), "pages after it")
        crashes.append(simulation.crash())
        run.wait(timeout=DEADLINE_S)
        report = simulation.log()
        assert run.returncode == 0, report
        assert f"participants  {BOTS} started, {BOTS} completed of {BOTS}" in report, report
        recovery = next(line for line in report.splitlines() if "recovery" in line)
        assert "HTTP 503" in recovery and "websocket HTTP 503" in recovery, recovery
        assert "live reconnects" in recovery, recovery
        assert f"verified: {BOTS} sessions" in report and "0 lost, 0 duplicated" in report
        export = exported_files(simulation.server.url, SLUG, "json")
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
        simulation.database.dispose()
        simulation.server.stop()
    for results_at_crash, steps_at_crash in crashes:
        _assert_whole(export, results_at_crash, steps_at_crash, live_ids)


def _assert_whole(
    export: dict[str, str],
    results_at_crash: dict[Any, Any],
    steps_at_crash: dict[Any, Any],
    live_ids: set[str],
) -> None:
    """Every session completed with one result per trial; what a crash left stored is all
    there, unchanged; every live trial's ticks run 1..n once each (n: the steps its result
    counts), so the ticks stepped but not yet stored at the crash were driven again from the
    last stored one, and none is missing or doubled."""
    sessions = json.loads(export["sessions.json"])
    trials = json.loads(export["trials.json"])
    steps = json.loads(export["steps.json"])
    assert len(sessions) == BOTS and {s["status"] for s in sessions} == {"completed"}
    for session in sessions:
        indices = [t["trial_index"] for t in trials if t["session_id"] == session["session_id"]]
        assert sorted(indices) == list(range(session["trial_count"])), session
    results = {(t["session_id"], t["trial_index"]): (t["trial_id"], t["response"]) for t in trials}
    assert results_at_crash.items() <= results.items()
    stepped = {
        (s["session_id"], s["trial_index"], s["tick"]): (s["snapshot"], s["input"]) for s in steps
    }
    assert len(stepped) == len(steps)
    assert steps_at_crash and steps_at_crash.items() <= stepped.items()
    ticks: dict[tuple[str, int], list[int]] = {}
    for step in steps:
        ticks.setdefault((step["session_id"], step["trial_index"]), []).append(step["tick"])
    live = {key: response for key, (trial_id, response) in results.items() if trial_id in live_ids}
    assert len(live) == BOTS and set(ticks) == set(live)
    for key, response in live.items():
        assert sorted(ticks[key]) == list(range(1, response["steps"] + 1)), key
