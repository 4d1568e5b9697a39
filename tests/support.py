"""Helpers the tests share: databases, real server processes, an HTTP participant."""

from __future__ import annotations

import contextlib
import csv
import importlib.util
import io
import json
import os
import secrets
import select
import signal
import socket
import subprocess
import sys
import tempfile
import time
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any

import httpx

REPO = Path(__file__).resolve().parents[1]
SHARED_EXPERIMENTS = REPO.parent / "shared" / "remotehri-experiments"
DEMO = REPO / "experiments" / "demo" / "Experiment.json"
POSTGRES_ADMIN_URL = os.environ.get("REMOTEHRI_TEST_POSTGRES_URL")


def passive_demo(folder: Path) -> Path:
    """The demo without its Robots block: the participant API under load, without the CPU of
    fifty bots steering live robots (live trials have tests and a benchmark of their own)."""
    document = json.loads(DEMO.read_text())
    document["blocks"] = [b for b in document["blocks"] if b.get("blockName") != "Robots"]
    path = folder / "demo-passive.json"
    path.write_text(json.dumps(document))
    return path


def sqlite_url(folder: Path, name: str = "db") -> str:
    """A SQLite file for a test whose experiments lie in ``folder`` (its ``tmp_path``): beside
    the folder, not in it, since a server refuses a database inside an experiment's folder."""
    return f"sqlite:///{folder.parent / f'{folder.name}-{name}.sqlite3'}"


def remotehri_files() -> list[Path]:
    files = sorted(SHARED_EXPERIMENTS.glob("*.json"))
    assert files, f"no RemoteHRI experiment files in {SHARED_EXPERIMENTS}"
    return files


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port: int = s.getsockname()[1]
        return port


def new_postgres_database() -> str:
    """A fresh, empty database on the test PostgreSQL server; its URL."""
    import psycopg

    assert POSTGRES_ADMIN_URL, "REMOTEHRI_TEST_POSTGRES_URL is not set (make test sets it)"
    name = f"t_{secrets.token_hex(6)}"
    with psycopg.connect(POSTGRES_ADMIN_URL, autocommit=True) as conn:
        conn.execute(f'CREATE DATABASE "{name}"')
    return POSTGRES_ADMIN_URL.rsplit("/", 1)[0] + f"/{name}"


class _Zygote:
    """The test process's forking server (``tests.zygote``), started on first use."""

    process: subprocess.Popen[str] | None = None

    @classmethod
    def fork(cls, argv: list[str], env: dict[str, str], log: Path, cwd: Path = REPO) -> int:
        if cls.process is None or cls.process.poll() is not None:
            cls.process = subprocess.Popen(
                [sys.executable, "-m", "tests.zygote"],
                cwd=REPO,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                text=True,
            )
        assert cls.process.stdin is not None and cls.process.stdout is not None
        request = {"argv": argv, "env": env, "cwd": str(cwd), "log": str(log)}
        cls.process.stdin.write(json.dumps(request) + "\n")
        cls.process.stdin.flush()
        return int(cls.process.stdout.readline())


