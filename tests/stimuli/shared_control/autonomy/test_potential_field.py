"""Potential-field autonomy of Sec. 5.5: position and orientation fields, 6-D twists."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stimuli.geometry import quat_error, quat_from_axis_angle, quat_mul
from stimuli.shared_control.autonomy.potential_field import PotentialField, quat_difference

#: No cap, tiny floors: the literal field of Sec. 5.5.
LITERAL = PotentialField(
    mu=1.0, mu_angular=1.0, min_distance=1e-9, min_angle=1e-9, max_speed=None,
    max_angular_speed=None,
)  # fmt: skip
HALF = math.sqrt(0.5)


def random_quats(rng: np.random.Generator, n: int) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    out: np.ndarray = q / np.linalg.norm(q, axis=1, keepdims=True)
    return out


# -- position -------------------------------------------------------------------------------


def test_position_field_by_hand() -> None:
    # x_r = 0, goals (2, 0) and (0, 2), mu = 2:
    # u_0 = (2, 0) + (0 - (0, 2)) / (2 * 4) = (2, -0.25); u_1 = (-0.25, 2) by symmetry.
    field = PotentialField(mu=2.0, min_distance=1e-9, max_speed=None)
    u = field.position([0.0, 0.0], [[2.0, 0.0], [0.0, 2.0]])
    np.testing.assert_allclose(u, [[2.0, -0.25], [-0.25, 2.0]])
    # Three goals, mu = 1: u_0 = (1, 0) + (0, -1) / 1 + (1, 0) / 1 = (2, -1).
    u3 = LITERAL.position([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    np.testing.assert_allclose(u3[0], [2.0, -1.0])
    np.testing.assert_allclose(u3[1], [0.0, 1.0])  # (0, 1) + (-1, 0) + (1, 0)


def test_position_field_any_dimension_and_one_goal() -> None:
    rng = np.random.default_rng(2)
    for d in (1, 2, 3, 6):
        goals = rng.normal(size=(5, d))
        assert LITERAL.position(rng.normal(size=d), goals).shape == (5, d)
    x = rng.normal(size=3)
    goal = rng.normal(size=(1, 3))
    np.testing.assert_allclose(LITERAL.position(x, goal), goal - x)  # attractor only


def test_speed_cap_keeps_direction() -> None:
    field = PotentialField(mu=1e6, max_speed=0.2)
    u = field.position([0.0, 0.0, 0.0], [[3.0, 4.0, 0.0], [0.01, 0.0, 0.0]])
    assert np.linalg.norm(u[0]) == pytest.approx(0.2)
    # The direction of attractor + repeller: the cap only rescales it.
    uncapped = PotentialField(mu=1e6, max_speed=None).position(
        [0.0, 0.0, 0.0], [[3.0, 4.0, 0.0], [0.01, 0.0, 0.0]]
    )
    np.testing.assert_allclose(u[0], 0.2 * uncapped[0] / np.linalg.norm(uncapped[0]))
    np.testing.assert_array_equal(u[1], uncapped[1])  # below the cap: untouched


def test_repeller_singularity_is_bounded_and_continuous() -> None:
    field = PotentialField(mu=10.0, min_distance=0.01, max_speed=None)
    goals = np.array([[1.0, 0.0], [0.0, 0.0]])
    at_goal = field.position([0.0, 0.0], goals)  # exactly on goal 1
    assert np.all(np.isfinite(at_goal))
    np.testing.assert_allclose(at_goal[0], [1.0, 0.0])  # goal 1's repeller vanishes there
    np.testing.assert_allclose(at_goal[1], [-0.1, 0.0])  # only goal 0's repeller: -1 / mu
    # Bounded by 1 / (mu min_distance) near the goal, continuous across the floor.
    for r in (1e-6, 0.005, 0.01 - 1e-9, 0.01 + 1e-9, 0.02):
        repel = field.position([r, 0.0], goals)[0] - (goals[0] - [r, 0.0])
        assert np.linalg.norm(repel) <= 1.0 / (10.0 * 0.01) + 1e-9
    below = field.position([0.01 - 1e-9, 0.0], goals)[0]
    above = field.position([0.01 + 1e-9, 0.0], goals)[0]
    np.testing.assert_allclose(below, above, atol=1e-6)


def test_coincident_goals_do_not_repel_each_other() -> None:
    field = PotentialField(max_speed=None)
    goals = np.array([[0.3, 0.1, 0.2], [0.3, 0.1, 0.2], [-0.3, 0.0, 0.2]])
    u = field.position(goals[0], goals)
    # At goal 0 only the distant goal 2 acts: (x - x_2) / (mu |x - x_2|^2).
    away = goals[0] - goals[2]
    expected = away / (field.mu * away @ away)
    np.testing.assert_allclose(u[0], expected)
    np.testing.assert_allclose(u[1], expected)


def test_never_nan_on_random_and_degenerate_points() -> None:
    rng = np.random.default_rng(9)
    field = PotentialField()
    for n in (1, 3, 10):
        goals = rng.uniform(-0.5, 0.5, size=(n, 3))
        quats = random_quats(rng, n)
        points = np.concatenate((rng.uniform(-1, 1, size=(50, 3)), goals))
        for i, x in enumerate(points):
            q = quats[i % n] if i % 2 else random_quats(rng, 1)[0]
            twist = field.twist(x, q, goals, quats)
            assert twist.shape == (n, 6)
            assert np.all(np.isfinite(twist))
            assert np.all(np.linalg.norm(twist[:, :3], axis=1) <= 0.2 + 1e-12)
            assert np.all(np.linalg.norm(twist[:, 3:], axis=1) <= 0.6 + 1e-12)


def test_following_a_goal_field_reaches_it() -> None:
    rng = np.random.default_rng(4)
    field = PotentialField()
    goals = np.array([[0.4, 0.12, 0.3], [0.3, -0.3, 0.12], [0.1, 0.3, 0.4]])
    for _ in range(10):
        x = rng.uniform(-0.5, 0.5, size=3)
        g = int(rng.integers(3))
        for _ in range(20 * 60):
            x = x + field.position(x, goals)[g] / 60.0
        # The repellers shift gamma_g's equilibrium by about 1 / (mu D), well under 1 cm.
        assert np.linalg.norm(x - goals[g]) < 0.01


# -- orientation -------------------------------------------------------------------------------


def test_quaternion_difference_of_a_90_degree_rotation() -> None:
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    about_z = np.array([HALF, 0.0, 0.0, HALF])  # [w, x, y, z]: 90 degrees about z
    np.testing.assert_allclose(quat_difference(about_z, identity), [0.0, 0.0, math.pi / 2])
    np.testing.assert_allclose(quat_difference(identity, about_z), [0.0, 0.0, -math.pi / 2])
    np.testing.assert_allclose(quat_difference(-about_z, identity), [0.0, 0.0, math.pi / 2])
    about_x = np.array([HALF, HALF, 0.0, 0.0])
    np.testing.assert_allclose(quat_difference(about_x, identity), [math.pi / 2, 0.0, 0.0])
    # 270 degrees about z is 90 degrees the other way: the short way round.
    q270 = np.array([math.cos(3 * math.pi / 4), 0.0, 0.0, math.sin(3 * math.pi / 4)])
    np.testing.assert_allclose(quat_difference(q270, identity), [0.0, 0.0, -math.pi / 2])
    # Unnormalised input is normalised; batches give one row per target.
    batch = quat_difference(np.array([2 * about_z, about_x, identity]), identity)
    np.testing.assert_allclose(batch[0], [0.0, 0.0, math.pi / 2])
    np.testing.assert_allclose(batch[2], [0.0, 0.0, 0.0])


def test_quaternion_difference_matches_the_arm_world() -> None:
    rng = np.random.default_rng(7)
    targets = random_quats(rng, 200)
    for target, current in zip(targets, random_quats(rng, 200), strict=True):
        np.testing.assert_allclose(
            quat_difference(target, current), quat_error(target, current), atol=1e-9
        )
        np.testing.assert_allclose(
            quat_difference(target, -current), quat_error(target, current), atol=1e-9
        )
    tiny = quat_from_axis_angle(np.array([0.0, 1.0, 0.0]), 1e-10)
    np.testing.assert_allclose(quat_difference(tiny, [1, 0, 0, 0]), [0.0, 1e-10, 0.0], atol=1e-20)


def test_orientation_field_turns_the_hand_onto_the_goal() -> None:
    rng = np.random.default_rng(8)
    field = PotentialField()
    goals = random_quats(rng, 3)
    for _ in range(5):
        q = random_quats(rng, 1)[0]
        g = int(rng.integers(3))
        for _ in range(30 * 60):
            omega = field.orientation(q, goals)[g]
            angle = float(np.linalg.norm(omega)) / 60.0
            # World-frame angular velocity: the increment multiplies from the left.
            q = quat_mul(quat_from_axis_angle(omega, angle), q)
        assert np.linalg.norm(quat_error(goals[g], q)) < 0.1


def test_orientation_attractor_alone_is_the_difference() -> None:
    rng = np.random.default_rng(1)
    goal, q = random_quats(rng, 1), random_quats(rng, 1)[0]
    np.testing.assert_allclose(LITERAL.orientation(q, goal)[0], quat_difference(goal[0], q))


def test_orientation_repeller_by_hand() -> None:
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    goals = np.array([[HALF, 0.0, 0.0, HALF], [HALF, -HALF, 0.0, 0.0]])  # +90 z, -90 x
    u = LITERAL.orientation(identity, goals)
    # u_0 = (0, 0, pi/2) - e_1 / |e_1|^2 with e_1 = (-pi/2, 0, 0): (2/pi, 0, pi/2).
    np.testing.assert_allclose(u[0], [2 / math.pi, 0.0, math.pi / 2])


def test_twist_is_position_then_orientation() -> None:
    rng = np.random.default_rng(6)
    field = PotentialField()
    x, q = rng.normal(size=3), random_quats(rng, 1)[0]
    goals, quats = rng.normal(size=(4, 3)), random_quats(rng, 4)
    twist = field.twist(x, q, goals, quats)
    np.testing.assert_array_equal(twist[:, :3], field.position(x, goals))
    np.testing.assert_array_equal(twist[:, 3:], field.orientation(q, quats))
    with pytest.raises(ValueError, match="goal"):
        field.twist(x, q, goals, quats[:3])


def test_goals_changed_in_place_are_seen() -> None:
    rng = np.random.default_rng(10)
    field = PotentialField()
    goals, quats = rng.normal(size=(3, 3)), random_quats(rng, 3)
    x, q = rng.normal(size=3), random_quats(rng, 1)[0]
    field.twist(x, q, goals, quats)
    goals[1] = goals[0]  # now coincident: goal 1 stops repelling in gamma_0
    quats[2] = -quats[2]
    np.testing.assert_array_equal(
        field.twist(x, q, goals, quats), PotentialField().twist(x, q, goals, quats)
    )


# -- parameters --------------------------------------------------------------------------------


def test_json_round_trip() -> None:
    for field in (PotentialField(), LITERAL, PotentialField(mu=3.0, max_speed=None)):
        assert PotentialField.from_json(json.loads(json.dumps(field.to_json()))) == field
    assert PotentialField.from_json({}) == PotentialField()


@pytest.mark.parametrize("name", ["mu", "mu_angular", "min_distance", "min_angle", "max_speed"])
def test_parameters_must_be_positive(name: str) -> None:
    with pytest.raises(ValueError, match=name):
        PotentialField(**{name: 0.0})


def test_bad_inputs_raise() -> None:
    field = PotentialField()
    with pytest.raises(ValueError, match="goals"):
        field.position(np.zeros(3), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        field.position(np.array([math.nan, 0.0, 0.0]), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="quaternion"):
        field.orientation(np.zeros(4), np.array([[1.0, 0.0, 0.0, 0.0]]))
    with pytest.raises(ValueError, match="quaternion"):
        quat_difference(np.ones(3), np.array([1.0, 0.0, 0.0, 0.0]))
