"""A server start imports only what its experiments need: no world module, physics engine or
migration tool that none of their trials (and no pending migration) calls for."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from server.core.db import Database
from server.persistence.schema import upgrade
from tests.support import REPO, SHARED_EXPERIMENTS, passive_demo, sqlite_url

# What ``remotehri serve`` does before it listens, in a fresh interpreter: load and check the
# experiments (building and stepping every live trial's world), then create the app.
_START = """
import json, sys
from pathlib import Path
from server.app import create_app
from server.core.settings import Settings
from server.services.catalog import load_all
experiment, database_url = Path(sys.argv[1]), sys.argv[2]
loaded = list(load_all([experiment]))
create_app(Settings(database_url=database_url, experiments=[experiment]), loaded)
print(json.dumps(sorted(sys.modules)))
"""

# The modules each kind of world brings with it.
WORLDS = {
    "grid": {"stimuli.worlds.grid"},
    "pymunk": {"pymunk", "stimuli.worlds.diff_drive"},
    "mujoco": {"mujoco", "stimuli.worlds.arm_mjcf", "stimuli.worlds.arm_common"},
}
# Never needed to serve: MuJoCo's OpenGL backends (nothing here renders) and Alembic when the
# database is at the newest revision.
NEVER = {"glfw", "OpenGL", "mujoco.glfw", "mujoco.egl", "mujoco.osmesa", "alembic", "mako"}


def _modules_of_a_start(experiment: Path, database_url: str) -> set[str]:
    done = subprocess.run(
        [sys.executable, "-c", _START, str(experiment), database_url],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    return set(json.loads(done.stdout.splitlines()[-1]))


ARM6, POINT_ROBOT = "stimuli.specs.arm6", "stimuli.specs.point_robot"
TUNING = "stimuli.types.assistance_tuning.spec"
# The passive types' spec modules and the bases they share.
PASSIVE = {
    "stimuli.specs.passive",
    *(
        f"stimuli.types.{kind}.spec"
        for kind in (
            "text_display",
            "consent",
            "image",
            "audio",
            "video",
            "survey",
            "post_experiment_questionnaire",
        )
    ),
}


@pytest.mark.parametrize(
    ("experiment", "needed", "unused_specs"),
    [
        ("passive-demo", set(), {ARM6, POINT_ROBOT, TUNING}),
        ("Experiment_GW.json", {"grid"}, {ARM6, POINT_ROBOT, TUNING}),
        ("Experiment_ContDyn.json", {"pymunk"}, {ARM6, POINT_ROBOT, TUNING, *PASSIVE}),
        ("Experiment.json", {"grid", "pymunk", "mujoco"}, {POINT_ROBOT, TUNING, *PASSIVE}),
    ],
)
def test_a_start_imports_the_worlds_its_trials_need_and_nothing_heavier(
    tmp_path: Path, experiment: str, needed: set[str], unused_specs: set[str]
) -> None:
    path = (
        passive_demo(tmp_path) if experiment == "passive-demo" else SHARED_EXPERIMENTS / experiment
    )
    database_url = sqlite_url(tmp_path)
    database = Database(database_url)
    upgrade(database)  # an earlier start made the database; this one finds it at head
    database.dispose()

    modules = _modules_of_a_start(path, database_url)

    for kind, brought in WORLDS.items():
        # A world that a trial needs is built (and stepped) when the file is checked.
        assert modules & brought == (brought if kind in needed else set()), kind
    assert not modules & NEVER, sorted(modules & NEVER)
    # Nor the spec models (pydantic builds each one's validator) of types the file does not use.
    assert not modules & unused_specs, sorted(modules & unused_specs)
