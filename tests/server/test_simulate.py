"""``remotehri simulate``: plausible answers pass the server's validation; bots lose nothing."""

from __future__ import annotations

import asyncio
import contextlib
import csv
import json
import random
import re
import signal
import sqlite3
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from datetime import UTC, datetime
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

import pytest

from server.bot_retry import Backoff, GaveUp, RetryPolicy, RetryTally, retry_after_s
from server.cli import main
from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.live_bots import _LiveDriver, drive_live_trial
from server.services.catalog import Catalog
from server.services.export import session_rows, trial_rows, write_export
from server.simulate import (
    PARTICIPANT_SIDE,
    UNSEEN,
    BotBehaviour,
    BotRecord,
    SimulationError,
    _BotFailure,
    _Run,
    check_loopback,
    plausible_response,
    run_simulation,
    simulate,
    verify_rows,
    verify_through_sessions,
)
from server.simulate_progress import progress_line
from stimuli.registry import REGISTRY
from stimuli.types.bots import plausible_answer
from tests.server.services.live.live_fixtures import write_point_robot_experiment
from tests.support import (
    ADMIN_HEADERS,
    DEMO,
    REPO,
    Participant,
    passive_demo,
    remotehri_files,
    running_server,
    sqlite_url,
)

ADMIN_TOKEN = ADMIN_HEADERS["Authorization"].removeprefix("Bearer ")

QUESTIONS: list[dict[str, Any]] = [
    {"id": "text", "type": "text"},
    {"id": "text_optional", "type": "text", "required": False},
    {"id": "textarea", "type": "textarea"},
    {"id": "number_unbounded", "type": "number"},
    {"id": "number_range", "type": "number", "min": 1, "max": 9},
    {"id": "number_min_only", "type": "number", "min": -5},
    {"id": "number_max_step", "type": "number", "max": 3, "step": 0.5},
    {"id": "number_fine_step", "type": "number", "min": 0.1, "max": 0.35, "step": 0.05},
    {"id": "number_narrow", "type": "number", "min": 0.2, "max": 0.4},
    {"id": "slider_default", "type": "slider"},
    {"id": "slider_unit", "type": "slider", "min": 0, "max": 1},
    {"id": "slider_point", "type": "slider", "min": 10, "max": 10},
    {"id": "slider_tlx", "type": "slider", "min": 0, "max": 100, "step": 5, "initial": 50},
    {"id": "slider_odd_step", "type": "slider", "min": 3, "max": 20, "step": 7},
    {"id": "dropdown", "type": "dropdown", "options": ["a", "b", "c"]},
    {"id": "single", "type": "single", "options": ["yes", "no"]},
    {"id": "multiple_one", "type": "multiple", "options": ["only"]},
    {"id": "multiple", "type": "multiple", "options": ["x", "y", "z"], "required": False},
    {"id": "likert5", "type": "likert"},
    {"id": "likert7", "type": "likert", "points": 7},
    {"id": "matrix", "type": "likert-matrix", "items": ["first", "second"]},
    {
        "id": "matrix_optional",
        "type": "likert-matrix",
        "points": 7,
        "required": False,
        "items": [{"id": "a", "text": "A"}, {"id": "b", "text": "B"}],
    },
    {"id": "legacy_text", "type": "0"},
    {"id": "legacy_select", "type": "1", "options": ["one", "two"]},
    {"id": "legacy_slider", "type": "2", "min": 1, "max": 7},
]

PASSIVE_SPECS: list[dict[str, Any]] = [
    {"stimulusType": "consent", "text": "<p>Agree?</p>"},
    {"stimulusType": "text-display", "text": "<p>Hello</p>"},
    {"stimulusType": "image", "src": "a.png", "questions": QUESTIONS},
    {"stimulusType": "image", "src": "a.png"},
    {"stimulusType": "audio", "src": "a.wav", "questions": QUESTIONS},
    {"stimulusType": "video", "videoLink": "v.webm", "questions": QUESTIONS},
    {"stimulusType": "survey", "questions": QUESTIONS},
    {"stimulusType": "post-experiment-questionnaire"},
    {"stimulusType": "post-experiment-questionnaire", "questions": QUESTIONS[:5]},
    {"stimulusType": "assistance-tuning"},
    {"stimulusType": "assistance-tuning", "cues": ["more", "less"], "minCues": 1, "maxCues": 3},
    {"stimulusType": "interface-calibration", "protocol": "internal-model"},
    {
        "stimulusType": "interface-calibration",
        "protocol": "input-distortion",
        "device": "head-array",
        "blocks": 2,
    },
    {"stimulusType": "device-check", "input": {"device": "gamepad-pressure", "axis": 5}},
    {"stimulusType": "device-check", "input": {"device": "gamepad-joystick", "axes": [2, 3]}},
    {"stimulusType": "device-check", "input": {"device": "buttons"}, "adjustable": False},
    {"stimulusType": "device-check", "input": {"device": "keys"}},
]


