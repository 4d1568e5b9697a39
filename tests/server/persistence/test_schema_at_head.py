"""A database already at the newest revision is recognised without importing Alembic."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from alembic import command
from alembic.script import ScriptDirectory

from server.core.db import Database
from server.persistence.schema import (
    MIGRATIONS,
    alembic_config,
    at_head,
    current_revisions,
    head_revisions,
    upgrade,
)

ROOT = Path(__file__).resolve().parents[3]

# Upgrades the database of argv[1] and prints which of Alembic's modules that imported.
_UPGRADE_AND_REPORT = """
import json, sys
from server.core.db import Database
from server.persistence.schema import upgrade
database = Database(sys.argv[1])
upgrade(database)
database.dispose()
print(json.dumps(sorted(m for m in sys.modules if m == "alembic" or m.startswith("alembic."))))
"""


def _alembic_modules_of_an_upgrade(database_url: str) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", _UPGRADE_AND_REPORT, database_url],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    modules: list[str] = json.loads(done.stdout)
    return modules


def test_the_heads_read_from_the_scripts_are_alembics(database_url: str) -> None:
    scripts = ScriptDirectory.from_config(alembic_config(Database(database_url)))
    assert head_revisions() == frozenset(scripts.get_heads())
    assert head_revisions()


def test_a_start_on_a_database_at_head_imports_no_alembic(database_url: str) -> None:
    assert _alembic_modules_of_an_upgrade(database_url) != []  # a new database: Alembic runs
    assert _alembic_modules_of_an_upgrade(database_url) == []  # at head: nothing to import
    database = Database(database_url)
    with database.engine.connect() as connection:
        assert current_revisions(connection) == head_revisions()
    database.dispose()


def test_a_database_at_an_older_revision_is_still_migrated(database_url: str) -> None:
    database = Database(database_url)
    config = alembic_config(database)
    with database.engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, "0004")
    assert not at_head(database)
    upgrade(database)
    assert at_head(database)
    database.dispose()


def test_a_new_database_is_not_at_head(database_url: str) -> None:
    database = Database(database_url)
    assert not at_head(database)
    database.dispose()


def _script(folder: Path, name: str, revision: str, down: str) -> None:
    (folder / name).write_text(f'"""{name}"""\n\nrevision = {revision}\ndown_revision = {down}\n')


def test_heads_of_branches_merges_and_unreadable_scripts(tmp_path: Path) -> None:
    _script(tmp_path, "a.py", '"a"', "None")
    _script(tmp_path, "b.py", '"b"', '"a"')
    _script(tmp_path, "c.py", '"c"', '"a"')
    (tmp_path / "__init__.py").write_text("")
    assert head_revisions(tmp_path) == {"b", "c"}
    _script(tmp_path, "d.py", '"d"', '("b", "c")')
    assert head_revisions(tmp_path) == {"d"}
    # A revision computed at import time: only Alembic can tell, so no head is claimed.
    _script(tmp_path, "e.py", 'f"e{1}"', '"d"')
    assert head_revisions(tmp_path) == frozenset()
    assert (MIGRATIONS / "versions").is_dir()
