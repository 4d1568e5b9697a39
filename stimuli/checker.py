"""The contracts of a stimulus type, checked in one call (like Gymnasium's ``check_env``).

``check_type(stimulus_type, example_spec_json)`` returns every broken contract as a
``Finding`` (an empty list: the type keeps them all); ``require_type`` raises ``CheckError``
listing them. ``tests/stimuli/test_checker.py`` runs it over every key of ``REGISTRY`` with
an example spec of each type, so a new type is checked as soon as it is registered (and the
test fails until it has an example). The contracts, by ``Finding.contract``:

``registry``
    the type is registered and its spec model's ``stimulusType`` accepts it.
``spec``
    the example validates.
``round-trip``
    validate -> ``model_dump(mode="json")`` -> validate gives an equal model, and the dump
    is the same the second time; the same for the dump the server serves
    (``exclude_none=True``). An example written with aliases or legacy keys (``imageLink``,
    ``robotLocationX``) checks that the model's own dump keeps what those keys said.
``schema``
    (``published_schema`` given) the published JSON Schema of Experiment.json has the type's
    spec under ``$defs`` with ``stimulusType`` as ``const`` in its ``Trial`` ``oneOf``, and
    (``schema_validator`` given) the example and its dump pass it. ``stimuli`` cannot import
    the server that generates it (``remotehri schema``): the caller passes the published file.
``renderer``
    (``renderers`` given) the client maps the registry's renderer name to a component:
    ``client_renderer_names`` reads the names from the client's TypeScript registries.

For active types, on the world the registry builds from the example:

``reset``
    ``reset(seed)`` returns the first snapshot as finite JSON (equal to ``snapshot()``), and
    ``scene()`` is finite JSON.
``step``
    ``step`` under the zero command, under each control axis at +1 and -1 and under each
    action the world offers returns a ``StepResult`` whose ``done``/``success`` are bools
    and whose events are JSON objects with a string ``kind``; every snapshot is finite JSON.
``snapshot-keys``
    the snapshot's top-level keys are the same at every step (nested objects may be maps
    that grow, e.g. a grid's blocked moves counted by reason). Wire models of snapshots come later: ``snapshot_validator`` is their hook (called on
    every snapshot; whatever it raises is a ``snapshot-keys`` finding).
``restore``
    a new world of the trial (reset), restored from a snapshot, has that snapshot (what a
    reconnect does).
``determinism``
    two worlds from the same spec, reset with the same seed and stepped under the same
    command sequence, give JSON-equal snapshots and events at every step (a world drawing
    from ``random`` or an unseeded generator instead of ``self.rng`` fails here).
``after-done``
    (where the bot, or else the seeded command sequence, ends the trial) a step after
    ``done`` returns a ``StepResult`` that is still ``done``, with the same
    ``success``.
``summary``
    ``summary()`` is finite JSON with ``success``, ``time_s``, ``path_length``,
    ``mode_switches`` and ``collisions``.
``bot``
    (the type's bot has a policy, ``stimuli/types/<type>/bot.py``, or ``policy`` is given)
    the policy, whose key meanings (``"+x"`` held, ``"mode_next"`` pressed) become commands
    through the trial's key map as in the live loop, finishes the trial with success within
    its time limit at its tick rate, in process.
"""

from __future__ import annotations

import json
import math
import random
import re
from collections.abc import Callable, Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from stimuli.interfaces.keyboard import KeyMap
from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec
from stimuli.specs.limits import tick_rate, time_limit
from stimuli.types.bots import LivePolicy, Stuck
from stimuli.types.plugin import StimulusPlugin
from stimuli.worlds.base import JSON, Command, StepResult, World, offered_actions

#: A live bot's policy: (local world, scene, snapshot) -> (held meanings, pressed meanings).
Policy = LivePolicy
#: The keys every summary has (``World.summary``).
SUMMARY_KEYS = ("success", "time_s", "path_length", "mode_switches", "collisions")
#: Steps of the seeded command sequence that the determinism check replays.
DETERMINISM_STEPS = 120
#: How often the bot's policy looks again (ticks; the live bots' 0.05 s at 60 Hz).
POLICY_TICKS = 3


