"""Specs are data at the bottom of ``stimuli``: importing any spec module imports no world and
no shared-control algorithm (pyproject.toml's import-linter layers say the same statically)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
# The shared spec modules (stimuli.specs) and each type's own (stimuli.types.<type>.spec).
SPEC_MODULES = sorted(
    [
        f"stimuli.specs.{path.stem}"
        for path in (ROOT / "stimuli" / "specs").glob("*.py")
        if path.stem != "__init__"
    ]
    + [
        f"stimuli.types.{path.parent.name}.spec"
        for path in (ROOT / "stimuli" / "types").glob("*/spec.py")
    ]
)


@pytest.mark.parametrize("module", SPEC_MODULES)
def test_a_spec_module_imports_no_world_and_no_algorithm(module: str) -> None:
    code = (
        "import importlib, sys\n"
        f"importlib.import_module({module!r})\n"
        "above = sorted(m for m in sys.modules\n"
        "               if m.startswith(('stimuli.worlds', 'stimuli.shared_control')))\n"
        "assert not above, above\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, timeout=60, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr


def test_every_spec_module_is_checked() -> None:
    assert "stimuli.specs.shared_control" in SPEC_MODULES and len(SPEC_MODULES) > 10
    assert "stimuli.types.interface_calibration.spec" in SPEC_MODULES