def _view(spec: Any, index: int = 0) -> dict[str, Any]:
    """The ``trial`` object of SessionState for a validated spec."""
    return {
        "trial_index": index,
        "trial_id": f"trials[{index}]",
        "trial_type": spec.stimulusType,
        "block_name": None,
        "active": REGISTRY[spec.stimulusType].active,
        "spec": spec.model_dump(mode="json", exclude_none=True),
    }


def _active_specs() -> list[Any]:
    """One spec of every active stimulus type, taken from RemoteHRI's files."""
    found: dict[str, Any] = {}
    for path in remotehri_files():
        for definition in load_experiment(path).trials.values():
            if REGISTRY[definition.trial_type].active:
                found.setdefault(definition.trial_type, definition.spec)
    remotehri_types = {
        "grid-world",
        "grid-world-modes",
        "grid-world-se2-modes",
        "continuous-world",
        "continuous-world-dynamic",
        "robot-arm",
    }
    missing = remotehri_types - set(found)
    assert not missing, f"no RemoteHRI file has a trial of {missing}"
    found["point-robot-modes"] = REGISTRY["point-robot-modes"].spec.model_validate(
        {"stimulusType": "point-robot-modes", "goals": [{"x": 0.5, "y": 0.5, "theta": 0.0}]}
    )
    found["robot-arm-6dof"] = REGISTRY["robot-arm-6dof"].spec.model_validate(
        {
            "stimulusType": "robot-arm-6dof",
            "goals": [{"position": [0.35, 0.0, 0.25], "orientation": [1.0, 0.0, 0.0, 0.0]}],
        }
    )
    return list(found.values())


def test_plausible_response_passes_the_server_validation_of_every_type() -> None:
    specs = [REGISTRY[raw["stimulusType"]].spec.model_validate(raw) for raw in PASSIVE_SPECS]
    specs += _active_specs()
    assert {spec.stimulusType for spec in specs} == set(REGISTRY)
    rng = random.Random(7)
    omitted: set[str] = set()
    for spec in specs:
        trial = _view(spec)
        for _ in range(40):
            response = plausible_response(trial, rng)
            assert spec.validate_response(response) == [], (spec.stimulusType, response)
            assert not spec.ends_session(response)
            if spec.stimulusType in ("audio", "video"):
                assert response["media"]["ended"] is True
            for question in trial["spec"].get("questions", []):
                answer = response["answers"].get(question["id"])
                if answer is None:
                    assert not question["required"], question
                    omitted.add(question["id"])
                elif question.get("step"):
                    base = question.get("min", 0)
                    steps = (answer - base) / question["step"]
                    assert abs(steps - round(steps)) < 1e-6, (question, answer)
    # Optional questions are sometimes left out.
    assert {"text_optional", "multiple", "matrix_optional"} <= omitted


def test_plausible_answers_span_sliders_as_wide_as_the_largest_doubles() -> None:
    # A valid file may set a slider between -1.7e308 and 1.7e308: the width overflows.
    from stimuli.specs.questions import Question

    rng = random.Random(1)
    for step in (None, 1.0, 3.0):
        question = Question(id="q", type="slider", min=-1.7e308, max=1.7e308, step=step)
        for _ in range(20):
            answer = plausible_answer(question.model_dump(), rng)
            assert question.check_answer(answer) is None, answer


def test_plausible_response_passes_for_every_trial_of_the_experiment_files() -> None:
    rng = random.Random(3)
    for path in [DEMO, *remotehri_files()]:
        for definition in load_experiment(path).trials.values():
            trial = _view(definition.spec)
            for _ in range(5):
                response = plausible_response(trial, rng)
                assert definition.spec.validate_response(response) == [], (path, trial, response)


