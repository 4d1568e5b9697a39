"""What the command line pays at start: ``serve`` imports and checks its files with the cyclic
garbage collector off and serves with it on (start-up frozen); the CLI module imports no
command's dependencies."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from tests.support import REPO, SHARED_EXPERIMENTS, sqlite_url

# ``remotehri serve`` in a fresh interpreter, with uvicorn replaced by a report of the
# collector's state when the files were checked and when the server would start serving.
_SERVE_AND_REPORT = """
import gc, json, os, sys
import server.cli as cli
import server.workers as workers

seen = {}
real_load = cli._load

def load(targets):
    seen["collecting while checking the files"] = gc.isenabled()
    seen["numpy loaded before the files"] = "numpy" in sys.modules
    seen["OpenBLAS threads"] = os.environ.get("OPENBLAS_NUM_THREADS")
    return real_load(targets)

def serve_one(app, settings, host, port, log_level):
    seen["collecting while serving"] = gc.isenabled()
    seen["frozen objects"] = gc.get_freeze_count()
    return 0

cli._load = load
workers.serve_one = serve_one
seen["exit code"] = cli.main(["serve", *sys.argv[1:]])
seen["collecting after main"] = gc.isenabled()
print(json.dumps(seen))
"""


def _serve(*argv: str, env: Mapping[str, str | None] | None = None) -> dict[str, Any]:
    """The report of ``remotehri serve argv`` (``env``: variables to set, or with None unset)."""
    changed = {**os.environ, **(env or {})}
    done = subprocess.run(
        [sys.executable, "-c", _SERVE_AND_REPORT, *argv],
        cwd=REPO,
        env={name: value for name, value in changed.items() if value is not None},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    report: dict[str, Any] = json.loads(done.stdout.splitlines()[-1])
    return report


def test_serve_checks_its_files_without_the_collector_and_serves_with_it(tmp_path: Path) -> None:
    experiment = SHARED_EXPERIMENTS / "Experiment_GW.json"
    report = _serve(str(experiment), "--database", sqlite_url(tmp_path), "--port", "0")
    assert report["exit code"] == 0
    assert report["collecting while checking the files"] is False
    assert report["collecting while serving"] is True
    assert report["frozen objects"] > 10_000
    assert report["collecting after main"] is True


def test_numpy_loads_with_one_blas_thread_unless_told_otherwise(tmp_path: Path) -> None:
    experiment = str(SHARED_EXPERIMENTS / "Experiment_GW.json")
    argv = (experiment, "--database", sqlite_url(tmp_path), "--port", "0")
    report = _serve(*argv, env={"OPENBLAS_NUM_THREADS": None})
    assert report["numpy loaded before the files"] is False
    assert report["OpenBLAS threads"] == "1"
    assert _serve(*argv, env={"OPENBLAS_NUM_THREADS": "2"})["OpenBLAS threads"] == "2"


def test_a_serve_that_refuses_its_files_gives_the_collector_back(tmp_path: Path) -> None:
    broken = tmp_path / "Experiment.json"
    broken.write_text(json.dumps({"blocks": [{"trials": [{"stimulusType": "no-such-type"}]}]}))
    report = _serve(str(broken), "--database", sqlite_url(tmp_path))
    assert report["exit code"] == 2
    assert report["collecting after main"] is True


def test_other_commands_run_with_the_collector() -> None:
    code = (
        "import gc, sys\n"
        "from server.cli import main\n"
        "from server import cli\n"
        "seen = []\n"
        "real = cli._validate\n"
        "cli._validate = lambda args: seen.append(gc.isenabled()) or real(args)\n"
        "assert main(['validate', '--quiet', sys.argv[1]]) == 0\n"
        "assert seen == [True] and gc.isenabled(), seen\n"
    )
    experiment = str(SHARED_EXPERIMENTS / "Experiment_GW.json")
    subprocess.run([sys.executable, "-c", code, experiment], cwd=REPO, check=True, timeout=60)


def test_the_cli_module_imports_no_commands_dependencies() -> None:
    # `remotehri --help` or `remotehri simulate --server ...` need neither the stimulus specs
    # nor the experiment file model; `serve` imports them after turning the collector off.
    code = (
        "import sys, server.cli\n"
        "loaded = [m for m in ('server.core.experiment_file', 'stimuli.registry', 'numpy',\n"
        "          'pydantic_settings', 'sqlalchemy', 'fastapi') if m in sys.modules]\n"
        "assert not loaded, loaded\n"
    )
    subprocess.run([sys.executable, "-c", code], cwd=REPO, check=True, timeout=60)
