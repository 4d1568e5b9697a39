"""The arm worlds: RemoteHRI's planar arm (``robot-arm``) and the 6-DoF arm (``robot-arm-6dof``)."""

from __future__ import annotations

import itertools
import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from stimuli.geometry import quat_error, quat_from_axis_angle, quat_mul
from stimuli.registry import REGISTRY
from stimuli.specs.active import RobotArmSpec
from stimuli.specs.arm6 import Arm6DofSpec
from stimuli.worlds.arm_6dof import Arm6Dof
from stimuli.worlds.arm_common import CONTACT_TOLERANCE, INTEGRATION_STEP
from stimuli.worlds.arm_kinematics import (
    ARM6_CHAIN,
    dls_inverse_apply,
    resolve_rates,
)
from stimuli.worlds.arm_planar import METRES_PER_PIXEL, PlanarArm
from stimuli.worlds.base import Command, StepResult

DT = 1.0 / 60.0
EXPERIMENT = (
    Path(__file__).resolve().parents[3].parent / "shared/remotehri-experiments/Experiment.json"
)
#: RemoteHRI's real robot-arm trial (the last trial of its Experiment.json), inline so the
#: tests do not depend on the shared folder; ``test_remotehri_trial_builds`` checks it is the same.
REMOTEHRI_TRIAL: dict[str, Any] = {
    "stimulusType": "robot-arm",
    "links": [{"color": "red"}, {"color": "blue"}, {"color": "orange"}],
    "jointAngularVelocity": 0.03,
    "handVelocity": 5,
    "winPositionThreshold": 0.95,
    "wallWidth": 50,
    "linkHeight": 100,
    "linkWidth": 25,
    "linkRadius": 10,
    "constraintsVisible": False,
    "robotA": 75,
    "handColor": "pink",
    "goal": {"x": 80, "y": 60, "theta": 2, "unit": "percent"},
}
# Hand poses for the 6-DoF goals: level and pointing forward (side grasp); pointing down and
# turned towards the object (top grasp of an object at bearing YAW).
SIDE = [math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0]
YAW = math.atan2(-0.22, 0.30)
TOP = [0.0, -math.sin(YAW / 2), math.cos(YAW / 2), 0.0]
GOALS = [
    {"name": "mug", "position": [0.42, 0.18, 0.12], "orientation": SIDE, "shape": "cylinder"},
    {
        "name": "box",
        "position": [0.30, -0.22, 0.12],
        "orientation": TOP,
        "shape": "box",
        "size": [0.1, 0.1, 0.08],
    },
]


def planar(**overrides: Any) -> PlanarArm:
    return PlanarArm.from_spec(RobotArmSpec.model_validate({**REMOTEHRI_TRIAL, **overrides}))


def arm6(**overrides: Any) -> Arm6Dof:
    return Arm6Dof.from_spec({"stimulusType": "robot-arm-6dof", "goals": GOALS, **overrides})


def run(world: Any, commands: list[Command]) -> list[tuple[dict[str, Any], StepResult]]:
    out = []
    for command in commands:
        result = world.step(command, DT)
        out.append((world.snapshot(), result))
    return out


def direction_command(error: np.ndarray, speed: np.ndarray, gain: float) -> np.ndarray:
    """A proportional command ``gain * error`` in normalised units, scaled down as a whole
    (never clipped per axis) so that its direction stays the error's."""
    u: np.ndarray = gain * error / speed
    peak = float(np.max(np.abs(u)))
    return u / peak if peak > 1 else u


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    distances: np.ndarray = np.linalg.norm(points - (a + t[:, None] * ab), axis=1)
    return distances


# -- robot-arm (planar) ----------------------------------------------------------------------


