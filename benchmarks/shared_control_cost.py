"""Per-call cost of the shared-control pieces a live trial runs every 60 Hz tick.

    .venv/bin/python benchmarks/shared_control_cost.py [--calls 5000] [--goals 3,5,10]
                                                      [--budget-us 100] [--strict]

Each row of ``ROWS`` is a ``Row``: a name and a ``setup(n_goals, rng)`` that builds its
objects and seeded inputs and returns the call to time, ``call(i)`` for tick i (inputs are
drawn beforehand so the timing holds no random-number generation). Every call is timed on
its own (``time.perf_counter_ns``) after a warm-up; the table shows the median and p99 in
microseconds per call. "well under 1 ms" is "yes" when the p99 is at most ``--budget-us``
(default 100 us, a tenth of a millisecond: a tick of 16.7 ms also steps the world and
serves every other participant's trial on the same core). Rows whose inputs do not depend
on the number of goals (tuning, the interface-aware filter) run once, with "-" for goals.

Rows for modules another part of the code base provides (the goal inference schemes and the
interface-aware filter) are skipped, with the reason, when their import or setup fails. The
script exits 1 if a row raises while being timed or returns a non-finite number; with
``--strict`` also when a row misses the budget. To add a row, append to ``ROWS`` (or
decorate a setup function with ``@row("name")``).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from stimuli.shared_control.arbitration.blending import Rho, alpha_theta, blend  # noqa: E402
from stimuli.shared_control.arbitration.tuning import MID, Cue, Tuner  # noqa: E402
from stimuli.shared_control.autonomy.dynamical_system import (  # noqa: E402
    GoalPolicies,
    StableDSEstimator,
)
from stimuli.shared_control.autonomy.potential_field import PotentialField  # noqa: E402

DT = 1.0 / 60.0
#: Distinct inputs per row; call i uses input i % INPUTS.
INPUTS = 256
Call = Callable[[int], object]
Setup = Callable[[int, np.random.Generator], Call]


@dataclass(frozen=True)
class Row:
    """One benchmark row: ``setup(n_goals, rng)`` returns the per-tick call to time."""

    name: str
    setup: Setup
    uses_goals: bool = True


ROWS: list[Row] = []


def row(name: str, uses_goals: bool = True) -> Callable[[Setup], Setup]:
    """Register ``setup`` as a row of ``ROWS``."""

    def register(setup: Setup) -> Setup:
        ROWS.append(Row(name, setup, uses_goals))
        return setup

    return register


def _unit_rows(a: np.ndarray) -> np.ndarray:
    out: np.ndarray = a / np.linalg.norm(a, axis=-1, keepdims=True)
    return out


def _scene(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """A 6-DoF arm scene: goal poses, and INPUTS hand poses and human commands."""
    return {
        "goals": rng.uniform([0.1, -0.4, 0.05], [0.5, 0.4, 0.5], size=(n, 3)),
        "quats": _unit_rows(rng.normal(size=(n, 4))),
        "x": rng.uniform([0.0, -0.5, 0.05], [0.6, 0.5, 0.6], size=(INPUTS, 3)),
        "q": _unit_rows(rng.normal(size=(INPUTS, 4))),
        "u_h": rng.uniform(-1, 1, size=(INPUTS, 6)),
    }


# -- this module's pieces ------------------------------------------------------------------------


@row("potential field, 6-D twist for all goals")
def _potential_field(n: int, rng: np.random.Generator) -> Call:
    field, s = PotentialField(), _scene(n, rng)
    return lambda i: field.twist(s["x"][i % INPUTS], s["q"][i % INPUTS], s["goals"], s["quats"])


@row("argmax p + alpha_rho (ch. 5) + blend")
def _alpha_rho_blend(n: int, rng: np.random.Generator) -> Call:
    rho, s = Rho.chapter5(n), _scene(n, rng)
    beliefs = rng.dirichlet(np.full(n, 0.5), size=INPUTS)
    u_a = rng.uniform(-1, 1, size=(INPUTS, n, 6))

    def call(i: int) -> object:
        p = beliefs[i % INPUTS]
        g = int(np.argmax(p))
        return blend(s["u_h"][i % INPUTS], u_a[i % INPUTS][g], rho(float(p[g])))

    return call


@row("argmax c + alpha_theta + blend")
def _alpha_theta_blend(n: int, rng: np.random.Generator) -> Call:
    s = _scene(n, rng)
    confidences = rng.uniform(size=(INPUTS, n))
    u_a = rng.uniform(-1, 1, size=(INPUTS, n, 6))

    def call(i: int) -> object:
        c = confidences[i % INPUTS]
        g = int(np.argmax(c))
        return blend(s["u_h"][i % INPUTS], u_a[i % INPUTS][g], alpha_theta(float(c[g]), MID))

    return call


@row("tuning: Tuner.apply(cue)", uses_goals=False)
def _tuning(n: int, rng: np.random.Generator) -> Call:
    tuner, cues = Tuner(), list(Cue)
    picks = rng.integers(len(cues), size=INPUTS)
    return lambda i: tuner.apply(cues[picks[i % INPUTS]]).theta.theta3


@row("stable DS f_g(q), 6-D joint space, all goals")
def _dynamical_system(n: int, rng: np.random.Generator) -> Call:
    estimator = StableDSEstimator(n_components=3, refine_iterations=50)
    models = []
    for _ in range(n):
        target = rng.uniform(-1, 1, size=6)
        demos = []
        for _ in range(3):
            start = target + rng.uniform(-1, 1, size=6)
            s = np.linspace(0, 1, 150)[:, None]
            bend = 0.2 * np.sin(np.pi * s) * rng.normal(size=6)
            demos.append(start + (target - start) * (3 * s**2 - 2 * s**3) + bend)
        models.append(estimator.fit(demos, DT))
    policies = GoalPolicies(models)
    q = rng.uniform(-2, 2, size=(INPUTS, 6))
    return lambda i: policies(q[i % INPUTS])


# -- other modules' pieces (skipped while they are missing) ------------------------------------------


def _inference_row(make: Callable[[], object]) -> Setup:
    """A ``GoalInference.update`` per tick on a hand moving along the human's commands."""

    def setup(n: int, rng: np.random.Generator) -> Call:
        scheme = make()
        s = _scene(n, rng)
        field = PotentialField()
        x = s["x"][0] + np.cumsum(0.2 * DT * s["u_h"][:, :3], axis=0)
        u_a = np.stack([field.position(x[k], s["goals"]) for k in range(INPUTS)])
        scheme.reset(n)  # type: ignore[attr-defined]
        update = scheme.update  # type: ignore[attr-defined]
        return lambda i: update(
            x[i % INPUTS], s["u_h"][i % INPUTS, :3], s["goals"], DT, u_a[i % INPUTS]
        )

    return setup


