"""``SharedControl`` on real worlds (point robot, 6-DoF arm): u_h -> p(t) -> g*, alpha -> u_f
(Sec. 5.5, eq. 5.8, Sec. 7.2), checked against the equations on the logged internals."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from server.core.experiment_file import ExperimentFileError, parse_experiment
from stimuli.registry import REGISTRY
from stimuli.shared_control.arbitration.tuning import Theta
from stimuli.shared_control.factory import make_inference, make_potential_field
from stimuli.shared_control.interface_layer import InterfaceAssist
from stimuli.shared_control.pipeline import Arbitration, SharedControl
from stimuli.specs.shared_control import InterfaceSpec, SharedControlSpec
from stimuli.worlds.base import Command, World

DT = 1.0 / 60.0
# A 6-DoF goal set: level and pointing forward (side grasp), and pointing down turned towards
# the object (top grasp), as in tests/stimuli/worlds/test_arm.py.
SIDE = [math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0]
YAW = math.atan2(-0.22, 0.30)
TOP = [0.0, -math.sin(YAW / 2), math.cos(YAW / 2), 0.0]
ARM_GOALS = [
    {"name": "mug", "position": [0.42, 0.18, 0.12], "orientation": SIDE},
    {"name": "box", "position": [0.30, -0.22, 0.12], "orientation": TOP},
]
# Goal A up and to the right of the start, goal B almost straight below it.
POINT_GOALS = [
    {"x": 0.7, "y": 0.6, "theta": 0.0, "name": "A"},
    {"x": 0.3, "y": 0.1, "theta": 0.0, "name": "B"},
]
INFERENCES = ["dynamic-field", "recursive-bayes", "memory-based", "confidence"]


def point_robot(**overrides: Any) -> World:
    entry = REGISTRY["point-robot-modes"]
    assert entry.world is not None
    data = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.2, "y": 0.5, "theta": 0.0},
        "goals": POINT_GOALS,
        "timeLimit": None,
        **overrides,
    }
    return entry.world(entry.spec.model_validate(data))


def arm(**overrides: Any) -> World:
    entry = REGISTRY["robot-arm-6dof"]
    assert entry.world is not None
    data = {"stimulusType": "robot-arm-6dof", "goals": ARM_GOALS, "timeLimit": None, **overrides}
    return entry.world(entry.spec.model_validate(data))


def shared(world: World, config: dict[str, Any], theta: Theta | None = None) -> SharedControl:
    return SharedControl(
        SharedControlSpec.model_validate(config),
        world.task_view,  # type: ignore[attr-defined]
        theta,
    )


def run(
    world: World, assist: SharedControl, command: Command, ticks: int
) -> list[tuple[Command, dict[str, Any]]]:
    """``ticks`` ticks of ``command`` through shared control into the world."""
    out = []
    for _ in range(ticks):
        assisted = assist.step(command, DT)
        world.step(assisted.command, DT)
        out.append((assisted.command, assisted.internals))
    return out


def check_tick(command: Command, tick: dict[str, Any], top: float, mode_axes: set[int]) -> None:
    """The per-tick invariants on the logged (6-digit) internals."""
    belief = np.array(tick["belief"])
    assert belief.sum() == pytest.approx(1.0, abs=1e-5)
    assert np.all(belief >= 0.0)
    assert tick["inferred_goal"] == int(np.argmax(belief))
    assert 0.0 <= tick["alpha"] <= top
    u_h, u_a, u_f = (np.array(tick[k]) for k in ("u_h", "u_a", "u_f"))
    assert all(u_h[k] == 0.0 for k in range(len(u_h)) if k not in mode_axes)
    alpha = tick["alpha"]
    # eq. 5.8, then saturation per axis; each logged value carries 5e-7 of rounding.
    expected = np.clip(alpha * u_a + (1.0 - alpha) * u_h, -1.0, 1.0)
    np.testing.assert_allclose(u_f, expected, rtol=0, atol=3e-6)
    np.testing.assert_allclose(command.velocity, u_f, rtol=0, atol=1e-6)
    assert command.all_axes


# -- the equations and invariants, every tick ------------------------------------------------


@pytest.mark.parametrize(
    ("arbitration", "top"),
    [
        ({"type": "probability", "preset": "chapter5"}, 0.7),
        ({"type": "probability", "rho": [0.5, 0.55, 0.9]}, 0.9),
        ({"type": "confidence", "preset": "max"}, None),
    ],
    ids=["chapter5", "rho", "confidence"],
)
@pytest.mark.parametrize("world_kind", ["point-robot", "arm"])
def test_every_tick_keeps_belief_alpha_and_the_blend(
    world_kind: str, arbitration: dict[str, Any], top: float | None
) -> None:
    world = point_robot() if world_kind == "point-robot" else arm()
    inference = {"type": "confidence"} if arbitration["type"] == "confidence" else {"tau": 1}
    assist = shared(world, {"inference": inference, "arbitration": arbitration})
    if top is None:
        assert assist.arbitration.theta is not None
        top = assist.arbitration.theta.theta3
    # Off-mode components too: u_h must drop them.
    raw = (0.9, -0.6, 0.4) if world_kind == "point-robot" else (0.8, -0.5, 0.3, 0.4, -0.2, 0.1)
    alphas = []
    for _ in range(120):
        mode_axes = set(world.task_view().mode_axes)  # type: ignore[attr-defined]
        assisted = assist.step(Command(raw), DT)
        check_tick(assisted.command, assisted.internals, top, mode_axes)
        alphas.append(assisted.internals["alpha"])
        world.step(assisted.command, DT)
    # The blend was exercised: the autonomy had a share on some ticks.
    assert max(alphas) > 0.05


def test_an_oversized_human_command_is_saturated_after_blending() -> None:
    world = point_robot(goals=[POINT_GOALS[0]])
    assist = shared(world, {"arbitration": {"preset": "chapter5"}})
    command, tick = run(world, assist, Command((2.0, 0.0, 0.0)), 1)[0]
    assert tick["u_h"][0] == 2.0 and tick["alpha"] == 0.7
    # One goal: alpha = rho3 = 0.7, and 0.7 u_a,x + 0.3 * 2.0 >= 0.6 + 0.7 * u_a,x > 1 for the
    # goal ahead (u_a,x > 0.58), so the x component saturates at 1.
    assert 0.7 * tick["u_a"][0] + 0.3 * 2.0 > 1.0
    assert tick["u_f"][0] == 1.0 and command.velocity[0] == 1.0
    check_tick(command, tick, 0.7, {0})


@pytest.mark.parametrize(
    "command",
    [Command(), Command((0.0, 0.0, 0.0)), Command((0.0, 1.0, -1.0))],
    ids=["empty", "zero", "off-mode only"],
)
def test_without_a_human_command_alpha_and_u_f_are_zero(command: Command) -> None:
    world = point_robot(goals=[POINT_GOALS[0]])  # one goal: alpha would be rho3 if moving
    assist = shared(world, {"arbitration": {"preset": "chapter5"}})
    start = world.task_view().position.copy()  # type: ignore[attr-defined]
    for assisted, tick in run(world, assist, command, 30):
        assert tick["u_h"] == [0.0, 0.0, 0.0]
        assert tick["alpha"] == 0.0 and tick["u_f"] == [0.0, 0.0, 0.0]
        assert assisted.velocity == (0.0, 0.0, 0.0)
        assert any(tick["u_a"])  # the autonomy had somewhere to go, and was not let
    np.testing.assert_array_equal(world.task_view().position, start)  # type: ignore[attr-defined]


def test_u_h_is_the_command_restricted_to_the_active_mode() -> None:
    world = point_robot()
    assist = shared(world, {})
    raw = (0.5, -0.25, 0.75)
    seen = []
    for mode in range(3):
        assert world.task_view().mode == mode  # type: ignore[attr-defined]
        seen.append(assist.step(Command(raw), DT).internals["u_h"])
        world.step(Command((), ("mode_next",)), DT)
    assert seen == [[0.5, 0.0, 0.0], [0.0, -0.25, 0.0], [0.0, 0.0, 0.75]]

    six = arm(interface="joystick-2axis")  # Fig. 5.5: {x, y}, {x, z}, {yaw, pitch}, {roll}
    assist = shared(six, {})
    raw6 = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)
    seen = []
    for _ in range(4):
        seen.append(assist.step(Command(raw6), DT).internals["u_h"])
        six.step(Command((), ("mode_next",)), DT)
    assert seen == [
        [0.1, 0.2, 0.0, 0.0, 0.0, 0.0],
        [0.1, 0.0, 0.3, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.5, 0.6],
        [0.0, 0.0, 0.0, 0.4, 0.0, 0.0],
    ]


@pytest.mark.parametrize(
    ("arbitration", "rho3"),
    [({"preset": "chapter5"}, 0.7), ({"preset": "chapter6"}, 0.8), ({"rho": [0.2, 0.5, 0.9]}, 0.9)],
)
def test_with_one_goal_alpha_is_rho3_whenever_the_human_moves(
    arbitration: dict[str, Any], rho3: float
) -> None:
    world = point_robot(goals=[POINT_GOALS[0]])
    assist = shared(world, {"arbitration": arbitration})
    for i in range(60):
        command = Command((1.0, 0.0, 0.0)) if i % 3 else Command()
        tick = assist.step(command, DT).internals
        assert tick["belief"] == [1.0] and tick["inferred_goal"] == 0
        assert tick["alpha"] == (rho3 if i % 3 else 0.0)
        world.step(Command((1.0, 0.0, 0.0)), DT)


@pytest.mark.parametrize(("robot", "goal", "sign"), [(-170, 170, -1.0), (170, -170, 1.0)])
def test_the_planar_heading_takes_the_short_way_round(robot: int, goal: int, sign: float) -> None:
    world = point_robot(
        start={"x": 0.2, "y": 0.5, "theta": math.radians(robot)},
        goals=[{"x": 0.7, "y": 0.5, "theta": math.radians(goal)}],
        initialMode=2,
    )
    assist = shared(world, {})
    # goal - robot = 340 deg (-170 -> 170), the short way -20 deg = -pi/9 rad; the field of one
    # goal is the difference itself (-pi/9 rad/s, under the pi/4 cap), over the pi/4 rad/s
    # limit: -(pi/9)/(pi/4) = -4/9.
    u_a = assist.autonomy(world.task_view())  # type: ignore[attr-defined]
    assert u_a[0, 2] == pytest.approx(sign * 4.0 / 9.0, abs=1e-12)
    tick = assist.step(Command((0.0, 0.0, sign)), DT).internals
    assert tick["u_a"][2] == pytest.approx(sign * 4.0 / 9.0, abs=1e-6)
    assert tick["u_f"][2] * sign > 0


@pytest.mark.parametrize(
    ("initial_mode", "push", "goal", "off_axis", "towards"),
    [(0, (1.0, 0.0, 0.0), 0, 1, +1.0), (1, (0.0, -1.0, 0.0), 1, 0, +1.0)],
    ids=["+x towards A", "-y towards B"],
)
def test_pushing_towards_a_goal_infers_it_and_the_blend_moves_off_mode_towards_it(
    initial_mode: int, push: tuple[float, ...], goal: int, off_axis: int, towards: float
) -> None:
    world = point_robot(initialMode=initial_mode)
    assist = shared(world, {"inference": {"type": "dynamic-field", "tau": 1}})
    start = world.task_view().position.copy()  # type: ignore[attr-defined]
    ticks = run(world, assist, Command(push), 90)
    final = ticks[-1][1]
    assert final["inferred_goal"] == goal and final["belief"][goal] > 0.8
    assert final["alpha"] > 0.0
    moved = world.task_view().position - start  # type: ignore[attr-defined]
    # A is at +0.1 in y from the start, B at +0.1 in x: the autonomy's share moved the robot
    # along an axis the human could not move in this mode, towards the inferred goal.
    assert towards * moved[off_axis] > 0.005
    assert all(t["u_h"][off_axis] == 0.0 for _, t in ticks)
    assert any(towards * c.velocity[off_axis] > 0 for c, _ in ticks)


def test_the_chapter6_preset_scales_rho_by_the_number_of_goals() -> None:
    two = shared(point_robot(), {"arbitration": {"preset": "chapter6"}})
    # (1.1/2, 1.2/2, 0.8) = (0.55, 0.6, 0.8)
    assert two.describe()["arbitration"]["rho"] == pytest.approx(
        {"rho1": 0.55, "rho2": 0.6, "rho3": 0.8}
    )
    four_goals = [{"x": 0.1 + 0.2 * i, "y": 0.9, "theta": 0.0} for i in range(4)]
    four = shared(point_robot(goals=four_goals), {"arbitration": {"preset": "chapter6"}})
    # (1.1/4, 1.2/4, 0.8) = (0.275, 0.3, 0.8)
    assert four.describe()["arbitration"]["rho"] == pytest.approx(
        {"rho1": 0.275, "rho2": 0.3, "rho3": 0.8}
    )
    # Half-way up the ramp of two goals: 0.8 (0.575 - 0.55) / (0.6 - 0.55) = 0.4.
    assert two.arbitration.alpha(0.575, 0.0) == pytest.approx(0.4)
    assert two.arbitration.alpha(0.55, 0.0) == 0.0 and two.arbitration.alpha(0.61, 0.0) == 0.8
    # The default is chapter 5's: (1.2/2, 1.4/2, 0.7).
    default = Arbitration(SharedControlSpec().arbitration, 2)
    assert default.to_json()["rho"] == pytest.approx({"rho1": 0.6, "rho2": 0.7, "rho3": 0.7})


def test_a_tuned_theta_replaces_the_arbitrations_own() -> None:
    theta = Theta(0.1, 0.2, 0.3)
    assist = shared(point_robot(), {"arbitration": {"type": "confidence", "tuned": True}}, theta)
    assert assist.describe()["arbitration"]["theta"] == theta.to_json()
    plain = shared(point_robot(), {"arbitration": {"type": "confidence", "preset": "min"}})
    assert plain.describe()["arbitration"]["theta"] != theta.to_json()


# -- resume and description ------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["dynamic-field", "recursive-bayes"])
def test_restore_continues_from_a_logged_belief(kind: str) -> None:
    world = point_robot()
    first = shared(world, {"inference": {"type": kind}})
    logged = run(world, first, Command((1.0, 0.0, 0.0)), 40)[-1][1]
    assert logged["belief"][0] > 0.6  # far from the uniform 0.5
    second = shared(world, {"inference": {"type": kind}})
    np.testing.assert_allclose(second.inference.belief, [0.5, 0.5])
    second.restore(logged)
    np.testing.assert_allclose(second.inference.belief, logged["belief"], atol=1e-12)
    # Both continue alike from the same world state (up to the log's 6-digit rounding).
    ahead = first.step(Command((1.0, 0.0, 0.0)), DT).internals["belief"]
    resumed = second.step(Command((1.0, 0.0, 0.0)), DT).internals["belief"]
    np.testing.assert_allclose(resumed, ahead, atol=1e-5)


def test_restore_ignores_a_belief_that_does_not_fit_and_normalises_one_that_does() -> None:
    assist = shared(point_robot(), {})
    for junk in ({}, {"belief": None}, {"belief": [1.0]}, {"belief": [0.0, 0.0]}):
        assist.restore(junk)
        np.testing.assert_allclose(assist.inference.belief, [0.5, 0.5])
    assist.restore({"belief": [3.0, 1.0]})  # 3/4, 1/4
    np.testing.assert_allclose(assist.inference.belief, [0.75, 0.25])
    for kind in INFERENCES:
        other = shared(point_robot(), {"inference": {"type": kind}})
        other.restore({"belief": [0.2, 0.8]})
        np.testing.assert_allclose(other.inference.belief, [0.2, 0.8])


@pytest.mark.parametrize(
    "config",
    [
        {},
        {"inference": {"type": "recursive-bayes", "switchRate": 0.1}, "autonomy": {"mu": 300}},
        {"inference": {"type": "memory-based"}, "arbitration": {"preset": "chapter6"}},
        {"inference": {"type": "confidence"}, "arbitration": {"type": "confidence"}},
        {"arbitration": {"type": "none"}},
    ],
    ids=["default", "recursive-bayes", "memory-based", "confidence", "none"],
)
def test_describe_round_trips_through_json(config: dict[str, Any]) -> None:
    for world in (point_robot(), arm()):
        assist = shared(world, config)
        assist.step(Command((1.0,) * len(world.control_axes)), DT)
        description = assist.describe()
        assert json.loads(json.dumps(description, allow_nan=False)) == description
        assert set(description) == {"inference", "autonomy", "arbitration"}


def test_describe_includes_the_interface_layer() -> None:
    world = point_robot()
    spec = SharedControlSpec.model_validate({"interface": {}, "arbitration": {"type": "none"}})
    assert spec.interface is not None
    layer = InterfaceAssist(spec.interface, 3, "bidirectional-cyclic", 0)
    assist = SharedControl(spec, world.task_view, None, layer)  # type: ignore[attr-defined]
    assisted = assist.step(Command(), DT, held=["ArrowUp"])
    description = assist.describe()
    assert json.loads(json.dumps(description, allow_nan=False)) == description
    assert description["interface"]["device"] == "sip-and-puff"
    assert description["arbitration"] == {"type": "none"}
    # ArrowUp is a soft puff: movePos in the x mode, passed by arbitration "none" (alpha 0).
    assert assisted.internals["interface"]["phi_m"] == "soft_puff"
    assert assisted.internals["alpha"] == 0.0 and assisted.command.velocity == (1.0, 0.0, 0.0)


@pytest.mark.parametrize("kind", INFERENCES)
def test_every_inference_runs_300_ticks_on_the_arm_without_nan(kind: str) -> None:
    world = arm()
    arbitration = {"type": "confidence"} if kind == "confidence" else {"preset": "chapter5"}
    assist = shared(world, {"inference": {"type": kind}, "arbitration": arbitration})
    top = 0.5 if kind == "confidence" else 0.7  # theta3 of "mid", rho3 of chapter 5
    rng = np.random.default_rng(3)
    moved = 0
    for i in range(300):
        raw = tuple(float(v) for v in rng.uniform(-1.0, 1.0, 6)) if i % 40 < 30 else ()
        actions = ("mode_next",) if i % 50 == 49 else ()
        mode_axes = set(world.task_view().mode_axes)  # type: ignore[attr-defined]
        assisted = assist.step(Command(raw, actions), DT)
        tick = assisted.internals
        values = [v for key in ("belief", "u_h", "u_a", "u_f") for v in tick[key]]
        assert all(math.isfinite(v) for v in [*values, tick["alpha"], tick["p_star"]])
        check_tick(assisted.command, tick, top, mode_axes)
        moved += bool(any(assisted.command.velocity))
        world.step(assisted.command, DT)
        assert np.isfinite(world.task_view().position).all()  # type: ignore[attr-defined]
    assert moved > 100
    json.dumps(assist.describe(), allow_nan=False)


# -- factory errors ---------------------------------------------------------------------------


def test_the_factory_refuses_unknown_and_invalid_parameters_by_name() -> None:
    with pytest.raises(ValueError, match=r"inference 'recursive-bayes' has no parameter 'tau'"):
        make_inference("recursive-bayes", {"tau": 3}, 2)
    with pytest.raises(ValueError, match=r"unknown inference 'kalman'"):
        make_inference("kalman", {}, 2)
    with pytest.raises(ValueError, match=r"inference 'dynamic-field': switch_probability"):
        make_inference("dynamic-field", {"switchProbability": 2}, 2)
    with pytest.raises(ValueError, match=r"no parameter 'translationalDims'"):
        make_inference("dynamic-field", {"translationalDims": 3}, 2)  # the world sets it
    with pytest.raises(ValueError, match=r"autonomy 'potential-field' has no parameter 'gain'"):
        make_potential_field({"gain": 1}, {})
    with pytest.raises(ValueError, match=r"autonomy 'potential-field': mu must be"):
        make_potential_field({"mu": 0}, {})
    # camelCase and snake_case reach the same keyword.
    camel = make_inference("recursive-bayes", {"switchRate": 0.2}, 2)
    snake = make_inference("recursive-bayes", {"switch_rate": 0.2}, 2)
    assert camel.to_json() == snake.to_json()  # type: ignore[attr-defined]
    assert camel.to_json()["switch_rate"] == 0.2  # type: ignore[attr-defined]


def test_a_bad_inference_parameter_is_refused_with_its_json_path() -> None:
    with pytest.raises(ValidationError) as caught:
        SharedControlSpec.model_validate({"inference": {"type": "recursive-bayes", "tau": 3}})
    assert caught.value.errors()[0]["loc"] == ("inference",)
    document = {
        "blocks": [
            {
                "trials": [
                    {
                        "stimulusType": "point-robot-modes",
                        "goals": POINT_GOALS,
                        "sharedControl": {"inference": {"type": "recursive-bayes", "tau": 3}},
                    }
                ]
            }
        ]
    }
    with pytest.raises(ExperimentFileError) as refused:
        parse_experiment(document, "assisted.json")
    [(path, message)] = refused.value.problems
    assert path == "blocks[0].trials[0].sharedControl.inference"
    assert "no parameter 'tau'" in message
    # The same file with a parameter the scheme has loads.
    document["blocks"][0]["trials"][0]["sharedControl"] = {
        "inference": {"type": "recursive-bayes", "switchRate": 0.1}
    }
    assert len(parse_experiment(document, "assisted.json").trials) == 1


def test_an_interface_layer_spec_is_checked_on_load_too() -> None:
    with pytest.raises(ValidationError) as caught:
        InterfaceSpec.model_validate({"device": "joystick"})
    assert caught.value.errors()[0]["loc"] == ("device",)
