"""Hostile world parameters: seeded mutations of the live trials of RemoteHRI's real files.

An attacker who can upload an Experiment.json controls every number a world reads: sizes,
speeds, accelerations, positions, extents, rates, counts. Each mutation below either fails
validation with the JSON path of a problem inside the trial, or validates, and then its world
(built as the live loop builds it) runs ticks of bounded cost with finite snapshots: no tick
that stalls the one event loop every participant shares, no overflow on every tick, no NaN.
"""

from __future__ import annotations

import copy
import json
import math
import random
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from stimuli.registry import REGISTRY
from stimuli.specs.limits import tick_rate
from stimuli.worlds.base import Command
from tests.support import REPO, remotehri_files

MUTATIONS = 240
SI_WORLDS = {"point-robot-modes", "robot-arm-6dof"}
TICKS = 6
#: Generous: a tick runs every 16 ms; the failures this guards against took 20 s and more.
TICK_BOUND_S = 0.5
#: Validation builds and steps the world once (``stimuli.smoke``): bounded the same way.
VALIDATION_BOUND_S = 2.0
#: Keys the worlds read that the specs leave undeclared, added to a trial that lacks them.
EXTRA_KEYS: dict[str, tuple[str, ...]] = {
    "continuous-world": ("fps", "timeLimit", "goalAngleTolerance", "humanAgent.lv"),
    "continuous-world-dynamic": ("timeLimit", "humanAgent.lv", "obstacles.0.velocityX"),
    "grid-world": ("fps", "timeLimit", "humanAgent.angle"),
    "grid-world-modes": ("fps", "timeLimit"),
    "grid-world-se2-modes": ("fps", "timeLimit"),
    "robot-arm": ("fps", "timeLimit", "winAngleThreshold", "links.0.length"),
}
HOSTILE: tuple[float, ...] = (
    0,
    -1,
    1e-300,
    -1e-9,
    1e-9,
    0.5,
    7,
    1e5,
    1e9,
    -1e9,
    1e18,
    1e308,
    -1e308,
    10**30,
    float("nan"),
    float("inf"),
    -float("inf"),
    # at or near the bounds (stimuli.specs.limits): the costliest worlds that still validate
    100,
    1000,
    7500,
    1e4,
    99999,
)
SCALES: tuple[float, ...] = (1e-3, 0.1, 2, 10, 40, 100, 1e3, 1e6, -10)

Loc = tuple[str | int, ...]


def live_trials(files: list[Path] | None = None) -> list[tuple[str, dict[str, Any]]]:
    """One live trial of each shape in ``files`` (RemoteHRI's by default): type, keys,
    agents, obstacles."""
    seen: set[tuple[Any, ...]] = set()
    out: list[tuple[str, dict[str, Any]]] = []
    for path in remotehri_files() if files is None else files:
        document = json.loads(path.read_text(encoding="utf-8-sig"))
        for block in document.get("blocks", []):
            for trial in block.get("trials", []):
                entry = REGISTRY.get(str(trial.get("stimulusType")))
                if entry is None or entry.world is None:
                    continue
                shape = (
                    trial["stimulusType"],
                    tuple(sorted(trial)),
                    "autonomousAgent" in trial,
                    bool(trial.get("obstacles")),
                )
                if shape not in seen:
                    seen.add(shape)
                    out.append((path.name, trial))
    return out


