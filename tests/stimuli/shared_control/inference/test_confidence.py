"""C1, C2 (Sec. 5.3.1), chapter 7's smoothed confidence (eq. 7.6, 7.7) and the belief adaptor."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator

import numpy as np
import pytest

from stimuli.shared_control.inference.base import FloatArray, GoalInference
from stimuli.shared_control.inference.confidence import (
    ConfidenceBelief,
    DirectednessConfidence,
    MovingAverage,
    ProximityConfidence,
    SmoothedConfidence,
    argmax_goal,
    directedness_confidence,
    proximity_confidence,
)

Tick = tuple[FloatArray, FloatArray, FloatArray, float]


def adversarial_ticks(seed: int, steps: int = 300) -> Iterator[Tick]:
    """Random (x_r, u_h, goals, dt), mixed with the cases that break naive code: zero commands,
    goals at the robot, coordinates near the float range (offsets that would overflow), tiny
    and huge dt."""
    rng = np.random.default_rng(seed)
    n_goals = int(rng.integers(1, 11))
    for _ in range(steps):
        scale = float(rng.choice([1e-300, 1e-3, 1.0, 1e6, 1e300]))
        goals = rng.normal(size=(n_goals, 3)) * scale
        x_r = rng.normal(size=3) * scale
        u_h = rng.normal(size=3) * float(rng.choice([0.0, 1e-300, 1.0, 1e300]))
        if rng.random() < 0.1:
            x_r = goals[0].copy()
        if rng.random() < 0.05:
            goals[0], x_r = np.full(3, 1.7e308), np.full(3, -1.7e308)
        yield x_r, u_h, goals, float(rng.choice([0.0, 1e-9, 1 / 60, 0.5, 1e6]))


def assert_distribution(p: FloatArray, n_goals: int) -> None:
    assert p.shape == (n_goals,)
    assert np.all(np.isfinite(p))
    assert np.all(p >= 0.0)
    assert math.isclose(float(p.sum()), 1.0, abs_tol=1e-9)


# -- C1, C2 ---------------------------------------------------------------------------------


def test_c1_by_hand() -> None:
    goals = np.array([[0.3, 0.0, 0.0], [0.15, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    # max(0, 1 - ||x_r - x_g|| / 0.3): distances 0.3, 0.15, 0, sqrt(3)
    np.testing.assert_allclose(
        proximity_confidence(np.zeros(3), goals, 0.3), [0.0, 0.5, 1.0, 0.0], atol=1e-15
    )


def test_c2_by_hand() -> None:
    x_r = np.array([1.0, 1.0, 1.0])
    goals = np.array([[2.0, 1.0, 1.0], [1.0, 3.0, 1.0], [0.0, 0.0, 1.0]])
    # u_h . (x_g - x_r) with offsets (1, 0, 0), (0, 2, 0), (-1, -1, 0) and u_h = (1, 2, 0)
    np.testing.assert_allclose(
        directedness_confidence(x_r, goals, np.array([1.0, 2.0, 0.0])), [1.0, 4.0, -3.0]
    )
    np.testing.assert_array_equal(directedness_confidence(x_r, goals, np.zeros(3)), np.zeros(3))


def test_c1_c2_stay_finite_and_silent_at_extreme_coordinates() -> None:
    goals = np.array([[1.7e308, 0.0, 0.0], [1e300, 1e300, 0.0], [-1e300, 0.0, 1e-300]])
    x_r = np.array([-1.7e308, 0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c1 = proximity_confidence(x_r, goals, 0.3)
        c2 = directedness_confidence(x_r, goals, np.array([1e300, -1e300, 1.0]))
    np.testing.assert_array_equal(c1, np.zeros(3))
    assert np.all(~np.isnan(c2))
    assert c2[0] > 0.0  # moving along +x towards the first goal: positive, saturated


def test_argmax_goal_is_eq_7_7_and_ties_go_first() -> None:
    assert argmax_goal(np.array([0.1, 0.7, 0.2])) == 1
    assert argmax_goal(np.array([0.4, 0.4, 0.2])) == 0


# -- the moving average -----------------------------------------------------------------------


def zoh_mean(times: FloatArray, values: FloatArray, t: float, window: float) -> float:
    """The mean over (t - window, t] of the signal that is values[k] on (times[k-1], times[k]]."""
    begins = np.concatenate(([0.0], times[:-1]))
    overlap = np.clip(np.minimum(times, t) - np.maximum(begins, t - window), 0.0, None)
    return float(overlap @ values / overlap.sum())


@pytest.mark.parametrize("dt", [1 / 60, 1 / 30, 0.1, 0.25, 0.45, 0.7, 5.0])
def test_moving_average_of_a_step_at_any_dt(dt: float) -> None:
    average = MovingAverage(0.6)
    switch_tick = math.ceil(2.0 / dt)
    for k in range(1, switch_tick + math.ceil(1.5 / dt)):
        mean = average.push(np.array([0.0 if k < switch_tick else 1.0]), dt)
        t = k * dt
        # the window (t - 0.6, t] holds the new value since (switch_tick - 1) dt
        expected = min(1.0, max(0.0, (t - (switch_tick - 1) * dt) / 0.6)) if t >= 0.6 else 0.0
        assert mean[0] == pytest.approx(expected, abs=1e-9), (k, t)


def test_moving_average_with_varying_dt_matches_the_integral() -> None:
    rng = np.random.default_rng(3)
    average = MovingAverage(0.6)
    dts = rng.choice([0.0, 1e-4, 1 / 60, 0.05, 0.3, 0.9], size=400)
    values = rng.normal(size=(400, 2, 3))
    times = np.cumsum(dts)
    for k in range(400):
        mean = average.push(values[k], float(dts[k]))
        assert mean.shape == (2, 3)
        seen = dts[: k + 1] > 0
        if not seen.any():
            continue
        expected = [
            zoh_mean(times[: k + 1][seen], values[: k + 1][seen][:, i, j], times[k], 0.6)
            for i in range(2)
            for j in range(3)
        ]
        np.testing.assert_allclose(mean.ravel(), expected, atol=1e-9)


# -- eq. 7.6 --------------------------------------------------------------------------------


def test_eq_7_6_by_hand() -> None:
    confidence = SmoothedConfidence(w1=0.5, w2=0.5)
    confidence.reset(3)
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [-0.5, 0.0, 0.0]])
    c = confidence.evaluate(np.zeros(3), np.array([0.4, 0.0, 0.0]), goals, 1 / 60)
    # u_a,g = the line to g: cos = 1, 0, -1 (clipped to 0); d = 1, 2, 0.5
    np.testing.assert_allclose(
        c, [0.5 + 0.5 * math.exp(-1.0), 0.5 * math.exp(-2.0), 0.5 * math.exp(-0.5)]
    )
    assert argmax_goal(c) == 0


def test_eq_7_6_uses_the_autonomy_commands_when_given() -> None:
    confidence = SmoothedConfidence(w1=1.0, w2=0.0)
    confidence.reset(2)
    goals = np.array([[1.0, 0.0], [0.0, 1.0]])
    u_a = np.array([[0.0, 3.0], [1.0, 1.0]])  # goal 0's autonomy happens to point along +y
    c = confidence.evaluate(np.zeros(2), np.array([0.0, 1.0]), goals, 0.1, u_a)
    np.testing.assert_allclose(c, [1.0, math.sqrt(0.5)])


def test_confidence_stays_in_the_unit_interval() -> None:
    for seed in range(4):
        confidence = SmoothedConfidence(w1=0.7, w2=0.3)
        n_goals = 0
        for x_r, u_h, goals, dt in adversarial_ticks(seed):
            if len(goals) != n_goals:
                n_goals = len(goals)
                confidence.reset(n_goals)
            c = confidence.evaluate(x_r, u_h, goals, dt)
            assert np.all(c >= 0.0)
            assert np.all(c <= 1.0)


def test_weights_that_could_leave_the_unit_interval_are_rejected() -> None:
    with pytest.raises(ValueError):
        SmoothedConfidence(w1=0.8, w2=0.3)
    with pytest.raises(ValueError):
        SmoothedConfidence(w1=-0.1, w2=0.5)


def test_confidence_is_held_while_the_human_gives_no_command() -> None:
    confidence = SmoothedConfidence()
    confidence.reset(2)
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    before = confidence.evaluate(np.zeros(3), np.array([1.0, 0.0, 0.0]), goals, 0.1).copy()
    held = confidence.evaluate(np.array([0.0, 0.9, 0.0]), np.zeros(3), goals, 0.1)
    np.testing.assert_array_equal(held, before)  # the robot moved, c was not recomputed
    moved = confidence.evaluate(np.array([0.0, 0.9, 0.0]), np.array([1e-3, 0, 0]), goals, 0.1)
    assert not np.array_equal(moved, before)


def test_smoothing_ignores_a_short_blip_that_the_raw_command_would_follow() -> None:
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    picks = {}
    for window in (0.6, 1e-3):
        confidence = SmoothedConfidence(window=window, w1=1.0, w2=0.0)
        confidence.reset(2)
        for _ in range(60):  # 1 s towards goal 0
            confidence.evaluate(np.zeros(3), np.array([1.0, 0.0, 0.0]), goals, 1 / 60)
        for _ in range(6):  # 0.1 s towards goal 1
            c = confidence.evaluate(np.zeros(3), np.array([0.0, 1.0, 0.0]), goals, 1 / 60)
        picks[window] = argmax_goal(c)
    assert picks == {0.6: 0, 1e-3: 1}


def test_the_smoothed_confidence_does_not_depend_on_the_tick_rate() -> None:
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 0.5, 0.5]])

    def after(dt: float) -> FloatArray:
        confidence = SmoothedConfidence()
        confidence.reset(3)
        ticks = round(0.4 / dt)
        for k in range(3 * ticks):  # 0.4 s each of three commands, at the origin
            command = np.eye(3)[k // ticks]
            c = confidence.evaluate(np.zeros(3), command, goals, dt)
        return c

    np.testing.assert_allclose(after(1 / 60), after(1 / 20), atol=1e-9)


# -- the belief adaptor -----------------------------------------------------------------------


def test_adaptor_normalises_and_is_uniform_when_nothing_is_confident() -> None:
    belief: GoalInference = ConfidenceBelief(ProximityConfidence(0.3))
    np.testing.assert_allclose(belief.reset(4), np.full(4, 0.25))
    goals = np.array([[0.15, 0.0, 0.0], [0.0, 0.0, 0.0], [5.0, 0, 0], [0.0, 5.0, 0]])
    np.testing.assert_allclose(
        belief.update(np.zeros(3), np.zeros(3), goals, 0.1), [1 / 3, 2 / 3, 0.0, 0.0]
    )
    far = np.full(3, 100.0)
    np.testing.assert_allclose(belief.update(far, np.zeros(3), goals, 0.1), np.full(4, 0.25))


def test_adaptor_gives_negative_c2_no_weight() -> None:
    belief = ConfidenceBelief(DirectednessConfidence())
    belief.reset(3)
    goals = np.array([[1.0, 0.0, 0.0], [0.0, 3.0, 0.0], [-1.0, 0.0, 0.0]])
    p = belief.update(np.zeros(3), np.array([1.0, 1.0, 0.0]), goals, 0.1)
    np.testing.assert_allclose(p, [0.25, 0.75, 0.0])
    p = belief.update(np.zeros(3), np.zeros(3), goals, 0.1)
    np.testing.assert_allclose(p, np.full(3, 1 / 3))


@pytest.mark.parametrize(
    "confidence", [ProximityConfidence(), DirectednessConfidence(), SmoothedConfidence()]
)
def test_adaptor_belief_is_a_distribution_at_every_tick(
    confidence: ProximityConfidence | DirectednessConfidence | SmoothedConfidence,
) -> None:
    for seed in range(4):
        belief = ConfidenceBelief(confidence)
        n_goals = 0
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for x_r, u_h, goals, dt in adversarial_ticks(seed):
                if len(goals) != n_goals:
                    n_goals = len(goals)
                    assert_distribution(belief.reset(n_goals), n_goals)
                assert_distribution(belief.update(x_r, u_h, goals, dt), n_goals)


@pytest.mark.parametrize(
    "confidence", [ProximityConfidence(), DirectednessConfidence(), SmoothedConfidence()]
)
def test_a_straight_approach_makes_the_argmax_its_goal(
    confidence: ProximityConfidence | DirectednessConfidence | SmoothedConfidence,
) -> None:
    goals = np.array([[0.8, 0.1, 0.3], [0.2, 0.5, 0.6], [0.9, 0.5, 0.1], [0.1, 0.1, 0.1]])
    for target in range(len(goals)):
        belief = ConfidenceBelief(confidence)
        belief.reset(len(goals))
        start = np.array([0.5, 0.3, 0.35])
        for s in np.linspace(0.0, 0.9, 60):
            x_r = start + s * (goals[target] - start)
            p = belief.update(x_r, goals[target] - start, goals, 1 / 60)
        assert argmax_goal(p) == target


def test_to_json_rebuilds_the_same_confidence() -> None:
    for confidence in (
        ProximityConfidence(0.2),
        DirectednessConfidence(),
        SmoothedConfidence(0.5, 0.3, 0.6, 2.0),
    ):
        params = dict(confidence.to_json())
        kind = params.pop("kind")
        assert kind.startswith("confidence-")
        assert type(confidence)(**params).to_json() == confidence.to_json()
    assert ConfidenceBelief(ProximityConfidence()).to_json() == {
        "kind": "confidence-belief",
        "confidence": {"kind": "confidence-c1", "radius": 0.3},
    }
