"""Live-trial cost per world: server cost per tick, and concurrent trials one core sustains.

    .venv/bin/python benchmarks/live_ticks.py [--seconds 7] [--ladder 10,25,50,100,150]

Part 1 steps each world in-process (step + snapshot, the loop's work per tick) and prints the
median and p99 cost. Part 2 starts ``remotehri serve`` (one process, so one core runs every
loop) on a temporary SQLite database, opens K live trials over websockets from this process
(each sending input every 50 ms, as a browser does), and after ``--seconds`` asks every
connection for its tick report (``ping`` -> ``pong.ticks``). A load is sustained when the
worst connection's tick-lateness p99 stays under 4 ms. Loopback only; bounded in time.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import random
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import httpx
import websockets

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from server.simulate import serving  # noqa: E402
from stimuli.registry import REGISTRY  # noqa: E402
from stimuli.shared_control.pipeline import SharedControl  # noqa: E402
from stimuli.worlds.base import Command  # noqa: E402

SHARED = REPO.parent / "shared" / "remotehri-experiments"
LATENESS_BUDGET_MS = 4.0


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


async def _one_connection(
    base: str, slug: str, seconds: float, keys: list[str], ready: asyncio.Barrier
) -> dict[str, Any] | None:
    async with httpx.AsyncClient(base_url=base, timeout=30) as http:
        started = (await http.post(f"/api/experiments/{slug}/sessions", json={})).json()
        headers = {"Authorization": f"Bearer {started['token']}"}
        state = (await http.get(f"/api/sessions/{started['session_id']}", headers=headers)).json()
    url = (
        base.replace("http://", "ws://")
        + f"/ws/sessions/{started['session_id']}/trials/{state['trial_index']}"
    )
    async with websockets.connect(url, max_size=2**22) as ws:
        await ws.send(json.dumps({"v": 1, "type": "hello", "token": started["token"]}))
        json.loads(await ws.recv())
        await ready.wait()  # measure only once every trial runs: openings stall the loop
        seq = 0
        deadline = time.monotonic() + seconds
        rng = random.Random(seq)
        pong: asyncio.Future[dict[str, Any] | None] = asyncio.get_running_loop().create_future()

        async def read() -> None:
            async for text in ws:
                message = json.loads(text)
                if message["type"] == "pong" and not pong.done():
                    pong.set_result(message["ticks"])

        reader = asyncio.ensure_future(read())
        try:
            while time.monotonic() < deadline:
                seq += 1
                held = [rng.choice(keys)] if keys else []
                await ws.send(
                    json.dumps(
                        {"v": 1, "type": "input", "seq": seq, "t": 0, "keys": held, "events": []}
                    )
                )
                await asyncio.sleep(0.05)
            await ws.send(json.dumps({"v": 1, "type": "ping", "t": 0}))
            return await asyncio.wait_for(pong, 10)
        finally:
            reader.cancel()


async def load(
    base: str, slug: str, count: int, seconds: float, keys: list[str]
) -> list[dict[str, Any]]:
    ready = asyncio.Barrier(count)
    results = await asyncio.gather(
        *(_one_connection(base, slug, seconds, keys, ready) for _ in range(count)),
        return_exceptions=True,
    )
    return [r for r in results if isinstance(r, dict)]


KEYS = {
    "grid-world": [],
    "continuous-world": ["w", "a", "d"],
    "continuous-world-dynamic": ["w", "a", "d"],
    "robot-arm": ["w", "a", "s", "d"],
    "point-robot-modes": ["a", "d"],
    "point-robot-modes assisted": ["a", "d"],
    "robot-arm-6dof assisted": ["ArrowLeft", "ArrowRight", "ArrowUp"],
}


def concurrency(
    kind: str, trial: dict[str, Any], ladder: list[int], seconds: float
) -> list[tuple[int, int, float, float]]:
    """(K, connections reporting, worst lateness p99 ms, median cost p99 ms) per load."""
    folder = Path(tempfile.mkdtemp(prefix="remotehri-bench-"))
    # In a folder of its own: the server refuses a database inside an experiment's folder.
    (folder / "study").mkdir()
    experiment = folder / "study" / "bench.json"
    trial = {**trial, "timeLimit": 3600} if "timeLimit" in trial else trial
    experiment.write_text(json.dumps({"slug": "bench", "blocks": [{"trials": [trial]}]}))
    rows = []
    with serving(experiment, f"sqlite:///{folder / 'bench.sqlite3'}") as base:
        for count in ladder:
            reports = asyncio.run(load(base, "bench", count, seconds, KEYS.get(kind, [])))
            worst = max((r["lateness_p99_ms"] for r in reports), default=float("nan"))
            cost = statistics.median(r["cost_p99_ms"] for r in reports) if reports else float("nan")
            rows.append((count, len(reports), worst, cost))
            if worst > 4 * LATENESS_BUDGET_MS:
                break  # far past the budget: larger loads only say the same
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--seconds",
        type=float,
        default=7.0,
        help="load time per step of the ladder (the server reports its last 5 s)",
    )
    parser.add_argument("--ladder", default="10,25,50,100,150")
    args = parser.parse_args()
    ladder = [int(x) for x in args.ladder.split(",")]
    trials = {
        k: t for k, t in sample_trials().items() if REGISTRY[t["stimulusType"]].world is not None
    }

    print("Per-tick server cost (step + snapshot, dt = 1/60 s, 2000 steps)")
    print(f"| {'world':26} | median µs | p99 µs |")
    print(f"|{'-' * 28}|-----------|--------|")
    for kind, trial in trials.items():
        median, p99 = step_costs(kind, trial)
        print(f"| {kind:26} | {median:9.1f} | {p99:6.1f} |")

    print(f"\nConcurrent live trials in one server process at 60 Hz ({args.seconds:g} s each)")
    print(
        f"| {'world':26} | trials | reporting | worst lateness p99 ms | loop cost p99 ms | within {LATENESS_BUDGET_MS:g} ms |"
    )
    print(
        f"|{'-' * 28}|--------|-----------|-----------------------|------------------|-------------|"
    )
    for kind, trial in trials.items():
        for count, reporting, worst, cost in concurrency(kind, trial, ladder, args.seconds):
            ok = "yes" if reporting == count and worst <= LATENESS_BUDGET_MS else "no"
            print(
                f"| {kind:26} | {count:6} | {reporting:9} | {worst:21.2f} | {cost:16.3f} | {ok:11} |"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
