"""Participant API side by side: RemoteHRI's Node server and this one, one Node load generator.

    .venv/bin/python benchmarks/participant_api.py                  # c = 1, 10, 50; 5 s a lane
    .venv/bin/python benchmarks/participant_api.py --concurrency 10 50 --seconds 10 --backends sqlite

Per concurrency, one lane after the other (interleaved, each on a fresh server and store):
a bare Node server speaking RemoteHRI's routes from memory (the load generator's ceiling),
RemoteHRI's own server (../shared/peers/remotehri-server) and this server, all on RemoteHRI's
Experiment.json through RemoteHRI's endpoints as its client calls them; then this server on the
passive demo through the native API. ``benchmarks/load/participants.mjs`` runs the closed-loop
participants (own cookie jar and connection each). After each lane the store is verified
(RemoteHRI's data files; this server's database). The table gives requests/s, latency
percentiles, the ratio to RemoteHRI at the same concurrency and whether the issue's target is
met. Exit code 1 when a verification fails or a request failed, not on a missed target.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from load import ours, peer  # noqa: E402
from load.databases import BACKENDS, BackendUnavailable, Databases  # noqa: E402
from load.generator import GeneratorFailed, LoadReport, run_generator  # noqa: E402
from load.processes import Running, ServerFailed, free_port, running  # noqa: E402
from load.verification import Verification  # noqa: E402

REMOTEHRI_EXPERIMENT = REPO.parent / "shared" / "remotehri-experiments" / "Experiment.json"
BARE_SERVER = Path(__file__).resolve().parent / "load" / "bare_server.mjs"
LEGACY_ENDPOINTS = ("name", "start", "stimulus", "batch", "answer", "end")
NATIVE_ENDPOINTS = ("start", "state", "result")
#: The issue's targets (issue 12): throughput against RemoteHRI's at the same concurrency.
ONE_PROCESS_RATIO = 2.0
TWO_WORKER_RATIO = 3.0
P99_C50_MS = 150.0


@dataclass(frozen=True)
class Target:
    """A server configuration one lane runs against."""

    server: str  # "bare node", "RemoteHRI", "this server"
    flow: str  # "legacy" (RemoteHRI's routes) or "native"
    backend: str
    workers: int = 1

    def label(self) -> str:
        return f"{self.server} {self.flow} {self.backend} w{self.workers}"


BARE = Target("bare node", "legacy", "memory")
REMOTEHRI = Target("RemoteHRI", "legacy", "memory+files")


@dataclass
class Lane:
    """One measured run: a target at one concurrency, what it served and what was verified."""

    target: Target
    concurrency: int
    load: float
    report: LoadReport | None = None
    verification: Verification = field(default_factory=lambda: Verification("-"))
    server_cpu_s: float | None = None
    error: str | None = None
    #: The whole lane: start, load, verification, stop.
    wall_s: float = 0.0

    @property
    def failed(self) -> bool:
        """A request failed, the store lost or altered something, or the lane did not run."""
        errors = bool(self.report and self.report.errors)
        return bool(self.error) or errors or not self.verification.ok

    def cpu_ms_per_request(self) -> float | None:
        if self.server_cpu_s is None or not self.report or not self.report.requests_total:
            return None
        return 1000 * self.server_cpu_s / self.report.requests_total


@dataclass
class Plan:
    """What one invocation runs."""

    concurrencies: list[int]
    flows: list[str]
    configs: list[tuple[str, int]]
    seconds: float | None
    participants: int | None
    warmup_s: float
    batches: int
    seed: int

    def load_config(self, url: str, flow: str, concurrency: int) -> dict[str, Any]:
        config: dict[str, Any] = {
            "base_url": url,
            "flow": flow,
            "concurrency": concurrency,
            "source_addresses": True,
            "batches": self.batches,
            "seed": self.seed,
        }
        if self.participants is not None:
            config["participants"] = self.participants
        else:
            config["seconds"] = self.seconds
            config["warmup_s"] = self.warmup_s
        return config


def measure(
    target: Target,
    concurrency: int,
    plan: Plan,
    serve: Callable[[], AbstractContextManager[Any]],
    config_extra: dict[str, Any],
    verify: Callable[[Any, LoadReport], Verification],
) -> Lane:
    """Start the target (``serve`` yields a Running or an object with one in ``.server``), run
    the generator against it, then ``verify`` its store (every answer was acknowledged, so it
    is stored by then) and stop it."""
    lane = Lane(target, concurrency, os.getloadavg()[0])
    began = time.monotonic()
    try:
        with serve() as served:
            server: Running = getattr(served, "server", served)
            config = plan.load_config(server.url, target.flow, concurrency) | config_extra
            cpu_before = server.cpu_s()
            lane.report = run_generator(config)
            lane.server_cpu_s = server.cpu_s() - cpu_before
            try:
                lane.verification = verify(served, lane.report)
            except Exception as error:  # a store that cannot be read is a failed verification
                lane.verification = Verification("store", problems=[f"unreadable: {error!r}"])
    except (ServerFailed, GeneratorFailed, BackendUnavailable, OSError) as error:
        lane.error = f"{type(error).__name__}: {error}"
    lane.wall_s = time.monotonic() - began
    return lane


def bare_lane(concurrency: int, plan: Plan) -> Lane:
    """The bare Node server (nothing stored, nothing to verify)."""

    def serve() -> AbstractContextManager[Running]:
        port = free_port()
        return running(
            ["node", str(BARE_SERVER), str(REMOTEHRI_EXPERIMENT)],
            f"http://127.0.0.1:{port}",
            "/getExperimentName",
            env={"PORT": str(port)},
        )

    def verify(_: Any, report: LoadReport) -> Verification:
        return Verification("-", skipped="the bare server stores nothing")

    return measure(BARE, concurrency, plan, serve, {}, verify)


def peer_lane(concurrency: int, plan: Plan, trials: int) -> Lane:
    """RemoteHRI's server on its Experiment.json, verified by its data files."""

    def verify(run: peer.PeerRun, report: LoadReport) -> Verification:
        return peer.verify_peer(run, report.participants["ended"], trials, plan.batches)

    return measure(
        REMOTEHRI, concurrency, plan, lambda: peer.running_peer(REMOTEHRI_EXPERIMENT), {}, verify
    )