def _dynamic_field() -> object:
    from stimuli.shared_control.inference.dynamic_field import DynamicField

    return DynamicField()


def _recursive_bayes() -> object:
    from stimuli.shared_control.inference.recursive_bayes import RecursiveBayes

    return RecursiveBayes()


def _memory_based() -> object:
    from stimuli.shared_control.inference.memory_based import MemoryBased

    return MemoryBased()


def _confidence() -> object:
    from stimuli.shared_control.inference.confidence import ConfidenceBelief, SmoothedConfidence

    return ConfidenceBelief(SmoothedConfidence())


ROWS.extend(
    [
        Row("inference: DynamicField.update (eq. 5.7)", _inference_row(_dynamic_field)),
        Row("inference: RecursiveBayes.update", _inference_row(_recursive_bayes)),
        Row("inference: MemoryBased.update", _inference_row(_memory_based)),
        Row("inference: confidence c_g (eq. 7.6) belief", _inference_row(_confidence)),
    ]
)


@row("interface-aware filter: handle(phi_m) (Alg. 1+2)", uses_goals=False)
def _interface_aware(n: int, rng: np.random.Generator) -> Call:
    from stimuli.interfaces.mapping import ControlMapping
    from stimuli.interfaces.user_models import UserModel
    from stimuli.shared_control.inference.interface_aware import InterfaceAwareAssistance

    mapping = ControlMapping.from_dict(
        {"move_pos": "hard_puff", "move_neg": "hard_sip", "mode_next": "soft_puff",
         "mode_prev": "soft_sip"}
    )  # fmt: skip
    assistance = InterfaceAwareAssistance(UserModel.mixture(mapping, 0.1, 0.2), mapping)
    phis = list(mapping.interface_actions)
    measured = [phis[int(k)] for k in rng.integers(len(phis), size=INPUTS)]
    priors = rng.dirichlet(np.ones(len(mapping.task_actions)), size=INPUTS)
    return lambda i: assistance.handle(measured[i % INPUTS], priors[i % INPUTS]).output


