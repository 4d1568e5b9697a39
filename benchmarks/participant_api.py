"""Participant API load: bot participants against a real server process on SQLite and PostgreSQL.

    .venv/bin/python benchmarks/participant_api.py [--participants 50] [--concurrency 25]

For each backend a fresh database is created (a temporary SQLite file; a new database on the
PostgreSQL server of ``scripts/postgres.sh start``), ``remotehri serve`` is started on it, the
bots of ``server.simulate`` take the demo experiment, the stored data is verified, and one
table row is printed: requests, requests/s and the p50/p90/p99 latency of the start, state and
result endpoints as the bots measured them (client side, so they include the HTTP round trip).
Exit code 1 when a run lost, duplicated or altered data or a bot failed.
"""

from __future__ import annotations

import argparse
import json
import secrets
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from server.simulate import SimulationReport, simulate  # noqa: E402

DEMO = REPO / "experiments" / "demo" / "Experiment.json"
ENDPOINTS = ("start", "state", "result")


@contextmanager
def sqlite_database() -> Iterator[str]:
    """A URL of a fresh SQLite file, removed afterwards."""
    with tempfile.TemporaryDirectory(prefix="remotehri-bench-") as folder:
        yield f"sqlite:///{Path(folder) / 'bench.sqlite3'}"


@contextmanager
def postgres_database() -> Iterator[str]:
    """A URL of a fresh database on the loopback PostgreSQL of ``scripts/postgres.sh``; dropped after."""
    import psycopg

    started = subprocess.run(
        [str(REPO / "scripts" / "postgres.sh"), "start"],
        check=True,
        capture_output=True,
        text=True,
    )
    admin_url = started.stdout.strip().splitlines()[-1]
    name = f"bench_{secrets.token_hex(6)}"
    with psycopg.connect(admin_url, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    try:
        yield admin_url.rsplit("/", 1)[0] + f"/{name}"
    finally:
        with psycopg.connect(admin_url, autocommit=True) as conn:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


DATABASES = {"sqlite": sqlite_database, "postgresql": postgres_database}


def passive_demo() -> Path:
    """The demo without its Robots block: this measures the participant API; the live loop has
    ``live_ticks.py``."""
    document = json.loads(DEMO.read_text())
    document["blocks"] = [b for b in document["blocks"] if b.get("blockName") != "Robots"]
    path = Path(tempfile.mkdtemp(prefix="remotehri-bench-")) / "demo-passive.json"
    path.write_text(json.dumps(document))
    return path


def run(backend: str, participants: int, concurrency: int, seed: int) -> SimulationReport:
    """One simulation of the (passive) demo experiment on a fresh database of ``backend``."""
    with DATABASES[backend]() as url:
        return simulate(passive_demo(), participants, concurrency, database=url, seed=seed)


def table(reports: dict[str, SimulationReport]) -> str:
    """The results as one Markdown table (latencies in milliseconds)."""
    latency_columns = [f"{e} p50/p90/p99" for e in ENDPOINTS]
    header = ["backend", "participants", "requests", "requests/s", *latency_columns]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for backend, report in reports.items():
        cells = [
            backend,
            str(report.participants),
            str(report.metrics.requests),
            f"{report.requests_per_s:.0f}",
            *("/".join(f"{report.latency_ms(e, q):.0f}" for q in (50, 90, 99)) for e in ENDPOINTS),
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark on every backend asked for; print the table and the verifications."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=50)
    parser.add_argument("--concurrency", type=int, default=25)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--backends", nargs="+", choices=list(DATABASES), default=list(DATABASES))
    args = parser.parse_args(argv)
    reports: dict[str, SimulationReport] = {}
    for backend in args.backends:
        reports[backend] = run(backend, args.participants, args.concurrency, args.seed)
    print(
        f"participant API, demo experiment, {args.participants} bots, concurrency "
        f"{args.concurrency}; latency in ms (client side)\n"
    )
    print(table(reports))
    print()
    failed = False
    for backend, report in reports.items():
        verification = report.verification
        print(f"{backend}: {verification.line() if verification else 'not verified'}")
        for problem in report.problems[:10]:
            print(f"  problem: {problem}")
        failed = failed or not report.ok
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
