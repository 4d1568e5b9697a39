"""Start-up: from exec to the first 200, this server against RemoteHRI's and a bare app.

    .venv/bin/python benchmarks/startup.py                       # 7 starts of each, interleaved
    .venv/bin/python benchmarks/startup.py --runs 15 --verbose   # and where the imports go
    git worktree add --detach /tmp/before f8fdbff^ && ln -s "$PWD/.venv" /tmp/before/.venv
    .venv/bin/python benchmarks/startup.py --before /tmp/before  # and that checkout's server

Lanes, each started ``--runs`` times, round-robin (one start of every lane, then the next
round), each start measured from ``Popen`` to the first HTTP 200 of its health route, polled
every 5 ms:

- ``remotehri serve EXPERIMENT`` (``python -m server.cli``) on each ``--experiment`` (default:
  the demo and RemoteHRI's own Experiment.json), ``GET /api/health``; on a SQLite database
  that an unmeasured first start made (a restart, the usual case: the migration check finds it
  at head). Every start still checks the whole file, building and stepping every live trial;
- with ``--before DIR``, the same in another checkout (the server before this work: f8fdbff^);
- RemoteHRI's Node server (``../shared/peers/remotehri-server``; npm install once into
  ``~/.cache/remotehri-bench``, a fresh folder with its Experiment.json per start),
  ``GET /getExperimentName``;
- the bare baseline: this script's ``--bare`` mode, FastAPI + SQLAlchemy's ORM on uvicorn and
  nothing else, ``GET /api/health`` running ``SELECT 1``: the floor of the frameworks this
  server stands on.

Python's bytecode is cached (``PYTHONPYCACHEPREFIX`` under the cache folder, as after any first
run of an installed server); ``--bytecode none`` compiles every module at every start
(``PYTHONDONTWRITEBYTECODE``, as in a container that sets it and ships no ``.pyc``). The table
gives p50 and max seconds, the server's CPU seconds at its first 200 (user + system; what the
machine's other work moves least) and the ratio of the p50 to RemoteHRI's, with the load
average before and after. ``--verbose`` adds ``python -X importtime`` of one start of each of
this server's lanes: the largest imports and the self time per package. Exit code 1 when a
server does not come up; a missed target is printed, not an error.
"""

from __future__ import annotations

import argparse
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "experiments" / "demo" / "Experiment.json"
REMOTEHRI_EXPERIMENT = REPO.parent / "shared" / "remotehri-experiments" / "Experiment.json"
CACHE = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "remotehri-bench"
#: The issue's target (issue 12, item 5): up in under a second.
TARGET_S = 1.0
POLL_S = 0.005
TIMEOUT_S = 60.0


# -- the bare baseline (runs in its own process: FastAPI, SQLAlchemy and uvicorn only) -------


def bare_server(port: int, database_url: str) -> None:
    """A FastAPI app whose health route runs ``SELECT 1`` through a SQLAlchemy ORM session."""
    import uvicorn
    from fastapi import FastAPI
    from sqlalchemy import create_engine, text
    from sqlalchemy.orm import sessionmaker

    sessions = sessionmaker(create_engine(database_url))
    app = FastAPI()

    @app.get("/api/health")
    def health() -> dict[str, str]:
        with sessions() as session:
            session.execute(text("SELECT 1"))
        return {"status": "ok"}

    uvicorn.run(app, host="127.0.0.1", port=port, log_level="warning")


# -- starting and timing ------------------------------------------------------------------


def _answers_200(port: int, path: str) -> bool:
    """Whether ``GET path`` on the port answers 200 (False while nothing listens)."""
    try:
        with socket.create_connection(("127.0.0.1", port), timeout=2) as connection:
            request = f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n"
            connection.sendall(request.encode())
            status = connection.recv(64)
    except OSError:
        return False
    return status.startswith((b"HTTP/1.1 200", b"HTTP/1.0 200"))


