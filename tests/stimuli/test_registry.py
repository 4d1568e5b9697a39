"""The registry names every world by import string and imports it on first use."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from stimuli.registry import REGISTRY

ROOT = Path(__file__).resolve().parents[2]


def test_importing_the_registry_or_the_server_imports_no_world() -> None:
    # A process that serves no arm never pays for MuJoCo, and none pays for it at start-up.
    code = (
        "import sys, server.app, stimuli.registry\n"
        "heavy = ('mujoco', 'pymunk', 'stimuli.worlds.arm', 'stimuli.worlds.arm_mjcf',\n"
        "         'stimuli.worlds.diff_drive', 'stimuli.worlds.grid')\n"
        "assert not [m for m in heavy if m in sys.modules], sys.modules.keys() & set(heavy)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_every_active_type_resolves_to_a_world_of_its_spec() -> None:
    for name, entry in REGISTRY.items():
        assert (entry.world is not None) == entry.active, name
        if entry.world_factory is not None:
            module, _, attribute = entry.world_factory.partition(":")
            assert module.startswith("stimuli.worlds.") and attribute.endswith(".from_spec"), name