def numeric_leaves(value: Any, at: Loc = ()) -> Iterator[Loc]:
    """Paths of the numbers (and numeric strings, as RemoteHRI's older files write them)."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from numeric_leaves(item, (*at, key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            yield from numeric_leaves(item, (*at, i))
    elif (isinstance(value, int | float) and not isinstance(value, bool)) or (
        isinstance(value, str) and value.lstrip("-").isdigit()
    ):
        yield at


def put(trial: dict[str, Any], at: Loc, value: Any) -> None:
    target: Any = trial
    for part in at[:-1]:
        target = target[part]
    target[at[-1]] = value


def extra_paths(trial: dict[str, Any]) -> list[Loc]:
    """The undeclared keys of ``EXTRA_KEYS`` that can be set in this trial."""
    out: list[Loc] = []
    for dotted in EXTRA_KEYS.get(trial["stimulusType"], ()):
        parts: Loc = tuple(int(p) if p.isdigit() else p for p in dotted.split("."))
        target: Any = trial
        for part in parts[:-1]:
            ok = (isinstance(part, int) and isinstance(target, list) and part < len(target)) or (
                isinstance(part, str) and isinstance(target, dict) and part in target
            )
            if not ok:
                break
            target = target[part]
        else:
            out.append(parts)
    return out


def mutate(rng: random.Random, trial: dict[str, Any]) -> tuple[dict[str, Any], list[str]]:
    """A copy of ``trial`` with one to three numbers made hostile; what changed."""
    mutated = copy.deepcopy(trial)
    paths = list(numeric_leaves(mutated)) + extra_paths(mutated)
    paths = [p for p in paths if p[-1] != "stimulusType"]
    changes = []
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        at = rng.choice(paths)
        if rng.random() < 0.5:
            value: Any = rng.choice(HOSTILE)
        else:  # the file's value scaled, often to the edge of what the bounds allow
            leaf: Any = mutated
            for part in at:
                leaf = leaf.get(part, 1) if isinstance(leaf, dict) else leaf[part]
            base = float(leaf) if isinstance(leaf, int | float | str) and leaf != "" else 1.0
            value = (base or 1.0) * rng.choice(SCALES)
            if isinstance(leaf, int) and not isinstance(leaf, bool) and abs(value) < 1e18:
                value = int(value)
        put(mutated, at, value)
        changes.append(f"{'.'.join(map(str, at))}={value!r}")
    return mutated, changes


def commands(axes: int, actions: tuple[str, ...]) -> list[Command]:
    full, back = Command(velocity=(1.0,) * axes), Command(velocity=(-1.0,) * axes)
    moves = [Command(actions=(a,)) for a in actions if a != "pause"][:4]
    return [Command(), full, *moves, back, full]


def finite_json(value: Any) -> bool:
    try:
        json.dumps(value, allow_nan=False)
    except ValueError:
        return False
    return True


def test_every_hostile_world_is_refused_with_a_path_or_runs_bounded_and_finite() -> None:
    trials = live_trials()
    assert {t["stimulusType"] for _, t in trials} >= {
        "grid-world",
        "continuous-world",
        "continuous-world-dynamic",
        "robot-arm",
    }
    run_mutations(trials, MUTATIONS, random.Random(20260411))


def test_the_si_worlds_of_this_platforms_files_hold_too() -> None:
    """The same for the point robot and the 6-DoF arm (SI units), which RemoteHRI lacks."""
    files = [
        REPO / "experiments" / name / "Experiment.json" for name in ("demo", "ch5-disambiguation")
    ]
    trials = [(s, t) for s, t in live_trials(files) if t["stimulusType"] in SI_WORLDS]
    assert {t["stimulusType"] for _, t in trials} == SI_WORLDS
    run_mutations(trials, MUTATIONS // 2, random.Random(20260412))


def run_mutations(trials: list[tuple[str, dict[str, Any]]], count: int, rng: random.Random) -> None:
    """Mutate ``count`` times round the ``trials``; check each outcome (the module docstring)."""
    refused = ran = 0
    slowest = 0.0
    for n in range(count):
        source, trial = trials[n % len(trials)]
        raw, changes = mutate(rng, trial)
        where = f"{source} {trial['stimulusType']} {changes}"
        document = {"blocks": [{"trials": [raw]}]}
        started = time.perf_counter()
        try:
            experiment = parse_experiment(document, "mutant")
        except ExperimentFileError as error:
            refused += 1
            assert error.problems, where
            for path, message in error.problems:
                assert path.startswith("blocks[0].trials[0]"), (where, path, message)
                assert message, where
            continue
        finally:
            assert time.perf_counter() - started < VALIDATION_BOUND_S, where
        ran += 1
        spec = experiment.trials["blocks[0].trials[0]"].spec
        factory = REGISTRY[spec.stimulusType].world
        assert factory is not None
        world = factory(spec)
        assert finite_json(world.reset(seed=n)), where
        assert finite_json(world.scene()), where
        dt = 1.0 / tick_rate(spec)
        for tick, command in enumerate(commands(len(world.control_axes), world.actions)):
            if tick >= TICKS:
                break
            started = time.perf_counter()
            world.step(command, dt)
            snapshot = world.snapshot()
            cost = time.perf_counter() - started
            slowest = max(slowest, cost)
            assert cost < TICK_BOUND_S, (where, tick, cost)
            assert finite_json(snapshot), (where, tick)
        assert finite_json(world.summary()), where
    # Both outcomes are exercised: the bounds refuse much, and much within them still runs.
    assert refused > count // 5 and ran > count // 5, (refused, ran)
    assert math.isfinite(slowest)


@pytest.mark.parametrize(
    ("stimulus", "key", "value"),
    [
        ("continuous-world", "humanAgent.velocity", 1e9),
        ("continuous-world", "humanAgent.width", 1e-9),
        ("continuous-world", "obstacles[0].width", 1e-9),
        ("continuous-world", "worldWidth", 1e18),
        ("continuous-world-dynamic", "humanAgent.maxLinearVelocity", 1e9),
        ("robot-arm", "robotA", 0),
        ("robot-arm", "linkWidth", 1e308),
        ("grid-world", "tickTime", 1e-9),
        ("grid-world", "fps", 1e-9),
    ],
)
def test_the_attacks_that_stalled_or_broke_the_server_are_refused_at_their_path(
    stimulus: str, key: str, value: float
) -> None:
    source, trial = next((s, t) for s, t in live_trials() if t["stimulusType"] == stimulus)
    raw = copy.deepcopy(trial)
    parts = key.replace("[", ".").replace("]", "").split(".")
    put(raw, tuple(int(p) if p.isdigit() else p for p in parts), value)
    with pytest.raises(ExperimentFileError) as refused:
        parse_experiment({"blocks": [{"trials": [raw]}]}, source)
    paths = [path for path, _ in refused.value.problems]
    assert f"blocks[0].trials[0].{key}" in paths, refused.value.problems