def _processes() -> ModuleType:
    """``benchmarks/load/processes.py``, imported when first needed, not at the top: the bare
    baseline runs this module, and urllib's imports would count in its start-up."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import load.processes

    return load.processes


class StartFailed(Exception):
    """A server exited, or did not answer 200, before the deadline."""


@dataclass(frozen=True)
class Start:
    seconds: float
    cpu_s: float


def timed_start(
    argv: Sequence[str], port: int, path: str, cwd: Path, env: Mapping[str, str], log: Path
) -> Start:
    """Start ``argv``; the time from ``Popen`` to the first 200 of ``path`` and its CPU then."""
    processes = _processes()
    with log.open("wb") as out:
        began = time.perf_counter()
        process = subprocess.Popen(
            list(argv),
            cwd=cwd,
            env=dict(env),
            stdin=subprocess.DEVNULL,
            stdout=out,
            stderr=out,
            start_new_session=True,
        )
        try:
            while not _answers_200(port, path):
                if process.poll() is not None:
                    raise StartFailed(f"{' '.join(argv)} exited:\n{log.read_text()[-3000:]}")
                if time.perf_counter() - began > TIMEOUT_S:
                    raise StartFailed(f"{' '.join(argv)} did not answer:\n{log.read_text()}")
                time.sleep(POLL_S)  # polling a starting process: there is nothing to wait on
            seconds = time.perf_counter() - began
            return Start(seconds, processes.tree_cpu_s(process.pid))
        finally:
            processes.stop(process)


@dataclass
class Lane:
    """One server configuration, started once a round."""

    name: str
    experiment: str
    #: Builds one start: (argv, port, health path, cwd, extra environment).
    command: Callable[[], tuple[list[str], int, str, Path, dict[str, str]]]
    starts: list[Start] = field(default_factory=list)

    def start(self, base_env: Mapping[str, str], log: Path) -> Start:
        argv, port, path, cwd, extra = self.command()
        return timed_start(argv, port, path, cwd, {**base_env, **extra}, log)

    def p50(self) -> float:
        return statistics.median(s.seconds for s in self.starts)


def our_lane(name: str, checkout: Path, experiment: Path, database_url: str) -> Lane:
    def command() -> tuple[list[str], int, str, Path, dict[str, str]]:
        port = _processes().free_port()
        argv = [sys.executable, "-m", "server.cli", "serve", str(experiment)]
        argv += ["--port", str(port), "--database", database_url]
        return argv, port, "/api/health", checkout, {}

    return Lane(name, _label(experiment), command)


def _label(experiment: Path) -> str:
    return "demo" if experiment == DEMO else f"{experiment.parent.name}/{experiment.name}"


def peer_lane(experiment: Path, scratch: Path) -> Lane:
    """RemoteHRI's server, a fresh copy of its folder (node_modules linked) per start."""
    _processes()  # benchmarks/ on the path
    from load.peer import installed_modules, prepare_folder

    modules = installed_modules()
    rounds = iter(range(10**6))

    def command() -> tuple[list[str], int, str, Path, dict[str, str]]:
        folder = scratch / f"peer-{next(rounds)}"
        folder.mkdir()
        prepare_folder(folder, modules, experiment)
        port = _processes().free_port()
        return ["node", "server.js"], port, "/getExperimentName", folder, {"PORT": str(port)}

    return Lane("RemoteHRI (node server.js)", _label(experiment), command)


def bare_lane(database_url: str) -> Lane:
    def command() -> tuple[list[str], int, str, Path, dict[str, str]]:
        port = _processes().free_port()
        argv = [sys.executable, str(Path(__file__).resolve()), "--bare", str(port), database_url]
        return argv, port, "/api/health", REPO, {}

    return Lane("bare FastAPI + SQLAlchemy", "-", command)


def python_env(mode: str, scratch: Path) -> dict[str, str]:
    """The environment of every start: bytecode cached under the cache folder, or never."""
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    if mode == "cached":
        env["PYTHONPYCACHEPREFIX"] = str(CACHE / "pycache")
    else:
        env["PYTHONDONTWRITEBYTECODE"] = "1"
        env["PYTHONPYCACHEPREFIX"] = str(scratch / "no-pycache")  # empty: nothing to read
    return env


# -- python -X importtime ----------------------------------------------------------------


@dataclass(frozen=True)
class Imported:
    name: str
    depth: int
    self_us: int
    cumulative_us: int


def importtime_of(lane: Lane, env: Mapping[str, str], log: Path) -> list[Imported]:
    """The ``-X importtime`` lines of one start of ``lane`` (run until its first 200)."""
    argv, port, path, cwd, extra = lane.command()
    argv = [argv[0], "-X", "importtime", *argv[1:]]
    timed_start(argv, port, path, cwd, {**env, **extra}, log)
    found = []
    for line in log.read_text(errors="replace").splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, cumulative_us, name = line.removeprefix("import time:").split("|")
        depth = (len(name) - len(name.lstrip())) // 2
        found.append(Imported(name.strip(), depth, int(self_us), int(cumulative_us)))
    return found