class ForkedProcess:
    """A server forked by the zygote: not our child, so watched through a pidfd."""

    def __init__(self, pid: int, log: Path) -> None:
        self.pid = pid
        self.log = log
        self._pidfd = os.pidfd_open(pid)

    def poll(self) -> bool:
        """Whether it has ended."""
        return bool(select.select([self._pidfd], [], [], 0)[0])

    def wait(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds for it to end; whether it did."""
        return bool(select.select([self._pidfd], [], [], timeout)[0])

    def signal(self, number: int) -> None:
        with contextlib.suppress(ProcessLookupError):
            signal.pidfd_send_signal(self._pidfd, number)

    def output(self) -> str:
        return self.log.read_text(errors="replace")[-8000:]


class PortTaken(RuntimeError):
    """The server could not bind its port: another process took it first."""


@dataclass
class ServerProcess:
    """``remotehri serve`` in its own process on loopback (forked by ``tests.zygote``, which
    has imported the server once, so a start costs the migrations, not the imports)."""

    experiments: list[Path]
    #: None: no ``--database``, the server's default.
    database_url: str | None
    port: int = field(default_factory=free_port)
    env: dict[str, str] = field(default_factory=dict)
    #: How live trials tick: "wall" (as participants get them) or "lockstep" (the test grants
    #: every tick with a ``step`` message: no test waits on the wall clock).
    clock: str = "wall"
    cwd: Path = REPO
    process: ForkedProcess | None = None
    #: Whether this server has come up once (a restart must keep the port).
    started: bool = False

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def start(self, timeout: float = 30.0) -> ServerProcess:
        """Start the server and wait for its health check. A port taken between ``free_port``
        and the bind (other test processes start servers too) is traded for another, unless
        this server ran before: a restart keeps its port."""
        for _ in range(3):
            try:
                return self._start(timeout)
            except PortTaken:
                if self.started:
                    raise
                self.port = free_port()
        return self._start(timeout)

    def _start(self, timeout: float) -> ServerProcess:
        argv = [
            "serve",
            *map(str, self.experiments),
            "--port",
            str(self.port),
            *(["--database", self.database_url] if self.database_url else []),
            "--clock",
            self.clock,
        ]
        env = {**os.environ, "REMOTEHRI_ADMIN_TOKEN": "test-admin-token-0123456789", **self.env}
        log = Path(tempfile.mkstemp(prefix="remotehri-test-server-", suffix=".log")[1])
        self.process = ForkedProcess(_Zygote.fork(argv, env, log, self.cwd), log)
        deadline = time.monotonic() + timeout
        with httpx.Client(timeout=1) as http:
            while time.monotonic() < deadline:
                if self.process.poll():
                    output = self.process.output()
                    if "address already in use" in output:
                        raise PortTaken(output)
                    raise RuntimeError(f"server exited:\n{output}")
                try:
                    if http.get(f"{self.url}/api/health").status_code == 200:
                        self.started = True
                        return self
                except httpx.HTTPError:
                    # Not listening yet: wait for the process to end or a moment to pass.
                    self.process.wait(0.05)
        self.stop()
        raise RuntimeError(f"server did not come up:\n{self.process.output()}")

    def kill(self) -> None:
        """SIGKILL: no shutdown handlers, no flushing."""
        if self.process and not self.process.poll():
            self.process.signal(signal.SIGKILL)
            assert self.process.wait(10), "the server survived SIGKILL"

    def stop(self) -> None:
        if self.process and not self.process.poll():
            self.process.signal(signal.SIGTERM)
            if not self.process.wait(10):
                self.kill()
        if self.process:
            self.process.log.unlink(missing_ok=True)


@contextmanager
def running_server(
    experiments: list[Path], database_url: str, **kw: Any
) -> Iterator[ServerProcess]:
    server = ServerProcess(experiments, database_url, **kw).start()
    try:
        yield server
    finally:
        server.stop()


ADMIN_HEADERS = {"Authorization": "Bearer test-admin-token-0123456789"}


class Participant:
    """A participant talking to the participant API like the browser client does."""

    def __init__(self, base_url: str, slug: str, url_params: dict[str, str] | None = None) -> None:
        self.http = httpx.Client(base_url=base_url, timeout=30)
        self.slug = slug
        self.url_params = url_params or {}
        self.session_id = ""
        self.token = ""

    def start(self, resume: bool = False) -> httpx.Response:
        body: dict[str, Any] = {"url_params": self.url_params}
        if resume and self.session_id:
            body["resume"] = {"session_id": self.session_id, "token": self.token}
        response = self.http.post(f"/api/experiments/{self.slug}/sessions", json=body)
        if response.status_code == 200:
            self.session_id = response.json()["session_id"]
            self.token = response.json()["token"]
        return response

    @property
    def headers(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.token}"}

    def state(self) -> dict[str, Any]:
        response = self.http.get(f"/api/sessions/{self.session_id}", headers=self.headers)
        response.raise_for_status()
        data: dict[str, Any] = response.json()
        return data

    def post(self, trial: dict[str, Any], response: Any, rt_ms: float = 500.0) -> httpx.Response:
        return self.http.post(
            f"/api/sessions/{self.session_id}/results",
            headers=self.headers,
            json={
                "trial_index": trial["trial_index"],
                "trial_id": trial["trial_id"],
                "response": response,
                "rt_ms": rt_ms,
            },
        )

    def answer_current(self) -> dict[str, Any]:
        """Answer the current trial plausibly; return the next state."""
        from server.simulate import plausible_response

        state = self.state()
        trial = state["trial"]
        assert trial is not None, state
        result = self.post(trial, plausible_response(trial, _rng()))
        assert result.status_code == 200, result.text
        data: dict[str, Any] = result.json()
        return data


def _rng() -> Any:
    import random

    return random.Random(0)


def exported_files(base_url: str, slug: str, fmt: str = "csv") -> dict[str, str]:
    """The admin export of ``slug`` in format ``fmt``: file name -> text."""
    reply = httpx.get(
        f"{base_url}/api/admin/experiments/{slug}/export",
        params={"format": fmt},
        headers=ADMIN_HEADERS,
        timeout=30,
    )
    assert reply.status_code == 200, reply.text
    archive = zipfile.ZipFile(io.BytesIO(reply.content))
    return {name: archive.read(name).decode("utf-8") for name in archive.namelist()}


def csv_rows(text: str) -> list[dict[str, str]]:
    """The rows of an exported CSV file (which starts with a byte-order mark)."""
    assert text.startswith("\ufeff")
    csv.field_size_limit(1 << 30)  # multi-MB response cells
    return list(csv.DictReader(io.StringIO(text.removeprefix("\ufeff"))))


def load_benchmark(name: str) -> ModuleType:
    """The script ``benchmarks/<name>.py`` as a module (registered in ``sys.modules``: its
    dataclasses look their module up while being built)."""
    spec = importlib.util.spec_from_file_location(name, REPO / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