@dataclass(frozen=True)
class Finding:
    """One broken contract of a stimulus type."""

    contract: str
    message: str

    def __str__(self) -> str:
        return f"{self.contract}: {self.message}"


class CheckError(AssertionError):
    """A stimulus type breaks contracts; ``findings`` lists every one."""

    def __init__(self, stimulus_type: str, findings: list[Finding]) -> None:
        self.stimulus_type = stimulus_type
        self.findings = findings
        lines = "\n".join(f"  - {finding}" for finding in findings)
        super().__init__(f"{stimulus_type!r} breaks {len(findings)} contract(s):\n{lines}")


class _Broken(Exception):
    """A contract broken inside a check: ends that check with a finding."""

    def __init__(self, contract: str, message: str) -> None:
        super().__init__(message)
        self.finding = Finding(contract, message)


def check_type(
    stimulus_type: str,
    example_spec_json: Mapping[str, Any],
    *,
    registry: Mapping[str, StimulusPlugin] = REGISTRY,
    published_schema: Mapping[str, Any] | None = None,
    schema_validator: Callable[[Any], Iterable[str]] | None = None,
    renderers: Collection[str] | None = None,
    policy: Policy | None = None,
    snapshot_validator: Callable[[JSON], object] | None = None,
    seed: int = 0,
) -> list[Finding]:
    """Every contract ``stimulus_type`` breaks for ``example_spec_json`` (see the module).

    ``schema_validator`` returns the problems of one trial's JSON against the published
    schema (none: it passes). ``policy`` (default: a fresh one of the type's bot, when it has
    one) drives the ``bot`` check; without one the seeded command sequence ends the trial."""
    entry = registry.get(stimulus_type)
    if entry is None:
        return [Finding("registry", f"{stimulus_type!r} is not registered")]
    findings: list[Finding] = []

    def run(check: Callable[[], None]) -> None:
        try:
            check()
        except _Broken as broken:
            findings.append(broken.finding)

    example = {**example_spec_json}
    if example.get("stimulusType", stimulus_type) != stimulus_type:
        findings.append(
            Finding("spec", f"the example is of stimulusType {example['stimulusType']!r}")
        )
    example["stimulusType"] = stimulus_type
    try:
        spec = entry.spec.model_validate(example)
    except ValidationError as error:
        return [*findings, Finding("spec", f"the example does not validate: {error}")]
    if spec.stimulusType != stimulus_type:
        findings.append(Finding("registry", f"the spec's stimulusType is {spec.stimulusType!r}"))
    run(lambda: _round_trip(entry, spec))
    if published_schema is not None:
        run(lambda: _published(stimulus_type, entry, published_schema))
    if schema_validator is not None:
        for what, value in (("the example", example), ("its dump", _dump(spec, True))):
            for problem in schema_validator(value):
                findings.append(Finding("schema", f"{what} fails the published schema: {problem}"))
    if renderers is not None and entry.renderer not in renderers:
        findings.append(
            Finding(
                "renderer",
                f"the client has no renderer {entry.renderer!r} (it has {sorted(renderers)})",
            )
        )
    if entry.world is None:
        return findings
    world = _build(entry, spec, findings)
    if world is None:
        return findings
    dt = 1.0 / tick_rate(spec)
    run(
        lambda: _reset_and_step(
            world, lambda: _fresh(entry, spec, seed), dt, seed, snapshot_validator
        )
    )
    run(lambda: _determinism(entry, spec, dt, seed))
    player = entry.player
    if policy is None and player is not None and player.policy is not None:
        policy = player.policy()
    if policy is not None:
        driver = policy
        run(lambda: _bot(entry, spec, dt, seed, driver))
    else:
        run(lambda: _end(entry, spec, dt, seed))
    return findings


def require_type(stimulus_type: str, example_spec_json: Mapping[str, Any], **options: Any) -> None:
    """``check_type``, raising ``CheckError`` with every finding when there are any."""
    findings = check_type(stimulus_type, example_spec_json, **options)
    if findings:
        raise CheckError(stimulus_type, findings)


