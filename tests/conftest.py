"""Shared fixtures: each test gets a fresh database on SQLite and, in the scale-out lane, PostgreSQL."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.support import POSTGRES_ADMIN_URL, new_postgres_database, sqlite_url

BACKENDS = ["sqlite", pytest.param("postgresql", marks=pytest.mark.postgres)]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if POSTGRES_ADMIN_URL:
        return
    if os.environ.get("REMOTEHRI_REQUIRE_POSTGRES"):
        raise pytest.UsageError(
            "REMOTEHRI_REQUIRE_POSTGRES is set but REMOTEHRI_TEST_POSTGRES_URL is not"
        )
    skip = pytest.mark.skip(
        reason="REMOTEHRI_TEST_POSTGRES_URL is not set (make test starts PostgreSQL)"
    )
    for item in items:
        if "postgres" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def make_database_url(tmp_path: Path) -> Callable[[str], str]:
    """A factory of fresh, empty databases: ``make_database_url("sqlite" | "postgresql")``."""
    counter = iter(range(1000))

    def make(backend: str) -> str:
        if backend == "sqlite":
            return sqlite_url(tmp_path, f"db{next(counter)}")
        return new_postgres_database()

    return make


@pytest.fixture(params=BACKENDS)
def database_url(request: pytest.FixtureRequest, make_database_url: Callable[[str], str]) -> str:
    """A fresh database on each backend."""
    return make_database_url(request.param)
