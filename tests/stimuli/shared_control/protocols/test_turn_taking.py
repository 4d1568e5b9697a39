"""Algorithm 4's turn taking (Sec. 6.5, Sec. 6.7) on a real point robot, driven by a fake clock:
the idle hand-over, the countdown, the autonomy's turn (s* or beta toward g'), the Control
condition, the frozen belief, and a scripted human who completes the trial."""

from __future__ import annotations

import itertools
import json
import math
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from stimuli.geometry import wrap_pi
from stimuli.interfaces.devices import HARD_PUFF, SOFT_PUFF
from stimuli.interfaces.mapping import NONE
from stimuli.shared_control.interface_layer import InterfaceAssist
from stimuli.shared_control.protocols.turn_taking import (
    TurnStep,
    TurnTaking,
    TurnTakingParameters,
    _entry,
)
from stimuli.specs.shared_control import InterfaceSpec
from stimuli.worlds.base import Command
from stimuli.worlds.point_robot import PointRobotModes, pose_to_cell

DT = 0.05
# Goals A and B both lie to the right of the start (+x is uninformative between them), C up.
GOALS: list[dict[str, Any]] = [
    {"x": 0.85, "y": 0.8, "theta": 0.0, "name": "A"},
    {"x": 0.85, "y": 0.2, "theta": 0.0, "name": "B"},
    {"x": 0.5, "y": 0.9, "theta": math.pi / 2, "name": "C"},
]
A = 0
PUSH = Command(velocity=(1.0, 0.0, 0.0))
IDLE = Command()

Human = Callable[[float, PointRobotModes, TurnStep | None], tuple[str, Command]]


def make_world(**overrides: Any) -> PointRobotModes:
    spec: dict[str, Any] = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.15, "y": 0.5, "theta": 0.0},
        "goals": GOALS,
        "timeLimit": None,
        "initialMode": 0,
        **overrides,
    }
    return PointRobotModes.from_spec(spec)


def make(
    world: PointRobotModes | None = None, prior: list[float] | None = None, **parameters: Any
) -> tuple[PointRobotModes, TurnTaking]:
    w = make_world() if world is None else world
    return w, TurnTaking.from_world(w, TurnTakingParameters(**parameters), prior=prior)


def run(
    world: PointRobotModes,
    machine: TurnTaking,
    human: Human,
    seconds: float,
    start: int = 0,
    until: Callable[[TurnStep], bool] | None = None,
) -> list[TurnStep]:
    """Ticks at now = i * DT (exact multiples: no clock drift), each stepping the world."""
    steps: list[TurnStep] = []
    last: TurnStep | None = None
    for i in range(start, start + round(seconds / DT)):
        now = i * DT
        phi_m, command = human(now, world, last)
        last = machine.tick(now, DT, phi_m, command)
        steps.append(last)
        json.dumps(last.internals)
        world.step(last.command, DT)
        if world.done or (until is not None and until(last)):
            break
    return steps


