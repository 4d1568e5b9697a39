"""The recursive Bayesian goal inference (Sec. 5.4.3, eq. 6.6): transitions, likelihood, limits."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

import numpy as np
import pytest

from stimuli.shared_control.inference.base import FloatArray, GoalInference
from stimuli.shared_control.inference.recursive_bayes import RecursiveBayes

Tick = tuple[FloatArray, FloatArray, FloatArray, float]
GOALS = np.array([[0.8, 0.1, 0.3], [0.2, 0.5, 0.6], [0.9, 0.5, 0.1], [0.1, 0.1, 0.1]])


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


def test_one_step_by_hand() -> None:
    # switch_rate ln(2)/2 over dt = 1 with n_g = 2: epsilon = (1/2)(1 - e^{-2 r}) = 1/4
    bayes = RecursiveBayes(concentration=1.0, switch_rate=math.log(2) / 2, prior=[0.8, 0.2])
    bayes.reset(2)
    np.testing.assert_allclose(bayes.predict(1.0), [0.65, 0.35])  # 0.75 * 0.8 + 0.25 * 0.2
    goals = np.array([[1.0, 0.0], [0.0, 1.0]])
    p = bayes.update(np.zeros(2), np.array([2.0, 0.0]), goals, 1.0)
    # likelihood e^{beta dt cos}: e^1 for goal 0 (cos 1), e^0 for goal 1 (cos 0)
    expected = 0.65 * math.e / (0.65 * math.e + 0.35)  # 0.83466
    np.testing.assert_allclose(p, [expected, 1.0 - expected])


def test_one_step_with_a_given_transition_matrix() -> None:
    transition = [[0.9, 0.1, 0.0], [0.0, 0.5, 0.5], [0.2, 0.2, 0.6]]
    bayes = RecursiveBayes(transition=transition, prior=[0.5, 0.5, 0.0])
    bayes.reset(3)
    # a zero command: the likelihood is uniform, the belief is b P
    p = bayes.update(np.zeros(3), np.zeros(3), GOALS[:3], 123.0)
    np.testing.assert_allclose(p, [0.45, 0.3, 0.25])


def test_zero_commands_converge_to_the_stationary_distribution() -> None:
    transition = np.array([[0.9, 0.1, 0.0], [0.0, 0.5, 0.5], [0.2, 0.2, 0.6]])
    values, vectors = np.linalg.eig(transition.T)
    stationary = np.real(vectors[:, np.argmin(abs(values - 1.0))])
    stationary /= stationary.sum()
    assert not np.allclose(stationary, 1 / 3)  # the point of Sec. 5.4.3: not uniform
    bayes = RecursiveBayes(concentration=5.0, transition=transition)
    bayes.reset(3)
    for _ in range(50):
        bayes.update(np.zeros(3), GOALS[0], GOALS[:3], 0.1)
    for _ in range(300):
        p = bayes.update(np.zeros(3), np.zeros(3), GOALS[:3], 0.1)
    np.testing.assert_allclose(p, stationary, atol=1e-9)


def test_the_default_chain_relaxes_to_uniform_at_its_rate() -> None:
    bayes = RecursiveBayes(concentration=20.0, switch_rate=0.5)
    bayes.reset(4)
    for _ in range(30):
        bayes.update(np.zeros(3), GOALS[2], GOALS, 0.1)
    start = bayes.belief.copy()
    assert start.max() > 0.8
    for _ in range(40):  # 2 s without a command
        p = bayes.update(np.zeros(3), np.zeros(3), GOALS, 0.05)
    # continuous-time chain: deviations from uniform decay as e^{-r t n/(n-1)}
    np.testing.assert_allclose(p - 0.25, (start - 0.25) * math.exp(-0.5 * 2.0 * 4 / 3))
    np.testing.assert_allclose(bayes.update(np.zeros(3), np.zeros(3), GOALS, 1e6), 0.25)


def test_evidence_per_second_does_not_depend_on_the_tick_rate() -> None:
    def after(dt: float, switch_rate: float) -> FloatArray:
        bayes = RecursiveBayes(concentration=2.0, switch_rate=switch_rate)
        bayes.reset(4)
        start = np.array([0.5, 0.3, 0.35])
        for k in range(round(1.0 / dt)):
            x_r = start + k * dt * 0.2 * (GOALS[1] - start)
            bayes.update(x_r, GOALS[1] - start, GOALS, dt)
        return bayes.belief

    np.testing.assert_allclose(after(1 / 60, 0.0), after(1 / 10, 0.0), atol=0.01)
    np.testing.assert_allclose(after(1 / 60, 0.3), after(1 / 10, 0.3), atol=0.02)
    assert np.argmax(after(1 / 60, 0.3)) == 1


def test_zero_command_likelihood_is_uniform() -> None:
    bayes = RecursiveBayes()
    bayes.reset(4)
    np.testing.assert_array_equal(
        bayes.log_likelihood(np.zeros(3), np.zeros(3), GOALS, 1 / 60), np.zeros(4)
    )


def test_belief_is_a_distribution_at_every_tick() -> None:
    for seed in range(6):
        n_goals = 1 + seed
        schemes: list[GoalInference] = [
            RecursiveBayes(),
            RecursiveBayes(concentration=1e3, switch_rate=0.0),
            RecursiveBayes(transition=np.eye(n_goals)),
        ]
        for bayes in schemes:
            bayes.reset(n_goals)
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                for x_r, u_h, goals, dt in adversarial_ticks(seed, n_goals):
                    p = bayes.update(x_r, u_h, goals, dt)
                    assert np.all(np.isfinite(p))
                    assert np.all(p >= 0.0)
                    assert math.isclose(float(p.sum()), 1.0, abs_tol=1e-9)


def test_a_straight_approach_makes_the_argmax_its_goal() -> None:
    for target in range(len(GOALS)):
        bayes = RecursiveBayes()
        bayes.reset(len(GOALS))
        start = np.array([0.5, 0.3, 0.35])
        for s in np.linspace(0.0, 0.9, 60):
            p = bayes.update(start + s * (GOALS[target] - start), GOALS[target] - start, GOALS, 0.1)
        assert int(np.argmax(p)) == target


def test_invalid_parameters_are_rejected() -> None:
    with pytest.raises(ValueError):
        RecursiveBayes(transition=[[0.5, 0.4], [0.5, 0.5]])
    with pytest.raises(ValueError):
        RecursiveBayes(prior=[0.5, 0.6])
    with pytest.raises(ValueError):
        RecursiveBayes(concentration=-1.0)
    with pytest.raises(ValueError):
        RecursiveBayes(prior=[0.5, 0.5]).reset(3)
    bayes = RecursiveBayes()
    bayes.reset(2)
    with pytest.raises(ValueError):
        bayes.update(np.zeros(2), np.ones(2), np.eye(2), math.nan)


def test_to_json_rebuilds_the_same_scheme() -> None:
    bayes = RecursiveBayes(2.5, 0.1, [[0.9, 0.1], [0.2, 0.8]], [0.3, 0.7])
    params = dict(bayes.to_json())
    assert params.pop("kind") == "recursive-bayes"
    assert RecursiveBayes(**params).to_json() == bayes.to_json()