def test_bots_refuse_servers_that_are_not_loopback(capsys: pytest.CaptureFixture[str]) -> None:
    for url in (
        "http://127.0.0.1:8000",
        "http://127.3.2.1",
        "http://[::1]:80/",
        "http://localhost",
    ):
        assert check_loopback(url) == url.rstrip("/")
    for url in (
        "http://10.0.0.1:8000",
        "https://example.org",
        "http://[::2]:80",
        "ftp://127.0.0.1",
    ):
        with pytest.raises(SimulationError):
            check_loopback(url)
    code = run_simulation(DEMO, 1, 1, None, "http://192.168.1.20:8000", 0)
    assert code == 2
    assert "192.168.1.20" in capsys.readouterr().err


def test_verification_reports_lost_and_duplicated_rows() -> None:
    bot = BotRecord(0, {"PROLIFIC_PID": "p0"}, session_id="s0", status="completed", trial_count=3)
    bot.posted = {0: ("t0", {}), 1: ("t1", {"answers": {"q": 1}}), 2: ("t2", {})}
    session = {"session_id": "s0", "external_id": "p0", "status": "completed", "trial_count": 3}

    def row(index: int) -> dict[str, Any]:
        return {"session_id": "s0", "trial_index": index, "trial_id": f"t{index}", "response": {}}

    good = [row(0), {**row(1), "response": {"answers": {"q": 1}}}, row(2)]
    assert verify_rows([bot], [session], good, "test").ok
    lost = verify_rows([bot], [session], good[:2], "test")
    assert (lost.lost, lost.duplicated, lost.ok) == (1, 0, False)
    doubled = verify_rows([bot], [session, {**session, "session_id": "s1"}], [*good, row(2)], "x")
    assert (doubled.lost, doubled.duplicated) == (0, 2)
    altered = verify_rows([bot], [session], [row(0), row(1), row(2)], "test")
    assert altered.altered == 1 and not altered.ok
    # A live result stored while the bot's connection was down: only its trial id is known.
    bot.posted[1] = ("t1", UNSEEN)
    assert verify_rows([bot], [session], [row(0), row(1), row(2)], "test").ok
    bot.posted[1] = ("t9", UNSEEN)
    assert verify_rows([bot], [session], [row(0), row(1), row(2)], "test").altered == 1


def _trial_count_of_completed(database: Database, slug: str) -> tuple[int, int]:
    """(sum of trial counts of completed sessions, trial rows) of one experiment."""
    with database.reader() as db:
        sessions = list(session_rows(db, slug))
        rows = sum(1 for _ in trial_rows(db, slug))
    return sum(s["trial_count"] for s in sessions if s["status"] == "completed"), rows


def test_fifty_concurrent_participants_lose_and_duplicate_nothing(
    database_url: str, tmp_path: Path
) -> None:
    demo = passive_demo(tmp_path)
    report = simulate(demo, participants=50, concurrency=50, database=database_url, seed=11)
    assert report.problems == []
    assert report.verification is not None and report.verification.ok, report.verification
    assert (report.started, report.completed) == (50, 50)
    assert report.retries > 0 and report.reloads > 0
    assert report.verification.line().startswith(
        f"verified: 50 sessions, {report.results_posted} trial rows, 0 lost, 0 duplicated"
    )

    experiment = load_experiment(demo)
    database = Database(database_url)
    try:
        catalog = Catalog(database, [experiment])
        write_export(database, catalog, experiment.slug, "csv", tmp_path / "export")
        expected, stored = _trial_count_of_completed(database, experiment.slug)
    finally:
        database.dispose()
    with (tmp_path / "export" / "trials.csv").open(encoding="utf-8-sig", newline="") as f:
        csv_rows = list(csv.DictReader(f))
    with (tmp_path / "export" / "sessions.csv").open(encoding="utf-8-sig", newline="") as f:
        sessions = list(csv.DictReader(f))
    assert len(sessions) == 50
    assert len(csv_rows) == expected == stored == report.results_posted
    pairs = {(r["session_id"], r["trial_index"]) for r in csv_rows}
    assert len(pairs) == len(csv_rows)