def client_renderer_names(*typescript: str) -> set[str]:
    """The stimulus types the client's registries map to a component: the keys of the object
    literals of ``registry.ts`` and ``active/index.ts`` (``"grid-world": GridWorld,`` and
    ``consent: Consent,``), read from their text."""
    names: set[str] = set()
    for text in typescript:
        for body in re.findall(r"(?:Registry>|ActiveType\]:[^=]*)\s*=\s*\{(.*?)\n\};", text, re.S):
            names.update(
                quoted or bare
                for quoted, bare in re.findall(
                    r'^\s*(?:"([\w-]+)"|([A-Za-z_]\w*))\s*:\s*[A-Z]\w*,?\s*$', body, re.M
                )
            )
    return names


def _dump(spec: TrialSpec, served: bool = False) -> dict[str, Any]:
    return spec.model_dump(mode="json", exclude_none=served)


def _round_trip(entry: StimulusPlugin, spec: TrialSpec) -> None:
    for served in (False, True):
        how = "model_dump(mode='json'" + (", exclude_none=True)" if served else ")")
        dumped = _dump(spec, served)
        try:
            json.dumps(dumped, allow_nan=False)
        except (TypeError, ValueError) as error:
            raise _Broken("round-trip", f"{how} is not JSON: {error}") from None
        try:
            again = entry.spec.model_validate(dumped)
        except ValidationError as error:
            raise _Broken("round-trip", f"{how} does not validate again: {error}") from None
        if again != spec:
            raise _Broken(
                "round-trip",
                f"{how} validates to another model: {_differences(spec, again)}",
            )
        if _dump(again, served) != dumped:
            raise _Broken("round-trip", f"{how} of the validated dump differs from the dump")


def _differences(first: TrialSpec, second: TrialSpec) -> str:
    """The fields (declared and extra) whose values differ between two models."""

    def fields(model: TrialSpec) -> dict[str, Any]:
        return {k: getattr(model, k) for k in type(model).model_fields} | (model.model_extra or {})

    one, two = fields(first), fields(second)
    keys = sorted(k for k in one.keys() | two.keys() if one.get(k) != two.get(k))
    if not keys:
        return "no field differs (private state?)"
    return ", ".join(
        f"{k}: {one.get(k, '<absent>')!r} -> {two.get(k, '<absent>')!r}" for k in keys[:5]
    )


def _published(stimulus_type: str, entry: StimulusPlugin, schema: Mapping[str, Any]) -> None:
    defs = schema.get("$defs", {})
    name = entry.spec.__name__
    trial = defs.get(name)
    if not isinstance(trial, dict):
        raise _Broken("schema", f"the published schema has no $defs.{name}")
    const = trial.get("properties", {}).get("stimulusType", {}).get("const")
    if const != stimulus_type:
        raise _Broken("schema", f"$defs.{name}.properties.stimulusType.const is {const!r}")
    refs = [ref.get("$ref") for ref in defs.get("Trial", {}).get("oneOf", [])]
    if f"#/$defs/{name}" not in refs:
        raise _Broken("schema", f"$defs.Trial.oneOf does not list #/$defs/{name}")


def _build(entry: StimulusPlugin, spec: TrialSpec, findings: list[Finding]) -> World | None:
    factory = entry.world
    assert factory is not None
    try:
        world = factory(spec)
    except Exception as error:  # any failure of the world is the finding
        findings.append(Finding("reset", f"the world cannot be built: {_said(error)}"))
        return None
    if not isinstance(world, World):
        findings.append(Finding("reset", f"the factory built a {type(world).__name__}"))
        return None
    return world


def _fresh(entry: StimulusPlugin, spec: TrialSpec, seed: int) -> World:
    factory = entry.world
    assert factory is not None
    world = factory(spec)
    world.reset(seed=seed)
    return world


