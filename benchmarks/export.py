"""The export's time and peak memory on a large study against a bare streaming exporter, on
SQLite and PostgreSQL, through the CLI and the HTTP download.

    .venv/bin/python benchmarks/export.py                       # 200k steps, both backends, 3-6 min
    .venv/bin/python benchmarks/export.py --steps 1000000       # 100 sessions of 10^4 ticks, ~15 min
    .venv/bin/python benchmarks/export.py --backends sqlite --formats csv --repeat 3
    git worktree add --detach /tmp/before ec737a5 && ln -s "$PWD/.venv" /tmp/before/.venv
    .venv/bin/python benchmarks/export.py --before /tmp/before  # and an older checkout's CLI

For each backend it builds a synthetic study (``tests/server/services/export_study.py``:
sessions started through the participant flow, results, events, and ``--steps`` live-trial
steps of about 450 bytes in sessions of 10^4 ticks) in a temporary SQLite file or a temporary
database on PostgreSQL (``--postgres URL``, else ``scripts/postgres.sh start``), then measures
each of these in a child process (wall seconds, user + system CPU seconds, peak RSS, by
``os.wait4``):

- ``bare csv``, the baseline: sqlite3 (or a psycopg server-side cursor) and the standard
  library's csv writing the steps table alone, as the export spells it (the stored JSON text
  as it is), in batches of 500 rows as the export reads them; ``bare json`` the same as the
  export's JSON list;
- ``CLI csv|json``: ``remotehri export --format csv|json`` (every table);
- ``HTTP zip csv|json``: the admin download from a running ``remotehri serve``: the seconds
  from the client's request to the last byte, the server's CPU seconds and peak RSS (VmHWM,
  reset before each download) over the download;
- ``CLI on 1 step``: the interpreter, the server's imports and the migrations check, the floor
  under the CLI's seconds and RSS;
- with ``--before``, that checkout's CLI (its files are not compared: their spelling may
  differ).

Every CLI steps file must equal the bare one's byte for byte, and every download's entries
the CLI's files (sizes, CRC-32, the steps entry decompressed); the script exits 1 otherwise.
The children keep their compiled modules (in the run's temporary folder, one unmeasured start
first), as an installed package does, whatever ``PYTHONDONTWRITEBYTECODE`` says.
Prints a table with each run's ratio to ``bare csv`` of its backend and the 1-minute load
average when it started; the target (issue 12): each CLI and HTTP run within 1.5x the bare
csv seconds and under 200 MB peak RSS.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import filecmp
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
import urllib.request
import zipfile
import zlib
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from json.encoder import encode_basestring
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from load.processes import free_port, stop, tree_cpu_s  # noqa: E402

TICKS_PER_SESSION = 10_000
SLUG = "export-study"
BACKENDS = ("sqlite", "postgresql")
TARGET_RATIO = 1.5
TARGET_RSS_MB = 200
BATCH_ROWS = 500
# The bare exporter's own copy of the export's columns and formula guard: importing them from
# server.services would load the server into the bare child and measure it too.
STEP_COLUMNS = [
    "session_id",
    "trial_index",
    "trial_id",
    "attempt",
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
    #: The 1-minute load average when the run started.
    load: float = 0.0
    #: The size of what it wrote: the steps file, or the zip of a download.
    mib: float = 0.0


def measured(argv: list[str], log: Path, cwd: Path = REPO) -> Run:
    """Run ``argv`` in ``cwd`` to its end; its wall and CPU time and peak RSS (exit 1 with its
    output if it fails)."""
    load = os.getloadavg()[0]
    with log.open("w") as out:
        start = time.perf_counter()
        child = subprocess.Popen(argv, cwd=cwd, stdout=out, stderr=subprocess.STDOUT)
        _pid, status, usage = os.wait4(child.pid, 0)
        seconds = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(argv)} failed:\n{log.read_text()}")
    return Run(seconds, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024, load)


# -- the bare exporter (runs in its own process: only the standard library and psycopg) -----

_SQLITE_STEPS = (
    "SELECT session_pk, trial_index, attempt, tick, t, mode, snapshot, input, command, events,"
    " assistance -> 'inferred_goal', assistance -> 'alpha', assistance"
    " FROM trial_steps ORDER BY session_pk, trial_index, tick"
)
_POSTGRES_STEPS = (
    "SELECT session_pk, trial_index, attempt, tick, t, mode, snapshot::text, input::text,"
    " command::text, events::text, (assistance -> 'inferred_goal')::text,"
    " (assistance -> 'alpha')::text, assistance::text"
    " FROM trial_steps ORDER BY session_pk, trial_index, tick"
)


Sessions = dict[int, tuple[str, list[str]]]


def _trial_ids(orders: dict[int, tuple[str, list[dict[str, Any]]]]) -> Sessions:
    return {pk: (sid, [e["trial_id"] for e in order]) for pk, (sid, order) in orders.items()}


@contextmanager
def _sqlite_steps(path: str) -> Iterator[tuple[Sessions, Iterator[Any]]]:
    """Each session's id and trial ids by pk, and the steps' rows, read by sqlite3."""
    db = sqlite3.connect(path)
    try:
        query = "SELECT pk, id, trial_order FROM participant_sessions"
        orders = {pk: (sid, json.loads(order)) for pk, sid, order in db.execute(query)}
        cursor = db.execute(_SQLITE_STEPS)
        batches = iter(lambda: cursor.fetchmany(BATCH_ROWS), [])
        yield _trial_ids(orders), (row for batch in batches for row in batch)
    finally:
        db.close()


@contextmanager
def _postgres_steps(url: str) -> Iterator[tuple[Sessions, Iterator[Any]]]:
    """The same as ``_sqlite_steps``, from a psycopg server-side cursor."""
    import psycopg

    with psycopg.connect(url.replace("postgresql+psycopg://", "postgresql://")) as db:
        query = "SELECT pk, id, trial_order FROM participant_sessions"
        orders = {pk: (sid, order) for pk, sid, order in db.execute(query)}
        with db.cursor(name="bare_steps") as cursor:
            cursor.itersize = BATCH_ROWS
            cursor.execute(_POSTGRES_STEPS)
            yield _trial_ids(orders), iter(cursor)


def _bare_steps(url: str) -> Any:
    if url.startswith("sqlite:///"):
        return _sqlite_steps(url.removeprefix("sqlite:///"))
    return _postgres_steps(url)


def _guard(text: str | None) -> str | None:
    return "'" + text if text is not None and text.startswith(FORMULA_STARTS) else text


_ELEMENT = "{\n" + ",\n".join(f"  {encode_basestring(c)}: %s" for c in STEP_COLUMNS) + "\n }"


def bare_export(url: str, fmt: str, out: Path) -> None:
    """The steps table as the CLI writes it for this study, from the driver's rows with
    nothing in between."""
    with (
        _bare_steps(url) as (sessions, rows),
        (out / f"steps.{fmt}").open("w", encoding="utf-8", newline="") as file,
    ):
        if fmt == "csv":
            file.write("\ufeff")
            writer = csv.writer(file, lineterminator="\r\n")
            writer.writerow(STEP_COLUMNS)
            for pk, index, attempt, tick, t, mode, *documents in rows:
                session_id, trial_ids = sessions[pk]
                if documents[-1] == "null":  # assistance
                    documents[-1] = None
                cells = (session_id, index, trial_ids[index], attempt, tick, t, _guard(mode))
                writer.writerow((*cells, *documents))
            return
        opening = "[\n "
        for pk, index, attempt, tick, t, mode, *documents in rows:
            session_id, trial_ids = sessions[pk]
            mode_json = "null" if mode is None else encode_basestring(mode)
            head = (encode_basestring(session_id), index, encode_basestring(trial_ids[index]))
            attempt_json = "null" if attempt is None else attempt
            values = (
                *head,
                attempt_json,
                tick,
                repr(t),
                mode_json,
                *(d or "null" for d in documents),
            )
            file.write(opening + _ELEMENT % values)
            opening = ",\n "
        file.write("[]" if opening == "[\n " else "\n]")


# -- the study, the server, the download -----------------------------------------------------


def build(folder: Path, url: str, steps: int) -> None:
    """Make the study (in a child: this process stays small, and a child forked from it
    counts the pages it had before its exec in its peak RSS)."""
    from tests.server.services.export_study import build_study

    ticks = min(steps, TICKS_PER_SESSION)
    build_study(folder, url, sessions=max(1, steps // ticks), ticks=ticks)


def download(url: str, token: str, out: Path) -> None:
    """The admin export at ``url`` into the file ``out``; the seconds from the request to the
    last byte into ``out`` + ``.seconds`` (this child's start-up is not the server's)."""
    import httpx

    headers = {"Authorization": f"Bearer {token}"}
    start = time.perf_counter()
    with (
        httpx.stream("GET", url, headers=headers, timeout=300) as reply,
        out.open("wb") as file,
    ):
        reply.raise_for_status()
        for chunk in reply.iter_raw(1 << 20):
            file.write(chunk)
    Path(f"{out}.seconds").write_text(repr(time.perf_counter() - start))


def _command() -> list[str]:
    script = REPO / ".venv" / "bin" / "remotehri"
    return [str(script)] if script.exists() else [sys.executable, "-m", "server.cli"]


@dataclass
class Server:
    """``remotehri serve`` of the study, on loopback."""

    process: subprocess.Popen[bytes]
    url: str
    token: str

    def cpu_s(self) -> float:
        return tree_cpu_s(self.process.pid)

    def reset_peak(self) -> bool:
        """Start the peak RSS afresh (``/proc/<pid>/clear_refs``); False where it cannot."""
        try:
            Path(f"/proc/{self.process.pid}/clear_refs").write_text("5")
        except OSError:
            return False
        return True

    def peak_mb(self) -> float:
        status = Path(f"/proc/{self.process.pid}/status").read_text()
        line = next(x for x in status.splitlines() if x.startswith("VmHWM:"))
        return int(line.split()[1]) / 1024


@contextmanager
def serving(experiment: Path, database_url: str, log: Path) -> Iterator[Server]:
    """The server of the study on ``database_url``, up (its health check answered)."""
    port = free_port()
    token = os.urandom(16).hex()
    argv = [*_command(), "serve", str(experiment), "--database", database_url]
    argv += ["--host", "127.0.0.1", "--port", str(port)]
    env = {**os.environ, "REMOTEHRI_ADMIN_TOKEN": token}
    with log.open("w") as out:
        process = subprocess.Popen(
            argv, cwd=REPO, env=env, stdout=out, stderr=out, start_new_session=True
        )
    server = Server(process, f"http://127.0.0.1:{port}", token)
    try:
        deadline = time.monotonic() + 120
        while not _healthy(server.url):
            if process.poll() is not None or time.monotonic() > deadline:
                sys.exit(f"the server did not come up:\n{log.read_text()}")
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(0.1)  # a moment, or the exit reported above
        yield server
    finally:
        stop(process)


def _healthy(url: str) -> bool:
    # urllib, not httpx: this process stays small (see ``build``).
    try:
        with urllib.request.urlopen(f"{url}/api/health", timeout=1) as reply:
            return bool(reply.status == 200)
    except OSError:
        return False


def _crc(path: Path) -> int:
    crc = 0
    with path.open("rb") as file:
        while block := file.read(1 << 20):
            crc = zlib.crc32(block, crc)
    return crc


def zip_problems(archive_path: Path, folder: Path) -> list[str]:
    """How the download differs from the CLI's files in ``folder`` (nothing: the same)."""
    problems = []
    with zipfile.ZipFile(archive_path) as archive:
        entries = {info.filename: info for info in archive.infolist()}
        files = {path.name: path for path in folder.iterdir()}
        if sorted(entries) != sorted(files):
            return [f"{archive_path.name}: entries {sorted(entries)}, CLI files {sorted(files)}"]
        for name, info in entries.items():
            if (info.file_size, info.CRC) != (files[name].stat().st_size, _crc(files[name])):
                problems.append(f"{archive_path.name}: {name} differs from the CLI's")
            elif name.startswith("steps."):
                with archive.open(name) as entry:  # its CRC is checked at the end
                    while entry.read(1 << 20):
                        pass
    return problems


