"""This server under the benchmark: a fresh database per lane, ``remotehri serve`` on it (with
``--workers`` when the command has it), the passive demo's answers, and the verification of
what the database holds afterwards."""

from __future__ import annotations

import functools
import json
import os
import random
import subprocess
import sys
from collections import Counter, defaultdict
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from load.databases import Databases
from load.generator import LoadReport
from load.processes import Running, free_port, running
from load.verification import Verification

REPO = Path(__file__).resolve().parents[2]
DEMO = REPO / "experiments" / "demo" / "Experiment.json"


def serve_command() -> list[str]:
    """``remotehri serve`` of this checkout's virtualenv (or the module, run by this Python)."""
    script = REPO / ".venv" / "bin" / "remotehri"
    return (
        [str(script), "serve"] if script.exists() else [sys.executable, "-m", "server.cli", "serve"]
    )


def checkout_env() -> dict[str, str]:
    """PYTHONPATH for this checkout's server, whichever checkout the virtualenv was installed
    from (a git worktree of another commit runs its own code)."""
    paths = (str(REPO), os.environ.get("PYTHONPATH"))
    return {"PYTHONPATH": os.pathsep.join(p for p in paths if p)}


@functools.cache
def serve_has_workers() -> bool:
    """Whether ``remotehri serve --help`` offers ``--workers``."""
    done = subprocess.run(
        [*serve_command(), "--help"],
        capture_output=True,
        text=True,
        cwd=REPO,
        env={**os.environ, **checkout_env()},
        check=False,
    )
    return "--workers" in done.stdout


@dataclass
class OursRun:
    """This server running for one lane, and its database."""

    server: Running
    database_url: str


@contextmanager
def running_ours(
    experiment: Path, databases: Databases, backend: str, workers: int
) -> Iterator[OursRun]:
    """``remotehri serve experiment`` on 127.0.0.1, a free port and a fresh ``backend``
    database (``--workers`` when ``workers`` is not 1)."""
    port = free_port()
    with databases.fresh(backend) as database_url:
        command = [
            *serve_command(),
            str(experiment),
            "--host",
            "127.0.0.1",
            "--port",
            str(port),
            "--database",
            database_url,
            "--log-level",
            "warning",
        ]
        if workers != 1:
            command += ["--workers", str(workers)]
        url = f"http://127.0.0.1:{port}"
        with running(command, url, "/api/health", cwd=REPO, env=checkout_env()) as server:
            yield OursRun(server, database_url)


def _trial_views(path: Path) -> list[dict[str, Any]]:
    from server.core.experiment_file import load_experiment
    from stimuli.registry import REGISTRY

    experiment = load_experiment(path)
    return [
        {
            "trial_id": d.trial_id,
            "trial_type": d.trial_type,
            "active": REGISTRY[d.trial_type].active,
            "spec": d.served_spec(),
        }
        for d in experiment.trials.values()
    ]


def _remove(document: dict[str, Any], trial_id: str) -> None:
    """Blank out the trial at JSON path ``trial_id`` (``blocks[2].trials[4]``)."""
    parts = trial_id.replace("]", "").replace("[", ".").split(".")
    target: Any = document
    for part in parts[:-1]:
        target = target[int(part)] if part.isdigit() else target[part]
    target[int(parts[-1])] = None


def passive_demo(folder: Path, seed: int = 1) -> tuple[Path, dict[str, Any]]:
    """The demo without its live trials (the live loop has ``live_ticks.py``), written into
    ``folder``, and one answer per trial id that the server accepts (``plausible_response`` of
    ``remotehri simulate``)."""
    from server.simulate import plausible_response

    document = json.loads(DEMO.read_text())
    for view in _trial_views(DEMO):
        if view["active"]:
            _remove(document, view["trial_id"])
    for block in document.get("blocks", []):
        for key in ("preTrials", "trials", "postTrials"):
            if key in block:
                block[key] = [t for t in block[key] if t is not None]
    path = folder / "Experiment.json"
    path.write_text(json.dumps(document))
    rng = random.Random(seed)
    answers = {v["trial_id"]: plausible_response(v, rng) for v in _trial_views(path)}
    return path, answers


@functools.cache
def slug_of(path: Path) -> str:
    """The slug this server serves ``path`` under."""
    from server.core.experiment_file import load_experiment

    return load_experiment(path).slug


def _stored(database_url: str, slug: str) -> tuple[list[dict[str, Any]], ...]:
    from server.core.db import Database
    from server.services.export import event_rows, session_rows, trial_rows

    database = Database(database_url)
    try:
        with database.reader() as db:
            return (
                list(session_rows(db, slug)),
                list(trial_rows(db, slug)),
                list(event_rows(db, slug)),
            )
    finally:
        database.dispose()


def verify_ours(
    database_url: str, slug: str, report: LoadReport, answers: dict[str, Any] | None
) -> Verification:
    """The database against what the participants were told: a session per started
    participant, one trial row per acknowledged answer (none twice), every finished session
    completed with exactly one row per trial; in the legacy flow (``answers`` None) one
    keypresses event per acknowledged batch and every answer client-reported, in the native
    flow every stored response the one that was posted."""
    sessions, trials, events = _stored(database_url, slug)
    check = Verification("database")
    counts = report.participants
    if len(sessions) != counts["started"]:
        check.problems.append(f"{len(sessions)} sessions for {counts['started']} started")
    rows_of: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in trials:
        rows_of[row["session_id"]].append(row)
    for session in sessions:
        indices = Counter(int(r["trial_index"]) for r in rows_of[session["session_id"]])
        twice = sorted(i for i, n in indices.items() if n > 1)
        if twice:
            check.problems.append(f"session {session['session_id']}: trials {twice} stored twice")
        if session["status"] == "completed":
            check.sessions += 1
            if set(indices) != set(range(int(session["trial_count"]))):
                check.problems.append(
                    f"session {session['session_id']} is completed with rows for {sorted(indices)}"
                )
    check.answers = len(trials)
    if check.sessions != counts["finished"]:
        check.problems.append(f"{check.sessions} completed sessions, {counts['finished']} finished")
    if len(trials) != counts["answers"]:
        check.problems.append(
            f"{len(trials)} trial rows for {counts['answers']} answers acknowledged"
        )
    if answers is None:
        batches = sum(e["kind"] == "keypresses" for e in events)
        if batches != counts["batches"]:
            check.problems.append(f"{batches} keypresses events for {counts['batches']} batches")
        others = sum(r["result_source"] != "client" for r in trials)
        if others:
            check.problems.append(f"{others} answers of RemoteHRI's client not client-reported")
    else:
        check.problems += _native_problems(sessions, rows_of, report, answers)
    return check


def _native_problems(
    sessions: list[dict[str, Any]],
    rows_of: dict[str, list[dict[str, Any]]],
    report: LoadReport,
    answers: dict[str, Any],
) -> list[str]:
    problems = []
    known = {s["session_id"] for s in sessions}
    for posted in report.sessions:
        if posted["id"] not in known:
            problems.append(f"session {posted['id']} is missing")
            continue
        rows = rows_of[posted["id"]]
        if len(rows) != posted["answered"]:
            problems.append(
                f"session {posted['id']}: {len(rows)} rows, {posted['answered']} posted"
            )
        altered = [r["trial_id"] for r in rows if r["response"] != answers.get(r["trial_id"])]
        if altered:
            problems.append(
                f"session {posted['id']}: responses of {altered} differ from the posted"
            )
    return problems