def _time_limited_copy(path: Path, folder: Path, seconds: float) -> Path:
    """A copy of the RemoteHRI file ``path`` whose live trials end after ``seconds``.

    One of them (Experiment_ContDyn.json, trial 2) cannot be finished by anyone: its turning
    friction exceeds its turning acceleration. Live trials end at their time limit (600 s by
    default); the copy keeps the test short. Everything else is the file as it is.
    """
    document = json.loads(path.read_text())
    lists = [document.get("preExperiment", [])]
    lists += [
        b.get(part, [])
        for b in document["blocks"]
        for part in ("preTrials", "trials", "postTrials")
    ]
    for trials in lists:
        for trial in trials:
            if REGISTRY[trial["stimulusType"]].world is not None:
                trial.setdefault("timeLimit", seconds)
    copy = folder / path.name
    copy.write_text(json.dumps(document))
    return copy


@pytest.mark.parametrize("original", remotehri_files(), ids=lambda path: path.name)
def test_bots_take_every_remotehri_file_through_a_running_server(
    tmp_path: Path, original: Path
) -> None:
    # SQLite only: the same flow on PostgreSQL is covered by the fifty-participant test. The
    # server runs in lock-step, so the live trials take their CPU, not their duration.
    database_url = sqlite_url(tmp_path)
    path = _time_limited_copy(original, tmp_path, 10.0)
    with running_server([path], database_url, clock="lockstep") as server:
        report = simulate(
            path, participants=2, concurrency=2, server=server.url, seed=7, admin_token=ADMIN_TOKEN
        )
    assert report.problems == [], report.problems
    assert report.verification is not None and report.verification.ok, report.verification
    assert report.verification.source == "admin export"
    assert report.completed == 2
    database = Database(database_url)
    try:
        expected, stored = _trial_count_of_completed(database, report.slug)
    finally:
        database.dispose()
    assert stored == expected == report.results_posted