def test_remotehri_trial_builds() -> None:
    if EXPERIMENT.exists():
        data = json.loads(EXPERIMENT.read_text())
        assert data["blocks"][-1]["trials"][-1] == REMOTEHRI_TRIAL
    spec = REGISTRY["robot-arm"].spec.model_validate(REMOTEHRI_TRIAL)
    assert isinstance(spec, RobotArmSpec)
    world = PlanarArm.from_spec(spec)
    scene = json.loads(json.dumps(world.scene()))
    assert [link["color"] for link in scene["links"]] == ["red", "blue", "orange"]
    assert scene["links"][0]["length"] == pytest.approx(100 * METRES_PER_PIXEL)
    assert len(scene["joint_limits"]) == 4  # three links and the wrist
    # Goal (80%, 60%) of the 1.5 m canvas, measured from the top-left corner; y is up here.
    assert (scene["goal"]["x"], scene["goal"]["y"]) == pytest.approx((1.2, 0.6))
    assert scene["goal"]["theta"] == pytest.approx(-2.0)  # matter.js turns clockwise
    assert scene["speed_limits"]["joint"] == pytest.approx(0.03 * 60)
    assert scene["speed_limits"]["x"] == pytest.approx(5 * 60 * METRES_PER_PIXEL)
    snapshot = world.snapshot()
    assert snapshot["mode_name"] == "joint" and snapshot["joint"] == 0
    # Upright: base pin 3 px above the floor's top, three 106-px spacings, hand 40.5 px on.
    base_y = (25 + 3) * METRES_PER_PIXEL
    assert snapshot["hand"]["y"] == pytest.approx(base_y + (3 * 106 + 40.5) * METRES_PER_PIXEL)
    assert len(json.dumps(snapshot)) < 1000
    assert set(world.summary()) >= {
        "success",
        "time_s",
        "path_length",
        "mode_switches",
        "collisions",
    }


def test_goal_in_pixels_and_percent_agree() -> None:
    by_percent = planar(goal={"x": 80, "y": 60, "unit": "percent"})
    by_pixels = planar(goal={"x": 600, "y": 450, "unit": "pixel"})
    assert by_pixels.goal == pytest.approx(by_percent.goal)


def test_planar_reaches_the_goal_along_a_straight_line() -> None:
    world = planar()
    gx, gy, _ = world.goal
    # Joint mode: bend the second joint clockwise (the upright arm is singular for motion
    # along itself), then select the wrist (RemoteHRI's hand node) and turn the hand
    # towards the goal.
    world.step(Command(actions=("joint_next",)), DT)
    run(world, [Command((0.0, 0.0, -1.0))] * round(0.6 / (world.joint_speed * DT)))
    assert world.q[1] == pytest.approx(-0.6)
    run(world, [Command(actions=("joint_next",))] * 2)
    assert world.joint == 3
    bearing = math.atan2(-(gx - world.base[0]), gy - world.base[1])  # ccw from upright
    for _ in range(200):
        error = bearing - world.hand_pose[2]
        if abs(error) < 1e-3:
            break
        world.step(Command((0.0, 0.0, float(np.clip(error / (world.joint_speed * DT), -1, 1)))), DT)
    assert world.hand_pose[2] == pytest.approx(bearing, abs=1e-3)
    # Hand mode: a proportional Cartesian command along the line to the goal.
    world.step(Command(actions=("mode:1",)), DT)
    start = np.array(world.hand_pose[:2])
    travelled = world.path_length
    goal = np.array([gx, gy])
    path = [start]
    speed = np.array([world.hand_speed, world.hand_speed])
    result = StepResult()
    for _ in range(600):
        u = direction_command(goal - np.array(world.hand_pose[:2]), speed, gain=4.0)
        result = world.step(Command((float(u[0]), float(u[1]), 0.0)), DT)
        path.append(np.array(world.hand_pose[:2]))
        if result.done:
            break
    assert result.success and world.success
    assert [e["kind"] for e in result.events] == ["goal"]
    summary = world.summary()
    assert summary["success"] and summary["closeness"] >= 0.95 and summary["mode_switches"] == 1
    deviation = distance_to_segment(np.array(path), start, goal)
    assert deviation.max() < 0.002  # 1 px of RemoteHRI's canvas
    hand_path = sum(float(np.linalg.norm(b - a)) for a, b in itertools.pairwise(path))
    assert summary["path_length"] - travelled == pytest.approx(hand_path, rel=1e-9)
    assert hand_path == pytest.approx(float(np.linalg.norm(path[-1] - start)), rel=0.01)
    # The hand's angle was held while it moved (RemoteHRI's hand mode).
    assert world.hand_pose[2] == pytest.approx(bearing, abs=0.02)


def test_planar_closeness_is_remotehris_depth_over_robota() -> None:
    world = planar()
    hx, hy, _ = world.hand_pose
    a = world.hand_size
    world.goal = (hx + 0.04 * a, hy, 0.0)  # aligned, offset along an edge
    assert world.closeness() == pytest.approx((0.96, 0.04 * a))
    world.goal = (hx, hy, math.pi / 4)  # turned: matter.js's depth exceeds the size
    assert world.closeness()[0] == pytest.approx((1 + math.sqrt(2)) / 2)
    world.goal = (hx + 1.5 * a, hy, 0.0)
    assert world.closeness()[0] == 0.0
    with pytest.raises(ValueError, match="handFrame"):
        planar(handFrame="yes")
    with pytest.raises(ValueError, match="timeLimit"):
        planar(timeLimit=-1)