def ours_lane(
    target: Target,
    concurrency: int,
    plan: Plan,
    databases: Databases,
    experiment: Path,
    answers: dict[str, Any] | None,
) -> Lane:
    """This server on ``experiment`` and a fresh database (RemoteHRI's routes when
    ``answers`` is None, else the native API with those answers), verified in the database."""
    slug = ours.slug_of(experiment)

    def verify(run: ours.OursRun, report: LoadReport) -> Verification:
        return ours.verify_ours(run.database_url, slug, report, answers)

    extra = {} if answers is None else {"slug": slug, "answers": answers}
    serve = partial(ours.running_ours, experiment, databases, target.backend, target.workers)
    return measure(target, concurrency, plan, serve, extra, verify)


def lanes(plan: Plan, databases: Databases, demo: Path, answers: dict[str, Any]) -> Iterator[Lane]:
    """Every lane of the plan, interleaved: per concurrency the bare server, RemoteHRI, then
    this server in each configuration and flow (native: on ``demo`` with ``answers``)."""
    trials = _trial_count(json.loads(REMOTEHRI_EXPERIMENT.read_text()))
    for concurrency in plan.concurrencies:
        yield bare_lane(concurrency, plan)
        yield peer_lane(concurrency, plan, trials)
        for flow in plan.flows:
            for backend, workers in plan.configs:
                target = Target("this server", flow, backend, workers)
                if flow == "legacy":
                    experiment, flow_answers = REMOTEHRI_EXPERIMENT, None
                else:
                    experiment, flow_answers = demo, answers
                yield ours_lane(target, concurrency, plan, databases, experiment, flow_answers)


