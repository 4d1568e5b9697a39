"""RemoteHRI's Node server (``../shared/peers/remotehri-server``) as the benchmark's peer:
installed once into a cache, run from a fresh folder per lane, its data files verified."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from load.processes import Running, free_port, running
from load.verification import Verification

REPO = Path(__file__).resolve().parents[2]
PEER = REPO.parent / "shared" / "peers" / "remotehri-server"
CACHE = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "remotehri-bench"
#: What server.js needs beside its node_modules (its static client is not part of the peer).
PEER_FILES = ("server.js", "package.json", "nodus-ponens", "static")


class PeerUnavailable(Exception):
    """The peer cannot be run here (its folder is missing or npm install failed)."""


def installed_modules() -> Path:
    """The peer's node_modules, installed once per package.json (keyed by its hash)."""
    package = PEER / "package.json"
    if not package.is_file():
        raise PeerUnavailable(f"RemoteHRI's server is not at {PEER}")
    key = hashlib.sha256(package.read_bytes()).hexdigest()[:16]
    home = CACHE / f"peer-{key}"
    modules = home / "node_modules"
    if (home / ".installed").is_file():
        return modules
    home.mkdir(parents=True, exist_ok=True)
    shutil.copy(package, home / "package.json")
    done = subprocess.run(
        ["npm", "install", "--no-audit", "--no-fund", "--loglevel=error"],
        cwd=home,
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise PeerUnavailable(f"npm install for RemoteHRI's server failed: {done.stderr[-2000:]}")
    (home / ".installed").touch()
    return modules


@dataclass
class PeerRun:
    """One running copy of the peer and the folder it writes its data files to."""

    server: Running
    folder: Path

    @property
    def data(self) -> Path:
        return self.folder / "data"


def prepare_folder(folder: Path, modules: Path, experiment: Path) -> None:
    """Fill ``folder`` (existing, empty) with RemoteHRI's server, its installed ``modules``,
    ``experiment`` as its Experiment.json and empty data folders."""
    for item in PEER_FILES:
        source = PEER / item
        if source.is_dir():
            shutil.copytree(source, folder / item)
        elif source.is_file():
            shutil.copy(source, folder / item)
    (folder / "node_modules").symlink_to(modules, target_is_directory=True)
    shutil.copy(experiment, folder / "Experiment.json")
    (folder / "data" / "incomplete").mkdir(parents=True)


@contextmanager
def running_peer(experiment: Path) -> Iterator[PeerRun]:
    """RemoteHRI's server on a free port, serving ``experiment``, with empty data folders."""
    modules = installed_modules()
    with tempfile.TemporaryDirectory(prefix="remotehri-bench-peer-") as name:
        folder = Path(name)
        prepare_folder(folder, modules, experiment)
        port = free_port()
        with running(
            ["node", "server.js"],
            f"http://127.0.0.1:{port}",
            "/getExperimentName",
            cwd=folder,
            env={"PORT": str(port)},
        ) as server:
            yield PeerRun(server, folder)


def _stimulus_problems(
    name: str, stimuli: list[dict[str, Any]], trials: int, batches: int
) -> list[str]:
    problems = []
    if len(stimuli) != trials:
        problems.append(f"{name}: {len(stimuli)} stimuli, the experiment has {trials}")
    for i, stimulus in enumerate(stimuli):
        if "Answer" not in stimulus or stimulus.get("TrialNumber") != i + 1:
            problems.append(f"{name}: Stimuli[{i}] has no answer")
        elif stimulus.get("stimulusType") == "continuous-world" and batches:
            # RemoteHRI keeps the batches as the answer's keypresses, one list per batch.
            kept = stimulus["Answer"].get("keypresses")
            if not isinstance(kept, list) or len(kept) != batches:
                problems.append(f"{name}: Stimuli[{i}] holds {kept!r:.60} for {batches} batches")
    return problems


def verify_peer(run: PeerRun, ended: int, trials: int, batches: int) -> Verification:
    """RemoteHRI writes data/data-<experiment>-P<n>-<date>.json when a participant ends: one file
    per participant whose /endExperiment was answered, each with an answer for every trial
    (``trials``) and the ``batches`` key-press batches of each continuous-world trial."""
    check = Verification("data files")
    files = sorted(run.data.glob("data-*.json"))
    participants = set()
    for path in files:
        document = json.loads(path.read_text())
        participants.add(document.get("ParticipantID"))
        stimuli = list(document.get("Stimuli") or [])
        check.problems += _stimulus_problems(path.name, stimuli, trials, batches)
        check.sessions += 1
        check.answers += sum("Answer" in s for s in document.get("Stimuli") or [])
    if len(files) != ended:
        check.problems.append(f"{len(files)} data files for {ended} participants who ended")
    if len(participants) != len(files):
        check.problems.append(f"{len(files)} data files name {len(participants)} participants")
    return check
