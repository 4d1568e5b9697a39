"""Every live type's wire models (``stimuli/types/<type>/wire.py``) describe exactly what its
world sends: every scene and snapshot of the example trials validates (the checker's
``snapshot_validator`` runs the snapshot models on every snapshot of its contract run, in
``test_checker``), and so do the client's frozen fixtures; a missing, renamed or extra key
does not."""

from __future__ import annotations

import copy
import functools
import json
from collections.abc import Callable, Iterator
from typing import Any

import pytest
from pydantic import ValidationError

from stimuli.registry import REGISTRY
from stimuli.specs.limits import tick_rate
from stimuli.types.wire import WireModel
from stimuli.worlds.base import JSON, Command, offered_actions
from tests.support import REPO, remotehri_files

EXAMPLE_FILES = [
    REPO / "experiments" / "demo" / "Experiment.json",
    *sorted((REPO / "experiments").glob("ch*/Experiment.json")),
]
LIVE = [kind for kind, plugin in REGISTRY.items() if plugin.active]
WORLDS_JSON = REPO / "client" / "src" / "test" / "worlds.json"


def wire_validator(stimulus_type: str) -> Callable[[JSON], object] | None:
    """The checker's ``snapshot_validator`` of a type: its ``Snapshot`` model, over the JSON
    text the websocket sends (lists as arrays, so fixed-length ones are tuples); None for a
    type without a world."""
    plugin = REGISTRY[stimulus_type]
    model = plugin.snapshot_model
    if not plugin.active:
        return None
    assert model is not None, f"{stimulus_type!r} names no wire module"
    return lambda snapshot: model.model_validate_json(json.dumps(snapshot))


def _validate(model: type[WireModel] | None, data: JSON) -> WireModel:
    assert model is not None
    return model.model_validate_json(json.dumps(data))


def _trials(document: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield from document.get("preExperiment", [])
    for block in document.get("blocks", []):
        for key in ("preTrials", "trials", "postTrials"):
            yield from block.get(key, [])
    yield from document.get("postExperiment", [])


@functools.cache
def _trials_of() -> dict[str, list[dict[str, Any]]]:
    """Every distinct trial of each live type in the demo, the replicas and RemoteHRI's files."""
    found: dict[str, dict[str, dict[str, Any]]] = {kind: {} for kind in LIVE}
    for path in [*EXAMPLE_FILES, *remotehri_files()]:
        for trial in _trials(json.loads(path.read_text())):
            if trial["stimulusType"] in found:
                found[trial["stimulusType"]].setdefault(json.dumps(trial, sort_keys=True), trial)
    return {kind: list(trials.values()) for kind, trials in found.items()}


def test_every_live_type_names_its_wire_models() -> None:
    for kind in LIVE:
        plugin = REGISTRY[kind]
        assert plugin.wire is not None, kind
        assert plugin.scene_model is not None and plugin.snapshot_model is not None, kind
        assert issubclass(plugin.scene_model, WireModel), kind
        assert issubclass(plugin.snapshot_model, WireModel), kind
    assert all(REGISTRY[kind].scene_model is None for kind in REGISTRY if kind not in LIVE)


@pytest.mark.timeout(120)
@pytest.mark.parametrize("stimulus_type", LIVE)
def test_every_scene_and_snapshot_of_the_example_trials_validates(stimulus_type: str) -> None:
    plugin = REGISTRY[stimulus_type]
    factory = plugin.world
    assert factory is not None
    trials = _trials_of()[stimulus_type]
    assert trials, f"no example trial of {stimulus_type!r}"
    for trial in trials:
        spec = plugin.spec.model_validate(trial)
        world = factory(spec)
        dt = 1.0 / tick_rate(spec)
        _validate(plugin.snapshot_model, world.reset(seed=0))
        _validate(plugin.scene_model, world.scene())
        axes = len(world.control_axes)
        commands = [
            Command(velocity=tuple(1.0 for _ in range(axes))),
            *(Command(actions=(action,)) for action in offered_actions(world)),
            Command(velocity=tuple(-1.0 for _ in range(axes))),
        ]
        for command in commands * 3:
            world.step(command, dt)
            _validate(plugin.snapshot_model, world.snapshot())


@functools.cache
def _fixtures() -> dict[str, Any]:
    fixtures: dict[str, Any] = json.loads(WORLDS_JSON.read_text())
    return fixtures


@pytest.mark.parametrize("stimulus_type", sorted(_fixtures()))
def test_the_client_fixtures_validate(stimulus_type: str) -> None:
    plugin = REGISTRY[stimulus_type]
    fixture = _fixtures()[stimulus_type]
    _validate(plugin.scene_model, fixture["scene"])
    assert fixture["snapshots"]
    for snapshot in fixture["snapshots"]:
        _validate(plugin.snapshot_model, snapshot)


def _renamed(data: JSON, key: str) -> JSON:
    out = copy.deepcopy(data)
    out[f"{key}_renamed"] = out.pop(key)
    return out


@pytest.mark.parametrize("stimulus_type", sorted(_fixtures()))
def test_a_missing_renamed_or_mistyped_key_fails(stimulus_type: str) -> None:
    plugin = REGISTRY[stimulus_type]
    fixture = _fixtures()[stimulus_type]
    scene, snapshot = fixture["scene"], fixture["snapshots"][0]
    for model, data in ((plugin.scene_model, scene), (plugin.snapshot_model, snapshot)):
        for key in data:
            missing = {k: v for k, v in data.items() if k != key}
            if model is not None and model.model_fields[key].is_required():
                with pytest.raises(ValidationError, match="Field required"):
                    _validate(model, missing)
            with pytest.raises(ValidationError):
                _validate(model, _renamed(data, key))
        with pytest.raises(ValidationError, match="Extra inputs are not permitted"):
            _validate(model, {**data, "extra": 1})


def test_the_grid_worlds_require_what_their_type_sends() -> None:
    se2 = _fixtures()["grid-world-se2-modes"]
    plain = REGISTRY["grid-world"]
    modes = REGISTRY["grid-world-modes"]
    snapshot = se2["snapshots"][0]
    # The SE(2) extras are not in a plain grid's snapshot, and a modes grid needs its mode.
    with pytest.raises(ValidationError, match="mode"):
        _validate(plain.snapshot_model, snapshot)
    without_mode = {k: v for k, v in snapshot.items() if k not in ("mode", "rotations")}
    with pytest.raises(ValidationError, match="mode"):
        _validate(modes.snapshot_model, without_mode)
    # Nested keys too: a pose's cell is an int, a snapshot's moving obstacle a pair.
    bad = {**snapshot, "human": {"x": 0.5, "y": 0, "angle": 0.0}}
    with pytest.raises(ValidationError, match=r"human\.x"):
        _validate(REGISTRY["grid-world-se2-modes"].snapshot_model, bad)
    bad = {**snapshot, "moving_obstacles": [[3, 0, 1]]}
    with pytest.raises(ValidationError, match="moving_obstacles"):
        _validate(REGISTRY["grid-world-se2-modes"].snapshot_model, bad)


def test_a_non_finite_number_fails() -> None:
    fixture = _fixtures()["point-robot-modes"]
    snapshot = {**fixture["snapshots"][0], "time": float("nan")}
    with pytest.raises(ValidationError):
        REGISTRY["point-robot-modes"].snapshot_model.model_validate(snapshot)  # type: ignore[union-attr]
