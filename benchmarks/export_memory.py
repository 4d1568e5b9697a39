"""The export's time and memory on a large study, against a bare sqlite3 + csv/json exporter.

    .venv/bin/python benchmarks/export_memory.py                  # 200k steps, ~1-2 min
    .venv/bin/python benchmarks/export_memory.py --steps 1000000  # 100 sessions of 10^4 ticks
    git worktree add --detach /tmp/before 7489252^ && ln -s "$PWD/.venv" /tmp/before/.venv
    .venv/bin/python benchmarks/export_memory.py --before /tmp/before  # and the exporter before

Builds a synthetic study in a temporary SQLite file (sessions started through the participant
flow, results, events, and ``--steps`` live-trial steps of about 450 bytes in sessions of 10^4
ticks: ``tests/server/services/export_study.py``), then runs each of these in a child process
measured by ``os.wait4`` (wall seconds, user + system CPU seconds, peak RSS):

- ``remotehri export --format csv|json`` (every table, through the server's code);
- with ``--before``, the same command in another checkout (7489252^ is the exporter that
  built each file whole in memory);
- the bare baseline: this script's ``--bare`` mode, sqlite3 and the standard library's csv and
  json only, writing the steps table alone;
- ``remotehri export`` of a study with one step: the interpreter, the server's imports and
  the migrations check, the floor under the CLI's time and RSS.

Every steps file must equal the CLI's byte for byte (the script exits 1 otherwise). Prints a
table with the ratios to the bare baseline and the load average before and after: the
machine's other work moves the seconds, the CPU seconds less.
"""

from __future__ import annotations

import argparse
import csv
import filecmp
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TICKS_PER_SESSION = 10_000
# The bare exporter's own copy of the export's columns and formula guard: importing them from
# server.services would load the server into the bare child and measure it too.
STEP_COLUMNS = [
    "session_id",
    "trial_index",
    "trial_id",
    "tick",
    "t",
    "mode",
    "snapshot",
    "input",
    "command",
    "events",
    "inferred_goal",
    "alpha",
    "assistance",
]
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


@dataclass(frozen=True)
class Run:
    seconds: float
    #: User and system CPU time: what the machine's other work moves least.
    cpu_s: float
    rss_mb: float