def run_lanes(plan: Plan, databases: Databases) -> list[Lane]:
    """Run every lane of the plan, printing a line as each ends."""
    results: list[Lane] = []
    with tempfile.TemporaryDirectory(prefix="remotehri-bench-demo-") as folder:
        demo, answers = ours.passive_demo(Path(folder), plan.seed)
        for lane in lanes(plan, databases, demo, answers):
            results.append(lane)
            summary = (
                f"{lane.report.requests_per_s:.0f} req/s, p99 {lane.report.overall.p99} ms"
                if lane.report
                else lane.error
            )
            print(
                f"  c={lane.concurrency} {lane.target.label()}: {summary}; "
                f"{lane.verification.line()} ({lane.wall_s:.0f} s)",
                flush=True,
            )
    return results


# -- targets and tables -------------------------------------------------------------------------


def target_verdict(lane: Lane, remotehri: Lane | None) -> str:
    """ "met"/"missed" with the reason, for the rows the issue sets a target for; "-" else."""
    if lane.target.server != "this server" or lane.concurrency not in (10, 50):
        return "-"
    one_process = lane.target.backend == "sqlite" and lane.target.workers == 1
    two_workers = lane.target.backend == "postgresql" and lane.target.workers == 2
    if not (one_process or two_workers):
        return "-"
    if lane.report is None or remotehri is None or remotehri.report is None:
        return "n/a (no RemoteHRI lane)"
    ratio_needed = ONE_PROCESS_RATIO if one_process else TWO_WORKER_RATIO
    ratio = lane.report.requests_per_s / remotehri.report.requests_per_s
    misses = []
    if ratio < ratio_needed:
        misses.append(f"{ratio:.2f}x < {ratio_needed:g}x")
    p99, peer_p99 = lane.report.overall.p99, remotehri.report.overall.p99
    c10 = one_process and lane.concurrency == 10
    if c10 and p99 is not None and peer_p99 is not None and p99 > peer_p99:
        misses.append(f"p99 {p99:.0f} > {peer_p99:.0f} ms")
    if one_process and lane.concurrency == 50 and p99 is not None and p99 >= P99_C50_MS:
        misses.append(f"p99 {p99:.0f} >= {P99_C50_MS:g} ms")
    return "target met" if not misses else "target missed: " + ", ".join(misses)


def _peer_at(results: list[Lane], concurrency: int) -> Lane | None:
    return next(
        (r for r in results if r.target == REMOTEHRI and r.concurrency == concurrency), None
    )


def table(results: list[Lane]) -> str:
    """The main table (Markdown): one row per lane."""
    header = [
        "server",
        "flow",
        "backend",
        "workers",
        "c",
        "req/s",
        "p50/p90/p99 ms",
        "x RemoteHRI",
        "server CPU ms/req",
        "generator CPU %",
        "load",
        "target",
    ]
    rows = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for lane in results:
        remotehri = _peer_at(results, lane.concurrency)
        report = lane.report
        ratio = "-"
        if report and remotehri and remotehri.report and lane is not remotehri:
            ratio = f"{report.requests_per_s / remotehri.report.requests_per_s:.2f}"
        cpu = lane.cpu_ms_per_request()
        cells = [
            lane.target.server,
            lane.target.flow,
            lane.target.backend,
            str(lane.target.workers),
            str(lane.concurrency),
            f"{report.requests_per_s:.0f}" if report else "failed",
            report.overall.triple() if report else "-",
            ratio,
            f"{cpu:.2f}" if cpu is not None else "-",
            f"{report.cpu_percent:.0f}" if report else "-",
            f"{lane.load:.2f}",
            target_verdict(lane, remotehri),
        ]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def endpoint_table(results: list[Lane], flow: str, endpoints: tuple[str, ...]) -> str:
    """Per-endpoint p50/p99 (ms) and request counts of the lanes of one flow."""
    header = ["lane", "c", "connect p50/p99", *(f"{e} p50/p99 (n)" for e in endpoints)]
    rows = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for lane in results:
        if lane.target.flow != flow or lane.report is None:
            continue
        cells = [lane.target.label(), str(lane.concurrency), lane.report.connect.pair()]
        for name in endpoints:
            latency = lane.report.endpoint(name)
            cells.append(
                "-"
                if latency is None or latency.p50 is None or latency.p99 is None
                else f"{latency.p50:.1f}/{latency.p99:.1f} ({latency.count})"
            )
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def generator_check(results: list[Lane], plan: Plan) -> list[str]:
    """Whether the bare server got well over 2x what the strictest target needs at each
    concurrency (else the generator, not the server, may set the numbers)."""
    needed_ratio = TWO_WORKER_RATIO if ("postgresql", 2) in plan.configs else ONE_PROCESS_RATIO
    lines = []
    for concurrency in plan.concurrencies:
        bare = next((r for r in results if r.target == BARE and r.concurrency == concurrency), None)
        remotehri = _peer_at(results, concurrency)
        if not (bare and bare.report and remotehri and remotehri.report):
            continue
        needed = needed_ratio * remotehri.report.requests_per_s
        headroom = bare.report.requests_per_s / needed
        verdict = "ok" if headroom >= 2 else "TOO LOW: the generator may be the bottleneck"
        lines.append(
            f"c={concurrency}: bare node {bare.report.requests_per_s:.0f} req/s = "
            f"{headroom:.2f}x the {needed:.0f} req/s of the {needed_ratio:g}x-RemoteHRI target "
            f"(generator at {bare.report.cpu_percent:.0f} % of a core): {verdict}"
        )
    return lines


