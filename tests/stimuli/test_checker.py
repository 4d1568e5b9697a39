"""Every registered stimulus type keeps its contracts (``stimuli.checker``), and the checker
catches deliberately broken worlds and specs.

The example of each type is the first trial of that type in the demo, the replicas
(``experiments/ch*``) and RemoteHRI's own files (their legacy keys included), in that order:
a type registered without a trial in any of them fails here until one gets one.
"""

from __future__ import annotations

import functools
import json
import math
import random
from collections.abc import Iterator
from typing import Any, ClassVar

import jsonschema_rs  # comes with schemathesis (the dev extra)
import numpy as np
import pytest
from pydantic import SerializerFunctionWrapHandler, model_serializer

from stimuli.checker import (
    CheckError,
    Finding,
    Policy,
    check_type,
    client_renderer_names,
    require_type,
)
from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec
from stimuli.types.plugin import StimulusPlugin
from stimuli.worlds.base import JSON, Command, StepResult, World
from stimuli.worlds.point_robot import PointRobotModes
from tests.stimuli.test_wire import wire_validator
from tests.support import REPO, remotehri_files

EXAMPLE_FILES = [
    REPO / "experiments" / "demo" / "Experiment.json",
    *sorted((REPO / "experiments").glob("ch*/Experiment.json")),
]
SCHEMA = REPO / "docs" / "experiment.schema.json"
CLIENT_REGISTRIES = [
    REPO / "client" / "src" / "stimuli" / "registry.ts",
    REPO / "client" / "src" / "stimuli" / "active" / "index.ts",
]
#: MuJoCo (the 6-DoF arm) and pymunk (the differential drives), whose bots plan by stepping a
#: copy of the world: seconds, not milliseconds. Every other type takes well under a second.
HEAVY = {"robot-arm-6dof", "continuous-world", "continuous-world-dynamic", "robot-arm"}


def _trials(document: dict[str, Any]) -> Iterator[dict[str, Any]]:
    yield from document.get("preExperiment", [])
    for block in document.get("blocks", []):
        for key in ("preTrials", "trials", "postTrials"):
            yield from block.get(key, [])
    yield from document.get("postExperiment", [])


@functools.cache
def examples() -> dict[str, tuple[str, dict[str, Any]]]:
    """stimulusType -> (where it is from, the first trial of that type)."""
    found: dict[str, tuple[str, dict[str, Any]]] = {}
    for path in [*EXAMPLE_FILES, *remotehri_files()]:
        for index, trial in enumerate(_trials(json.loads(path.read_text()))):
            found.setdefault(trial["stimulusType"], (f"{path.name} trial {index}", trial))
    return found


def example(stimulus_type: str) -> dict[str, Any]:
    if stimulus_type not in examples():
        pytest.fail(
            f"no example of {stimulus_type!r}: add a trial of it to experiments/demo "
            "(or a replica) so the checker can run it"
        )
    return examples()[stimulus_type][1]


@functools.cache
def published_schema() -> dict[str, Any]:
    schema: dict[str, Any] = json.loads(SCHEMA.read_text())
    return schema


@functools.cache
def _trial_validator() -> jsonschema_rs.Draft202012Validator:
    return jsonschema_rs.Draft202012Validator(
        {"$defs": published_schema()["$defs"], "$ref": "#/$defs/Trial"}
    )


def schema_problems(trial: Any) -> list[str]:
    return [f"{e.instance_path}: {e.message}"[:300] for e in _trial_validator().iter_errors(trial)]


@functools.cache
def renderers() -> frozenset[str]:
    return frozenset(client_renderer_names(*(p.read_text() for p in CLIENT_REGISTRIES)))


def policy_of(stimulus_type: str) -> Policy | None:
    """A fresh policy of the type's own bot (``stimuli/types/<type>/bot.py``), if it has one."""
    player = REGISTRY[stimulus_type].player
    return player.policy() if player is not None and player.policy is not None else None


@pytest.mark.parametrize(
    "stimulus_type",
    [
        pytest.param(kind, marks=pytest.mark.timeout(60 if kind in HEAVY else 15))
        for kind in REGISTRY
    ],
)
def test_every_registered_type_keeps_its_contracts(stimulus_type: str) -> None:
    spec = example(stimulus_type)
    policy = policy_of(stimulus_type)
    if REGISTRY[stimulus_type].active:
        assert policy is not None, f"the bot of {stimulus_type!r} has no live policy"
    findings = check_type(
        stimulus_type,
        spec,
        published_schema=published_schema(),
        schema_validator=schema_problems,
        renderers=renderers(),
        policy=policy,
        snapshot_validator=wire_validator(stimulus_type),
    )
    assert findings == [], "\n".join(
        [f"{stimulus_type} ({examples()[stimulus_type][0]}):", *map(str, findings)]
    )


