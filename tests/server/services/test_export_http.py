"""The HTTP export is produced while it is sent, at the client's pace: a client that stops
reading holds the export where it is (its database transaction open, a few chunks ahead), and
one that goes away mid-download ends it, giving its database connection back; the server
answers other requests all along."""

from __future__ import annotations

import io
import socket
import sqlite3
import time
import zipfile
from collections.abc import Iterator
from contextlib import closing, contextmanager
from pathlib import Path

import httpx
import psycopg
from sqlalchemy.engine import make_url

from tests.server.services.export_study import SLUG, build_study
from tests.support import ADMIN_HEADERS, ServerProcess, running_server


class ExportReads:
    """Whether some connection of the server reads the database inside a transaction."""

    def __init__(self, database_url: str) -> None:
        self.url = make_url(database_url)

    def __call__(self) -> bool:
        if self.url.get_backend_name() == "sqlite":
            return self._sqlite_reader()
        query = (
            "SELECT count(*) FROM pg_stat_activity WHERE datname = current_database()"
            " AND pid <> pg_backend_pid() AND state IN ('active', 'idle in transaction')"
        )
        dsn = self.url.set(drivername="postgresql").render_as_string(hide_password=False)
        with psycopg.connect(dsn, autocommit=True) as conn:
            row = conn.execute(query).fetchone()
        return row is not None and row[0] > 0

    def _sqlite_reader(self) -> bool:
        # A write after a reader's snapshot cannot be checkpointed until that reader ends: a
        # TRUNCATE checkpoint then reports busy (without waiting: timeout 0).
        assert self.url.database
        with closing(sqlite3.connect(self.url.database, timeout=0, isolation_level=None)) as db:
            (version,) = db.execute("PRAGMA user_version").fetchone()
            db.execute(f"PRAGMA user_version = {version + 1}")
            busy, _log, _done = db.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchone()
        return bool(busy)


@contextmanager
def stalled_download(server: ServerProcess, fmt: str) -> Iterator[bytes]:
    """An export request whose client reads its first bytes, then nothing; closed on exit."""
    sock = socket.socket()
    # A small receive window: the server's socket buffers fill after some kilobytes.
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.settimeout(30)
    try:
        sock.connect(("127.0.0.1", server.port))
        token = ADMIN_HEADERS["Authorization"]
        sock.sendall(
            f"GET /api/admin/experiments/{SLUG}/export?format=csv HTTP/1.1\r\n"
            f"Host: 127.0.0.1\r\nAuthorization: {token}\r\n\r\n".encode()
        )
        first = b""
        while b"\r\n\r\n" not in first or len(first) < 2048:
            first += sock.recv(4096)
        yield first
    finally:
        sock.close()


def _until(condition: ExportReads, want: bool, server: ServerProcess, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    with httpx.Client(base_url=server.url, timeout=5) as http:
        while condition() != want:
            assert time.monotonic() < deadline, f"export reading is not {want} in {timeout} s"
            # The server answers while an export runs; each round trip paces the poll.
            assert http.get("/api/health").status_code == 200


def test_a_download_is_produced_at_the_clients_pace_and_ends_with_it(
    tmp_path: Path, database_url: str
) -> None:
    # About 10 MB of CSV, 6 MB zipped: far more than the socket buffers and the few chunks
    # the server produces ahead.
    study = build_study(tmp_path / "experiment", database_url, sessions=2, ticks=1000, padding=5000)
    reading = ExportReads(database_url)
    with running_server([study.experiment], database_url) as server:
        assert not reading()
        with stalled_download(server, "csv") as first:
            assert first.startswith(b"HTTP/1.1 200"), first[:200]
            # The exporter before streaming read everything before its first byte was sent.
            assert reading(), "the export is not held back by the client"
            assert httpx.get(f"{server.url}/api/health").status_code == 200
        _until(reading, False, server, timeout=15)
        # Stopped, not broken: the next download is whole.
        reply = httpx.get(
            f"{server.url}/api/admin/experiments/{SLUG}/export",
            params={"format": "csv"},
            headers=ADMIN_HEADERS,
            timeout=60,
        )
        assert reply.status_code == 200
        archive = zipfile.ZipFile(io.BytesIO(reply.content))
        assert archive.testzip() is None
        assert archive.read("steps.csv").count(b"\r\n") > 2000