# -- main -----------------------------------------------------------------------------------------


#: Without --workers: the configurations the issue's targets are for.
DEFAULT_CONFIGS = [("sqlite", 1), ("postgresql", 2)]


def _configs(args: argparse.Namespace) -> tuple[list[tuple[str, int]], list[str]]:
    """The (backend, workers) configurations to run and the messages for those skipped."""
    if args.workers is None:
        wanted = [c for c in DEFAULT_CONFIGS if c[0] in args.backends]
    else:
        wanted = [(b, w) for b in args.backends for w in args.workers]
    configs, skipped = [], []
    for backend, workers in wanted:
        if workers > 1 and backend == "sqlite":
            skipped.append(f"skipped sqlite with {workers} workers: one process per SQLite file")
        elif workers > 1 and not ours.serve_has_workers():
            skipped.append(
                f"skipped {backend} with {workers} workers: `remotehri serve --help` has no "
                "--workers option"
            )
        else:
            configs.append((backend, workers))
    return configs, skipped


def _postgres_reachable(
    configs: list[tuple[str, int]], databases: Databases
) -> tuple[list[tuple[str, int]], str | None]:
    """The configurations without PostgreSQL's, and why, when it cannot be used here."""
    if not any(b == "postgresql" for b, _ in configs):
        return configs, None
    try:
        with databases.fresh("postgresql"):
            pass
    except (BackendUnavailable, OSError, ImportError) as error:
        return [c for c in configs if c[0] != "postgresql"], f"skipped PostgreSQL: {error}"
    return configs, None


def _trial_count(document: dict[str, Any]) -> int:
    """Trials RemoteHRI's server flattens a RemoteHRI experiment file into (setupStimuli)."""
    blocks = document.get("blocks") or []
    parts = ("preTrials", "trials", "postTrials")
    in_blocks = sum(len(block.get(part) or []) for block in blocks for part in parts)
    return len(document.get("preExperiment") or []) + in_blocks