def _json(value: Any, what: str, contract: str) -> str:
    """``value`` as canonical JSON text (finite numbers only), or a broken ``contract``."""
    try:
        return json.dumps(value, allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as error:
        raise _Broken(contract, f"{what} is not finite JSON: {error}") from None


def _keys(value: Any) -> set[str]:
    """A snapshot's top-level keys (nested objects may be maps, e.g. counts by reason)."""
    return set(value) if isinstance(value, dict) else set()


def _probe_commands(world: World) -> list[tuple[str, Command]]:
    """The zero command, each axis at +1 and -1, each offered action: (name, command)."""
    axes = world.control_axes
    probes: list[tuple[str, Command]] = [("the zero command", Command())]
    for i, axis in enumerate(axes):
        for sign in (1.0, -1.0):
            velocity = tuple(sign if j == i else 0.0 for j in range(len(axes)))
            probes.append((f"{'+' if sign > 0 else '-'}{axis}", Command(velocity=velocity)))
    probes += [(f"action {a!r}", Command(actions=(a,))) for a in offered_actions(world)]
    return probes


def _check_result(result: Any, what: str) -> None:
    if not isinstance(result, StepResult):
        raise _Broken("step", f"step under {what} returned a {type(result).__name__}")
    for name in ("done", "success"):
        if not isinstance(getattr(result, name), bool):
            raise _Broken("step", f"step under {what}: {name} is {getattr(result, name)!r}")
    if not isinstance(result.events, list) or not all(
        isinstance(e, dict) and isinstance(e.get("kind"), str) for e in result.events
    ):
        raise _Broken("step", f"step under {what}: events without a kind: {result.events!r}")
    _json(result.events, f"the events under {what}", "step")


def _reset_and_step(
    world: World,
    fresh: Callable[[], World],
    dt: float,
    seed: int,
    validator: Callable[[JSON], object] | None,
) -> None:
    try:
        first = world.reset(seed=seed)
        scene = world.scene()
    except Exception as error:
        raise _Broken("reset", f"reset/scene raises {_said(error)}") from None
    if not isinstance(first, dict):
        raise _Broken("reset", f"reset returned a {type(first).__name__}, not a JSON object")
    _json(first, "the first snapshot", "reset")
    _json(scene, "the scene", "reset")
    if _json(world.snapshot(), "snapshot()", "reset") != _json(first, "reset()", "reset"):
        raise _Broken("reset", "reset()'s snapshot differs from snapshot() right after it")
    keys = _keys(first)

    def look(what: str) -> None:
        snapshot = world.snapshot()
        _json(snapshot, f"the snapshot after {what}", "step")
        if validator is not None:
            try:
                validator(snapshot)
            except Exception as error:
                raise _Broken("snapshot-keys", f"after {what}: {_said(error)}") from None
        now = _keys(snapshot)
        if now != keys:
            raise _Broken(
                "snapshot-keys",
                f"after {what} the snapshot gained {sorted(now - keys)} and lost "
                f"{sorted(keys - now)}",
            )
        text = _json(snapshot, "the snapshot", "step")
        other = fresh()  # a reconnect restores a new world of the trial from its last snapshot
        try:
            other.restore(json.loads(text))
        except Exception as error:
            raise _Broken("restore", f"restore raises {_said(error)} after {what}") from None
        if _json(other.snapshot(), "the restored snapshot", "restore") != text:
            raise _Broken(
                "restore", f"a new world restored from the snapshot after {what} has another one"
            )

    look("reset")
    for what, command in _probe_commands(world):
        world.reset(seed=seed)
        try:
            result = world.step(command, dt)
        except Exception as error:
            raise _Broken("step", f"step under {what} raises {_said(error)}") from None
        _check_result(result, what)
        look(what)
    summary = world.summary()
    _json(summary, "the summary", "summary")
    missing = [key for key in SUMMARY_KEYS if key not in summary]
    if missing:
        raise _Broken("summary", f"the summary lacks {missing}")


def _sequence(world: World, seed: int, n: int) -> list[Command]:
    """A command sequence of ``n`` ticks drawn from ``seed`` (runs of held axes, presses)."""
    draw = random.Random(seed)
    axes, actions = len(world.control_axes), offered_actions(world)
    commands: list[Command] = []
    while len(commands) < n:
        velocity = tuple(draw.choice((-1.0, 0.0, 1.0)) for _ in range(axes))
        pressed = (draw.choice(actions),) if actions and draw.random() < 0.3 else ()
        commands.append(Command(velocity=velocity, actions=pressed))
        commands += [Command(velocity=velocity)] * draw.randrange(1, 8)
    return commands[:n]


def _determinism(entry: StimulusPlugin, spec: TrialSpec, dt: float, seed: int) -> None:
    worlds = (_fresh(entry, spec, seed), _fresh(entry, spec, seed))
    texts = [_json(w.snapshot(), "the first snapshot", "reset") for w in worlds]
    if texts[0] != texts[1]:
        raise _Broken("determinism", f"two worlds reset with seed {seed} differ")
    for tick, command in enumerate(_sequence(worlds[0], seed, DETERMINISM_STEPS)):
        results = [w.step(command, dt) for w in worlds]
        outs = [
            _json([w.snapshot(), r.events, r.done, r.success], "a step", "step")
            for w, r in zip(worlds, results, strict=True)
        ]
        if outs[0] != outs[1]:
            raise _Broken(
                "determinism",
                f"two worlds from the same spec and seed {seed} differ at tick {tick} under "
                f"{command.to_json()}",
            )
        if results[0].done:
            break


def _after_done(world: World, result: StepResult, dt: float) -> None:
    """Step a world that is ``done`` (after ``result``) once more."""
    try:
        after = world.step(Command(), dt)
    except Exception as error:
        raise _Broken("after-done", f"a step after done raises {_said(error)}") from None
    _check_result(after, "the zero command after done")
    if not after.done or after.success != result.success:
        raise _Broken(
            "after-done",
            f"a step after done (success={result.success}) gives done={after.done}, "
            f"success={after.success}",
        )


def _end(entry: StimulusPlugin, spec: TrialSpec, dt: float, seed: int) -> None:
    """Without a bot: the seeded command sequence, and a step after done if it ends there."""
    world = _fresh(entry, spec, seed)
    for command in _sequence(world, seed, DETERMINISM_STEPS):
        result = world.step(command, dt)
        if result.done:
            _after_done(world, result, dt)
            return


def _drive(
    entry: StimulusPlugin, spec: TrialSpec, world: World, dt: float, seed: int, policy: Policy
) -> StepResult | None:
    """Drive ``world`` with ``policy`` until done or the time limit; the last step's result."""
    local = _fresh(entry, spec, seed)
    overrides = getattr(spec, "keyMap", None)
    keymap = KeyMap.for_world(
        world.control_axes,
        offered_actions(world),
        overrides if isinstance(overrides, dict) else None,
    )
    keys = {meaning: key for key, meaning in keymap.describe().items()}
    scene = world.scene()
    limit = time_limit(spec)
    held_keys: list[str] = []
    pressed_keys: list[str] = []
    stuck = Stuck()
    result: StepResult | None = None
    for tick in range(math.ceil(limit / dt) + 1):
        if tick % POLICY_TICKS == 0:
            snapshot = world.snapshot()
            held, pressed = policy(local, scene, snapshot)
            if stuck.since(snapshot, held, world.time) and "mode_next" in keys:
                held, pressed = [], ["mode_next"]
                stuck.switched(world.time)
            held_keys = [keys[m] for m in held if m in keys]
            pressed_keys = [keys[m] for m in pressed if m in keys]
        result = world.step(keymap.command(held_keys, pressed_keys), dt)
        pressed_keys = []
        if result.done or world.time >= limit - 1e-9:
            break
    return result


def _bot(entry: StimulusPlugin, spec: TrialSpec, dt: float, seed: int, policy: Policy) -> None:
    world = _fresh(entry, spec, seed)
    try:
        result = _drive(entry, spec, world, dt, seed, policy)
    except Exception as error:
        raise _Broken("bot", f"driving the trial raises {_said(error)}") from None
    if result is None or not result.done or not result.success:
        raise _Broken(
            "bot",
            f"the bot does not finish the trial within its {time_limit(spec):g} s time limit "
            f"(done={result is not None and result.done}, t={world.time:.2f} s, "
            f"snapshot {json.dumps(world.snapshot())[:200]})",
        )
    _after_done(world, result, dt)


def _said(error: Exception) -> str:
    return f"{type(error).__name__}: {error}"


__all__ = [
    "CheckError",
    "Finding",
    "Policy",
    "check_type",
    "client_renderer_names",
    "require_type",
]