def test_a_registered_type_without_an_example_fails() -> None:
    with pytest.raises(pytest.fail.Exception, match="no example of 'teleport'"):
        example("teleport")


def test_the_client_registries_are_read_whole() -> None:
    # Both registries (passive types written bare, active ones quoted), nothing else.
    assert renderers() == {entry.renderer for entry in REGISTRY.values()}
    assert client_renderer_names('export const x = { "a-b": A };') == set()


# --- A small world to break on purpose --------------------------------------------------------


class LineSpec(TrialSpec):
    """Drive a point along a line to ``goal``."""

    goal: float = 1.0
    speed: float = 2.0


class LineWorld(World):
    """One axis; done (with success) on reaching the goal. Keeps every contract."""

    control_axes: ClassVar[tuple[str, ...]] = ("x",)
    actions: ClassVar[tuple[str, ...]] = ("jump",)

    def __init__(self, spec: LineSpec) -> None:
        super().__init__()
        self.spec = spec
        self.x = 0.0
        self.done = False

    @classmethod
    def from_spec(cls, spec: LineSpec) -> LineWorld:
        return cls(spec)

    def reset(self, seed: int | None = None) -> JSON:
        self.rng = np.random.default_rng(seed)
        self.x, self.time, self.done = 0.0, 0.0, False
        return self.snapshot()

    def move(self, command: Command, dt: float) -> None:
        velocity = command.velocity[0] if command.velocity else 0.0
        self.x += velocity * self.spec.speed * dt + 1e-3 * float(self.rng.normal())

    def step(self, command: Command, dt: float) -> StepResult:
        if self.done:
            return StepResult(done=True, success=True)
        self.time += dt
        self.move(command, dt)
        self.done = self.x >= self.spec.goal
        return StepResult(
            events=[{"kind": "goal"}] if self.done else [], done=self.done, success=self.done
        )

    def scene(self) -> JSON:
        return {"goal": self.spec.goal}

    def snapshot(self) -> JSON:
        return {"x": self.x, "t": self.time, "done": self.done}

    def restore(self, snapshot: JSON) -> None:
        self.x, self.time, self.done = snapshot["x"], snapshot["t"], snapshot["done"]

    def summary(self) -> JSON:
        return {
            "success": self.done,
            "time_s": self.time,
            "path_length": abs(self.x),
            "mode_switches": 0,
            "collisions": 0,
        }


class UnseededLine(LineWorld):
    def move(self, command: Command, dt: float) -> None:
        super().move(command, dt)
        self.x += 1e-3 * random.random()  # not self.rng: two runs differ


class GrowingSnapshot(LineWorld):
    def snapshot(self) -> JSON:
        return {**super().snapshot(), **({"moved": True} if self.time > 0 else {})}


class IntDone(LineWorld):
    def step(self, command: Command, dt: float) -> StepResult:
        result = super().step(command, dt)
        result.done = int(result.done)  # type: ignore[assignment]
        return result


class RaisesAfterDone(LineWorld):
    def step(self, command: Command, dt: float) -> StepResult:
        if self.done:
            raise RuntimeError("the trial is over")
        return super().step(command, dt)


class ForgetfulRestore(LineWorld):
    def restore(self, snapshot: JSON) -> None:
        self.x = snapshot["x"]  # time stays


class NaNSnapshot(LineWorld):
    def snapshot(self) -> JSON:
        return {**super().snapshot(), "x": math.nan if self.time > 0 else self.x}


class ShortSummary(LineWorld):
    def summary(self) -> JSON:
        return {"success": self.done}


class DroppingSpec(LineSpec):
    """Its dump leaves ``goal`` out: served to a client and validated again, the goal moves."""

    @model_serializer(mode="wrap")
    def _drop_goal(self, handler: SerializerFunctionWrapHandler) -> dict[str, Any]:
        dumped: dict[str, Any] = handler(self)
        dumped.pop("goal", None)
        return dumped


def _registry(world: str = "LineWorld", spec: str = "LineSpec") -> dict[str, StimulusPlugin]:
    return {"line": StimulusPlugin(f"{__name__}:{spec}", "line", f"{__name__}:{world}")}


LINE = {"stimulusType": "line", "goal": 0.5}


def forward(world: World, scene: dict[str, Any], snapshot: dict[str, Any]) -> Any:
    return ["+x"], []


def idle(world: World, scene: dict[str, Any], snapshot: dict[str, Any]) -> Any:
    return [], []


