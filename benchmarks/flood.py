"""Floods against a healthy live trial: does anything one client sends slow another's ticks?

    .venv/bin/python benchmarks/flood.py [--quiet 15] [--flood 30] [--idle 2000] [--floods ...]

Starts ``remotehri serve`` (wall clock, a temporary SQLite database) on 127.0.0.1 with one
trial: the demo's differential drive (``continuous-world``) at 60 Hz, its time limit raised.
A healthy participant (its own process, from 127.0.0.2) turns it with held keys sent every
50 ms, as a browser does, and pings every 5 s: each ``pong.ticks`` reports the server's tick
lateness over the last 300 ticks (5 s). It runs ``--quiet`` seconds alone, then ``--flood``
seconds while one process per flood (``--floods``, at the lowest CPU priority: an attacker's
CPU is elsewhere) floods the server from 127.0.0.3 (the key flooders from 127.0.0.4):

- ``keys``: two live trials sending 200 messages a second of 64 key-downs each (under the
  240/s limit); they open before the quiet phase and send what a browser sends (one held key
  every 50 ms) until the flood begins, so both phases tick three trials and the difference is
  the flood's messages, not two more trials sharing the loop;
- ``frames``: websocket frames announcing 16 MiB each, 30 sockets at a time;
- ``idle``: ``--idle`` connections that send nothing or half a request, reopened when the
  server drops them;
- ``starts``: session starts as fast as four connections go;
- ``bodies``: chunked request bodies of 200 MB, one after the other.

New connections are opened at most ``OPEN_PER_S`` a second per flood. Then it prints the
healthy trial's tick lateness quiet and flooded (p50: median of the 5 s windows; p99: the
worst window's; max: at the client, from the snapshots' arrival, so it includes this machine's
scheduling of the benchmark itself), their ratio, the server's peak RSS and CPU, the load
average, and what each flood got back. Loopback only; bounded in time and count.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import multiprocessing
import os
import random
import resource
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import websockets
from load.processes import free_port, stop, tree_cpu_s

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "experiments" / "demo" / "Experiment.json"
SLUG = "flood"
HEALTHY_SOURCE = "127.0.0.2"
FLOOD_SOURCE = "127.0.0.3"  # not the trusted proxy (127.0.0.1): every limit counts it
KEY_FLOOD_SOURCE = "127.0.0.4"  # the two key-flooding participants
WINDOW_S = 5.0  # a TickReport covers the last 300 ticks: 5 s at 60 Hz
KEY_FLOODERS = 2
KEY_MESSAGES_PER_S = 200
KEY_DOWNS = 64
BIG_FRAME_SOCKETS = 30
START_FLOODERS = 4
BODY_BYTES = 200 * 1024 * 1024
#: New connections a second the idle and frame floods each open at most.
OPEN_PER_S = 500
FLOODS = ("keys", "frames", "idle", "starts", "bodies")


# -- the server ------------------------------------------------------------------------------


def _experiment(folder: Path) -> Path:
    """The demo's differential-drive trial alone, for an hour (it never ends during a run)."""
    document = json.loads(DEMO.read_text())
    trial = next(
        t
        for block in document["blocks"]
        for t in block["trials"]
        if t["stimulusType"] == "continuous-world"
    )
    path = folder / "experiment" / "flood.json"
    path.parent.mkdir()
    trial = {**trial, "timeLimit": 3600}
    path.write_text(json.dumps({"slug": SLUG, "blocks": [{"trials": [trial]}]}))
    return path


@contextlib.contextmanager
def serving(folder: Path) -> Iterator[tuple[str, int]]:
    """``remotehri serve`` on a free loopback port; its URL and pid."""
    port = free_port()
    command = [
        sys.executable,
        "-m",
        "server.cli",
        "serve",
        str(_experiment(folder)),
        "--port",
        str(port),
        "--database",
        f"sqlite:///{folder / 'flood.sqlite3'}",
    ]
    log = (folder / "server.log").open("w")
    process = subprocess.Popen(
        command, cwd=REPO, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
    )
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            with contextlib.suppress(httpx.HTTPError):
                if httpx.get(f"{url}/api/health", timeout=1).status_code == 200:
                    break
            if time.monotonic() > deadline:
                raise RuntimeError((folder / "server.log").read_text()[-3000:])
            with contextlib.suppress(subprocess.TimeoutExpired):
                process.wait(timeout=0.1)  # paces the poll; a server that exits ends it
                raise RuntimeError((folder / "server.log").read_text()[-3000:])
        yield url, process.pid
    finally:
        stop(process)
        log.close()