def test_planar_hand_frame_moves_along_the_hands_axes() -> None:
    world = planar(handFrame=True)
    world.step(Command(actions=("joint_next",)), DT)
    run(world, [Command((0.0, 0.0, -1.0))] * 30)  # the hand turns clockwise with link 1
    world.step(Command(actions=("mode:1",)), DT)
    phi = world.hand_pose[2]
    assert phi == pytest.approx(-0.9)
    start = np.array(world.hand_pose[:2])
    run(world, [Command((1.0, 0.0, 0.0))] * 10)  # "right" is the hand's own right
    moved = np.array(world.hand_pose[:2]) - start
    assert moved / np.linalg.norm(moved) == pytest.approx([math.cos(phi), math.sin(phi)], abs=5e-3)


def test_planar_jacobian_matches_finite_differences() -> None:
    world = planar()
    chain = world.chain
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(chain.lower, chain.upper)
        chain.set_q(q)
        jacobian = chain.jacobian()
        p0 = chain.site_position()
        numeric = np.zeros((3, chain.n))
        for i in range(chain.n):
            dq = q.copy()
            dq[i] += 1e-7
            chain.set_q(dq)
            numeric[:, i] = (chain.site_position() - p0) / 1e-7
        assert np.allclose(jacobian[:3], numeric, atol=1e-5)
        assert np.allclose(jacobian[5], 1.0)  # every hinge turns the hand about +z


def test_planar_joint_limits_and_walls_under_saturating_commands() -> None:
    world = planar()
    rng = np.random.default_rng(11)
    lower, upper = world.chain.lower, world.chain.upper
    xmin, ymin, xmax, ymax = world.free
    blocked = 0
    velocity: tuple[float, ...] = ()
    for tick in range(900):
        actions: tuple[str, ...] = ()
        if tick % 45 == 0:
            actions = (str(rng.choice(["joint_next", "joint_prev", "mode_next"])),)
            velocity = tuple(float(v) for v in rng.choice([-1.0, 1.0], size=3))
        result = world.step(Command(velocity, actions), DT)
        blocked += any(e["kind"] == "blocked" for e in result.events)
        assert np.all(world.q >= lower) and np.all(world.q <= upper)
        world.chain.set_q(world.q)
        for x, y, r in world._discs():
            assert xmin + r - CONTACT_TOLERANCE * 2 <= x <= xmax - r + CONTACT_TOLERANCE * 2
            assert ymin + r - CONTACT_TOLERANCE * 2 <= y <= ymax - r + CONTACT_TOLERANCE * 2
    assert blocked > 0 and world.summary()["collisions"] > 0


def test_planar_joint_mode_stops_at_the_limit_and_the_wall() -> None:
    # The wrist stops at its limit (150 degrees), well clear of any wall.
    world = planar()
    run(world, [Command(actions=("joint_next",))] * 3)
    events = [e for _, r in run(world, [Command((0.0, 0.0, -1.0))] * 120) for e in r.events]
    assert world.q[3] == -5 * math.pi / 6 and np.all(world.q[:3] == 0.0)
    assert {e["kind"] for e in events} == {"joint_limit"}
    # RemoteHRI's arm, stretched, meets the left wall first.
    world = planar()
    events = [e for _, r in run(world, [Command((0.0, 0.0, 1.0))] * 120) for e in r.events]
    assert 0 < world.q[0] < math.pi / 2
    assert any(e["kind"] == "blocked" for e in events)
    assert world._violation(world.q) <= CONTACT_TOLERANCE
    assert world.summary()["collisions"] == 1  # one contact, however many ticks it lasts


def test_planar_hand_slides_along_a_wall() -> None:
    world = planar(linkHeight=150)  # long enough to reach the side wall unstretched
    world.step(Command(actions=("joint_next",)), DT)
    run(world, [Command((0.0, 0.0, -1.0))] * 30)  # bend: the upright arm is singular
    world.step(Command(actions=("mode:1",)), DT)
    angle = world.hand_pose[2]
    run(world, [Command((0.0, -1.0, 0.0))] * 40)
    results = run(world, [Command((1.0, 0.0, 0.0))] * 30)  # into the right wall
    assert any(e["kind"] == "blocked" for _, r in results for e in r.events)
    assert abs(world._hand_clearance()[2]) <= CONTACT_TOLERANCE
    y0 = world.hand_pose[1]
    run(world, [Command((1.0, -1.0, 0.0))] * 20)  # down along it, still pushing in
    assert world.hand_pose[1] < y0 - 0.15
    assert abs(world._hand_clearance()[2]) <= CONTACT_TOLERANCE
    assert world.hand_pose[2] == pytest.approx(angle, abs=1e-3)


