"""Servers the bots talk to: the loopback check, and ``remotehri serve`` run as a subprocess."""

from __future__ import annotations

import ipaddress
import os
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlsplit

import httpx

from server.core.settings import ClockKind
from server.simulate.records import SimulationError

REPO_ROOT = Path(__file__).resolve().parents[2]


def check_loopback(url: str) -> str:
    """``url`` without a trailing slash if its host is loopback; otherwise a SimulationError."""
    parts = urlsplit(url)
    host = parts.hostname
    if parts.scheme not in ("http", "https") or not host:
        raise SimulationError(
            f"the server must be an http:// URL such as http://127.0.0.1:8000, not {url!r}"
        )
    loopback = host.lower() == "localhost"
    if not loopback:
        try:
            loopback = ipaddress.ip_address(host).is_loopback
        except ValueError:
            loopback = False
    if not loopback:
        raise SimulationError(
            f"refusing to simulate against {host}: bots create real sessions, so they only talk "
            "to a server on this machine (127.0.0.0/8, localhost or ::1)"
        )
    return url.rstrip("/")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


@contextmanager
def serving(
    experiment: Path,
    database_url: str,
    timeout_s: float = 60.0,
    clock: ClockKind = "wall",
    admin_token: str | None = None,
) -> Iterator[str]:
    """Run ``remotehri serve`` for ``experiment`` on ``database_url`` on loopback; yield its URL.

    The server is a subprocess on a free port (``clock``: how its live trials tick), in a
    session of its own so that a Ctrl-C stops the bots first; it is stopped when the block
    ends. ``admin_token`` is its ``REMOTEHRI_ADMIN_TOKEN`` (default: the environment's).
    """
    port = _free_port()
    command = [
        sys.executable,
        "-m",
        "server.cli",
        "serve",
        str(experiment.resolve()),
        "--host",
        "127.0.0.1",
        "--port",
        str(port),
        "--database",
        database_url,
        "--log-level",
        "warning",
        "--clock",
        clock,
    ]
    python_path = os.pathsep.join(p for p in (str(REPO_ROOT), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "PYTHONPATH": python_path}
    if admin_token is not None:
        env["REMOTEHRI_ADMIN_TOKEN"] = admin_token
    url = f"http://127.0.0.1:{port}"
    with tempfile.TemporaryFile() as output:
        process = subprocess.Popen(
            command, env=env, stdout=output, stderr=subprocess.STDOUT, start_new_session=True
        )

        def log() -> str:
            output.seek(0)
            return output.read().decode(errors="replace")[-4000:]

        try:
            deadline = time.monotonic() + timeout_s
            while True:
                if process.poll() is not None:
                    raise SimulationError(
                        f"the server exited with code {process.returncode}:\n{log()}"
                    )
                try:
                    if httpx.get(f"{url}/api/health", timeout=1).status_code == 200:
                        break
                except httpx.TransportError:
                    pass
                if time.monotonic() > deadline:
                    raise SimulationError(
                        f"the server did not come up in {timeout_s:g} s:\n{log()}"
                    )
                time.sleep(0.1)
            yield url
        finally:
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(15)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait(10)


def _backend_name(database_url: str) -> str:
    from sqlalchemy.engine import make_url

    return make_url(database_url).get_backend_name()