def contracts(findings: list[Finding]) -> set[str]:
    return {finding.contract for finding in findings}


def test_the_line_world_keeps_every_contract() -> None:
    assert check_type("line", LINE, registry=_registry(), renderers={"line"}, policy=forward) == []


@pytest.mark.parametrize(
    ("world", "contract", "said"),
    [
        ("UnseededLine", "determinism", "two worlds from the same spec and seed 0 differ"),
        ("GrowingSnapshot", "snapshot-keys", "the snapshot gained ['moved']"),
        ("IntDone", "step", "done is 0"),
        ("RaisesAfterDone", "after-done", "RuntimeError: the trial is over"),
        ("ForgetfulRestore", "restore", "restored from the snapshot after the zero command has"),
        ("NaNSnapshot", "step", "is not finite JSON"),
        ("ShortSummary", "summary", "the summary lacks ['time_s', 'path_length'"),
    ],
)
def test_the_checker_reports_a_broken_world(world: str, contract: str, said: str) -> None:
    findings = check_type("line", LINE, registry=_registry(world), policy=forward)
    assert contract in contracts(findings), findings
    assert any(said in f.message for f in findings if f.contract == contract), findings


def test_the_checker_reports_a_spec_whose_dump_drops_a_field() -> None:
    findings = check_type("line", LINE, registry=_registry(spec="DroppingSpec"))
    assert [str(f) for f in findings] == [
        "round-trip: model_dump(mode='json') validates to another model: goal: 0.5 -> 1.0"
    ]


def test_the_checker_reports_a_bot_that_cannot_finish() -> None:
    [finding] = check_type("line", LINE | {"timeLimit": 5}, registry=_registry(), policy=idle)
    assert finding.contract == "bot"
    assert finding.message.startswith("the bot does not finish the trial within its 5 s")


def test_the_checker_reports_a_type_missing_from_the_schema_and_the_client() -> None:
    schema = json.loads(json.dumps(published_schema()))
    del schema["$defs"]["GridWorldSpec"]
    findings = check_type(
        "grid-world", example("grid-world"), published_schema=schema, renderers={"consent"}
    )
    assert [str(f) for f in findings] == [
        "schema: the published schema has no $defs.GridWorldSpec",
        "renderer: the client has no renderer 'grid-world' (it has ['consent'])",
    ]


def test_the_checker_reports_an_example_the_published_schema_refuses() -> None:
    assert schema_problems({"stimulusType": "image"}) != []  # no src: the schema says so too
    findings = check_type("image", example("image"), schema_validator=lambda trial: ["no src"])
    assert [str(f) for f in findings] == [
        "schema: the example fails the published schema: no src",
        "schema: its dump fails the published schema: no src",
    ]


class JitteryPointRobot(PointRobotModes):
    """The real point robot with a hand tremor drawn from a generator nobody seeded."""

    def step(self, command: Command, dt: float) -> StepResult:
        result = super().step(command, dt)
        self.x += 1e-6 * float(np.random.default_rng().normal())
        return result


def test_the_checker_reports_unseeded_randomness_in_a_real_world() -> None:
    entry = REGISTRY["point-robot-modes"]
    registry = {
        "point-robot-modes": StimulusPlugin(
            entry.spec_model, entry.renderer, f"{__name__}:JitteryPointRobot.from_spec"
        )
    }
    findings = check_type("point-robot-modes", example("point-robot-modes"), registry=registry)
    assert contracts(findings) == {"determinism"}, findings
    assert findings[0].message.startswith(
        "two worlds from the same spec and seed 0 differ at tick 0 under"
    )


def test_a_snapshot_validator_refusing_a_snapshot_is_a_finding() -> None:
    def no_x(snapshot: JSON) -> None:
        if "x" in snapshot:
            raise ValueError("x is not in the wire model")

    [finding] = check_type("line", LINE, registry=_registry(), snapshot_validator=no_x)
    assert str(finding) == "snapshot-keys: after reset: ValueError: x is not in the wire model"


def test_require_type_raises_listing_every_broken_contract() -> None:
    registry = _registry("UnseededLine", "DroppingSpec")
    with pytest.raises(CheckError) as raised:
        require_type("line", LINE, registry=registry, renderers=set())
    assert contracts(raised.value.findings) == {"round-trip", "renderer", "determinism"}
    text = str(raised.value)
    assert text.startswith("'line' breaks 3 contract(s):\n  - round-trip: ")
    assert "\n  - determinism: " in text and "\n  - renderer: " in text


def test_an_unregistered_type_is_a_finding() -> None:
    assert check_type("teleport", {}) == [Finding("registry", "'teleport' is not registered")]
