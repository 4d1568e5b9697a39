"""Server processes for the benchmark: start in a session of their own, wait until they answer,
read the CPU time of their whole process tree, stop them."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import tempfile
import time
import urllib.error
import urllib.request
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from pathlib import Path
from typing import IO

CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


class ServerFailed(Exception):
    """A server did not come up (its exit code or its log say why)."""


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def _children(pid: int) -> list[int]:
    found: list[int] = []
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except FileNotFoundError:
        return found
    for task in tasks:
        try:
            found += [int(c) for c in Path(f"/proc/{pid}/task/{task}/children").read_text().split()]
        except (FileNotFoundError, ProcessLookupError):
            continue
    return found


def tree_cpu_s(pid: int) -> float:
    """User + system CPU seconds of ``pid`` and every live process below it (uvicorn's workers
    are children of the serve command)."""
    total, pending = 0, [pid]
    while pending:
        current = pending.pop()
        try:
            fields = Path(f"/proc/{current}/stat").read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError):
            continue
        total += int(fields[11]) + int(fields[12])  # utime, stime (fields 14 and 15 of stat)
        pending += _children(current)
    return total / CLOCK_TICKS


@dataclass
class Running:
    """A started server: its base URL, its process and where its output goes."""

    url: str
    process: subprocess.Popen[bytes]
    log: IO[bytes]

    def output(self) -> str:
        """The last 4000 characters the server printed."""
        self.log.seek(0)
        return self.log.read().decode(errors="replace")[-4000:]

    def cpu_s(self) -> float:
        """CPU seconds the server's process tree has used so far."""
        return tree_cpu_s(self.process.pid)


def _answers(url: str) -> bool:
    try:
        with urllib.request.urlopen(url, timeout=1) as response:
            return bool(response.status == 200)
    except (urllib.error.URLError, OSError):
        return False


@contextmanager
def running(
    command: Sequence[str],
    url: str,
    ready_path: str,
    cwd: Path | None = None,
    env: Mapping[str, str] | None = None,
    timeout_s: float = 60.0,
) -> Iterator[Running]:
    """Run ``command`` until the block ends; first wait until ``url + ready_path`` answers 200.

    The process gets a session of its own so that stopping it (SIGTERM, then SIGKILL after 15 s)
    reaches every worker it forked.
    """
    with tempfile.TemporaryFile() as log:
        process = subprocess.Popen(
            list(command),
            cwd=cwd,
            env={**os.environ, **(env or {})},
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        server = Running(url, process, log)
        try:
            deadline = time.monotonic() + timeout_s
            while not _answers(url + ready_path):
                if process.poll() is not None:
                    raise ServerFailed(
                        f"{command[0]} exited with code {process.returncode}:\n{server.output()}"
                    )
                if time.monotonic() > deadline:
                    raise ServerFailed(
                        f"{url} did not answer in {timeout_s:g} s:\n{server.output()}"
                    )
                time.sleep(0.05)  # polling a process that is starting: nothing to wait on
            yield server
        finally:
            stop(process)


def stop(process: subprocess.Popen[bytes]) -> None:
    """Stop ``process`` and its session (workers left behind included): SIGTERM, SIGKILL if it
    is still there after 15 s."""
    with suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(15)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(10)
