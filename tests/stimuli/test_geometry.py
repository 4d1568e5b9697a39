"""The shared angle and quaternion math (``stimuli.geometry``) against its invariants."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from stimuli.geometry import (
    Vector,
    quat_angle,
    quat_conj,
    quat_error,
    quat_from_axis_angle,
    quat_mul,
    quat_multiply,
    rotation_vectors,
    rotation_vectors_against,
    wrap_pi,
    wrap_pi_floor,
)

angles = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False)
unit = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)
quats = st.tuples(unit, unit, unit, unit).filter(lambda q: sum(c * c for c in q) > 1e-3)


def _unit(q: tuple[float, ...]) -> Vector:
    arr = np.array(q, dtype=float)
    out: Vector = arr / np.linalg.norm(arr)
    return out


def _congruent(a: float, b: float) -> bool:
    """``a`` and ``b`` differ by a whole number of turns (to rounding of |a| + |b|)."""
    turns = (a - b) / (2 * math.pi)
    return abs(turns - round(turns)) * 2 * math.pi <= 1e-9 * (1 + abs(a) + abs(b))


@given(angles)
def test_wrap_pi_lands_in_minus_pi_exclusive_to_pi_and_keeps_the_angle(angle: float) -> None:
    wrapped = wrap_pi(angle)
    assert -math.pi < wrapped <= math.pi
    assert _congruent(wrapped, angle)


@given(angles)
def test_wrap_pi_floor_lands_in_minus_pi_to_pi_and_keeps_the_angle(angle: float) -> None:
    wrapped = wrap_pi_floor(angle)
    # [-pi, pi) up to the rounding of angle + pi (documented): never outside [-pi, pi].
    assert -math.pi <= wrapped <= math.pi
    assert _congruent(wrapped, angle)


def test_the_two_conventions_differ_only_at_the_ends() -> None:
    assert wrap_pi(-math.pi) == math.pi
    assert wrap_pi(math.pi) == math.pi
    assert wrap_pi_floor(math.pi) == -math.pi
    assert wrap_pi_floor(-math.pi) == -math.pi
    for angle in (0.0, 1.0, -1.0, 3.0, -3.0, 7.0, -7.0, 100.0):
        assert math.isclose(wrap_pi(angle), wrap_pi_floor(angle), abs_tol=1e-12)


def test_wrapping_is_idempotent_and_exact_inside_the_range() -> None:
    for angle in (0.0, 0.5, -0.5, 3.0, -3.0, math.pi):
        assert wrap_pi(angle) == angle
        assert wrap_pi(wrap_pi(angle + 10.0)) == wrap_pi(angle + 10.0)


@given(quats)
def test_the_difference_of_a_quaternion_with_itself_is_zero(q: tuple[float, ...]) -> None:
    a = _unit(q)
    np.testing.assert_allclose(quat_error(a, a), np.zeros(3), atol=1e-7)
    np.testing.assert_allclose(quat_error(a, -a), np.zeros(3), atol=1e-7)  # -q: same rotation
    np.testing.assert_allclose(rotation_vectors(a[None, :], a), np.zeros((1, 3)), atol=1e-7)
    np.testing.assert_allclose(quat_mul(a, quat_conj(a)), [1.0, 0.0, 0.0, 0.0], atol=1e-12)


@given(quats, quats)
def test_the_difference_turns_current_onto_target(
    t: tuple[float, ...], c: tuple[float, ...]
) -> None:
    target, current = _unit(t), _unit(c)
    rotation = quat_error(target, current)
    angle = float(np.linalg.norm(rotation))
    assert angle <= math.pi + 1e-12
    assert math.isclose(quat_angle(target, current), angle)
    # Composition: rotating current by the difference gives target (up to sign).
    turned = quat_mul(quat_from_axis_angle(rotation, angle), current)
    assert min(np.linalg.norm(turned - target), np.linalg.norm(turned + target)) < 1e-9
    # The reverse difference is the same rotation backwards (away from the half turn).
    if angle < math.pi - 1e-6:
        np.testing.assert_allclose(quat_error(current, target), -rotation, atol=1e-9)
    # The batch agrees with the single pair.
    np.testing.assert_allclose(rotation_vectors(target[None, :], current)[0], rotation, atol=1e-9)


def test_batches_broadcast_over_targets_and_current_orientations() -> None:
    rng = np.random.default_rng(1)
    targets = rng.normal(size=(3, 4))
    targets /= np.linalg.norm(targets, axis=1, keepdims=True)
    currents = rng.normal(size=(2, 4))
    currents /= np.linalg.norm(currents, axis=1, keepdims=True)
    batch = rotation_vectors(targets, currents)
    assert batch.shape == (2, 3, 3)
    for i, current in enumerate(currents):
        np.testing.assert_allclose(
            rotation_vectors_against(targets, current), batch[i], rtol=0, atol=1e-15
        )
    for i, current in enumerate(currents):
        for j, target in enumerate(targets):
            np.testing.assert_allclose(batch[i, j], quat_error(target, current), atol=1e-9)
            np.testing.assert_allclose(
                quat_multiply(target, current), quat_mul(target, current), atol=1e-15
            )


def test_rotations_about_one_axis_compose_by_adding_angles() -> None:
    z = np.array([0.0, 0.0, 1.0])
    a, b = quat_from_axis_angle(z, 0.3), quat_from_axis_angle(z, 0.5)
    np.testing.assert_allclose(quat_mul(a, b), quat_from_axis_angle(z, 0.8), atol=1e-15)
    np.testing.assert_allclose(quat_error(quat_mul(a, b), b), 0.3 * z, atol=1e-12)
