"""The memory-based (minimum-cost) prediction of [49] (Sec. 5.4.3)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from stimuli.shared_control.inference.memory_based import MemoryBased

GOALS = np.array([[0.8, 0.1, 0.3], [0.2, 0.5, 0.6], [0.9, 0.5, 0.1], [0.1, 0.1, 0.1]])


def test_one_step_by_hand() -> None:
    memory = MemoryBased(cost_scale=2.0)
    memory.reset(2)
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    np.testing.assert_allclose(memory.update(np.zeros(3), np.zeros(3), goals, 0.1), [0.5, 0.5])
    p = memory.update(np.array([0.5, 0.0, 0.0]), np.zeros(3), goals, 0.1)
    # detour L + ||x_g - U|| - ||x_g - S||: A 0.5 + 0.5 - 1 = 0; B 0.5 + sqrt(1.25) - 1 = 0.618
    # p_A = 1 / (1 + e^{-2 * 0.618}) = 0.7749
    detour_b = 0.5 + math.sqrt(1.25) - 1.0
    np.testing.assert_allclose(p[0], 1.0 / (1.0 + math.exp(-2.0 * detour_b)))
    assert memory.path_length == pytest.approx(0.5)
    np.testing.assert_array_equal(memory.start, np.zeros(3))


def test_path_length_is_the_travelled_length() -> None:
    memory = MemoryBased()
    memory.reset(4)
    square = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 0), (0, 0, 0)]
    for corner in square:
        memory.update(np.array(corner, dtype=float), np.zeros(3), GOALS, 0.1)
    assert memory.path_length == pytest.approx(4.0)


def test_no_motion_leaves_the_belief_where_it_was() -> None:
    memory = MemoryBased()
    memory.reset(4)
    start = np.array([0.5, 0.3, 0.35])
    for s in np.linspace(0.0, 0.5, 20):
        p = memory.update(start + s * (GOALS[1] - start), GOALS[1] - start, GOALS, 0.1).copy()
    for _ in range(100):  # u_h = 0: the robot stays, the prediction does not decay (Fig. 5.4 A)
        held = memory.update(start + 0.5 * (GOALS[1] - start), np.zeros(3), GOALS, 0.1)
    np.testing.assert_array_equal(held, p)


def test_a_horizon_forgets_the_old_path_but_not_during_stillness() -> None:
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    whole, recent = MemoryBased(), MemoryBased(horizon=3)
    for memory in (whole, recent):
        memory.reset(2)
    path = [np.array([0.1 * k, 0.0, 0.0]) for k in range(6)]  # towards goal 0 ...
    path += [np.array([0.5, 0.1 * k, 0.0]) for k in range(1, 5)]  # ... then towards goal 1
    for x in path:
        p_whole = whole.update(x, np.zeros(3), goals, 0.1)
        p_recent = recent.update(x, np.zeros(3), goals, 0.1)
    assert np.argmax(p_whole) == 0  # the whole path still favours the first goal
    assert np.argmax(p_recent) == 1  # the last 3 moves favour the second
    moved_start = recent.start
    assert moved_start is not None
    np.testing.assert_allclose(moved_start, [0.5, 0.1, 0.0])  # S: 3 moves back
    # detour over the window: ||g - U|| - ||g - S|| + (L cancels)
    u, start = path[-1], path[-4]
    detour = np.linalg.norm(goals - u, axis=1) - np.linalg.norm(goals - start, axis=1)
    expected = np.exp(-10.0 * (detour - detour.min()))
    np.testing.assert_allclose(p_recent, expected / expected.sum())
    for _ in range(10):  # standing still adds no samples: S and the belief stay
        held = recent.update(path[-1], np.zeros(3), goals, 0.1)
    np.testing.assert_allclose(held, p_recent)
    held_start = recent.start
    assert held_start is not None
    np.testing.assert_allclose(held_start, [0.5, 0.1, 0.0])
    assert recent.path_length == pytest.approx(whole.path_length)
    recent.reset(2)
    assert recent.start is None
    assert recent.to_json()["horizon"] == 3 and MemoryBased().to_json()["horizon"] is None
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="horizon"):
            MemoryBased(horizon=bad)  # type: ignore[arg-type]


def test_the_prior_multiplies_and_survives_equal_detours() -> None:
    memory = MemoryBased(prior=[0.6, 0.3, 0.1])
    np.testing.assert_allclose(memory.reset(3), [0.6, 0.3, 0.1])
    goals = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 5.0]])
    p = memory.update(np.zeros(2), np.zeros(2), goals, 0.1)
    np.testing.assert_allclose(p, [0.6, 0.3, 0.1])
    p = memory.update(np.array([0.0, 0.1]), np.zeros(2), goals, 0.1)  # equal detours to 0, 1
    assert p[0] / p[1] == pytest.approx(2.0)


def test_cost_scale_sets_the_sharpness_not_the_argmax() -> None:
    rng = np.random.default_rng(8)
    soft, sharp = MemoryBased(cost_scale=1.0), MemoryBased(cost_scale=50.0)
    soft.reset(4)
    sharp.reset(4)
    x = np.array([0.5, 0.3, 0.35])
    for _ in range(200):
        x = x + rng.normal(0.0, 0.02, 3)
        p, q = soft.update(x, np.zeros(3), GOALS, 0.1), sharp.update(x, np.zeros(3), GOALS, 0.1)
        assert np.argmax(p) == np.argmax(q)
        assert q.max() >= p.max() - 1e-12


def test_belief_is_a_distribution_at_every_tick() -> None:
    rng = np.random.default_rng(2)
    for _ in range(20):
        n_goals = int(rng.integers(1, 11))
        memory = MemoryBased(cost_scale=float(rng.choice([0.0, 10.0, 1e6])))
        memory.reset(n_goals)
        scale = float(rng.choice([1e-300, 1.0, 1e300]))
        goals = rng.normal(size=(n_goals, 3)) * scale
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for _ in range(100):
                x_r = rng.normal(size=3) * scale
                if rng.random() < 0.1:
                    x_r = goals[-1].copy()
                if rng.random() < 0.05:
                    x_r = np.full(3, float(rng.choice([-1.7e308, 1.7e308])))
                p = memory.update(x_r, np.zeros(3), goals, float(rng.choice([0.0, 1e6])))
                assert np.all(np.isfinite(p))
                assert np.all(p >= 0.0)
                assert math.isclose(float(p.sum()), 1.0, abs_tol=1e-9)


def test_a_straight_approach_makes_the_argmax_its_goal() -> None:
    for target in range(len(GOALS)):
        memory = MemoryBased()
        memory.reset(len(GOALS))
        start = np.array([0.5, 0.3, 0.35])
        for s in np.linspace(0.0, 0.9, 60):
            p = memory.update(start + s * (GOALS[target] - start), np.zeros(3), GOALS, 0.1)
        assert int(np.argmax(p)) == target


def test_reset_forgets_the_start() -> None:
    memory = MemoryBased()
    memory.reset(4)
    memory.update(np.zeros(3), np.zeros(3), GOALS, 0.1)
    memory.update(np.ones(3), np.zeros(3), GOALS, 0.1)
    memory.reset(4)
    assert memory.start is None
    assert memory.path_length == 0.0


def test_to_json_rebuilds_the_same_scheme() -> None:
    memory = MemoryBased(3.0, [0.25, 0.75])
    params = dict(memory.to_json())
    assert params.pop("kind") == "memory-based"
    assert MemoryBased(**params).to_json() == memory.to_json()
    with pytest.raises(ValueError):
        MemoryBased(prior=[0.5, 0.5]).reset(3)