def rss_mb(pid: int) -> float:
    """Resident memory of process ``pid`` in MB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


# -- participants ----------------------------------------------------------------------------


async def start_live(url: str, source: str) -> dict[str, str]:
    """Start a session from ``source``: the websocket URL of its live trial and its token."""
    transport = httpx.AsyncHTTPTransport(local_address=source)
    async with httpx.AsyncClient(base_url=url, transport=transport, timeout=30) as http:
        started = (await http.post(f"/api/experiments/{SLUG}/sessions", json={})).json()
        headers = {"Authorization": f"Bearer {started['token']}"}
        state = (await http.get(f"/api/sessions/{started['session_id']}", headers=headers)).json()
    ws = url.replace("http://", "ws://")
    trial = f"/ws/sessions/{started['session_id']}/trials/{state['trial_index']}"
    return {"url": ws + trial, "token": started["token"]}


async def _healthy(url: str, seconds: float) -> dict[str, Any]:
    live = await start_live(url, HEALTHY_SOURCE)
    windows: list[dict[str, Any]] = []
    arrivals: list[tuple[int, float]] = []
    async with websockets.connect(live["url"], max_size=2**22) as ws:
        await ws.send(json.dumps({"v": 1, "type": "hello", "token": live["token"]}))
        welcome = json.loads(await ws.recv())
        hz = float(welcome["tick_hz"])
        began = time.time()

        async def read() -> None:
            async for text in ws:
                message = json.loads(text)
                if message["type"] == "snapshot":
                    arrivals.append((int(message["tick"]), time.perf_counter()))
                elif message["type"] == "pong" and message["ticks"]:
                    windows.append({"at": time.time(), **message["ticks"]})

        reader = asyncio.ensure_future(read())
        rng = random.Random(1)
        seq, next_ping = 0, time.monotonic() + WINDOW_S
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            seq += 1
            held = [rng.choice(["a", "d"])]  # turning in place: the trial never ends
            message = {"v": 1, "type": "input", "seq": seq, "t": 0, "keys": held, "events": []}
            await ws.send(json.dumps(message))
            if time.monotonic() >= next_ping:
                await ws.send(json.dumps({"v": 1, "type": "ping", "t": seq}))
                next_ping += WINDOW_S
            await asyncio.sleep(0.05)
        reader.cancel()
    # Client-side lateness: each snapshot's arrival after its tick's ideal time, the offset
    # taken from the earliest arrival of the run (the least delayed tick).
    offsets = [(at - tick / hz, tick, at) for tick, at in arrivals]
    base = min(o for o, _, _ in offsets)
    wall0 = time.time() - time.perf_counter()
    late = [(wall0 + at, 1000 * (o - base)) for o, _, at in offsets]
    return {"began": began, "windows": windows, "late": late}


def healthy(url: str, seconds: float, out: Any) -> None:
    """The healthy participant's process: its tick reports and snapshot lateness to ``out``."""
    out.send(asyncio.run(_healthy(url, seconds)))


# -- floods ----------------------------------------------------------------------------------


