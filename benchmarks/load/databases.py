"""Empty, migrated databases for the benchmark's lanes: a SQLite file or a PostgreSQL database
per lane, each a copy of a template migrated once per run (the migrations take seconds, which
would be paid again by every lane's server start)."""

from __future__ import annotations

import functools
import secrets
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from types import TracebackType

REPO = Path(__file__).resolve().parents[2]
BACKENDS = ("sqlite", "postgresql")


class BackendUnavailable(Exception):
    """The backend cannot be used here (e.g. PostgreSQL could not be started)."""


@functools.cache
def postgres_admin_url() -> str:
    """The URL of the loopback PostgreSQL of ``scripts/postgres.sh start`` (started if needed)."""
    done = subprocess.run(
        [str(REPO / "scripts" / "postgres.sh"), "start"],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0 or not done.stdout.strip():
        raise BackendUnavailable(f"scripts/postgres.sh start failed: {done.stderr.strip()[-500:]}")
    return done.stdout.strip().splitlines()[-1]


def _migrate(url: str) -> None:
    from server.core.db import Database
    from server.persistence.schema import upgrade

    database = Database(url)
    try:
        upgrade(database)
    finally:
        database.dispose()


def _postgres(sql: str) -> None:
    import psycopg

    try:
        with psycopg.connect(postgres_admin_url(), autocommit=True) as conn:
            conn.execute(sql.encode())  # names made here, quoted
    except psycopg.OperationalError as error:
        raise BackendUnavailable(f"PostgreSQL: {error}") from None


def _postgres_url(name: str) -> str:
    return postgres_admin_url().rsplit("/", 1)[0] + f"/{name}"


class Databases(AbstractContextManager["Databases"]):
    """Fresh databases for one run; the templates are removed when the run ends."""

    def __init__(self) -> None:
        self._folder = Path(tempfile.mkdtemp(prefix="remotehri-bench-db-"))
        self._sqlite: Path | None = None
        self._postgres: str | None = None

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        shutil.rmtree(self._folder, ignore_errors=True)
        if self._postgres is not None:
            _postgres(f'DROP DATABASE IF EXISTS "{self._postgres}" WITH (FORCE)')

    def _sqlite_template(self) -> Path:
        if self._sqlite is None:
            path = self._folder / "template.sqlite3"
            _migrate(f"sqlite:///{path}")
            self._sqlite = path
        return self._sqlite

    def _postgres_template(self) -> str:
        if self._postgres is None:
            name = f"bench_template_{secrets.token_hex(4)}"
            _postgres(f'CREATE DATABASE "{name}"')
            self._postgres = name
            _migrate(_postgres_url(name))
        return self._postgres

    @contextmanager
    def fresh(self, backend: str) -> Iterator[str]:
        """The URL of an empty, migrated database of ``backend``, removed afterwards."""
        if backend == "sqlite":
            with tempfile.TemporaryDirectory(dir=self._folder) as folder:
                path = Path(folder) / "bench.sqlite3"
                shutil.copy(self._sqlite_template(), path)
                yield f"sqlite:///{path}"
            return
        if backend != "postgresql":
            raise BackendUnavailable(f"unknown backend {backend!r}: one of {BACKENDS}")
        name = f"bench_{secrets.token_hex(6)}"
        _postgres(f'CREATE DATABASE "{name}" TEMPLATE "{self._postgres_template()}"')
        try:
            yield _postgres_url(name)
        finally:
            _postgres(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
