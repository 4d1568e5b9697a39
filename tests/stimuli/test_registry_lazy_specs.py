"""The registry names every spec model by import string: a process imports the spec modules
of the types it uses."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec

ROOT = Path(__file__).resolve().parents[2]


def test_importing_the_registry_imports_no_spec_module_but_the_base() -> None:
    code = (
        "import sys, stimuli.registry\n"
        "specs = sorted(m for m in sys.modules if m.startswith('stimuli.specs.'))\n"
        "assert specs == ['stimuli.specs.base'], specs\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, timeout=60)


def test_using_one_type_imports_its_spec_module_only() -> None:
    code = (
        "import sys\n"
        "from stimuli.registry import REGISTRY\n"
        "assert REGISTRY['grid-world'].spec.__name__ == 'GridWorldSpec'\n"
        "for module in ('stimuli.specs.passive', 'stimuli.types.survey.spec',\n"
        "               'stimuli.specs.point_robot', 'stimuli.specs.arm6',\n"
        "               'stimuli.types.assistance_tuning.spec'):\n"
        "    assert module not in sys.modules, module\n"
        "assert 'stimuli.specs.active' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, timeout=60)


def test_every_entry_names_the_spec_model_of_its_type() -> None:
    for kind, entry in REGISTRY.items():
        module = entry.spec_model.partition(":")[0]
        own = f"stimuli.types.{kind.replace('-', '_')}.spec"
        assert module.startswith("stimuli.specs.") or module == own, kind
        assert issubclass(entry.spec, TrialSpec), kind
        assert entry.spec.model_fields["stimulusType"].default == kind, kind
