"""The client's TypeScript types are generated from this document: it must be current."""

from __future__ import annotations

import json
import subprocess
import sys

from tests.support import REPO


def test_client_openapi_document_is_current() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "server.cli", "openapi"],
        capture_output=True,
        text=True,
        cwd=REPO,
        check=True,
    )
    committed = (REPO / "client" / "openapi.json").read_text()
    assert json.loads(run.stdout) == json.loads(committed), "run `make openapi` and commit"


def test_trial_specs_are_typed_as_a_union_of_every_stimulus_type() -> None:
    from stimuli.registry import REGISTRY

    document = json.loads((REPO / "client" / "openapi.json").read_text())
    spec = document["components"]["schemas"]["TrialView"]["properties"]["spec"]
    assert set(spec["discriminator"]["mapping"]) == set(REGISTRY)
    survey = document["components"]["schemas"]["SurveySpec"]
    assert "title" not in survey["required"] and "submitLabel" in survey["required"]


def test_every_live_type_publishes_its_scene_and_snapshot() -> None:
    from stimuli.registry import REGISTRY

    schemas = json.loads((REPO / "client" / "openapi.json").read_text())["components"]["schemas"]
    for kind, entry in REGISTRY.items():
        for model in (entry.scene_model, entry.snapshot_model):
            if entry.active:
                assert model is not None, kind
                assert schemas[model.__name__]["additionalProperties"] is False, kind
    grid = schemas["GridWorldSE2ModesSnapshot"]
    assert {"human", "mode", "rotations"} <= set(grid["required"])
