"""The Alembic migrations build exactly the schema of the models, on SQLite and PostgreSQL."""

from __future__ import annotations

from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from sqlalchemy import inspect

from server.core.db import Database
from server.persistence.models import Base
from server.persistence.schema import upgrade


def test_migrations_match_the_models_and_rerun_safely(database_url: str) -> None:
    database = Database(database_url)
    upgrade(database)
    upgrade(database)  # a second start finds nothing to do
    with database.engine.connect() as connection:
        diff = compare_metadata(MigrationContext.configure(connection), Base.metadata)
        assert diff == []
        tables = set(inspect(connection).get_table_names())
    assert {
        "experiment_versions",
        "participant_sessions",
        "trial_results",
        "session_events",
        "alembic_version",
    } <= tables
    database.dispose()