def _header(plan: Plan) -> str:
    head = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True
    ).stdout.strip()
    node = subprocess.run(["node", "--version"], capture_output=True, text=True).stdout.strip()
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    length = (
        f"{plan.participants} participants a lane"
        if plan.participants is not None
        else f"{plan.warmup_s:g} s warm-up + {plan.seconds:g} s measured a lane"
    ) + f", {plan.batches} dumpQuery batches per continuous-world trial"
    return (
        f"participant API, {os.cpu_count()} cores, load average {load} at the start; "
        f"commit {head or '?'}, Python {platform.python_version()}, Node {node}; {length}"
    )


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--concurrency", type=int, nargs="+", default=[1, 10, 50])
    parser.add_argument("--seconds", type=float, default=5.0, help="measured seconds a lane")
    parser.add_argument("--warmup", type=float, default=1.0, help="unmeasured seconds first")
    parser.add_argument(
        "--participants", type=int, help="run this many participants a lane instead of --seconds"
    )
    parser.add_argument(
        "--flows", nargs="+", choices=["legacy", "native"], default=["legacy", "native"]
    )
    parser.add_argument("--backends", nargs="+", choices=list(BACKENDS), default=list(BACKENDS))
    parser.add_argument(
        "--workers",
        type=int,
        nargs="+",
        help="worker processes of this server, each on every backend (more than 1: "
        "PostgreSQL only); default: 1 on SQLite, 2 on PostgreSQL",
    )
    parser.add_argument(
        "--batches",
        type=int,
        default=2,
        help="dumpQuery batches per continuous-world trial (RemoteHRI's client: one per 101 "
        "events while it runs, then the final flush); 0: none",
    )
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--json", type=Path, help="also write every lane's report here")
    args = parser.parse_args(argv)
    if any(c < 1 for c in args.concurrency) or any(w < 1 for w in args.workers or []):
        parser.error("--concurrency and --workers must be 1 or more")
    if args.seconds <= 0 or args.warmup < 0 or args.batches < 0:
        parser.error("--seconds must be > 0, --warmup and --batches >= 0")
    if args.participants is not None and args.participants < 1:
        parser.error("--participants must be 1 or more")
    return args


def print_results(results: list[Lane], plan: Plan) -> None:
    """The tables, the generator check and what failed."""
    print(f"\nload average at the end: {', '.join(f'{v:.2f}' for v in os.getloadavg())}\n")
    print(table(results))
    print("\nPer endpoint, RemoteHRI's routes (ms; n requests in the window):\n")
    print(endpoint_table(results, "legacy", LEGACY_ENDPOINTS))
    if "native" in plan.flows:
        print("\nPer endpoint, native API on the passive demo:\n")
        print(endpoint_table(results, "native", NATIVE_ENDPOINTS))
    print("\nLoad generator check (the bare server must reach >= 2x the strictest target):")
    for line in generator_check(results, plan):
        print(f"  {line}")
    failed = [lane for lane in results if lane.failed]
    for lane in failed:
        print(f"\nFAILED c={lane.concurrency} {lane.target.label()}: {lane.error or ''}")
        for key, count in (lane.report.errors if lane.report else {}).items():
            print(f"  {count} x {key}")
        for line in (lane.report.failures if lane.report else [])[:5]:
            print(f"  {line}")
        for problem in lane.verification.problems[:10]:
            print(f"  problem: {problem}")


def write_json(path: Path, results: list[Lane]) -> None:
    """Every lane's report, verification and load as JSON."""
    path.write_text(
        json.dumps(
            [
                {
                    "target": lane.target.__dict__,
                    "concurrency": lane.concurrency,
                    "load": lane.load,
                    "server_cpu_s": lane.server_cpu_s,
                    "report": lane.report.raw if lane.report else None,
                    "verification": lane.verification.__dict__,
                    "error": lane.error,
                }
                for lane in results
            ],
            indent=1,
        )
    )


def main(argv: list[str] | None = None) -> int:
    """Run every lane, print the tables, the generator check and the verifications."""
    args = parse_args(argv)
    try:
        peer.installed_modules()
    except peer.PeerUnavailable as error:
        print(f"RemoteHRI's server cannot run here: {error}")
        return 1
    with Databases() as databases:
        configs, skipped = _configs(args)
        configs, pg_skipped = _postgres_reachable(configs, databases)
        skipped += [pg_skipped] if pg_skipped else []
        plan = Plan(
            args.concurrency,
            args.flows,
            configs,
            None if args.participants is not None else args.seconds,
            args.participants,
            args.warmup,
            args.batches,
            args.seed,
        )
        print(_header(plan))
        for message in skipped:
            print(message)
        results = run_lanes(plan, databases)
    print_results(results, plan)
    if args.json:
        write_json(args.json, results)
    return 1 if any(lane.failed for lane in results) else 0


if __name__ == "__main__":
    raise SystemExit(main())