def push_until(stop: float) -> Human:
    def human(now: float, world: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
        return (SOFT_PUFF, PUSH) if now < stop - 1e-9 else (NONE, IDLE)

    return human


def idle(now: float, world: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
    return NONE, IDLE


def first(steps: list[TurnStep], event: str) -> tuple[int, TurnStep]:
    for i, step in enumerate(steps):
        if event in step.internals["events"]:
            return i, step
    raise AssertionError(f"no {event!r} event")


# -- transitions ---------------------------------------------------------------------------------


def test_idle_hands_over_after_idle_s_then_counts_down_for_countdown_s() -> None:
    world, machine = make()
    steps = run(world, machine, push_until(0.5), 7.0)
    # Last action at t = 0.45: the countdown starts at 1.95, the autonomy at 5.45.
    i, countdown = first(steps, "countdown")
    assert [s.turn for s in steps[:i]] == ["human"] * i
    assert countdown.turn == "countdown" and countdown.internals["time"] == pytest.approx(1.95)
    assert countdown.internals["countdown_left"] == pytest.approx(3.5)
    j, autonomy = first(steps, "autonomy_turn")
    assert autonomy.internals["time"] == pytest.approx(5.45)
    lefts = [s.internals["countdown_left"] for s in steps[i:j]]
    assert all(a > b for a, b in itertools.pairwise(lefts))
    progress = [s.internals["countdown_progress"] for s in steps[i:j]]
    assert progress[0] == 0.0 and 0.95 < progress[-1] < 1.0
    # The robot stands still during the countdown.
    assert all(s.command.velocity == (0.0, 0.0, 0.0) and not s.command.actions for s in steps[i:j])
    assert steps[i - 1].internals["idle_left"] == pytest.approx(0.05)


@pytest.mark.parametrize("idle_s, countdown_s", [(2.0, 3.0), (1.5, 0.0)])
def test_idle_and_countdown_are_configurable(idle_s: float, countdown_s: float) -> None:
    world, machine = make(idle_s=idle_s, countdown_s=countdown_s)
    steps = run(world, machine, push_until(0.5), 8.0)
    assert first(steps, "countdown")[1].internals["time"] == pytest.approx(0.45 + idle_s)
    _, autonomy = first(steps, "autonomy_turn")
    assert autonomy.internals["time"] == pytest.approx(0.45 + idle_s + countdown_s)


def test_waiting_at_the_start_of_a_turn_keeps_the_turn() -> None:
    """Sec. 6.7.1: "At the beginning of the subject's turn they were allowed to wait"."""
    world, machine = make()
    steps = run(world, machine, idle, 20.0)
    assert {s.turn for s in steps} == {"human"}
    assert steps[-1].internals["idle"] is None
    world, machine = make(require_action=False)
    steps = run(world, machine, idle, 6.0)
    assert first(steps, "autonomy_turn")[1].internals["time"] == pytest.approx(5.0)


def test_any_action_in_the_countdown_gives_the_turn_back() -> None:
    world, machine = make()

    def human(now: float, w: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
        if now < 0.5 - 1e-9 or abs(now - 3.0) < 1e-9:
            return SOFT_PUFF, PUSH
        return NONE, IDLE

    steps = run(world, machine, human, 9.0)
    i, cancelled = first(steps, "countdown_cancelled")
    assert cancelled.turn == "human" and cancelled.internals["time"] == pytest.approx(3.0)
    assert steps[i - 1].turn == "countdown"
    assert cancelled.command.velocity[0] > 0.0  # the action takes effect in the same tick
    # The idle clock restarts from that action: countdown at 4.5, autonomy at 8.0.
    later = steps[i:]
    assert first(later, "countdown")[1].internals["time"] == pytest.approx(4.5)
    assert first(later, "autonomy_turn")[1].internals["time"] == pytest.approx(8.0)


def test_the_autonomy_turn_ends_on_arrival_in_s_star() -> None:
    world, machine = make()
    steps = run(world, machine, push_until(0.5), 20.0)
    i, start = first(steps, "autonomy_turn")
    j, back = first(steps, "arrived")
    assert all(s.turn == "autonomy" for s in steps[i:j])
    assert back.turn == "human" and "human_turn" in back.internals["events"]
    assert back.internals["human_turns"] == 2 and back.internals["autonomy_turns"] == 1
    plan = machine.plan
    assert plan is not None and plan.strategy == "disambiguate" and plan.choice is not None
    # The robot sits in s*'s cell and mode, within the arrival tolerance of the target pose.
    assert tuple(world.discrete_state()) == plan.choice.coordinates
    x, y, theta = world.pose
    assert abs(x - plan.target[0]) <= machine.tolerance[0]
    assert abs(y - plan.target[1]) <= machine.tolerance[1]
    assert abs(wrap_pi(theta - plan.target[2])) <= machine.tolerance[2]
    # Mode switches on the first tick, as the paradigm's shortest path; all axes move.
    assert start.command.actions == machine.mdp.switching.path(plan.start_mode, plan.mode)
    assert all(not s.command.actions for s in steps[i + 1 : j])
    assert all(s.command.all_axes for s in steps[i:j])
    assert j - i < round(3.0 / DT)


def test_the_belief_is_frozen_in_the_autonomy_turn_and_updated_in_the_human_turn() -> None:
    world, machine = make()
    updates: list[int] = []

    def human(now: float, w: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
        updates.append(machine.inference.updates)
        if last is not None and last.turn == "autonomy":
            return SOFT_PUFF, PUSH  # ignored
        return (SOFT_PUFF, PUSH) if now < 0.5 - 1e-9 else (NONE, IDLE)

    steps = run(world, machine, human, 8.0)
    i, _ = first(steps, "autonomy_turn")
    j, _ = first(steps, "arrived")
    frozen = [s.internals["belief"] for s in steps[i:j]]
    assert all(b == frozen[0] for b in frozen)
    assert updates[i + 1] == updates[j]
    ignored = steps[i + 1 : j]
    assert ignored and all(s.internals["human_input_ignored"] for s in ignored)
    # The human's push does not reach the world during the autonomy's turn.
    for s in ignored:
        assert s.command.velocity == pytest.approx(s.internals["u_a"], abs=1e-6)
    assert steps[j].internals["belief_updated"]  # the push counts again once the turn is back


def test_per_action_evidence_counts_one_update_per_cell() -> None:
    world, machine = make()
    steps = run(world, machine, push_until(1.0), 1.0)
    cells = {tuple(s.internals["state"]) for s in steps}
    assert (
        machine.inference.updates == len(cells) == sum(s.internals["belief_updated"] for s in steps)
    )
    world, machine = make(evidence="per-tick")
    run(world, machine, push_until(1.0), 1.0)
    assert machine.inference.updates == round(1.0 / DT)


def test_informative_actions_move_the_belief() -> None:
    """A soft puff in Vertical mode halfway between A (up) and B (down) is evidence against B
    (C is up too)."""
    world, machine = make(make_world(start={"x": 0.85, "y": 0.5, "theta": 0.0}, initialMode=1))
    human = push_until(0.5)

    def up(now: float, w: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
        phi, command = human(now, w, last)
        return phi, Command(
            velocity=(0.0, command.velocity[0], 0.0)
        ) if command.velocity else command

    steps = run(world, machine, up, 0.5)
    belief = steps[-1].internals["belief"]
    assert belief[1] < 0.05 and belief[A] == pytest.approx(belief[2], abs=0.05)
    assert steps[-1].internals["alpha"] == pytest.approx(0.8)  # rho3: p(g') > 1.2 / 3


# -- Lines 12-16 --------------------------------------------------------------------------------


def test_a_uniform_belief_nudges_into_s_star() -> None:
    world, machine = make(require_action=False)
    s0 = machine.state_index()
    expected = machine.disambiguation.best_state(s0, np.full(3, 1 / 3), "local", 1)
    steps = run(world, machine, idle, 10.0, until=lambda s: "arrived" in s.internals["events"])
    _, start = first(steps, "autonomy_turn")
    nudge = start.internals["nudge"]
    assert start.internals["entropy"] == pytest.approx(math.log2(3))
    assert start.internals["entropy"] > machine.kappa
    assert nudge["strategy"] == "disambiguate" and nudge["kind"] == expected.nudge
    assert nudge["s_star"]["state"] == expected.state
    assert nudge["s_star"]["cell"] == list(expected.coordinates[:3])
    assert nudge["s_star"]["mode"] == expected.coordinates[3] == nudge["mode"]
    assert nudge["s_star"]["D"] == pytest.approx(expected.metric, abs=1e-6)
    assert tuple(world.discrete_state()) == expected.coordinates


def test_a_confident_belief_moves_beta_toward_g_prime_in_the_same_mode() -> None:
    world, machine = make(prior=[0.96, 0.02, 0.02], require_action=False, beta=0.25)
    assert machine.inference.belief[A] == pytest.approx(0.96)
    start = world.pose
    steps = run(world, machine, idle, 10.0, until=lambda s: "arrived" in s.internals["events"])
    _, begin = first(steps, "autonomy_turn")
    nudge = begin.internals["nudge"]
    assert begin.internals["entropy"] < machine.kappa
    assert nudge["strategy"] == "goal" and nudge["kind"] == "location" and nudge["goals"] == [A]
    assert nudge["mode"] == nudge["start_mode"] == 0 and not begin.command.actions
    goal = (GOALS[A]["x"], GOALS[A]["y"], GOALS[A]["theta"])
    target = tuple(s + 0.25 * (g - s) for s, g in zip(start, goal, strict=True))
    assert [nudge["target"][k] for k in ("x", "y", "theta")] == pytest.approx(target, abs=1e-6)
    assert world.mode == 0
    assert world.pose == pytest.approx(target, abs=machine.tolerance[0])
    # The path is the straight line from the start to the target.
    direction = np.subtract(target, start)
    offset = np.subtract(world.pose, start)
    assert abs(direction[0] * offset[1] - direction[1] * offset[0]) < 1e-9


@pytest.mark.parametrize("kappa, strategy", [(0.3, "disambiguate"), (0.4, "goal")])
def test_kappa_decides_between_the_two_strategies(kappa: float, strategy: str) -> None:
    prior = [0.94, 0.03, 0.03]  # H = 0.393 bits
    world, machine = make(prior=prior, require_action=False, kappa=kappa)
    steps = run(world, machine, idle, 5.1)
    assert steps[-1].internals["nudge"]["strategy"] == strategy


def test_the_default_kappa_is_half_the_maximum_entropy() -> None:
    _, machine = make()
    assert machine.kappa == pytest.approx(0.5 * math.log2(3))
    assert machine.to_json()["kappa_bits"] == pytest.approx(0.5 * math.log2(3))


# -- the Control condition -----------------------------------------------------------------------


def control_plan(seed: int, prior: list[float] | None = None) -> tuple[PointRobotModes, Any]:
    world, machine = make(prior=prior, condition="control", require_action=False, seed=seed)
    run(world, machine, idle, 10.0, until=lambda s: "arrived" in s.internals["events"])
    return world, machine.plan


def test_control_nudges_toward_the_mean_of_the_tied_goals_within_the_neighbourhood() -> None:
    world, plan = control_plan(0)
    assert plan.strategy == "control" and plan.kappa is None and plan.goals == (0, 1, 2)
    mean = (np.mean([g["x"] for g in GOALS]), np.mean([g["y"] for g in GOALS]))
    assert plan.goal_pose[:2] == pytest.approx(mean)
    start, target = np.array(plan.start), np.array(plan.target)
    towards = np.array(mean) - start[:2]
    moved = target[:2] - start[:2]
    assert np.linalg.norm(moved) > 0.0
    assert abs(towards[0] * moved[1] - towards[1] * moved[0]) < 1e-9 and towards @ moved > 0
    assert target[2] == start[2] and plan.mode == plan.start_mode == 0  # heading, mode held
    assert 0.0 <= plan.distance < plan.distance_max
    assert np.linalg.norm(moved / 0.1) == pytest.approx(plan.distance)
    cell, end = pose_to_cell(plan.start, world.grid), pose_to_cell(plan.target, world.grid)
    assert abs(end.ix - cell.ix) <= 1 and abs(end.iy - cell.iy) <= 1
    assert world.pose == pytest.approx(plan.target, abs=0.005)


def test_control_is_deterministic_per_seed_and_follows_g_prime() -> None:
    assert control_plan(3)[1].target == control_plan(3)[1].target
    assert control_plan(3)[1].distance != control_plan(4)[1].distance
    distances = [control_plan(seed)[1].distance for seed in range(20)]
    # Uniform on [0, d_max): spread over the range.
    assert min(distances) < 0.3 * max(distances)
    _, plan = control_plan(0, prior=[0.1, 0.8, 0.1])
    assert plan.goals == (1,)
    moved = np.subtract(plan.target[:2], plan.start[:2])
    towards = np.subtract((GOALS[1]["x"], GOALS[1]["y"]), plan.start[:2])
    assert abs(towards[0] * moved[1] - towards[1] * moved[0]) < 1e-9 and towards @ moved > 0


# -- the trial ends in the human's turn ------------------------------------------------------------


def test_the_autonomy_stops_short_of_the_goal_region() -> None:
    near = make_world(start={"x": 0.78, "y": 0.8, "theta": 0.0})
    world, machine = make(near, prior=[0.98, 0.01, 0.01], require_action=False, beta=1.0)
    run(world, machine, idle, 10.0, until=lambda s: "arrived" in s.internals["events"])
    plan = machine.plan
    assert plan is not None and plan.strategy == "goal" and plan.kept < 1.0
    assert not world.done
    distance = math.hypot(world.x - GOALS[A]["x"], world.y - GOALS[A]["y"])
    assert world.spec.positionThreshold < distance < 0.03 + world.spec.positionThreshold
    world, machine = make(
        make_world(start={"x": 0.78, "y": 0.8, "theta": 0.0}),
        prior=[0.98, 0.01, 0.01],
        require_action=False,
        beta=1.0,
        end_in_human_turn=False,
    )
    run(world, machine, idle, 10.0)
    assert world.done and world.success  # what the guard prevents


def test_entry_into_a_success_region() -> None:
    goal = (1.0, 0.0, 0.0)
    assert _entry((0.0, 0.0, 0.0), (2.0, 0.0, 0.0), goal, 0.1, 0.5) == pytest.approx(0.45)
    assert _entry((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), goal, 0.1, 0.5) is None
    assert _entry((0.0, 0.0, 2.0), (2.0, 0.0, 0.0), goal, 0.1, 0.5) is None  # heading off
    # Position inside on [0.45, 0.55], heading on [0.75, 1.25]: never both.
    assert _entry((0.0, 0.0, 2.0), (2.0, 0.0, -2.0), goal, 0.1, 0.5) is None
    # Position from 0.9, heading from 1.5 / 1.6: the later one counts.
    assert _entry((0.0, 0.0, 2.0), (1.0, 0.0, -1.6), goal, 0.1, 0.5) == pytest.approx(1.5 / 1.6)
    assert _entry((0.0, 0.0, 2.0), (1.0, 0.0, -2.5), goal, 0.1, 0.5) == pytest.approx(0.9)
    # Across the +-pi seam: from 3.0 rad by +0.5 reaches -2.78, no region at 0 rad.
    assert _entry((1.0, 0.0, 3.0), (0.0, 0.0, 0.5), goal, 0.1, 0.5) is None
    assert _entry((1.0, 0.0, 3.0), (0.0, 0.0, 0.5), (1.0, 0.0, -3.0), 0.1, 0.1) == pytest.approx(
        (2 * math.pi - 6.0 - 0.1) / 0.5
    )


# -- end to end ---------------------------------------------------------------------------------


def scripted_human(goal: int, push_s: float) -> Human:
    """Pushes toward ``goal`` along the active mode's axis, switching modes when that axis is
    done (one hard puff, then a tick without), for ``push_s`` seconds; then idles until the
    autonomy has had its turn, and then drives to the goal."""
    target = (GOALS[goal]["x"], GOALS[goal]["y"], GOALS[goal]["theta"])
    tolerances = (0.02, 0.02, 0.1)
    memory = {"switched": False, "served": False}

    def human(now: float, world: PointRobotModes, last: TurnStep | None) -> tuple[str, Command]:
        if last is not None and last.turn == "autonomy":
            memory["served"] = True
        if now >= push_s - 1e-9 and not memory["served"]:
            return NONE, IDLE
        errors = (
            target[0] - world.x,
            target[1] - world.y,
            wrap_pi(target[2] - world.theta),
        )
        axis = next(iter(world.mode_axes[world.mode]))
        if abs(errors[axis]) > tolerances[axis]:
            memory["switched"] = False
            velocity = [0.0, 0.0, 0.0]
            velocity[axis] = math.copysign(1.0, errors[axis])
            return SOFT_PUFF if errors[axis] > 0 else "soft_sip", Command(velocity=tuple(velocity))
        if memory["switched"]:
            memory["switched"] = False
            return NONE, IDLE
        memory["switched"] = True
        return HARD_PUFF, Command(actions=("mode_next",))

    return human


def play(condition: str, goal: int) -> tuple[PointRobotModes, list[TurnStep]]:
    # Only the true goal ends the trial (g_true among distractors, Sec. 6.7.3).
    world, machine = make(make_world(targetGoal=goal), condition=condition)
    steps = run(world, machine, scripted_human(goal, 1.0), 60.0)
    return world, steps


@pytest.mark.parametrize("goal", [0, 1, 2])
@pytest.mark.parametrize("condition", ["disambiguation", "control"])
def test_a_scripted_human_completes_the_trial_around_an_autonomy_turn(
    condition: str, goal: int
) -> None:
    world, steps = play(condition, goal)
    assert world.done and world.success and world.goal == goal
    turns = [s.turn for s in steps]
    assert "autonomy" in turns and turns[0] == turns[-1] == "human"
    i, start = first(steps, "autonomy_turn")
    j, back = first(steps, "arrived")
    assert i < j and back.turn == "human"
    strategy = start.internals["nudge"]["strategy"]
    if condition == "control":
        assert strategy == "control"
    else:
        # +x from the start is the same action for every goal: still uncertain, so s*.
        assert start.internals["entropy"] > start.internals["kappa"]
        assert strategy == "disambiguate"
    # The human's actions after the autonomy's turn leave the true goal the most probable one
    # (or tied with a goal they never told apart from it).
    belief = steps[-1].internals["belief"]
    assert belief[goal] == pytest.approx(max(belief), abs=1e-3)
    assert play(condition, goal)[1][-1].internals == steps[-1].internals  # deterministic


# -- the live loop's entry point and JSON --------------------------------------------------------


def test_step_measures_phi_m_from_the_command_or_the_interface_layer() -> None:
    world, machine = make()
    assert machine.measured(PUSH) == SOFT_PUFF
    assert machine.measured(Command(velocity=(-1.0, 0.0, 0.0))) == "soft_sip"
    assert machine.measured(Command(velocity=(0.0, 1.0, 0.0))) == NONE  # not the active axis
    assert machine.measured(Command(actions=("mode_prev",))) == "hard_sip"
    out = machine.step(PUSH, DT)
    assert out.internals["phi_m"] == SOFT_PUFF and out.internals["belief_updated"]
    assert machine.step(IDLE, DT).internals["time"] == pytest.approx(DT)

    world = make_world()
    layer = InterfaceAssist(InterfaceSpec(), 3, "bidirectional-cyclic", None)
    machine = TurnTaking.from_world(world, interface=layer)
    assert machine.inference.user is layer.user
    out = machine.step(IDLE, DT, held=["ArrowUp"])
    assert out.internals["phi_m"] == SOFT_PUFF and out.internals["interface"]["phi_m"] == SOFT_PUFF
    assert out.command.velocity[0] > 0.0
    assert machine.to_json()["interface"]["device"] == "sip-and-puff"


def test_parameters_are_checked_and_round_trip() -> None:
    p = TurnTakingParameters(condition="control", idle_s=2.0, kappa=0.5, beta=0.5, seed=7)
    assert TurnTakingParameters.from_json(json.loads(json.dumps(p.to_json()))) == p
    for bad in (
        {"condition": "other"},
        {"idle_s": 0.0},
        {"countdown_s": -1.0},
        {"beta": 0.0},
        {"beta": 1.5},
        {"kappa": -0.1},
        {"goal_margin": 1.0},
        {"evidence": "sometimes"},
    ):
        with pytest.raises(ValueError):
            TurnTakingParameters(**bad)
    _, machine = make()
    config = json.loads(json.dumps(machine.to_json()))
    assert config["parameters"]["condition"] == "disambiguation"
    assert config["rho"] == pytest.approx({"rho1": 1.1 / 3, "rho2": 1.2 / 3, "rho3": 0.8})
    assert config["disambiguation"]["lambda"] == 1.0


# -- cost ------------------------------------------------------------------------------------------


def median_us(ticks: list[tuple[TurnTaking, float, str, Command]]) -> float:
    """The median cost of ``machine.tick(now, DT, phi_m, command)`` over ``ticks``."""
    costs = []
    for machine, now, phi_m, command in ticks:
        started = time.perf_counter()
        machine.tick(now, DT, phi_m, command)
        costs.append(time.perf_counter() - started)
    return statistics.median(costs) * 1e6


def test_tick_cost_per_state() -> None:
    """Median cost of one tick in each state (printed with ``pytest -s``); only the tick that
    plans the autonomy's turn (s*) may approach a millisecond."""
    _, machine = make()
    costs = {"human": median_us([(machine, i * DT, SOFT_PUFF, PUSH) for i in range(300)])}
    for label, prior in (
        ("autonomy, planning s*", None),
        ("autonomy, planning beta", [0.96, 0.02, 0.02]),
    ):
        fresh = [make(prior=prior, require_action=False, countdown_s=0.0)[1] for _ in range(50)]
        costs[label] = median_us([(m, 1.5, NONE, IDLE) for m in fresh])
    _, machine = make(require_action=False)
    machine.tick(1.5, DT, NONE, IDLE)
    assert machine.turn == "countdown"
    costs["countdown"] = median_us([(machine, 1.5 + i * 1e-3, NONE, IDLE) for i in range(300)])
    assert machine.tick(5.0, DT, NONE, IDLE).turn == "autonomy"
    costs["autonomy"] = median_us([(machine, 5.0 + i * 1e-4, NONE, IDLE) for i in range(300)])
    print("\n| state | median µs per tick |")
    print("|---|---|")
    for label, cost in costs.items():
        print(f"| {label} | {cost:.1f} |")
    assert max(costs["human"], costs["countdown"], costs["autonomy"]) < 1000.0
