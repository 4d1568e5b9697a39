"""A live trial's smoke run when its file is validated: build the world the live loop would
build, reset it, step it a few ticks at the loop's rate under a still, a full and a full
reverse command, restore it from its own snapshot (what a reconnect does) and step again,
checking that every snapshot, scene and summary is finite JSON.

Anything that raises, or a NaN or infinity anywhere, is a problem at the trial's JSON path,
so a world that cannot run is refused when the file loads, never when a participant reaches
it. It costs about a millisecond a trial (MuJoCo models are compiled once per process,
``stimuli.worlds.arm_mjcf.compiled``). The shared-control pipeline is not built here (turn
taking solves an MDP, tens of ms a trial); the live loop ends a trial whose pipeline fails.
Its parts are (``stimuli.shared_control.factory.shared_control_problems``): the spec names
them and their parameters, but only the schemes know which values they take.
"""

from __future__ import annotations

import json
import math
from typing import Any

from stimuli.interfaces.keyboard import KeyMap
from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec
from stimuli.specs.input_device import InputPart
from stimuli.specs.limits import tick_rate
from stimuli.worlds.base import Command, World, offered_actions

#: The seed of the smoke run's reset (any seed would do: the world is checked, not the draw).
SMOKE_SEED = 0
#: Ticks under each smoke command.
SMOKE_TICKS = 1

Problem = tuple[str, str]


def nonfinite_path(value: Any, path: str = "") -> str | None:
    """The JSON path (from ``path``) of the first NaN or infinity in ``value``, or None."""
    if isinstance(value, float):
        return None if math.isfinite(value) else path or "$"
    if isinstance(value, dict):
        for key, item in value.items():
            found = nonfinite_path(item, f"{path}.{key}" if path else str(key))
            if found is not None:
                return found
    elif isinstance(value, list | tuple):
        for i, item in enumerate(value):
            found = nonfinite_path(item, f"{path}[{i}]")
            if found is not None:
                return found
    return None


def check_finite(value: Any, what: str) -> None:
    """Raise ``ValueError`` naming the first non-finite number of ``value`` (JSON of a world)."""
    try:
        json.dumps(value, allow_nan=False)
    except ValueError:
        raise ValueError(f"{what} holds a NaN or infinity at {nonfinite_path(value)}") from None


def smoke_trial(spec: TrialSpec, path: str) -> list[Problem]:
    """Problems of running ``spec``'s world (none for a trial that is not live), at ``path``."""
    shared = getattr(spec, "sharedControl", None)
    if shared is not None:
        # Imported here: only a trial with shared control pays for the schemes' modules.
        from stimuli.shared_control.factory import shared_control_problems

        refused = shared_control_problems(shared)
        if refused:
            prefix = f"{path}.sharedControl"
            return [(".".join([prefix, *map(str, loc)]), message) for loc, message in refused]
    entry = REGISTRY.get(spec.stimulusType)
    factory = None if entry is None else entry.world
    if factory is None:
        return []
    try:
        world = factory(spec)
    except Exception as error:  # any failure of a world is the file's problem, reported
        return [(path, f"the world cannot be built: {_said(error)}")]
    problems = _controls(spec, world, path)
    try:
        _run(world, 1.0 / tick_rate(spec))
    except Exception as error:
        problems.append((path, f"the world fails when run: {_said(error)}"))
    return problems


def _run(world: World, dt: float) -> None:
    check_finite(world.reset(seed=SMOKE_SEED), "the first snapshot")
    check_finite(world.scene(), "the scene")
    n = len(world.control_axes)
    commands = [Command(), Command(velocity=(1.0,) * n), Command(velocity=(-1.0,) * n)]
    for command in commands:
        for _ in range(SMOKE_TICKS):
            world.step(command, dt)
            check_finite(world.snapshot(), "a snapshot")
    world.restore(world.snapshot())
    world.step(commands[1], dt)
    check_finite(world.snapshot(), "a restored world's snapshot")
    check_finite(world.summary(), "the summary")


def _controls(spec: TrialSpec, world: World, path: str) -> list[Problem]:
    """Problems of the key map and input device the live loop would build for ``world``."""
    problems: list[Problem] = []
    overrides = getattr(spec, "keyMap", None)
    try:
        KeyMap.for_world(
            world.control_axes,
            offered_actions(world),
            overrides if isinstance(overrides, dict) else None,
        )
    except ValueError as error:
        problems.append((f"{path}.keyMap", str(error)))
    device = getattr(spec, "input", None)
    if isinstance(device, InputPart):
        try:
            scene = world.scene()
            device.reader(
                world.control_axes,
                [mode["axes"] for mode in scene["modes"]],
                scene["mode_switching"],
            )
        except (ValueError, KeyError, TypeError) as error:
            problems.append((f"{path}.input", _said(error)))
    return problems


def _said(error: Exception) -> str:
    text = str(error) or type(error).__name__
    return text if isinstance(error, ValueError) else f"{type(error).__name__}: {text}"