def test_planar_mode_restrictions() -> None:
    world = planar()
    run(world, [Command((1.0, 1.0, 0.0))] * 10)  # joint mode: x and y do nothing
    assert np.all(world.q == 0.0)
    run(world, [Command((0.0, 0.0, 1.0))] * 10)
    assert world.q[0] > 0 and np.all(world.q[1:] == 0.0)
    world.step(Command(actions=("mode_next",)), DT)
    q = world.q.copy()
    run(world, [Command((0.0, 0.0, 1.0))] * 10)  # hand mode: the joint axis does nothing
    assert np.array_equal(world.q, q)
    # Joint selection only in joint mode, within 0..N; mode switches wrap.
    world.step(Command(actions=("joint_next",)), DT)
    assert world.joint == 0
    result = world.step(Command(actions=("mode_next", "joint_prev")), DT)
    assert world.mode == 0 and world.joint == 0
    assert [e["kind"] for e in result.events] == ["mode_switch"]
    with pytest.raises(ValueError, match="unknown action"):
        world.step(Command(actions=("jump",)), DT)
    with pytest.raises(ValueError, match="components"):
        world.step(Command((1.0,)), DT)


def test_planar_snapshot_restore_round_trip() -> None:
    rng = np.random.default_rng(5)
    commands = [
        Command(
            tuple(float(v) for v in rng.uniform(-1, 1, size=3)),
            ("mode_next",) if i % 25 == 0 else ("joint_next",) if i % 10 == 0 else (),
        )
        for i in range(120)
    ]
    world = planar()
    run(world, commands[:60])
    saved = json.loads(json.dumps(world.snapshot()))
    expected = run(world, commands[60:])
    copy = planar()
    copy.restore(saved)
    assert copy.snapshot() == saved
    assert [s for s, _ in run(copy, commands[60:])] == [s for s, _ in expected]
    assert copy.summary() == world.summary()


def test_planar_angle_threshold_and_time_limit() -> None:
    world = planar(winAngleThreshold=0.1, timeLimit=0.5)
    assert world.angle_threshold == 0.1
    world.q = np.zeros(world.n)
    results = run(world, [Command()] * 40)
    assert results[-1][1].done and not results[-1][1].success
    assert results[29][1].events == [{"kind": "timeout", "time_limit": 0.5}]
    assert world.step(Command(), DT).events == []  # done: nothing more happens


# -- robot-arm-6dof ----------------------------------------------------------------------------


def test_arm6_spec_tables_and_validation() -> None:
    spec = Arm6DofSpec.model_validate({"goals": GOALS, "interface": "joystick-2axis"})
    assert [m.axes for m in spec.control_modes()] == [
        ["x", "y"],
        ["x", "z"],
        ["yaw", "pitch"],
        ["roll"],
    ]
    assert spec.mode_switching() == "direct"
    head = Arm6DofSpec.model_validate({"goals": GOALS, "interface": "head-array"})
    assert len(head.control_modes()) == 6  # Fig. 5.5's seven, less the gripper
    assert head.mode_actions() == ("mode_next",)
    full = Arm6DofSpec.model_validate({"goals": GOALS, "interface": "full"})
    assert [m.axes for m in full.control_modes()] == [["x", "y", "z", "roll", "pitch", "yaw"]]
    assert full.mode_switching() == "direct" and full.mode_actions() == ("mode:0",)
    three_d = Arm6DofSpec.model_validate({"goals": GOALS, "interface": "joystick-3axis-3d"})
    assert [m.label for m in three_d.control_modes()] == ["Translation", "Rotation"]
    goal = Arm6DofSpec.model_validate(
        {"goals": [{"position": [0.4, 0, 0.2], "orientation": [0, 0, -2, 0]}]}
    ).goals[0]
    assert goal.orientation == [0.0, 0.0, -1.0, 0.0]
    flipped = Arm6DofSpec.model_validate(
        {"goals": [{"position": [0.4, 0, 0.2], "orientation": [-2, 0, 0, 0]}]}
    )
    assert flipped.goals[0].orientation == [1.0, 0.0, 0.0, 0.0]  # w >= 0
    bad: list[dict[str, Any]] = [
        {"goals": [{"position": [1.2, 0, 0.3]}]},  # out of reach
        {"goals": GOALS, "modes": [["x", "y", "z"]]},  # rotation uncovered
        {"goals": GOALS, "initialMode": 2},  # the 3D table has two modes
        {"goals": GOALS, "targetGoal": 2},
        {"goals": GOALS, "initialJoints": [0, 0, 3.0, 0, 0, 0]},  # elbow beyond its range
        {"goals": [{"position": [0.4, 0, 0.2], "orientation": [0, 0, 0, 0]}]},
        {"goals": []},
    ]
    for data in bad:
        with pytest.raises(ValidationError):
            Arm6DofSpec.model_validate(data)


