"""Field-theoretic intent inference (eq. 5.7), and the Sec. 5.4.3 comparison it was made for."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.dynamic_field import (
    DynamicField,
    biased_sigmoid,
    clip_renormalise,
    project_to_simplex,
)
from tests.support import load_benchmark

Tick = tuple[FloatArray, FloatArray, FloatArray, float]
GOALS = np.array([[0.8, 0.1, 0.3], [0.2, 0.5, 0.6], [0.9, 0.5, 0.1], [0.1, 0.1, 0.1]])
REPO = Path(__file__).resolve().parents[4]


def adversarial_ticks(seed: int, n_goals: int, steps: int = 300) -> Iterator[Tick]:
    """Random ticks mixed with zero commands, goals at the robot, coordinates near the float
    range, tiny and huge dt."""
    rng = np.random.default_rng(seed)
    for _ in range(steps):
        scale = float(rng.choice([1e-300, 1e-3, 1.0, 1e6, 1e300]))
        goals = rng.normal(size=(n_goals, 3)) * scale
        x_r = goals[0].copy() if rng.random() < 0.1 else rng.normal(size=3) * scale
        u_h = rng.normal(size=3) * float(rng.choice([0.0, 1e-300, 1.0, 1e300]))
        if rng.random() < 0.05:
            goals[0], x_r = np.full(3, 1.7e308), np.full(3, -1.7e308)
        yield x_r, u_h, goals, float(rng.choice([0.0, 1e-9, 1 / 60, 0.5, 1e6]))


def drive_towards(field: DynamicField, target: int, steps: int, dt: float = 0.5) -> FloatArray:
    """Hold a command from a point near the middle straight at GOALS[target]."""
    start = np.array([0.5, 0.3, 0.35])
    for _ in range(steps):
        field.update(start, GOALS[target] - start, GOALS, dt)
    return field.belief


def test_biased_sigmoid() -> None:
    np.testing.assert_allclose(
        biased_sigmoid(np.array([0.0, 1.0, -2.0, 50.0])),
        [0.0, 1 / (1 + math.exp(-1)) - 0.5, 1 / (1 + math.exp(2)) - 0.5, 0.5],
    )


def test_two_euler_steps_by_hand() -> None:
    field = DynamicField(tau=10.0, excitation=1.0, radius=0.05)
    np.testing.assert_allclose(field.reset(2), [0.5, 0.5])
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    p = field.update(np.zeros(3), np.array([0.3, 0.0, 0.0]), goals, 1.0).copy()
    # xi = (1 + eta)/2 + 0 + 0: eta = 1, 0 -> xi = 1, 0.5 (both goals beyond R)
    # sigma = 0.2310585786, 0.1224593182; lambda = [[1, -1], [-1, 1]] -> +-0.1085992604
    # decay (1/10)(-p + 1/2) = 0 at p = 1/2, so p = 1/2 +- 0.1085992604
    np.testing.assert_allclose(p, [0.6085992604, 0.3914007396], atol=1e-10)
    # no command: p += (1/10)(1/2 - p) = 0.6085992604 - 0.01085992604
    p = field.update(np.zeros(3), np.zeros(3), goals, 1.0)
    np.testing.assert_allclose(p, [0.5977393344, 0.4022606656], atol=1e-10)


def test_without_input_the_field_relaxes_to_uniform_with_time_constant_tau() -> None:
    field = DynamicField(tau=2.0, excitation=0.2)
    field.reset(4)
    start = drive_towards(field, 2, 4, dt=0.25).copy()
    assert start.min() > 0.0  # not clipped, so the relaxation is linear
    assert np.argmax(start) == 2
    for _ in range(8):
        p = field.update(np.zeros(3), np.zeros(3), GOALS, 0.25)
    np.testing.assert_allclose(p - 0.25, (start - 0.25) * (1 - 0.25 / 2.0) ** 8, atol=1e-12)
    for _ in range(400):
        p = field.update(np.zeros(3), np.zeros(3), GOALS, 0.25)
    np.testing.assert_allclose(p, 0.25, atol=1e-9)


@pytest.mark.parametrize("epsilon", [0.0, 0.3])
def test_without_input_the_field_relaxes_to_a_given_prior(epsilon: float) -> None:
    prior = np.array([0.7, 0.2, 0.1])
    field = DynamicField(tau=10.0, switch_probability=epsilon, prior=prior)
    np.testing.assert_allclose(field.reset(3), prior)
    np.testing.assert_allclose(field.rest_state, prior)
    start = np.array([0.5, 0.3, 0.35])
    for _ in range(40):
        field.update(start, GOALS[2] - start, GOALS[:3], 0.5)
    assert np.argmax(field.belief) == 2
    for _ in range(2000):
        p = field.update(start, np.zeros(3), GOALS[:3], 0.5)
    np.testing.assert_allclose(p, prior, atol=1e-9)


def test_switch_probability_slows_the_relaxation_by_its_eigenvalue() -> None:
    # P = (1 - e) I + e/(n-1) (J - I): deviations decay at a / tau, a = 1 - e n/(n-1)
    field = DynamicField(tau=1.0, excitation=0.2, switch_probability=0.3)
    field.reset(4)
    start = drive_towards(field, 1, 3, dt=0.1).copy()
    assert start.min() > 0.0
    for _ in range(10):
        p = field.update(np.zeros(3), np.zeros(3), GOALS, 0.1)
    a = 1 - 0.3 * 4 / 3
    np.testing.assert_allclose(p - 0.25, (start - 0.25) * (1 - 0.1 * a) ** 10, atol=1e-12)


def test_the_proximity_term_does_not_drive_the_field_without_a_command() -> None:
    field = DynamicField(radius=0.3)  # only goal 0 within R of x_r
    field.reset(4)
    x_r = GOALS[0] + np.array([0.01, 0.0, 0.0])
    np.testing.assert_array_equal(field.drive(x_r, np.zeros(3), GOALS), np.zeros(4))
    near = field.drive(x_r, np.array([0.0, 0.0, 1e-3]), GOALS)
    far = DynamicField(radius=1e-3)
    far.reset(4)
    assert near[0] > far.drive(x_r, np.array([0.0, 0.0, 1e-3]), GOALS)[0] + 0.1


def test_the_default_lambda_moves_probability_without_creating_it() -> None:
    rng = np.random.default_rng(4)
    for n_goals in (2, 3, 10):
        field = DynamicField()
        field.reset(n_goals)
        goals = rng.uniform(size=(n_goals, 3))
        drive = field.drive(rng.uniform(size=3), rng.normal(size=3), goals)
        assert abs(drive.sum()) < 1e-15
        assert np.argmax(drive) != np.argmin(drive)


def test_agreement_uses_the_rotational_components() -> None:
    # (x, y, theta) goals, translational_dims = 2: the autonomy commands' theta parts
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    field = DynamicField(translational_dims=2)
    field.reset(2)
    u_h = np.array([1.0, 1.0, 0.5])  # equally directed at both goals, turning positive
    u_a = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 2.0]])
    drive = field.drive(np.zeros(3), u_h, goals, u_a)
    assert drive[1] > 0.0 > drive[0]
    np.testing.assert_allclose(field.drive(np.zeros(3), u_h, goals), [0.0, 0.0], atol=1e-15)
    # xi = 0.5(1 + cos 45) + (-1, +1): sigma difference through lambda = [[k, -k], [-k, k]]
    xi = 0.5 * (1 + math.sqrt(0.5)) + np.array([-1.0, 1.0])
    s = 1 / (1 + np.exp(-xi)) - 0.5
    np.testing.assert_allclose(drive, 4.0 * np.array([s[0] - s[1], s[1] - s[0]]))


def test_a_long_tick_is_cut_into_stable_substeps() -> None:
    one, three = DynamicField(tau=10.0), DynamicField(tau=10.0)
    one.reset(4)
    three.reset(4)
    x_r, u_h = np.array([0.5, 0.3, 0.35]), np.array([0.1, -0.3, 0.2])
    p = one.update(x_r, u_h, GOALS, 25.0)  # ceil(25 / 10) = 3 substeps of 25/3
    for _ in range(3):
        q = three.update(x_r, u_h, GOALS, 25.0 / 3)
    np.testing.assert_allclose(p, q, atol=1e-15)


def test_a_huge_tick_lands_on_the_fixed_point_of_the_held_input() -> None:
    field = DynamicField(tau=10.0)
    field.reset(4)
    x_r, u_h = np.array([0.5, 0.3, 0.35]), np.array([0.1, -0.3, 0.2])
    p = field.update(x_r, u_h, GOALS, 1e6)
    # P = I: the fixed point of p = project(p + h (r - p)/tau + h drive) is project(r + tau drive)
    expected = project_to_simplex(0.25 + 10.0 * field.drive(x_r, u_h, GOALS))
    np.testing.assert_allclose(p, expected, atol=1e-12)
    np.testing.assert_allclose(field.update(x_r, np.zeros(3), GOALS, 1e6), 0.25, atol=1e-12)


def test_projection_onto_the_simplex() -> None:
    rng = np.random.default_rng(9)
    for _ in range(500):
        v = rng.normal(size=int(rng.integers(1, 12))) * float(rng.choice([1e-3, 1.0, 1e3]))
        p = project_to_simplex(v)
        assert np.all(p >= 0.0)
        assert math.isclose(float(p.sum()), 1.0)
        # the closest point: p = max(v - theta, 0) for one theta, found here by bisection
        low, high = float(v.min()) - 1.0, float(v.max())
        for _ in range(200):
            theta = 0.5 * (low + high)
            low, high = (theta, high) if np.maximum(v - theta, 0).sum() > 1 else (low, theta)
        np.testing.assert_allclose(p, np.maximum(v - theta, 0.0), atol=1e-9)
    np.testing.assert_allclose(project_to_simplex(np.array([0.9, 0.4, -0.3])), [0.75, 0.25, 0])


def test_the_two_simplex_constraints_by_hand() -> None:
    v = np.array([0.9, 0.4, -0.3])
    # the projection keeps the difference 0.5; clipping and renormalising keeps the ratio 9:4
    np.testing.assert_allclose(project_to_simplex(v), [0.75, 0.25, 0.0])
    np.testing.assert_allclose(clip_renormalise(v), [0.9 / 1.3, 0.4 / 1.3, 0.0])
    np.testing.assert_allclose(clip_renormalise(np.array([-1.0, -0.5])), [0.25, 0.75])
    with pytest.raises(ValueError, match="simplex"):
        DynamicField(simplex="softmax")  # type: ignore[arg-type]


def test_clip_renormalise_is_an_option_and_the_projection_the_default() -> None:
    assert DynamicField().simplex == "projection"
    assert DynamicField(simplex="clip-renormalise").to_json()["simplex"] == "clip-renormalise"
    x_r = np.array([0.5, 0.3, 0.35])
    u_h = GOALS[0] - x_r + np.array([0.0, 0.3, 0.0])
    beliefs = {}
    for simplex in ("projection", "clip-renormalise"):
        field = DynamicField(tau=10.0, excitation=4.0, simplex=simplex)
        before = field.reset(4)
        for _ in range(6):
            previous = before.copy()
            before = field.update(x_r, u_h, GOALS, 1.0)
        beliefs[simplex] = before
        # the last step by hand: Euler, then the constraint
        step = previous + (0.25 - previous) / 10.0 + field.drive(x_r, u_h, GOALS)
        expected = project_to_simplex(step) if simplex == "projection" else clip_renormalise(step)
        np.testing.assert_allclose(before, expected, atol=1e-12)
    # goals 1 and 3 are clipped either way; the survivors share the mass differently
    for p in beliefs.values():
        assert p[1] == p[3] == 0.0
    np.testing.assert_allclose(beliefs["projection"], [0.1032, 0, 0.8968, 0], atol=1e-4)
    np.testing.assert_allclose(beliefs["clip-renormalise"], [0.4116, 0, 0.5884, 0], atol=1e-4)


def test_belief_is_a_distribution_at_every_tick() -> None:
    for seed in range(6):
        n_goals = 1 + seed
        for field in (
            DynamicField(),
            DynamicField(tau=1e-3, excitation=1e6, switch_probability=0.49, radius=1e6),
            DynamicField(inhibition=0.0, translational_dims=2),
            DynamicField(tau=1e-3, excitation=1e6, simplex="clip-renormalise"),
        ):
            field.reset(n_goals)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                for x_r, u_h, goals, dt in adversarial_ticks(seed, n_goals):
                    p = field.update(x_r, u_h, goals, dt, u_a=-goals)
                    assert np.all(np.isfinite(p))
                    assert np.all(p >= 0.0)
                    assert math.isclose(float(p.sum()), 1.0, abs_tol=1e-9)


def test_a_straight_approach_makes_the_argmax_its_goal() -> None:
    for target in range(len(GOALS)):
        field = DynamicField()
        field.reset(len(GOALS))
        start = np.array([0.5, 0.3, 0.35])
        for s in np.linspace(0.0, 0.9, 60):
            p = field.update(start + s * (GOALS[target] - start), GOALS[target] - start, GOALS, 0.1)
        assert int(np.argmax(p)) == target


def test_invalid_parameters_are_rejected() -> None:
    for bad in (
        {"tau": 0.0},
        {"radius": -1.0},
        {"switch_probability": 0.5},
        {"excitation": -1.0},
        {"prior": [0.2, 0.2]},
        {"max_substeps": 0},
    ):
        with pytest.raises(ValueError):
            DynamicField(**bad)
    field = DynamicField()
    field.reset(3)
    with pytest.raises(ValueError):
        field.update(np.zeros(3), np.ones(3), GOALS[:3], -1.0)
    with pytest.raises(ValueError):
        field.update(np.zeros(3), np.ones(3), GOALS, 0.1)  # reset for 3 goals, given 4


def test_to_json_rebuilds_the_same_scheme() -> None:
    field = DynamicField(5.0, 2.0, 0.3, 0.1, 0.2, [0.5, 0.25, 0.25], 2, 50)
    params = dict(field.to_json())
    assert params.pop("kind") == "dynamic-field"
    assert DynamicField(**params).to_json() == field.to_json()


# -- the Sec. 5.4.3 comparison ---------------------------------------------------------------


def load_reproduction() -> ModuleType:
    return load_benchmark("reproduce_ch5_inference")


def test_field_and_recursive_bayes_beat_memory_based_in_the_simulation() -> None:
    reproduction = load_reproduction()
    results = reproduction.run(trials=12, seed=7, settings=reproduction.Settings())
    accuracy = {name: score.percent for name, score in results.overall.items()}
    assert accuracy["field-theoretic"] > accuracy["memory-based"] + 10.0
    assert accuracy["recursive Bayes"] > accuracy["memory-based"] + 10.0
    assert sum(results.trials_by_goals.values()) == 12
    assert set(results.trials_by_goals) == {3, 4, 5}


def test_memory_based_lands_near_the_dissertation_with_the_matched_horizon() -> None:
    reproduction = load_reproduction()
    settings = reproduction.Settings()
    assert settings.horizon == 26  # 6.5 steps per draw / 0.25 switch probability
    matched = reproduction.run(trials=12, seed=7, settings=settings).overall["memory-based"]
    whole = reproduction.Settings(memory_horizon=None)
    assert whole.horizon is None
    old = reproduction.run(trials=12, seed=7, settings=whole).overall["memory-based"]
    assert abs(matched.percent - 59.15) < 6.0, matched.percent
    assert old.percent < matched.percent - 10.0, (old.percent, matched.percent)


def test_the_simulation_is_seeded_per_trial() -> None:
    reproduction = load_reproduction()
    settings = reproduction.Settings()
    first = [
        reproduction.simulate(np.random.default_rng(child), settings)
        for child in np.random.SeedSequence(3).spawn(2)
    ]
    again = reproduction.simulate(
        np.random.default_rng(np.random.SeedSequence(3).spawn(5)[1]), settings
    )
    np.testing.assert_array_equal(first[1].positions, again.positions)
    assert 500 <= len(again.commands) <= 730
    speeds = np.linalg.norm(again.commands, axis=1)
    assert np.all(speeds <= settings.speed + 1e-12)
    assert 0.1 < np.mean(speeds == 0.0) < 0.6  # dropout, the zero section, waiting at goals