# -- the databases ---------------------------------------------------------------------------


def postgres_admin_url(given: str | None) -> str:
    """The PostgreSQL server's URL: ``given``, or that of ``scripts/postgres.sh start``."""
    if given:
        return given
    done = subprocess.run(
        [str(REPO / "scripts" / "postgres.sh"), "start"], capture_output=True, text=True
    )
    if done.returncode != 0 or not done.stdout.strip():
        raise RuntimeError(f"scripts/postgres.sh start failed: {done.stderr.strip()[-300:]}")
    return done.stdout.strip().splitlines()[-1]


def postgres(action: str, admin_url: str, name: str) -> None:
    """CREATE or DROP (``action``) the database ``name`` (in a child: psycopg stays out of
    this process, whose pages a child counts until its exec)."""
    import psycopg

    with psycopg.connect(admin_url, autocommit=True) as conn:
        if action == "create":
            conn.execute(f'CREATE DATABASE "{name}"')
        else:
            conn.execute(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')


@contextmanager
def databases(backend: str, root: Path, admin_url: str | None) -> Iterator[Callable[[str], str]]:
    """A maker of empty databases by name (SQLite files in ``root``, or databases on
    PostgreSQL dropped on exit)."""
    if backend == "sqlite":
        yield lambda name: f"sqlite:///{root / f'{name}.sqlite3'}"
        return
    assert admin_url
    made: list[str] = []

    def make(name: str) -> str:
        database = f"bench_export_{os.getpid()}_{name}"
        subprocess.run(
            [sys.executable, __file__, "--postgres-do", "create", admin_url, database], check=True
        )
        made.append(database)
        return admin_url.rsplit("/", 1)[0] + f"/{database}"

    try:
        yield make
    finally:
        for database in made:
            subprocess.run(
                [sys.executable, __file__, "--postgres-do", "drop", admin_url, database], check=True
            )


# -- the benchmark ---------------------------------------------------------------------------


@dataclass
class Lane:
    """What the runs of one backend share."""

    backend: str
    root: Path
    log: Path
    experiment: Path
    url: str
    tiny_experiment: Path
    tiny_url: str


def _cli(lane: Lane, fmt: str, out: Path, checkout: Path = REPO) -> list[str]:
    """``remotehri export`` of ``checkout`` (its module, run by this Python, if not this one)."""
    command = _command() if checkout == REPO else [sys.executable, "-m", "server.cli"]
    study = [str(lane.experiment), "--database", lane.url]
    return [*command, "export", *study, "--format", fmt, "--out", str(out)]


class Runs:
    """Each run's measurements by name (several with ``--repeat``), and what failed to
    verify."""

    def __init__(self) -> None:
        self.runs: dict[str, list[Run]] = {}
        self.problems: list[str] = []

    def add(self, name: str, run: Run, written: Path) -> None:
        self.runs.setdefault(name, []).append(replace(run, mib=written.stat().st_size / 2**20))

    def medians(self) -> dict[str, Run]:
        """Each run of median seconds (the first of two middle ones)."""
        return {
            name: sorted(each, key=lambda r: r.seconds)[(len(each) - 1) // 2]
            for name, each in self.runs.items()
        }


def run_format(lane: Lane, fmt: str, server: Server, before: Path | None, runs: Runs) -> None:
    """The bare, CLI, HTTP (and ``before``) runs of one format, their output verified and
    removed."""
    with tempfile.TemporaryDirectory(dir=lane.root) as temp:
        bare, cli, archive = Path(temp) / "bare", Path(temp) / "CLI", Path(temp) / "HTTP.zip"
        bare.mkdir()
        argv = [sys.executable, __file__, "--bare", lane.url, fmt, str(bare)]
        runs.add(f"bare {fmt}", measured(argv, lane.log), bare / f"steps.{fmt}")

        runs.add(f"CLI {fmt}", measured(_cli(lane, fmt, cli), lane.log), cli / f"steps.{fmt}")
        if not filecmp.cmp(cli / f"steps.{fmt}", bare / f"steps.{fmt}", shallow=False):
            runs.problems.append(f"{lane.backend}: the CLI's steps.{fmt} differs from bare's")

        url = f"{server.url}/api/admin/experiments/{SLUG}/export?format={fmt}"
        fresh_peak = server.reset_peak()
        cpu = server.cpu_s()
        argv = [sys.executable, __file__, "--download", url, server.token, str(archive)]
        took = measured(argv, lane.log)
        peak = server.peak_mb() if fresh_peak else float("nan")
        seconds = float(Path(f"{archive}.seconds").read_text())
        served = Run(seconds, server.cpu_s() - cpu, peak, took.load)
        runs.add(f"HTTP zip {fmt}", served, archive)
        runs.problems += [f"{lane.backend}: {p}" for p in zip_problems(archive, cli)]

        if before is not None:
            out = Path(temp) / "before"
            argv = _cli(lane, fmt, out, checkout=before)
            runs.add(f"before {fmt}", measured(argv, lane.log, before), out / f"steps.{fmt}")


def run_lane(lane: Lane, args: argparse.Namespace) -> Runs:
    """Every run of one backend, ``--repeat`` times."""
    runs = Runs()

    def tiny_export(checkout: Path = REPO) -> tuple[Run, Path]:
        tiny = Path(tempfile.mkdtemp(dir=lane.root))
        command = _command() if checkout == REPO else [sys.executable, "-m", "server.cli"]
        argv = [*command, "export", str(lane.tiny_experiment)]
        argv += ["--database", lane.tiny_url, "--out", str(tiny)]
        return measured(argv, lane.log, checkout), tiny / "steps.csv"

    # Unmeasured: the first start of each checkout compiles its modules.
    tiny_export()
    if args.before:
        tiny_export(args.before)
    with serving(lane.experiment, lane.url, lane.root / "server.log") as server:
        for _ in range(args.repeat):
            for fmt in args.formats:
                run_format(lane, fmt, server, args.before, runs)
            runs.add("CLI on 1 step", *tiny_export())
    return runs


def _lane(backend: str, root: Path, make: Callable[[str], str], steps: int) -> Lane:
    """Build the study and the one-step study of ``backend`` (each in a child)."""
    folder = root / backend
    folder.mkdir()
    log = folder / "log"
    url, tiny_url = make("study"), make("tiny")
    for name, database, count in (("study", url, steps), ("tiny", tiny_url, 1)):
        measured(
            [sys.executable, __file__, "--build", str(folder / name), database, str(count)], log
        )
    return Lane(
        backend,
        folder,
        log,
        folder / "study" / "export-study.json",
        url,
        folder / "tiny" / "export-study.json",
        tiny_url,
    )


def table(results: dict[str, dict[str, Run]]) -> list[str]:
    """The markdown table of every backend's runs, with the ratios to its ``bare csv``."""
    lines = [
        "| backend | run | output MiB | s | CPU s | s / bare csv | CPU / bare csv | peak RSS MB "
        "| load | target |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for backend, runs in results.items():
        baseline = runs["bare csv"]
        for name, run in runs.items():
            ratio = run.seconds / baseline.seconds
            judged = name.startswith(("CLI csv", "CLI json", "HTTP"))
            met = ratio <= TARGET_RATIO and run.rss_mb < TARGET_RSS_MB
            cells = [backend, name, f"{run.mib:.0f}", f"{run.seconds:.1f}", f"{run.cpu_s:.1f}"]
            cells += [f"{ratio:.2f}", f"{run.cpu_s / baseline.cpu_s:.2f}", f"{run.rss_mb:.0f}"]
            cells += [f"{run.load:.1f}", ("met" if met else "missed") if judged else ""]
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--formats", type=lambda text: text.split(","), default=["csv", "json"])
    parser.add_argument("--backends", type=lambda text: text.split(","), default=list(BACKENDS))
    parser.add_argument("--repeat", type=int, default=1, help="runs of each, the median shown")
    parser.add_argument(
        "--postgres", metavar="URL", help="a PostgreSQL server to make databases on"
    )
    parser.add_argument(
        "--before",
        type=Path,
        metavar="CHECKOUT",
        help="also run the CLI of this checkout (e.g. a `git worktree` of an older commit)",
    )
    parser.add_argument("--bare", nargs=3, metavar=("URL", "FORMAT", "OUT"), help=argparse.SUPPRESS)
    parser.add_argument(
        "--build", nargs=3, metavar=("FOLDER", "URL", "STEPS"), help=argparse.SUPPRESS
    )
    parser.add_argument(
        "--download", nargs=3, metavar=("URL", "TOKEN", "OUT"), help=argparse.SUPPRESS
    )
    parser.add_argument(
        "--postgres-do", nargs=3, metavar=("ACTION", "URL", "NAME"), help=argparse.SUPPRESS
    )
    args = parser.parse_args()
    if args.bare:
        bare_export(args.bare[0], args.bare[1], Path(args.bare[2]))
        return 0
    if args.build:
        build(Path(args.build[0]), args.build[1], int(args.build[2]))
        return 0
    if args.download:
        download(args.download[0], args.download[1], Path(args.download[2]))
        return 0
    if args.postgres_do:
        postgres(*args.postgres_do)
        return 0

    results: dict[str, dict[str, Run]] = {}
    problems: list[str] = []
    notes: list[str] = []
    started = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="remotehri-export-") as temp:
        # The children keep their compiled modules, as an installed package does: a Python
        # that may not write them compiles every module at each start (2 s of the CLI's 3).
        os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
        os.environ["PYTHONPYCACHEPREFIX"] = str(Path(temp) / "pycache")
        for backend in args.backends:
            admin_url = None
            if backend == "postgresql":
                try:
                    admin_url = postgres_admin_url(args.postgres)
                except (RuntimeError, OSError) as error:
                    notes.append(f"PostgreSQL skipped: {error}")
                    continue
            with databases(backend, Path(temp), admin_url) as make:
                lane = _lane(backend, Path(temp), make, args.steps)
                print(
                    f"{backend}: built {args.steps} steps ({time.perf_counter() - started:.0f} s)"
                )
                runs = run_lane(lane, args)
                results[backend] = runs.medians()
                problems += runs.problems

    sessions = max(1, args.steps // TICKS_PER_SESSION)
    print(
        f"\nexport of {args.steps} steps ({sessions} sessions); {os.cpu_count()} cores; "
        f"load average now {' '.join(f'{x:.2f}' for x in os.getloadavg())}; "
        f"{time.perf_counter() - started:.0f} s in all"
    )
    print(
        "(s: wall seconds, for HTTP from the request to the last byte; CPU s and peak RSS: the"
        " server's for HTTP; output: the steps file, or the zip)"
    )
    print(
        f"(target: CLI and HTTP within {TARGET_RATIO}x bare csv's seconds, under {TARGET_RSS_MB} MB)\n"
    )
    print("\n".join(table(results)))
    for line in notes + problems:
        print(line)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