def test_arm6_jacobian_matches_finite_differences() -> None:
    chain = arm6().chain
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(chain.lower, chain.upper)
        chain.set_q(q)
        jacobian = chain.jacobian()
        p0, quat0 = chain.site_position(), chain.site_quat()
        numeric = np.zeros((6, chain.n))
        for i in range(chain.n):
            dq = q.copy()
            dq[i] += 1e-7
            chain.set_q(dq)
            numeric[:3, i] = (chain.site_position() - p0) / 1e-7
            numeric[3:, i] = quat_error(chain.site_quat(), quat0) / 1e-7
        assert np.allclose(jacobian, numeric, atol=1e-5)


def test_dls_tracks_exactly_away_from_singularities_and_stays_bounded_at_them() -> None:
    rng = np.random.default_rng(0)
    jacobian = rng.normal(size=(6, 6))
    xdot = rng.normal(size=6)
    qdot, damping = dls_inverse_apply(jacobian, xdot, epsilon=1e-3, max_damping=0.05)
    assert damping == 0.0 and np.allclose(jacobian @ qdot, xdot)
    singular = np.array([[1.0, 1.0], [0.0, 0.0]])  # a stretched 2-link arm cannot move along y
    qdot, damping = dls_inverse_apply(singular, np.array([0.0, 1.0]), 0.04, 0.04)
    assert damping == pytest.approx(0.04) and np.allclose(qdot, 0.0)
    # The clamping loop lands a joint exactly on its limit and lets the others take over.
    solution = resolve_rates(
        np.eye(2)[:1] + np.array([[0.0, 1.0]]),
        np.array([1.0]),
        q=np.array([0.99, 0.0]),
        lower=np.array([-1.0, -1.0]),
        upper=np.array([1.0, 1.0]),
        h=0.1,
        max_rate=100.0,
        epsilon=1e-3,
        max_damping=0.0,
    )
    assert solution.at_limit == (0,)
    assert 0.99 + solution.qdot[0] * 0.1 == pytest.approx(1.0)
    assert solution.qdot.sum() == pytest.approx(1.0)


def test_arm6_reaches_a_goal_along_a_straight_line_and_reports_which() -> None:
    world = arm6(interface="full", positionThreshold=0.01, orientationThreshold=0.05)
    target = np.array(GOALS[1]["position"])
    target_quat = np.array(GOALS[1]["orientation"])
    start, _ = world.hand_pose()
    path = [start]
    result = StepResult()
    for _ in range(1200):
        p, quat = world.hand_pose()
        error = np.concatenate((target - p, quat_error(target_quat, quat)))
        u = direction_command(error, world.speed_limits, gain=3.0)
        result = world.step(Command(tuple(float(v) for v in u)), DT)
        path.append(world.hand_pose()[0])
        if result.done:
            break
    assert result.success
    goal_events = [e for e in result.events if e["kind"] == "goal"]
    assert goal_events and goal_events[0]["goal"] == 1 and goal_events[0]["name"] == "box"
    summary = world.summary()
    assert summary["goal"] == 1 and summary["goal_name"] == "box"
    assert summary["position_error"] <= 0.01 and summary["orientation_error"] <= 0.05
    # Position and orientation errors shrink in proportion, so the fingertips go straight.
    assert distance_to_segment(np.array(path), start, target).max() < 0.003
    assert summary["path_length"] == pytest.approx(
        float(np.linalg.norm(path[-1] - start)), rel=0.01
    )