def test_ctrl_c_stops_the_bots_and_prints_what_they_stored(tmp_path: Path) -> None:
    database = tmp_path / "interrupted.sqlite3"
    ch4 = REPO / "experiments" / "ch4-interface-aware" / "Experiment.json"
    command = [sys.executable, "-m", "server.cli", "simulate", str(ch4), "--participants", "2"]
    run = subprocess.Popen(
        [*command, "--database", f"sqlite:///{database}"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # A background job of a non-interactive shell ignores SIGINT; a person's terminal not.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 120
        stored = 0
        while stored < 3:  # polled: each query waits for the file and the writer's lock
            assert run.poll() is None and time.monotonic() < deadline, "no results stored"
            with contextlib.suppress(sqlite3.Error), sqlite3.connect(database, timeout=5) as db:
                stored = db.execute("SELECT count(*) FROM trial_results").fetchone()[0]
        run.send_signal(signal.SIGINT)
        out, _err = run.communicate(timeout=120)
    finally:
        if run.poll() is None:
            run.kill()
    assert run.returncode == 1, out
    assert "problem: interrupted (Ctrl-C)" in out
    assert re.search(r"participants  2 started, 0 completed of 2", out), out
    assert re.search(r"verified: 2 sessions, \d+ trial rows, 0 lost, 0 duplicated", out), out


def test_the_progress_line_says_how_far_the_bots_are() -> None:
    bots = [BotRecord(number=n, url_params={"PROLIFIC_PID": str(n)}) for n in range(4)]
    bots[0].status, bots[0].session_id, bots[0].trial_count = "completed", "a", 3
    bots[0].posted = {i: ("t", {}) for i in range(3)}
    bots[1].status, bots[1].session_id, bots[1].trial_count = "active", "b", 3
    bots[1].posted, bots[1].live_trials = {0: ("t", {})}, 2
    bots[2].status = "failed"
    assert progress_line(bots, 12.34) == (
        "  12.3 s  2/4 done (1 completed, 1 failed)  1 running: trials 1/3  2 live trials"
    )


# -- riding out errors ------------------------------------------------------------------------


def test_backoff_doubles_from_a_tenth_of_a_second_to_two_with_jitter() -> None:
    policy, rng = RetryPolicy(), random.Random(1)
    for attempt in range(12):
        step = min(2.0, 0.1 * 2**attempt)
        for _ in range(50):
            assert step / 2 <= policy.delay(attempt, rng) <= step
    assert len({round(policy.delay(3, rng), 6) for _ in range(20)}) > 10  # jittered
    assert RetryPolicy(retry_for_s=-1).problems() == [
        "retry_for_s must be a finite number of seconds >= 0, not -1"
    ]
    assert RetryPolicy(first_s=1, cap_s=0.5).problems()


def test_retry_after_is_read_in_seconds_or_as_an_http_date() -> None:
    now = datetime(2025, 1, 1, 12, 0, 0, tzinfo=UTC)
    assert retry_after_s("3", now) == 3.0
    assert retry_after_s(" 0 ", now) == 0.0
    assert retry_after_s("Wed, 01 Jan 2025 12:00:07 GMT", now) == 7.0
    assert retry_after_s("Wed, 01 Jan 2025 11:00:00 GMT", now) == 0.0  # already past
    for unreadable in (None, "", "soon", "-1", "1.5e3"):
        assert retry_after_s(unreadable, now) is None


def test_a_backoff_gives_up_after_its_budget_or_when_asked_to_wait_longer() -> None:
    async def exhaust(policy: RetryPolicy, retry_after: float | None) -> tuple[RetryTally, str]:
        tally = RetryTally()
        backoff = Backoff(policy, tally, "GET /x")
        with pytest.raises(GaveUp) as gave_up:
            while True:
                await backoff.pause("HTTP 503", retry_after, "HTTP 503 busy")
        return tally, str(gave_up.value)

    began = time.monotonic()
    tally, message = asyncio.run(exhaust(RetryPolicy(0.3, 0.02, 0.05), None))
    assert 0.3 <= time.monotonic() - began < 3
    assert tally.retries >= 6 and tally.reasons == {"HTTP 503": tally.retries}
    assert 0.25 <= tally.waited_s <= tally.longest_s + 1e-6
    assert "GET /x: still failing after" in message and "last: HTTP 503 busy" in message
    # Asked to come back after the budget: no point waiting, and never earlier than asked.
    began = time.monotonic()
    tally, message = asyncio.run(exhaust(RetryPolicy(5.0), 60.0))
    assert time.monotonic() - began < 1 and tally.retries == 0
    assert "the server asks to wait 60 s" in message
    # Never retrying: the first failure is final.
    tally, _ = asyncio.run(exhaust(RetryPolicy(0.0), None))
    assert tally.retries == 0


class _Scripted(BaseHTTPRequestHandler):
    """Answers each GET with the next (status, headers) of the server's script, then 200."""

    def do_GET(self) -> None:
        server: Any = self.server
        server.arrivals.append(time.monotonic())
        status, headers = server.script.pop(0) if server.script else (200, {})
        body = json.dumps({"detail": {"code": "busy"}} if status >= 400 else {"ok": True})
        self.send_response(status)
        for name, value in {**headers, "Content-Type": "application/json"}.items():
            self.send_header(name, value)
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body.encode())

    def log_message(self, format: str, *args: Any) -> None:
        pass


@contextlib.contextmanager
def _scripted_server(script: list[tuple[int, dict[str, str]]]) -> Iterator[Any]:
    server: Any = ThreadingHTTPServer(("127.0.0.1", 0), _Scripted)
    server.script, server.arrivals = script, []
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield server
    finally:
        server.shutdown()
        server.server_close()


def test_a_bot_request_honours_retry_after_and_rides_out_5xx() -> None:
    script = [(429, {"Retry-After": "1"}), (503, {}), (500, {}), (502, {})]
    with _scripted_server(script) as server:
        url = f"http://127.0.0.1:{server.server_address[1]}"
        run = _Run(url, "x", "run", BotBehaviour(), 1)

        async def get() -> int:
            async with run.client() as client:
                return (await run.call(client, "state", "GET", "/script")).status_code

        assert asyncio.run(get()) == 200
    arrivals = server.arrivals
    assert len(arrivals) == 5
    assert arrivals[1] - arrivals[0] >= 1.0  # the Retry-After, longer than the backoff's 0.1 s
    recovery = run.metrics.recovery
    assert recovery.reasons == {"HTTP 429": 1, "HTTP 503": 1, "HTTP 500": 1, "HTTP 502": 1}
    assert recovery.waited_s >= 1.0
    # Retried outages are no surprise; a 500 is a server bug even when the retry went through.
    assert run.metrics.http_errors == {"500 busy": 1}


def test_a_bot_request_gives_up_when_the_server_stays_away_for_its_retry_budget() -> None:
    with _scripted_server([(503, {})] * 100) as server:
        url = f"http://127.0.0.1:{server.server_address[1]}"
        run = _Run(url, "x", "run", BotBehaviour(retry=RetryPolicy(0.4, 0.05, 0.1)), 1)

        async def get() -> None:
            async with run.client() as client:
                await run.call(client, "state", "GET", "/script")

        with pytest.raises(_BotFailure, match=r"GET /script: still failing after 0\.\d s"):
            asyncio.run(get())
    assert 3 <= len(server.arrivals) <= 12


def test_a_live_trial_stored_before_a_drop_is_taken_as_done_on_the_reconnect(
    tmp_path: Path,
) -> None:
    path = write_point_robot_experiment(tmp_path)
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        p = Participant(server.url, "live", {"PROLIFIC_PID": "drop"})
        p.start()
        trial = p.answer_current()["trial"]
        summary, state = asyncio.run(
            drive_live_trial(server.url, p.session_id, p.token, trial, random.Random(0))
        )
        assert summary is not None and state is not None and state["status"] == "completed"

        # The server stored the result, then died before its done reached the bot: the
        # reconnect is told the trial is no longer current.
        def reconnect(dropped_at: int | None) -> Any:
            driver = _LiveDriver(
                server.url,
                p.session_id,
                p.token,
                trial,
                random.Random(0),
                None,
                None,
                RetryPolicy(),
                RetryTally(),
            )
            driver.dropped_at = dropped_at
            return asyncio.run(driver.run())

        assert reconnect(dropped_at=40) == (None, None)
        # Without a drop the same answer is a real refusal.
        with pytest.raises(RuntimeError, match="not_current"):
            reconnect(dropped_at=None)


def test_retry_for_must_be_a_number_of_seconds(capsys: pytest.CaptureFixture[str]) -> None:
    for value in ("-1", "nan", "inf"):
        assert main(["simulate", str(DEMO), "--retry-for", value]) == 2
        assert "--retry-for must be a number of seconds >= 0" in capsys.readouterr().err


def test_a_simulation_on_its_own_server_verifies_through_its_own_admin_token(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Whatever the environment says (nothing, or a token of another server), simulate gives
    # the server it starts a token of its own and checks the export as well as the database.
    for environment in (None, "a-token-of-some-other-server-0123456789"):
        if environment is None:
            monkeypatch.delenv("REMOTEHRI_ADMIN_TOKEN", raising=False)
        else:
            monkeypatch.setenv("REMOTEHRI_ADMIN_TOKEN", environment)
        report = simulate(passive_demo(tmp_path), participants=2, concurrency=2, seed=3)
        assert report.problems == []
        assert report.verification is not None and report.verification.ok, report.verification
        assert report.verification.source == "database and admin export"
        assert report.verification.trial_rows == report.results_posted


def test_without_an_admin_token_an_external_server_is_verified_by_the_participant_side(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("REMOTEHRI_ADMIN_TOKEN", raising=False)
    demo = passive_demo(tmp_path)
    with running_server([demo], sqlite_url(tmp_path)) as server:
        report = simulate(demo, participants=3, concurrency=3, server=server.url, seed=5)
        assert report.problems == []
        check = report.verification
        assert check is not None and check.ok, check
        assert check.source == PARTICIPANT_SIDE
        assert (check.sessions, check.trial_rows) == (3, report.results_posted)
        assert "not verified" not in report.summary() + "".join(report.notes)
        assert any("participant API" in note for note in report.notes)
        # A bot told its session was completed whose session stopped at its first trial.
        person = Participant(server.url, report.slug, {"PROLIFIC_PID": "p-lost"})
        assert person.start().status_code == 200
        record = BotRecord(
            0,
            {"PROLIFIC_PID": "p-lost"},
            session_id=person.session_id,
            token=person.token,
            status="completed",
            trial_count=report.bots[0].trial_count,
        )
        lost = verify_through_sessions(server.url, [record])
    assert not lost.ok
    assert lost.lost == record.trial_count
    assert any("completed for the bot but is active" in p for p in lost.problems)
