"""Bring a database to the current schema with Alembic (run at every server start)."""

from __future__ import annotations

from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy import text

from server.core.db import Database

MIGRATIONS = Path(__file__).resolve().parents[1] / "migrations"
# Any constant works: it only has to be the same for every server process of this platform.
_PG_MIGRATION_LOCK = 0x52484952


def alembic_config(database: Database) -> Config:
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.set_main_option("sqlalchemy.url", database.url.replace("%", "%%"))
    return config


def upgrade(database: Database) -> None:
    """Apply every pending migration; concurrent server starts on PostgreSQL take turns."""
    config = alembic_config(database)
    with database.engine.begin() as connection:
        if connection.dialect.name == "postgresql":
            connection.execute(
                text("SELECT pg_advisory_xact_lock(:key)"), {"key": _PG_MIGRATION_LOCK}
            )
        config.attributes["connection"] = connection
        command.upgrade(config, "head")