def test_arm6_mode_restrictions() -> None:
    world = arm6(interface="joystick-3axis-3d")  # mode 0 = translation, 1 = rotation
    q0 = world.q.copy()
    run(world, [Command((0, 0, 0, 1.0, -1.0, 1.0))] * 20)  # rotation in the translation mode
    assert np.array_equal(world.q, q0)
    p0, quat0 = world.hand_pose()
    run(world, [Command((0, 0, 1.0, 1.0, 1.0, 1.0))] * 30)  # only z acts
    p1, quat1 = world.hand_pose()
    # Straight up (first-order integration at 240 Hz drifts sideways by a few 0.1 mm).
    assert p1 - p0 == pytest.approx([0.0, 0.0, 0.2 * 0.5], abs=1e-3)
    assert np.linalg.norm(quat_error(quat1, quat0)) < 1e-4
    world.step(Command(actions=("mode:1",)), DT)
    assert world.snapshot()["mode_axes"] == ["roll", "pitch", "yaw"]
    q1 = world.q.copy()
    run(world, [Command((1.0, 1.0, 1.0, 0, 0, 0))] * 20)  # translation in the rotation mode
    assert np.array_equal(world.q, q1)
    run(world, [Command((1.0, 0, 0, 0, 0, 1.0))] * 30)  # only yaw: the fingertips stay put
    p2, quat2 = world.hand_pose()
    assert p2 == pytest.approx(p1, abs=1e-3)
    turn = quat_error(quat2, quat1)  # about +z (slower than 0.6 rad/s: joint speed limit)
    assert turn[2] > 0.05 and np.linalg.norm(turn[:2]) < 0.01 * turn[2]
    # The head array: one dimension per mode, cycled one way.
    head = arm6(interface="head-array")
    q0 = head.q.copy()
    run(head, [Command((1.0, 1.0, 1.0, 1.0, 1.0, 1.0))] * 10)  # mode 0 is {x}: x alone acts
    p0 = head.hand_pose()[0]
    assert not np.array_equal(head.q, q0)
    start = arm6(interface="head-array").hand_pose()[0]
    assert p0[1:] == pytest.approx(start[1:], abs=1e-3) and p0[0] > start[0] + 0.02
    # Unrestricted, every dimension acts.
    free = arm6(interface="head-array", restrictToMode=False)
    run(free, [Command((0, 1.0, 0, 0, 0, 0))] * 10)
    assert free.hand_pose()[0][1] > start[1] + 0.02


def test_arm6_mode_actions() -> None:
    world = arm6(interface="joystick-2axis")
    results = run(
        world,
        [
            Command(actions=("mode_prev",)),
            Command(actions=("mode:1", "mode:1")),
            Command(actions=("mode:5",)),
            Command(actions=("mode_next", "mode_next", "mode_next")),
        ],
    )
    assert [s["mode"] for s, _ in results] == [3, 1, 1, 0]
    assert results[2][1].events == [{"kind": "mode_unavailable", "action": "mode:5"}]
    assert world.summary()["mode_switches"] == 5
    with pytest.raises(ValueError, match="unknown action"):
        world.step(Command(actions=("mode:9",)), DT)
    with pytest.raises(ValueError, match="not finite"):
        world.step(Command((math.nan, 0, 0, 0, 0, 0)), DT)


def test_arm6_joint_limit_is_landed_on_exactly() -> None:
    world = arm6(interface="full", initialJoints=[6.1, 0.5, 1.8, 0.0, -0.73, 0.0])
    results = run(world, [Command((0, 1.0, 0, 0, 0, 0))] * 60)  # leftwards: joint 1 turns on
    limit = ARM6_CHAIN[0].limits[1]
    assert world.q[0] == limit
    events = [e for _, r in results for e in r.events if e["kind"] == "joint_limit"]
    assert events and events[0]["joints"] == [0] and events[0]["names"] == ["base_yaw"]


def test_arm6_joint_limits_and_workspace_under_saturating_commands() -> None:
    # Start next to the roll joints' limits (one turn either way) so that they are met.
    # A small workspace box, so that its faces are met too.
    world = arm6(
        interface="full",
        timeLimit=None,
        initialJoints=[6.0, 0.5, 1.8, -6.0, -0.73, 6.0],
        workspace={"min": [0.1, -0.3, 0.1], "max": [0.55, 0.3, 0.6]},
    )
    rng = np.random.default_rng(8)
    lower, upper = world.chain.lower, world.chain.upper
    events: set[str] = set()
    velocity = rng.choice([-1.0, 1.0], size=6)
    for tick in range(1500):
        if tick % 30 == 0:
            velocity = rng.choice([-1.0, 1.0], size=6)
        result = world.step(Command(tuple(float(v) for v in velocity)), DT)
        events.update(e["kind"] for e in result.events)
        assert np.all(world.q >= lower) and np.all(world.q <= upper)
        assert world._violation(world.q) <= 2 * CONTACT_TOLERANCE
        if result.done:  # a random walk may pass through a goal
            break
    assert {"joint_limit", "blocked"} <= events