def print_importtime(lane: Lane, imported: list[Imported], top: int) -> None:
    total = sum(i.self_us for i in imported)
    print(f"\n{lane.name}, {lane.experiment}: python -X importtime, {total / 1000:.0f} ms in all")
    print("largest imports (cumulative ms, self ms):")
    for entry in sorted(imported, key=lambda i: -i.cumulative_us)[:top]:
        indent = "  " * entry.depth
        cumulative, own = entry.cumulative_us / 1000, entry.self_us / 1000
        print(f"  {cumulative:7.1f} {own:6.1f}  {indent}{entry.name}")
    packages: Counter[str] = Counter()
    for entry in imported:
        parts = entry.name.split(".")
        packages[".".join(parts[:2]) if parts[0] in ("server", "stimuli") else parts[0]] += (
            entry.self_us
        )
    print("self time per package (ms):")
    print("  " + ", ".join(f"{name} {us / 1000:.0f}" for name, us in packages.most_common(top)))


# -- the run ------------------------------------------------------------------------------


def _load() -> str:
    return " ".join(f"{value:.2f}" for value in os.getloadavg())


def print_table(lanes: list[Lane], peer: Lane | None) -> None:
    print(
        "\n| server | experiment | first 200 p50 s | max s | CPU p50 s "
        "| p50 / RemoteHRI's | under 1 s |"
    )
    print("|---|---|---|---|---|---|---|")
    for lane in lanes:
        p50 = lane.p50()
        cpu = statistics.median(s.cpu_s for s in lane.starts)
        ratio = f"{p50 / peer.p50():.2f}x" if peer is not None else "-"
        met = "yes" if p50 < TARGET_S else "no"
        worst = max(s.seconds for s in lane.starts)
        print(
            f"| {lane.name} | {lane.experiment} | {p50:.3f} | {worst:.3f} | {cpu:.2f} "
            f"| {ratio} | {met} |"
        )


def main(argv: list[str] | None = None) -> int:
    arguments = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    arguments.add_argument("--runs", type=int, default=7, help="starts of each lane")
    arguments.add_argument(
        "--experiment",
        action="append",
        type=Path,
        help="this server's experiment file (repeatable; default: the demo and RemoteHRI's "
        "Experiment.json)",
    )
    arguments.add_argument(
        "--peer-experiment",
        type=Path,
        default=REMOTEHRI_EXPERIMENT,
        help="the Experiment.json RemoteHRI's server reads (default RemoteHRI's own)",
    )
    arguments.add_argument("--before", type=Path, help="another checkout's server, too")
    arguments.add_argument("--no-peer", action="store_true", help="skip RemoteHRI's server")
    arguments.add_argument("--bytecode", choices=["cached", "none"], default="cached")
    arguments.add_argument("--verbose", action="store_true", help="and python -X importtime")
    arguments.add_argument("--top", type=int, default=25, help="importtime entries shown")
    arguments.add_argument("--bare", nargs=2, metavar=("PORT", "URL"), help=argparse.SUPPRESS)
    args = arguments.parse_args(argv)
    if args.bare:
        bare_server(int(args.bare[0]), args.bare[1])
        return 0

    experiments = args.experiment or [DEMO, REMOTEHRI_EXPERIMENT]
    with tempfile.TemporaryDirectory(prefix="remotehri-bench-startup-") as name:
        scratch = Path(name)
        env = python_env(args.bytecode, scratch)
        lanes: list[Lane] = []
        checkouts = [("remotehri serve", REPO)]
        if args.before:
            checkouts.append((f"remotehri serve ({args.before})", args.before.resolve()))
        for i, (label, checkout) in enumerate(checkouts):
            for j, experiment in enumerate(experiments):
                database = f"sqlite:///{scratch / f'db-{i}-{j}.sqlite3'}"
                lanes.append(our_lane(label, checkout, experiment.resolve(), database))
        peer = None if args.no_peer else peer_lane(args.peer_experiment.resolve(), scratch)
        if peer is not None:
            lanes.append(peer)
        lanes.append(bare_lane(f"sqlite:///{scratch / 'bare.sqlite3'}"))

        log = scratch / "start.log"
        print(
            f"startup: {args.runs} starts of each lane, interleaved; bytecode {args.bytecode}; "
            f"Python {sys.version.split()[0]}, {os.cpu_count()} cores"
        )
        print(f"load average before: {_load()}")
        try:
            for lane in lanes:  # unmeasured: makes the databases, the bytecode, the page cache
                lane.start(env, log)
            for _ in range(args.runs):
                for lane in lanes:
                    lane.starts.append(lane.start(env, log))
            print(f"load average after:  {_load()}")
            print_table(lanes, peer)
            if args.verbose:
                for lane in lanes:
                    if lane.name.startswith("remotehri serve") or lane is lanes[-1]:
                        print_importtime(lane, importtime_of(lane, env, log), args.top)
        except StartFailed as error:
            print(f"a server did not come up: {error}", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
