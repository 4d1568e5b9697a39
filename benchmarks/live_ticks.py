"""Live-trial cost per world, and the live loop against a bare Starlette loop in the same run.

    .venv/bin/python benchmarks/live_ticks.py [--seconds 5] [--trials 10,50,100] [--rounds 3]
        [--worlds grid-world,point-robot-modes] [--skip-step-costs]

Part 1 steps each world in-process (step + snapshot, the loop's work per tick) and prints the
median and p99 cost.

Part 2 runs, for each world and each number K of concurrent trials, two servers one after the
other, each a fresh process on loopback: ``remotehri serve`` (the wall clock, SQLite in a
temporary folder, every tick logged) and the bare Starlette loop of
``baselines/bare_live_loop.py`` (one shared clock, the same world and snapshots, no
database). K websocket clients (this process) each send input every 50 ms, as a browser does.
After a warm-up, over a window of ``--seconds``: the server process's CPU time
(``/proc/<pid>/stat``, all its threads: the step writer too) divided by the trial-ticks it ran
(each connection's ``pong.ticks`` before and after the window), and each connection's
tick-lateness p99 over its last 300 ticks (the server's own report, measured the same way by
both). The table gives both servers' CPU per trial-tick, their ratio, the median and the
worst connection's lateness p99, the trial-ticks a second each ran (K x 60 when it keeps up,
"behind" when it ran under 95 % of them), and the load average at the time (the client runs on the same machine: on a busy one,
every number moves). Issue 12's targets: CPU per trial-tick at most 1.5x the bare loop's, and
100 concurrent trials with a tick-lateness p99 under 8 ms.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Awaitable, Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import httpx
import websockets

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from load.processes import free_port, stop, tree_cpu_s  # noqa: E402

from stimuli.registry import REGISTRY  # noqa: E402
from stimuli.shared_control.pipeline import SharedControl  # noqa: E402
from stimuli.worlds.base import Command  # noqa: E402

SHARED = REPO.parent / "shared" / "remotehri-experiments"
LATENESS_TARGET_MS = 8.0
CPU_RATIO_TARGET = 1.5
WARMUP_S = 1.5
INPUT_EVERY_S = 0.05
#: The server's limits on session starts are for one participant's address, not a benchmark.
SERVER_ENV = {"REMOTEHRI_SESSION_START_BURST": "100000", "REMOTEHRI_CONNECTION_BURST": "100000"}


def _trial(path: Path, kind: str) -> dict[str, Any]:
    document = json.loads(path.read_text())
    for block in document["blocks"]:
        for trial in block["trials"]:
            if trial["stimulusType"] == kind:
                return dict(trial)
    raise LookupError(kind)


def sample_trials() -> dict[str, dict[str, Any]]:
    """One representative trial per live stimulus type (RemoteHRI's own where it has one)."""
    return {
        "grid-world": _trial(SHARED / "Experiment.json", "grid-world"),
        "continuous-world": _trial(SHARED / "Experiment.json", "continuous-world"),
        "continuous-world-dynamic": _trial(
            SHARED / "Experiment_ContDyn.json", "continuous-world-dynamic"
        ),
        "robot-arm": _trial(SHARED / "Experiment.json", "robot-arm"),
        "point-robot-modes": {
            "stimulusType": "point-robot-modes",
            "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
            "goals": [{"x": 0.8, "y": 0.5, "theta": 0.0}, {"x": 0.5, "y": 0.9, "theta": 1.0}],
            "timeLimit": 600,
        },
        "point-robot-modes assisted": {
            "stimulusType": "point-robot-modes",
            "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
            "goals": [{"x": 0.8, "y": 0.5, "theta": 0.0}, {"x": 0.5, "y": 0.9, "theta": 1.0}],
            "timeLimit": 600,
            "sharedControl": {},
        },
        "robot-arm-6dof assisted": {
            "stimulusType": "robot-arm-6dof",
            "goals": [
                {"position": [0.45, 0.2, 0.12]},
                {"position": [0.5, -0.05, 0.1]},
                {"position": [0.35, -0.25, 0.12]},
            ],
            "timeLimit": 600,
            "sharedControl": {},
        },
    }


def step_costs(kind: str, trial: dict[str, Any], steps: int = 2000) -> tuple[float, float]:
    """Median and p99 microseconds of ``step(dt=1/60)`` plus ``snapshot()`` (and, for an
    assisted trial, the shared-control tick before the step)."""
    entry = REGISTRY[trial["stimulusType"]]
    assert entry.world is not None
    spec = entry.spec.model_validate(trial)
    world = entry.world(spec)
    world.reset(seed=1)
    shared = getattr(spec, "sharedControl", None)
    assist = None if shared is None else SharedControl(shared, world.task_view)  # type: ignore[attr-defined]
    rng = random.Random(1)
    costs = []
    for i in range(steps):
        velocity = tuple(rng.choice((-1.0, 0.0, 1.0)) for _ in world.control_axes)
        actions = (rng.choice(world.actions),) if world.actions and i % 20 == 0 else ()
        started = time.perf_counter()
        command = Command(velocity, actions)
        if assist is not None:
            command = assist.step(command, 1 / 60).command
        result = world.step(command, 1 / 60)
        world.snapshot()
        costs.append((time.perf_counter() - started) * 1e6)
        if result.done:
            world.reset(seed=i)
    costs.sort()
    return statistics.median(costs), costs[int(0.99 * len(costs))]


KEYS = {
    "grid-world": [],
    "continuous-world": ["w", "a", "d"],
    "continuous-world-dynamic": ["w", "a", "d"],
    "robot-arm": ["w", "a", "s", "d"],
    "point-robot-modes": ["a", "d"],
    "point-robot-modes assisted": ["a", "d"],
    "robot-arm-6dof assisted": ["ArrowLeft", "ArrowRight", "ArrowUp"],
}


@dataclass
class Server:
    """A server process under test: its pid and how a client opens one live trial on it."""

    name: str
    pid: int
    open_trial: Callable[[], Awaitable[tuple[str, str]]]  # (websocket URL, hello token)


@contextlib.contextmanager
def _process(command: list[str], ready: Callable[[], bool]) -> Iterator[int]:
    """Run ``command`` (a server) until the block ends; yield its pid once ``ready()``."""
    with tempfile.TemporaryFile() as output:
        process = subprocess.Popen(
            command,
            cwd=REPO,
            env={**os.environ, **SERVER_ENV},
            stdout=output,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            deadline = time.monotonic() + 60
            while not ready():
                if process.poll() is not None or time.monotonic() > deadline:
                    output.seek(0)
                    raise RuntimeError(f"{command[2]} did not start:\n{output.read().decode()}")
                time.sleep(0.1)
            yield process.pid
        finally:
            stop(process)


def _answers(url: str) -> bool:
    try:
        return httpx.get(url, timeout=1).status_code < 500
    except httpx.TransportError:
        return False


@contextlib.contextmanager
def remotehri(trial: dict[str, Any]) -> Iterator[Server]:
    """``remotehri serve`` on a one-trial experiment and a fresh SQLite database."""
    with tempfile.TemporaryDirectory(prefix="remotehri-bench-") as folder:
        # In a folder of its own: the server refuses a database inside an experiment's folder.
        (Path(folder) / "study").mkdir()
        experiment = Path(folder) / "study" / "bench.json"
        experiment.write_text(json.dumps({"slug": "bench", "blocks": [{"trials": [trial]}]}))
        port = free_port()
        base = f"http://127.0.0.1:{port}"
        command = [sys.executable, "-m", "server.cli", "serve", str(experiment)]
        command += ["--host", "127.0.0.1", "--port", str(port), "--log-level", "warning"]
        command += ["--database", f"sqlite:///{Path(folder) / 'bench.sqlite3'}"]
        command += ["--clock", "wall"]

        async def open_trial() -> tuple[str, str]:
            async with httpx.AsyncClient(base_url=base, timeout=30) as http:
                started = (await http.post("/api/experiments/bench/sessions", json={})).json()
                headers = {"Authorization": f"Bearer {started['token']}"}
                session = started["session_id"]
                state = (await http.get(f"/api/sessions/{session}", headers=headers)).json()
            ws = f"ws://127.0.0.1:{port}/ws/sessions/{session}/trials/{state['trial_index']}"
            return ws, started["token"]

        with _process(command, lambda: _answers(f"{base}/api/health")) as pid:
            yield Server("remotehri", pid, open_trial)


@contextlib.contextmanager
def bare_loop(trial: dict[str, Any]) -> Iterator[Server]:
    """The bare Starlette loop (``baselines/bare_live_loop.py``) serving ``trial``."""
    with tempfile.TemporaryDirectory(prefix="remotehri-bare-") as folder:
        spec = Path(folder) / "trial.json"
        spec.write_text(json.dumps(trial))
        port = free_port()
        command = [sys.executable, str(REPO / "benchmarks" / "baselines" / "bare_live_loop.py")]
        command.append(str(spec))
        command.append(str(port))

        async def open_trial() -> tuple[str, str]:
            return f"ws://127.0.0.1:{port}/ws", "-"

        with _process(command, lambda: _answers(f"http://127.0.0.1:{port}/")) as pid:
            yield Server("bare loop", pid, open_trial)


class Client:
    """One participant's websocket: input every 50 ms, pongs collected."""

    def __init__(self, ws: Any, keys: list[str], seed: int) -> None:
        self.ws = ws
        self.keys = keys
        self.rng = random.Random(seed)
        self.pongs: asyncio.Queue[dict[str, Any] | None] = asyncio.Queue()
        self.tasks = [asyncio.ensure_future(self._read()), asyncio.ensure_future(self._drive())]

    async def _read(self) -> None:
        async for text in self.ws:
            if '"type":"pong"' in text:  # snapshots are only counted by the server
                self.pongs.put_nowait(json.loads(text)["ticks"])

    async def _drive(self) -> None:
        seq = 0
        while True:
            seq += 1
            held = [self.rng.choice(self.keys)] if self.keys else []
            message = {"v": 1, "type": "input", "seq": seq, "t": 0, "keys": held, "events": []}
            await self.ws.send(json.dumps(message))
            await asyncio.sleep(INPUT_EVERY_S)

    async def report(self) -> dict[str, Any] | None:
        """The server's tick report for this connection now."""
        await self.ws.send(json.dumps({"v": 1, "type": "ping", "t": 0}))
        return await asyncio.wait_for(self.pongs.get(), 10)

    async def close(self) -> None:
        for task in self.tasks:
            task.cancel()
        await asyncio.gather(*self.tasks, return_exceptions=True)
        await self.ws.close()


async def _connect(server: Server, keys: list[str], seed: int) -> Client:
    url, token = await server.open_trial()
    ws = await websockets.connect(url, max_size=2**22, open_timeout=30)
    await ws.send(json.dumps({"v": 1, "type": "hello", "token": token}))
    welcome = json.loads(await ws.recv())
    assert welcome["type"] == "welcome", welcome
    return Client(ws, keys, seed)


@dataclass
class Measured:
    """One server at one load."""

    trials: int
    reporting: int
    cpu_us_per_tick: float
    lateness_p99_median_ms: float
    lateness_p99_worst_ms: float
    ticks_per_s: float


async def measure(server: Server, count: int, seconds: float, keys: list[str]) -> Measured:
    """Open ``count`` trials on ``server``, let them run, measure the window (module docstring)."""
    opening = asyncio.Semaphore(10)

    async def connect(seed: int) -> Client:
        async with opening:
            return await _connect(server, keys, seed)

    clients = await asyncio.gather(*(connect(i) for i in range(count)))
    try:
        await asyncio.sleep(WARMUP_S)
        before = await asyncio.gather(*(c.report() for c in clients))
        cpu0, t0 = tree_cpu_s(server.pid), time.monotonic()
        await asyncio.sleep(seconds)
        cpu1, t1 = tree_cpu_s(server.pid), time.monotonic()
        after = await asyncio.gather(*(c.report() for c in clients))
    finally:
        await asyncio.gather(*(c.close() for c in clients), return_exceptions=True)
    pairs = [(b, a) for b, a in zip(before, after, strict=True) if a is not None and b is not None]
    ticks = sum(a["ticks"] - b["ticks"] for b, a in pairs)
    p99 = sorted(a["lateness_p99_ms"] for _, a in pairs)
    return Measured(
        trials=count,
        reporting=len(pairs),
        cpu_us_per_tick=1e6 * (cpu1 - cpu0) / max(1, ticks),
        lateness_p99_median_ms=statistics.median(p99) if p99 else float("nan"),
        lateness_p99_worst_ms=p99[-1] if p99 else float("nan"),
        ticks_per_s=ticks / (t1 - t0),
    )


@dataclass
class Compared:
    """One world at one load: each server's median over the rounds, and the paired ratio."""

    ours: Measured
    bare: Measured
    ratio: float  # median over the rounds of remotehri's CPU per trial-tick over the bare loop's
    load: tuple[float, float]  # the 1-minute load average, lowest and highest of the rounds


def _median(runs: list[Measured]) -> Measured:
    """Each field's median over ``runs``."""
    return Measured(
        trials=runs[0].trials,
        reporting=min(r.reporting for r in runs),
        cpu_us_per_tick=statistics.median(r.cpu_us_per_tick for r in runs),
        lateness_p99_median_ms=statistics.median(r.lateness_p99_median_ms for r in runs),
        lateness_p99_worst_ms=statistics.median(r.lateness_p99_worst_ms for r in runs),
        ticks_per_s=statistics.median(r.ticks_per_s for r in runs),
    )


def _behind(measured: Measured) -> str:
    """A mark for a server that ran under 95 % of its trials' ticks in the window."""
    return " (behind)" if measured.ticks_per_s < 0.95 * 60 * measured.trials else ""


def compare(
    kind: str, trial: dict[str, Any], counts: list[int], seconds: float, rounds: int
) -> list[Compared]:
    """Both servers at each count, ``rounds`` times, back to back and in alternating order (a
    machine that gets busier favours neither)."""
    trial = {**trial, "timeLimit": 3600} if "timeLimit" in trial else trial
    keys = KEYS.get(kind, [])
    rows = []
    for count in counts:
        runs: dict[str, list[Measured]] = {"remotehri": [], "bare": []}
        loads = []
        for round_ in range(rounds):
            order = [("remotehri", remotehri), ("bare", bare_loop)]
            for name, serve in order if round_ % 2 == 0 else order[::-1]:
                with serve(trial) as server:
                    runs[name].append(asyncio.run(measure(server, count, seconds, keys)))
                loads.append(os.getloadavg()[0])
        ratios = [
            ours.cpu_us_per_tick / bare.cpu_us_per_tick
            for ours, bare in zip(runs["remotehri"], runs["bare"], strict=True)
        ]
        rows.append(
            Compared(
                _median(runs["remotehri"]),
                _median(runs["bare"]),
                statistics.median(ratios),
                (min(loads), max(loads)),
            )
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--seconds",
        type=float,
        default=5.0,
        help="measured window per load (the tick report covers the last 5 s at 60 Hz)",
    )
    parser.add_argument("--trials", default="10,50,100", help="concurrent trials per run")
    parser.add_argument(
        "--worlds", default="grid-world,point-robot-modes", help="the worlds of part 2"
    )
    parser.add_argument(
        "--rounds", type=int, default=3, help="runs of each server per load (medians printed)"
    )
    parser.add_argument("--skip-step-costs", action="store_true", help="part 2 only")
    args = parser.parse_args()
    counts = [int(x) for x in args.trials.split(",")]
    trials = {
        k: t for k, t in sample_trials().items() if REGISTRY[t["stimulusType"]].world is not None
    }

    if not args.skip_step_costs:
        print("Per-tick world cost in-process (step + snapshot, dt = 1/60 s, 2000 steps)")
        print(f"| {'world':26} | median µs | p99 µs |")
        print(f"|{'-' * 28}|-----------|--------|")
        for kind, trial in trials.items():
            median, p99 = step_costs(kind, trial)
            print(f"| {kind:26} | {median:9.1f} | {p99:6.1f} |")
        print()

    print(
        f"Concurrent live trials at 60 Hz, one server process each, {args.seconds:g} s windows, "
        f"medians of {args.rounds} rounds: remotehri serve (SQLite, every tick logged) against "
        "a bare Starlette loop"
    )
    print(
        "| world | trials | CPU µs/trial-tick: remotehri | bare | ratio "
        "| lateness p99 ms, median / worst trial: remotehri | bare "
        "| trial-ticks/s: remotehri | bare | load 1 min |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for kind in args.worlds.split(","):
        for row in compare(kind, trials[kind], counts, args.seconds, args.rounds):
            ours, bare = row.ours, row.bare
            missing = "" if ours.reporting == ours.trials else f" ({ours.reporting} reporting)"
            print(
                f"| {kind} | {ours.trials} | {ours.cpu_us_per_tick:.1f} "
                f"| {bare.cpu_us_per_tick:.1f} | {row.ratio:.2f} "
                f"| {ours.lateness_p99_median_ms:.2f} / {ours.lateness_p99_worst_ms:.2f} "
                f"| {bare.lateness_p99_median_ms:.2f} / {bare.lateness_p99_worst_ms:.2f} "
                f"| {ours.ticks_per_s:.0f}{_behind(ours)}{missing} "
                f"| {bare.ticks_per_s:.0f}{_behind(bare)} | {row.load[0]:.2f}-{row.load[1]:.2f} |",
                flush=True,
            )
    print(
        "\n(behind): the server ran under 95 % of its trials' ticks, CPU-starved; its CPU per "
        "trial-tick and lateness then say more about the machine than about the loop."
    )
    print(
        f"Targets: ratio <= {CPU_RATIO_TARGET:g}; at 100 trials a worst lateness p99 "
        f"< {LATENESS_TARGET_MS:g} ms."
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