def measured(argv: list[str], log: Path, cwd: Path = REPO) -> Run:
    """Run ``argv`` in ``cwd`` to its end; its wall and CPU time and peak RSS (exit 1 with its
    output if it fails)."""
    with log.open("w") as out:
        start = time.perf_counter()
        child = subprocess.Popen(argv, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
        _pid, status, usage = os.wait4(child.pid, 0)
        seconds = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        sys.exit(f"{' '.join(argv)} failed:\n{log.read_text()}")
    return Run(seconds, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024)


# -- the bare exporter (runs in its own process: only the standard library imported) --------


NESTED = (dict, list, bool)


def _cell(value: object, compact: json.JSONEncoder) -> object:
    if isinstance(value, NESTED):
        return compact.encode(value)
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return "" if value is None else value


def bare_export(database: Path, fmt: str, out: Path) -> None:
    """The steps table as the CLI writes it, from sqlite3 rows with nothing in between."""
    db = sqlite3.connect(database)
    sessions = {
        pk: (session_id, [entry["trial_id"] for entry in json.loads(order)])
        for pk, session_id, order in db.execute(
            "SELECT pk, id, trial_order FROM participant_sessions"
        )
    }
    rows = db.execute(
        "SELECT session_pk, trial_index, tick, t, mode, snapshot, input, command, events,"
        " assistance FROM trial_steps ORDER BY session_pk, trial_index, tick"
    )
    compact = json.JSONEncoder(ensure_ascii=False, separators=(",", ":"))
    element = json.JSONEncoder(ensure_ascii=False, indent=1)
    with (out / f"steps.{fmt}").open("w", encoding="utf-8", newline="") as file:
        if fmt == "csv":
            file.write("\ufeff")
            writer = csv.writer(file, lineterminator="\r\n")
            writer.writerow(STEP_COLUMNS)
        opening = "[\n "
        for pk, index, tick, t, mode, *documents in rows:
            snapshot, input_, command, events, assistance = map(json.loads, documents)
            session_id, trial_ids = sessions[pk]
            goal = (assistance or {}).get("inferred_goal")
            alpha = (assistance or {}).get("alpha")
            values = [session_id, index, trial_ids[index], tick, t, mode, snapshot, input_]
            values += [command, events, goal, alpha, assistance]
            if fmt == "csv":
                writer.writerow([_cell(v, compact) for v in values])
                continue
            text = element.encode(dict(zip(STEP_COLUMNS, values, strict=True)))
            file.write(opening + text.replace("\n", "\n "))
            opening = ",\n "
        if fmt == "json":
            file.write("[]" if opening == "[\n " else "\n]")


# -- the benchmark ---------------------------------------------------------------------------


def build(folder: Path, steps: int) -> None:
    """Make the study (in a child: this process stays small, and a child forked from it
    counts the pages it had before its exec in its peak RSS)."""
    from tests.server.services.export_study import build_study

    ticks = min(steps, TICKS_PER_SESSION)
    build_study(folder, _url(folder), sessions=max(1, steps // ticks), ticks=ticks)


def _url(folder: Path) -> str:
    return f"sqlite:///{folder.parent / f'{folder.name}.sqlite3'}"


def _study(folder: Path, steps: int, log: Path) -> tuple[Path, str]:
    measured([sys.executable, __file__, "--build", str(folder), str(steps)], log)
    return folder / "export-study.json", _url(folder)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--formats", default="csv,json")
    parser.add_argument(
        "--before",
        type=Path,
        metavar="CHECKOUT",
        help="also run the CLI of this checkout (e.g. a `git worktree` of an older commit)",
    )
    parser.add_argument(
        "--bare", nargs=3, metavar=("DATABASE", "FORMAT", "OUT"), help=argparse.SUPPRESS
    )
    parser.add_argument("--build", nargs=2, metavar=("FOLDER", "STEPS"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.bare:
        bare_export(Path(args.bare[0]), args.bare[1], Path(args.bare[2]))
        return 0
    if args.build:
        build(Path(args.build[0]), int(args.build[1]))
        return 0

    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="remotehri-export-") as temp:
        root = Path(temp)
        log = root / "log"
        failed = False
        started = time.perf_counter()
        experiment, url = _study(root / "study", args.steps, log)
        tiny_experiment, tiny_url = _study(root / "tiny", 1, log)
        print(f"built {args.steps} steps in {time.perf_counter() - started:.1f} s")
        rows = []
        for fmt in args.formats.split(","):
            export = [sys.executable, "-m", "server.cli", "export", "--format", fmt]
            study = [str(experiment), "--database", url, "--out"]
            runs = {"CLI": measured([*export, *study, str(root / f"CLI-{fmt}")], log)}
            if args.before:
                out = str(root / f"before-{fmt}")
                runs["before"] = measured([*export, *study, out], log, cwd=args.before)
            (root / f"bare-{fmt}").mkdir()
            database = url.removeprefix("sqlite:///")
            bare_export_argv = [sys.executable, __file__, "--bare", database, fmt]
            runs["bare"] = measured([*bare_export_argv, str(root / f"bare-{fmt}")], log)
            tiny = [str(tiny_experiment), "--database", tiny_url, "--out", str(root / "tiny")]
            runs["CLI on 1 step"] = measured([*export, *tiny], log)
            steps = root / f"CLI-{fmt}" / f"steps.{fmt}"
            for name in ("bare", "before"):
                other = root / f"{name}-{fmt}" / f"steps.{fmt}"
                if name in runs and not filecmp.cmp(steps, other, shallow=False):
                    print(f"{other} differs from {steps}")
                    failed = True
            rows.append((fmt, steps.stat().st_size / 2**20, runs))
    load_after = os.getloadavg()

    print(
        f"\n{args.steps} steps; load average {load_before[0]:.2f} before, {load_after[0]:.2f} after"
    )
    print("(CLI on 1 step: the interpreter, the server's imports and the migrations check)")
    print("(steps files: the CLI's equal the bare exporter's and the checkout's, byte for byte)\n")
    print("| format | steps file MiB | run | s | CPU s | CPU / bare | peak RSS MB | RSS / bare |")
    print("|---|---|---|---|---|---|---|---|")
    for fmt, size, runs in rows:
        baseline = runs["bare"]
        for name, run in runs.items():
            cells = [fmt, f"{size:.0f}", name, f"{run.seconds:.1f}", f"{run.cpu_s:.1f}"]
            cells += [f"{run.cpu_s / baseline.cpu_s:.2f}", f"{run.rss_mb:.0f}"]
            cells += [f"{run.rss_mb / baseline.rss_mb:.1f}"]
            print("| " + " | ".join(cells) + " |")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