class Flood:
    """Every flood of one run, each counting what the server answered."""

    def __init__(
        self, url: str, port: int, seconds: float, idle: int, kinds: set[str], calm_until: float
    ) -> None:
        self.url = url
        self.kinds = kinds
        self.port = port
        #: The key flooders behave until then (the quiet phase's end, ``time.time()`` in the
        #: main process); every flood ends at ``end``.
        self.calm_end = time.monotonic() + max(0.0, calm_until - time.time())
        self.end = self.calm_end + seconds
        self.idle = idle
        self.counts: Counter[str] = Counter()

    def going(self) -> bool:
        return time.monotonic() < self.end

    async def run(self) -> dict[str, int]:
        floods = []
        if "keys" in self.kinds:
            lives = [await start_live(self.url, KEY_FLOOD_SOURCE) for _ in range(KEY_FLOODERS)]
            floods += [self.keys(live) for live in lives]
        if "frames" in self.kinds:
            floods += [self.big_frames() for _ in range(BIG_FRAME_SOCKETS)]
        if "idle" in self.kinds:
            floods.append(self.idle_connections())
        if "starts" in self.kinds:
            floods += [self.session_starts() for _ in range(START_FLOODERS)]
        if "bodies" in self.kinds:
            floods.append(self.bodies())
        for outcome in await asyncio.gather(*floods, return_exceptions=True):
            if isinstance(outcome, BaseException):
                self.counts[f"a flood stopped early: {type(outcome).__name__}"] += 1
        return dict(self.counts)

    async def _open(self) -> tuple[asyncio.StreamReader, asyncio.StreamWriter]:
        return await asyncio.open_connection(
            "127.0.0.1", self.port, local_addr=(FLOOD_SOURCE, 0), limit=2**20
        )

    async def keys(self, live: dict[str, str]) -> None:
        """200 inputs a second, 64 key-downs each, for the whole flood; snapshots read."""
        events = [{"key": "ArrowUp", "down": True, "t": 0}] * KEY_DOWNS
        async with websockets.connect(live["url"], max_size=2**22) as ws:
            await ws.send(json.dumps({"v": 1, "type": "hello", "token": live["token"]}))
            await ws.recv()

            async def drain() -> None:
                async for _ in ws:
                    pass

            reader = asyncio.ensure_future(drain())
            seq, batch = 0, KEY_MESSAGES_PER_S // 20
            try:
                while time.monotonic() < self.calm_end:  # a browser turning in place
                    seq += 1
                    calm = {"v": 1, "type": "input", "seq": seq, "t": 0, "keys": ["a"]}
                    await ws.send(json.dumps({**calm, "events": []}))
                    await asyncio.sleep(0.05)
                while self.going():
                    for _ in range(batch):  # 10 every 50 ms: 200 a second
                        seq += 1
                        message = {"v": 1, "type": "input", "seq": seq, "t": 0, "keys": []}
                        await ws.send(json.dumps({**message, "events": events}))
                    self.counts["key messages sent"] += batch
                    await asyncio.sleep(0.05)
            except websockets.ConnectionClosed as closed:
                self.counts[f"key flooder closed {closed.rcvd.code if closed.rcvd else '?'}"] += 1
            finally:
                reader.cancel()

    async def big_frames(self) -> None:
        """Open a websocket, announce a 16 MiB frame, send 64 KiB of it; until the flood ends."""
        payload = os.urandom(65536)
        while self.going():
            await asyncio.sleep(BIG_FRAME_SOCKETS / OPEN_PER_S)  # OPEN_PER_S over all loops
            reader, writer = await self._open()
            writer.write(
                b"GET /ws/sessions/nobody/trials/0 HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\n"
                b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                b"Sec-WebSocket-Version: 13\r\n\r\n"
            )
            try:
                head = await reader.readuntil(b"\r\n\r\n")
                if not head.startswith(b"HTTP/1.1 101"):
                    self.counts[f"big frame handshake {head[9:12].decode()}"] += 1
                    continue
                header = struct.pack("!BBQ", 0x81, 0xFF, 16 * 1024 * 1024) + os.urandom(4)
                writer.write(header + payload)
                close = await asyncio.wait_for(reader.read(4), 10)
                code = struct.unpack("!H", close[2:4])[0] if len(close) == 4 else 0
                self.counts[f"16 MiB frames closed {code}"] += 1
            except (OSError, asyncio.IncompleteReadError, TimeoutError):
                self.counts["16 MiB frames: connection lost"] += 1
            finally:
                writer.close()

    async def idle_connections(self) -> None:
        """Keep ``idle`` connections open that send nothing or half a request's headers."""
        held: set[asyncio.Task[None]] = set()

        async def hold(half: bool) -> None:
            try:
                reader, writer = await self._open()
            except OSError:
                self.counts["idle: connect failed"] += 1
                return
            if half:
                writer.write(b"GET /api/health HTTP/1.1\r\nHost: x\r\nX-Slow: ")
            self.counts["idle connections opened"] += 1
            answer = await reader.read(64)
            status = answer[9:12].decode() if answer else "closed"
            self.counts[f"idle connections ended by the server: {status}"] += 1
            writer.close()

        while self.going():
            # At most OPEN_PER_S new ones a second: a refused connection comes back at once,
            # and an unbounded loop would measure this machine's CPU, not the server.
            for _ in range(min(self.idle - len(held), OPEN_PER_S // 10)):
                task = asyncio.ensure_future(hold(half=len(held) % 2 == 1))
                held.add(task)
                task.add_done_callback(held.discard)
            await asyncio.sleep(0.1)
        for task in list(held):
            task.cancel()
        await asyncio.gather(*held, return_exceptions=True)

    async def session_starts(self) -> None:
        transport = httpx.AsyncHTTPTransport(local_address=FLOOD_SOURCE)
        async with httpx.AsyncClient(base_url=self.url, transport=transport, timeout=30) as http:
            while self.going():
                try:
                    reply = await http.post(f"/api/experiments/{SLUG}/sessions", json={})
                except httpx.TransportError:
                    self.counts["session starts: connection refused or lost"] += 1
                    await asyncio.sleep(0.01)
                    continue
                self.counts[f"session starts {reply.status_code}"] += 1

    async def bodies(self) -> None:
        """Chunked 200 MB bodies, one after the other, sent until the server answers."""
        chunk = b"[" * 65536
        framed = b"%x\r\n" % len(chunk) + chunk + b"\r\n"
        while self.going():
            reader, writer = await self._open()
            writer.write(
                f"POST /api/experiments/{SLUG}/sessions HTTP/1.1\r\nHost: x\r\n"
                "Content-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n".encode()
            )
            answer = asyncio.ensure_future(reader.read(12))
            sent = 0
            try:
                while sent < BODY_BYTES and not answer.done():
                    writer.write(framed)
                    await writer.drain()
                    sent += len(chunk)
                status = (await asyncio.wait_for(answer, 10))[9:12].decode() or "closed"
            except (OSError, TimeoutError):
                status = "connection lost"
            finally:
                answer.cancel()
                writer.close()
            self.counts[f"200 MB bodies answered {status}"] += 1
            self.counts["body MB sent"] += sent // (1024 * 1024)


def flood(
    url: str, port: int, seconds: float, idle: int, kinds: set[str], calm_until: float, out: Any
) -> None:
    """A flooding process (one per kind, so that none starves another): counts to ``out``.

    At the lowest priority: an attacker's CPU is on another machine, and here the floods'
    own work would otherwise take the cores the server and the healthy participant need.
    """
    os.nice(19)
    hard = resource.getrlimit(resource.RLIMIT_NOFILE)[1]
    resource.setrlimit(resource.RLIMIT_NOFILE, (hard, hard))
    try:
        out.send(asyncio.run(Flood(url, port, seconds, idle, kinds, calm_until).run()))
    except Exception as error:  # reported in the table, not lost in a traceback
        out.send({f"the {','.join(kinds)} flood failed: {error!r}": 1})


# -- the run ---------------------------------------------------------------------------------


def _phase(result: dict[str, Any], start: float, end: float) -> tuple[float, float, float, int]:
    """p50 (median window), p99 (worst window), client max and windows within [start, end]."""
    inside = [w for w in result["windows"] if start + WINDOW_S <= w["at"] <= end + 0.5]
    late = [ms for at, ms in result["late"] if start <= at <= end]
    if not inside:
        return float("nan"), float("nan"), float("nan"), 0
    p50 = statistics.median(w["lateness_p50_ms"] for w in inside)
    p99 = max(w["lateness_p99_ms"] for w in inside)
    return p50, p99, max(late, default=float("nan")), len(inside)


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--quiet", type=float, default=15.0, help="seconds alone (default 15)")
    parser.add_argument("--flood", type=float, default=30.0, help="seconds flooded (default 30)")
    parser.add_argument("--idle", type=int, default=2000, help="idle connections held")
    parser.add_argument(
        "--floods",
        default=",".join(FLOODS),
        help=f"which floods, comma-separated (default all: {','.join(FLOODS)})",
    )
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="remotehri-flood-"))
    context = multiprocessing.get_context("spawn")
    with serving(folder) as (url, pid):
        port = int(url.rsplit(":", 1)[1])
        healthy_out, healthy_in = context.Pipe(duplex=False)
        total = args.quiet + args.flood + 1
        bot = context.Process(target=healthy, args=(url, total, healthy_in))
        bot.start()
        rss = {"quiet": 0.0, "flooded": 0.0}
        load, cpu = {}, {}
        quiet_start, cpu_start = time.time(), tree_cpu_s(pid)
        quiet_s = args.quiet + 0.5  # the bot's session start is in the first
        pipes, flooders, later = [], [], []
        for kind in args.floods.split(","):
            flood_out, flood_in = context.Pipe(duplex=False)
            pipes.append(flood_out)
            calm = kind == "keys"  # see the module docstring
            calm_until = quiet_start + quiet_s if calm else 0.0
            flooder = context.Process(
                target=flood,
                args=(url, port, args.flood, args.idle, {kind}, calm_until, flood_in),
            )
            flooders.append(flooder)
            if calm:
                flooder.start()
            else:
                later.append(flooder)
        while time.time() < quiet_start + quiet_s:
            rss["quiet"] = max(rss["quiet"], rss_mb(pid))
            time.sleep(0.5)  # a benchmark's sampling period, not a wait for the server
        load["quiet"] = os.getloadavg()[0]
        cpu["quiet"] = 100 * (tree_cpu_s(pid) - cpu_start) / (time.time() - quiet_start)
        flood_start, cpu_start = time.time(), tree_cpu_s(pid)
        for flooder in later:
            flooder.start()
        while any(f.is_alive() for f in flooders) and time.time() < flood_start + args.flood + 30:
            rss["flooded"] = max(rss["flooded"], rss_mb(pid))
            time.sleep(0.5)  # the sampling period
        flood_end = min(time.time(), flood_start + args.flood)
        load["flooded"] = os.getloadavg()[0]
        cpu["flooded"] = 100 * (tree_cpu_s(pid) - cpu_start) / (time.time() - flood_start)
        counts: Counter[str] = Counter()
        for flood_out in pipes:
            if flood_out.poll(30):
                counts.update(flood_out.recv())
        result = healthy_out.recv() if healthy_out.poll(60) else {"windows": [], "late": []}
        bot.join(10)
        for flooder in flooders:
            flooder.join(10)
        health = httpx.get(f"{url}/api/health", timeout=10).status_code

    quiet = _phase(result, result.get("began", flood_start - args.quiet), flood_start)
    flooded = _phase(result, flood_start, flood_end)
    print("Healthy live trial (continuous-world, 60 Hz) quiet and under floods")
    print(
        "| phase | windows | lateness p50 ms | lateness p99 ms | max ms (client) "
        "| server RSS MB | server CPU % | load 1 min |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, (p50, p99, peak, n) in (("quiet", quiet), ("flooded", flooded)):
        print(
            f"| {name} | {n} | {p50:.2f} | {p99:.2f} | {peak:.1f} | {rss[name]:.0f} "
            f"| {cpu[name]:.0f} | {load[name]:.2f} |"
        )
    ratios = [f / q if q > 0 else float("nan") for q, f in zip(quiet[:3], flooded[:3], strict=True)]
    print(
        f"| flooded / quiet | | {ratios[0]:.2f} | {ratios[1]:.2f} | {ratios[2]:.2f} "
        f"| {rss['flooded'] / rss['quiet']:.2f} | | |"
    )
    print("\nWhat the floods got back")
    for key in sorted(counts):
        print(f"- {key}: {counts[key]}")
    print(f"- /api/health after the floods: {health}")
    return 0 if health == 200 and flooded[3] else 1


if __name__ == "__main__":
    raise SystemExit(main())