def test_arm6_workspace_box_and_table() -> None:
    # Hand level (the home pose): going down, the wrist meets the table before the fingertips.
    level = arm6(interface="full")
    results = run(level, [Command((0, 0, -1.0, 0, 0, 0))] * 180)
    assert any(e["kind"] == "blocked" for _, r in results for e in r.events)
    wrist_z = level.chain.body_positions()[5, 2]
    assert wrist_z == pytest.approx(ARM6_CHAIN[4].radius, abs=CONTACT_TOLERANCE)
    # Hand pointing down: the fingertips stop on the workspace's floor and slide along it.
    world = arm6(interface="full", workspace={"min": [-0.6, -0.6, 0.03], "max": [0.45, 0.6, 0.9]})
    down = np.array([0.0, 0.0, 1.0, 0.0])
    for _ in range(300):  # pitch the hand down by pi/2, the fingertips in place
        error = quat_error(down, world.hand_pose()[1])
        if np.linalg.norm(error) < 1e-3:
            break
        u = direction_command(np.concatenate(([0, 0, 0], error)), world.speed_limits, 3.0)
        world.step(Command(tuple(float(v) for v in u)), DT)
    assert world.chain.site_matrix()[:, 2] == pytest.approx([0, 0, -1], abs=0.01)
    run(world, [Command((0, 0, -1.0, 0, 0, 0))] * 180)
    p = world.hand_pose()[0]
    assert p[2] == pytest.approx(world.box_min[2], abs=CONTACT_TOLERANCE)
    x0 = p[0]
    run(world, [Command((-1.0, 0, -1.0, 0, 0, 0))] * 30)  # back along the floor
    p = world.hand_pose()[0]
    assert p[0] < x0 - 0.05 and p[2] == pytest.approx(world.box_min[2], abs=CONTACT_TOLERANCE)
    run(world, [Command((1.0, 0, 1.0, 0, 0, 0))] * 30)
    run(world, [Command((1.0, 0, 0, 0, 0, 0))] * 150)  # forward into the box's face
    assert world.hand_pose()[0][0] == pytest.approx(world.box_max[0], abs=CONTACT_TOLERANCE)
    assert world.summary()["collisions"] >= 2


def test_arm6_seeded_determinism() -> None:
    spec: dict[str, Any] = {"initialMode": None, "startJitter": 0.2, "interface": "head-array"}
    a, b = arm6(**spec), arm6(**spec)
    assert a.reset(seed=7) == b.reset(seed=7)
    rng = np.random.default_rng(1)
    commands = [
        Command(
            tuple(float(v) for v in rng.uniform(-1, 1, 6)), ("mode_next",) if i % 20 == 0 else ()
        )
        for i in range(60)
    ]
    assert run(a, commands) == run(b, commands)
    starts = {json.dumps(a.reset(seed=s)["q"]) for s in range(5)}
    modes = {a.reset(seed=s)["mode"] for s in range(20)}
    assert len(starts) == 5 and len(modes) > 1
    assert a.reset(seed=3) != a.reset(seed=4)


def test_arm6_snapshot_restore_round_trip() -> None:
    rng = np.random.default_rng(2)
    commands = [
        Command(
            tuple(float(v) for v in rng.uniform(-1, 1, 6)), ("mode_next",) if i % 15 == 0 else ()
        )
        for i in range(120)
    ]
    world = arm6(interface="joystick-3axis-2d")
    run(world, commands[:60])
    saved = json.loads(json.dumps(world.snapshot()))
    assert len(json.dumps(saved)) < 1500
    expected = run(world, commands[60:])
    copy = arm6(interface="joystick-3axis-2d")
    copy.restore(saved)
    assert copy.snapshot() == saved
    assert [s for s, _ in run(copy, commands[60:])] == [s for s, _ in expected]
    assert copy.summary() == world.summary()
    with pytest.raises(ValueError, match="snapshot"):
        copy.restore({"q": [0.0] * 6})


