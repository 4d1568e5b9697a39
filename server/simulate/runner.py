"""``simulate`` (run the bots, verify the stored data) and ``remotehri simulate``'s entry point."""

from __future__ import annotations

import asyncio
import math
import os
import secrets
import sys
import tempfile
from pathlib import Path
from typing import Any, TextIO

from server.bot_retry import (
    RetryPolicy,
)
from server.core.experiment_file import ExperimentFileError, load_experiment
from server.simulate.bots import _checked, simulate_async
from server.simulate.records import BotBehaviour, SimulationError
from server.simulate.report import SimulationReport
from server.simulate.servers import _backend_name, check_loopback, serving
from server.simulate.verification import (
    Verification,
    verify_in_database,
    verify_through_export,
    verify_through_sessions,
)


def simulate(
    experiment: Path,
    participants: int = 10,
    concurrency: int = 10,
    database: str | None = None,
    server: str | None = None,
    seed: int | None = None,
    *,
    timeout_s: float = 600.0,
    behaviour: BotBehaviour | None = None,
    admin_token: str | None = None,
    verify: bool = True,
    real_time: bool = False,
    progress: TextIO | None = None,
) -> SimulationReport:
    """Run the bots and verify the stored data; return the report.

    With ``server`` the bots use that running (loopback) server, and the data is verified
    through the admin export when ``admin_token`` (default: ``REMOTEHRI_ADMIN_TOKEN``) is set,
    otherwise through the bots' own session states (``verify_through_sessions``); its live
    trials run on its clock. Otherwise a server is started on ``database`` (a temporary SQLite
    file when None), in lock-step unless ``real_time``, so the bots take every live trial in
    trial time, as fast as the server steps it, with an admin token simulate makes for it
    (``admin_token``, default a random one; the environment's is not used): the database is
    read afterwards and the admin export downloaded, and both are verified.
    """
    if database and server:
        raise SimulationError("give either a database or a server, not both")
    if behaviour is not None:
        _checked(behaviour)
    try:
        slug = load_experiment(Path(experiment)).slug
    except ExperimentFileError as error:
        raise SimulationError("\n".join(error.lines())) from error
    seed = secrets.randbits(32) if seed is None else seed
    options: dict[str, Any] = {
        "participants": participants,
        "concurrency": concurrency,
        "seed": seed,
        "timeout_s": timeout_s,
        "behaviour": behaviour,
        "progress": progress,
    }
    if server:
        base_url = check_loopback(server)
        report = asyncio.run(simulate_async(base_url, slug, **options))
        token = admin_token if admin_token is not None else os.environ.get("REMOTEHRI_ADMIN_TOKEN")
        if verify and token:
            report.verification = verify_through_export(base_url, slug, token, report.bots)
        elif verify:
            report.verification = verify_through_sessions(base_url, report.bots)
            report.notes.append(
                "verified through the participant API (each bot's session state): without an "
                "admin token duplicated rows and stored responses cannot be checked; set "
                "REMOTEHRI_ADMIN_TOKEN (the server's) to verify through the admin export"
            )
        return report
    with tempfile.TemporaryDirectory(prefix="remotehri-simulate-") as folder:
        temporary = database is None
        url = database or f"sqlite:///{Path(folder) / 'simulate.sqlite3'}"
        backend = _backend_name(url) + (" (temporary file)" if temporary else "")
        backend += ", wall clock" if real_time else ", lock-step clock"
        own_token = admin_token if admin_token is not None else secrets.token_urlsafe(32)
        with serving(
            Path(experiment),
            url,
            clock="wall" if real_time else "lockstep",
            admin_token=own_token,
        ) as base_url:
            report = asyncio.run(simulate_async(base_url, slug, backend=backend, **options))
            exported = (
                verify_through_export(base_url, slug, own_token, report.bots) if verify else None
            )
        if verify:
            report.verification = _both(verify_in_database(url, slug, report.bots), exported)
    return report


def _both(database: Verification, exported: Verification | None) -> Verification:
    """The database's verification, with the export's discrepancies added (named as such)."""
    if exported is None:
        return database
    database.source = "database and admin export"
    if not exported.ok:
        database.lost = max(database.lost, exported.lost)
        database.duplicated = max(database.duplicated, exported.duplicated)
        database.altered = max(database.altered, exported.altered)
        database.problems += [f"admin export: {problem}" for problem in exported.problems]
        if not exported.problems:
            database.problems.append(
                f"admin export: {exported.lost} lost, {exported.duplicated} duplicated, "
                f"{exported.altered} altered"
            )
    return database


def run_simulation(
    experiment: Path,
    participants: int,
    concurrency: int,
    database: str | None,
    server: str | None,
    seed: int | None,
    distortion: float | None = None,
    real_time: bool = False,
    retry_for_s: float = RetryPolicy.retry_for_s,
) -> int:
    """``remotehri simulate``: run, print the summary and the verification; the exit code.

    0 when every bot completed without surprises and nothing was lost or duplicated, 1 with
    the discrepancies, 2 when the simulation could not run. ``distortion`` is the bots'
    ``BotBehaviour.distortion``; ``retry_for_s`` how long a bot keeps retrying a failing
    request or live connection (``RetryPolicy.retry_for_s``).
    """
    if not (math.isfinite(retry_for_s) and retry_for_s >= 0):
        print(
            f"remotehri simulate: --retry-for must be a number of seconds >= 0, not {retry_for_s}",
            file=sys.stderr,
        )
        return 2
    behaviour = BotBehaviour(distortion=distortion, retry=RetryPolicy(retry_for_s=retry_for_s))
    try:
        report = simulate(
            experiment,
            participants,
            concurrency,
            database,
            server,
            seed,
            behaviour=behaviour,
            real_time=real_time,
            progress=sys.stderr,
        )
    except SimulationError as error:
        print(f"remotehri simulate: {error}", file=sys.stderr)
        return 2
    print(report.summary())
    print()
    for note in report.notes:
        print(note)
    problems = report.problems
    for problem in problems[:50]:
        print(f"problem: {problem}")
    if len(problems) > 50:
        print(f"... and {len(problems) - 50} more problems")
    if report.verification is not None:
        print(report.verification.line())
        for problem in report.verification.problems[:50]:
            print(f"  {problem}")
    return 0 if report.ok else 1
