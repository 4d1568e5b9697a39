"""Bring a database to the current schema with Alembic (run at every server start).

Almost every start finds the database already at the newest revision, and importing Alembic
(with Mako and its DDL modules) costs a few hundred milliseconds of every start; so the
revision is checked first without Alembic: one query of ``alembic_version`` against the
revisions named in ``migrations/versions``. Anything else (a new database, an older or unknown
revision, a file this check cannot read) goes through Alembic as before.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import TYPE_CHECKING

from sqlalchemy import Connection, inspect, text

from server.core.db import Database

if TYPE_CHECKING:
    from alembic.config import Config

MIGRATIONS = Path(__file__).resolve().parents[1] / "migrations"
# Any constant works: it only has to be the same for every server process of this platform.
_PG_MIGRATION_LOCK = 0x52484952
#: Alembic's default version table (``server/migrations/env.py`` keeps the default).
VERSION_TABLE = "alembic_version"
# ``revision = "0006"`` / ``down_revision: str | None = "0005"`` at the start of a line.
_ASSIGNMENT = re.compile(r"^(revision|down_revision)\s*(?::[^=\n]*)?=\s*(.+?)\s*$", re.MULTILINE)


def alembic_config(database: Database) -> Config:
    """Alembic's configuration for ``database`` and this platform's migrations."""
    from alembic.config import Config

    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.set_main_option("sqlalchemy.url", database.url.replace("%", "%%"))
    return config


def head_revisions(versions: Path = MIGRATIONS / "versions") -> frozenset[str]:
    """The revisions of the migration scripts in ``versions`` that no other script revises.

    Read from each script's ``revision`` and ``down_revision`` assignments, without importing
    Alembic or the scripts; empty when a script does not name both as literals (then only
    Alembic can tell, and ``upgrade`` asks it).
    """
    revisions: set[str] = set()
    revised: set[str] = set()
    for script in sorted(versions.glob("*.py")):
        if script.name == "__init__.py":
            continue
        found = {m[1]: m[2] for m in _ASSIGNMENT.finditer(script.read_text("utf-8"))}
        try:
            revision = ast.literal_eval(found["revision"])
            down = ast.literal_eval(found["down_revision"])
        except (KeyError, ValueError, SyntaxError):
            return frozenset()
        downs = down if isinstance(down, tuple | list) else (down,)
        if not isinstance(revision, str) or not all(d is None or isinstance(d, str) for d in downs):
            return frozenset()
        revisions.add(revision)
        revised.update(d for d in downs if d is not None)
    return frozenset(revisions - revised)


def current_revisions(connection: Connection) -> frozenset[str]:
    """The revisions ``connection``'s database is stamped with (empty for a new database)."""
    if not inspect(connection).has_table(VERSION_TABLE):
        return frozenset()
    rows = connection.execute(text(f"SELECT version_num FROM {VERSION_TABLE}"))
    return frozenset(str(row[0]) for row in rows)


def at_head(database: Database) -> bool:
    """Whether ``database`` is stamped with exactly the newest revision of the scripts."""
    heads = head_revisions()
    if not heads:
        return False
    # A read (DEFERRED on SQLite): other processes may be writing to a database in use.
    engine = database.engine.execution_options(sqlite_begin="DEFERRED")
    with engine.connect() as connection:
        return current_revisions(connection) == heads


def upgrade(database: Database) -> None:
    """Apply every pending migration; concurrent server starts on PostgreSQL take turns."""
    if at_head(database):
        return
    from alembic import command

    config = alembic_config(database)
    with database.engine.begin() as connection:
        if connection.dialect.name == "postgresql":
            connection.execute(
                text("SELECT pg_advisory_xact_lock(:key)"), {"key": _PG_MIGRATION_LOCK}
            )
        config.attributes["connection"] = connection
        command.upgrade(config, "head")