def test_fixed_integration_step_does_not_depend_on_how_time_is_sliced() -> None:
    command = Command((0.3, -0.5, 0.2, 0.1, 0.4, -0.2))
    fine, coarse = arm6(interface="full"), arm6(interface="full")
    run(fine, [command] * 12)
    for _ in range(4):
        coarse.step(command, 3 * DT)
    assert fine.ticks == coarse.ticks == round(12 * DT / INTEGRATION_STEP)
    assert np.array_equal(fine.q, coarse.q)
    tiny = arm6(interface="full")
    for _ in range(8):
        tiny.step(command, INTEGRATION_STEP / 2)
    assert tiny.ticks == 4


def test_arm6_scene_has_what_a_3d_renderer_needs() -> None:
    world = arm6()
    scene = json.loads(json.dumps(world.scene()))
    assert [link["name"] for link in scene["links"]] == [j.name for j in ARM6_CHAIN]
    assert scene["links"][1]["parent"] == "base_yaw"
    assert [g["name"] for g in scene["goals"]] == ["mug", "box"]
    assert scene["goals"][1]["size"] == [0.1, 0.1, 0.08]
    assert scene["speed_limits"]["x"] == 0.2
    frames = world.snapshot()["frames"]
    assert len(frames) == 6 and all(len(f) == 7 for f in frames)
    # A frame's pose composed with the next link's offset gives the next frame's origin.
    shoulder, elbow = np.array(frames[1]), np.array(frames[2])
    offset = quat_mul(
        quat_mul(shoulder[3:], np.array([0.0, *ARM6_CHAIN[2].offset])),
        np.array([shoulder[3], *-shoulder[4:]]),
    )[1:]
    assert shoulder[:3] + offset == pytest.approx(elbow[:3], abs=1e-5)
    assert quat_from_axis_angle(np.array([0.0, 1.0, 0.0]), math.pi / 2) == pytest.approx(SIDE)


def test_arm6_time_limit() -> None:
    world = arm6(timeLimit=0.25)
    results = run(world, [Command()] * 20)
    assert results[14][1].done and not results[14][1].success
    assert results[14][1].events == [{"kind": "timeout", "time_limit": 0.25}]


def test_cost_per_tick() -> None:
    """Median cost of ``step(dt=1/60)`` under a moving command (a loose bound; the measured
    numbers are printed with ``pytest -s``)."""
    for world, command in (
        (planar(), Command((0.5, -0.5, 0.0), ())),
        (arm6(interface="full", timeLimit=None), Command((0.3, 0.2, -0.1, 0.2, 0.1, -0.2))),
    ):
        if isinstance(world, PlanarArm):
            world.step(Command(actions=("mode:1",)), DT)
        costs = []
        for i in range(300):
            sign = 1.0 if (i // 100) % 2 == 0 else -1.0
            scaled = Command(tuple(sign * v for v in command.velocity))
            t0 = time.perf_counter()
            world.step(scaled, DT)
            costs.append(time.perf_counter() - t0)
        median = float(np.median(costs))
        print(
            f"{type(world).__name__}: median {median * 1e3:.3f} ms, p99 {np.percentile(costs, 99) * 1e3:.3f} ms"
        )
        assert median < 0.01


def test_a_step_integrates_at_most_a_second_of_fixed_steps_and_keeps_the_clock(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from stimuli.worlds.arm_common import INTEGRATION_STEP, MAX_STEPS_PER_CALL

    for world in (planar(), arm6()):
        steps = 0
        fixed_step = world._fixed_step

        def counted(*args: Any, step: Any = fixed_step) -> Any:
            nonlocal steps
            steps += 1
            return step(*args)

        monkeypatch.setattr(world, "_fixed_step", counted)
        velocity = (1.0,) * len(world.control_axes)
        world.step(Command(velocity=velocity), 60.0)  # a minute's stall: 14 400 fixed steps
        assert steps == MAX_STEPS_PER_CALL
        assert world.snapshot()["ticks"] == round(60.0 / INTEGRATION_STEP)
        assert not world.done
        world.step(Command(velocity=velocity), DT)
        assert steps == MAX_STEPS_PER_CALL + 4  # and the clock goes on from there
        assert world.snapshot()["ticks"] == round(60.0 / INTEGRATION_STEP) + 4


def test_arm_worlds_share_their_compiled_model() -> None:
    assert arm6().chain.model is arm6(targetGoal=1).chain.model
    assert planar().chain.model is planar().chain.model
    assert planar().chain.model is not planar(linkHeight=120).chain.model