def _pipeline_row(world_type: str, shared_control: dict[str, object]) -> Setup:
    """One whole tick of ``SharedControl.step`` on a real world (its ``task_view`` included)
    with ``n`` goals; the world itself is not stepped, so the row is shared control's cost."""

    def setup(n: int, rng: np.random.Generator) -> Call:
        from stimuli.registry import REGISTRY
        from stimuli.shared_control.pipeline import SharedControl
        from stimuli.specs.arm6 import Arm6DofSpec
        from stimuli.specs.point_robot import PointRobotModesSpec
        from stimuli.worlds.arm_6dof import Arm6Dof
        from stimuli.worlds.base import Command
        from stimuli.worlds.point_robot import PointRobotModes

        if world_type == "point-robot-modes":
            xy = rng.uniform(0.1, 0.9, size=(n, 2))
            goals: list[dict[str, object]] = [
                {"x": float(x), "y": float(y), "theta": 0.0} for x, y in xy
            ]
            axes = 3
        else:
            p = rng.uniform([0.3, -0.3, 0.1], [0.5, 0.3, 0.4], size=(n, 3))
            goals = [{"position": [float(v) for v in q]} for q in p]
            axes = 6
        entry = REGISTRY[world_type]
        spec = entry.spec.model_validate(
            {"stimulusType": world_type, "goals": goals, "sharedControl": shared_control}
        )
        assert isinstance(spec, PointRobotModesSpec | Arm6DofSpec)
        assert spec.sharedControl is not None and entry.world is not None
        world = entry.world(spec)
        assert isinstance(world, PointRobotModes | Arm6Dof)
        world.reset(seed=0)
        assist = SharedControl(spec.sharedControl, world.task_view)
        commands = [Command(tuple(float(v) for v in u)) for u in rng.uniform(-1, 1, (INPUTS, axes))]
        return lambda i: assist.step(commands[i % INPUTS], DT).command.velocity

    return setup


ROWS.extend(
    [
        Row(
            "pipeline: point robot, dynamic field + alpha_rho",
            _pipeline_row("point-robot-modes", {}),
        ),
        Row(
            "pipeline: 6-DoF arm, dynamic field + alpha_rho",
            _pipeline_row("robot-arm-6dof", {}),
        ),
        Row(
            "pipeline: 6-DoF arm, confidence + alpha_theta",
            _pipeline_row(
                "robot-arm-6dof",
                {"inference": {"type": "confidence"}, "arbitration": {"type": "confidence"}},
            ),
        ),
    ]
)


# -- timing ----------------------------------------------------------------------------------------


def _finite(value: object) -> bool:
    if isinstance(value, str | type(None)):
        return True
    try:
        return bool(np.all(np.isfinite(np.asarray(value, dtype=float))))
    except (TypeError, ValueError):
        return True  # not numeric: nothing to check


def measure(call: Call, calls: int, warmup: int = 200) -> tuple[float, float, bool]:
    """Median and p99 microseconds per call, and whether every result was finite."""
    finite = True
    for i in range(warmup):
        finite &= _finite(call(i))
    costs = []
    for i in range(calls):
        started = time.perf_counter_ns()
        result = call(i)
        costs.append((time.perf_counter_ns() - started) / 1e3)
        if i % 64 == 0:
            finite &= _finite(result)
    costs.sort()
    return statistics.median(costs), costs[min(len(costs) - 1, int(0.99 * len(costs)))], finite


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--calls", type=int, default=5000, help="timed calls per row")
    parser.add_argument("--goals", default="3,5,10", help="goal counts n_g")
    parser.add_argument("--budget-us", type=float, default=100.0, help="p99 budget per call")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--strict", action="store_true", help="exit 1 on a missed budget")
    args = parser.parse_args()
    goal_counts = [int(n) for n in args.goals.split(",")]

    failed = False
    print(
        f"Per-call cost at 60 Hz ({args.calls} calls per row, budget p99 <= {args.budget_us:g} µs)"
    )
    print(f"| {'row':50} | goals | median µs | p99 µs | well under 1 ms |")
    print(f"|{'-' * 52}|-------|-----------|--------|-----------------|")
    for entry in ROWS:
        for n in goal_counts if entry.uses_goals else goal_counts[:1]:
            goals = str(n) if entry.uses_goals else "-"
            rng = np.random.default_rng([args.seed, n])
            try:
                call = entry.setup(n, rng)
            except Exception as error:  # another module missing or changed: report, go on
                reason = f"skipped: {type(error).__name__}: {error}"[:60]
                print(f"| {entry.name:50} | {goals:>5} | {reason} |")
                break
            try:
                median, p99, finite = measure(call, args.calls)
            except Exception as error:
                print(f"| {entry.name:50} | {goals:>5} | FAILED: {type(error).__name__}: {error}")
                failed = True
                continue
            ok = p99 <= args.budget_us and math.isfinite(p99)
            mark = ("yes" if ok else "no") + ("" if finite else " (non-finite!)")
            failed |= not finite or (args.strict and not ok)
            print(f"| {entry.name:50} | {goals:>5} | {median:9.1f} | {p99:6.1f} | {mark:15} |")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
