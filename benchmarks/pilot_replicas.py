"""Piloting the dissertation's replicas with bots in lock-step: wall time against trial time.

    .venv/bin/python benchmarks/pilot_replicas.py [--participants 3] [--distortion 0.1]
        [--replicas ch4-interface-aware,ch5-disambiguation,ch6-turn-taking,ch7-user-tuning]

For each replica, ``remotehri simulate`` (``server.simulate.simulate``) starts a lock-step
server on a temporary SQLite file and runs the bots through the whole experiment; the stored
steps then say how much trial time the live trials took. The baseline is the wall clock every
participant gets: on it the same live trials would take their trial time (at least), so
``speed-up`` = trial time / wall time is how much faster piloting is in lock-step. The run
fails (exit 1) when a replica loses or duplicates anything, a bot does not complete, or a
replica takes longer than ``--budget`` seconds (issue 10's acceptance: 3 minutes for 3 bots).
The stored data is verified in the database and through the admin export (``verified``).

With ch6 in the list, ``benchmarks/ch6_person_bot.py`` then drives every ch6 trial in process
with a bot that steers straight at the true goal (what a person who knows the goal does): the
check that the blending trap of issue 13 is gone. The run fails when one of them is not
reached.
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "benchmarks"))

from server.simulate import BotBehaviour, simulate  # noqa: E402

REPLICAS = (
    "ch4-interface-aware",
    "ch5-disambiguation",
    "ch6-turn-taking",
    "ch7-user-tuning",
    "demo",
)


def _trial_time(database: Path) -> tuple[float, int, int, int]:
    """(seconds of trial time, ticks, live trials, live trials that succeeded)."""
    with sqlite3.connect(database) as db:
        per_trial = db.execute(
            "SELECT max(t), count(*) FROM trial_steps GROUP BY session_pk, trial_index"
        ).fetchall()
        succeeded = db.execute(
            "SELECT count(*) FROM trial_results WHERE json_extract(response, '$.success') = 1"
        ).fetchone()[0]
    return (
        sum(t for t, _ in per_trial),
        sum(n for _, n in per_trial),
        len(per_trial),
        int(succeeded),
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--participants", type=int, default=3)
    parser.add_argument("--distortion", type=float, default=0.1)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--budget", type=float, default=180.0, help="seconds per replica")
    parser.add_argument("--replicas", default=",".join(REPLICAS))
    args = parser.parse_args()

    print(f"load average at start: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    header = (
        f"{'replica':<22}{'bots':>5}{'wall s':>9}{'trial s':>10}{'ticks':>9}{'live':>6}"
        f"{'reached':>9}{'speed-up':>10}  verified"
    )
    print(header)
    failed = False
    for name in args.replicas.split(","):
        experiment = REPO / "experiments" / name / "Experiment.json"
        with tempfile.TemporaryDirectory(prefix="remotehri-pilot-") as folder:
            database = Path(folder) / "pilot.sqlite3"
            began = time.perf_counter()
            report = simulate(
                experiment,
                participants=args.participants,
                concurrency=args.participants,
                database=f"sqlite:///{database}",
                seed=args.seed,
                behaviour=BotBehaviour(distortion=args.distortion),
            )
            wall = time.perf_counter() - began
            trial_s, ticks, live, reached = _trial_time(database)
        verification = report.verification
        line = verification.line() if verification is not None else "not verified"
        print(
            f"{name:<22}{args.participants:>5}{wall:>9.1f}{trial_s:>10.1f}{ticks:>9}{live:>6}"
            f"{reached:>9}{trial_s / wall:>9.1f}x  {line}"
        )
        for problem in report.problems:
            print(f"  problem: {problem}")
        failed |= not report.ok or wall > args.budget
    if "ch6-turn-taking" in args.replicas.split(","):
        from ch6_person_bot import run_all

        runs = run_all()
        times = [r.trial_s for r in runs if r.reached]
        mean = sum(times) / max(len(times), 1)
        print(
            f"ch6 person-like bot (in process): reached {len(times)} of {len(runs)}, trial "
            f"time mean {mean:.1f} s, max {max(times, default=0.0):.1f} s"
        )
        failed |= len(times) != len(runs)
    print(f"load average at end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
