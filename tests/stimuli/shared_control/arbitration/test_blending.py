"""Blending (eq. 5.8 / 7.5), alpha(p(g*); rho) (Sec. 5.5, 6.5) and alpha_theta(c) (fig. 7.1)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stimuli.shared_control.arbitration.blending import (
    Rho,
    Theta,
    alpha_rho,
    alpha_theta,
    blend,
)

# -- blend ----------------------------------------------------------------------------------


def test_blend_is_the_convex_combination() -> None:
    rng = np.random.default_rng(5)
    for _ in range(200):
        u_h, u_a = rng.normal(size=6), rng.normal(size=6)
        alpha = float(rng.uniform())
        u_f = blend(u_h, u_a, alpha)
        np.testing.assert_allclose(u_f, alpha * u_a + (1 - alpha) * u_h, rtol=0, atol=1e-15)
        assert np.all(u_f >= np.minimum(u_h, u_a) - 1e-12)
        assert np.all(u_f <= np.maximum(u_h, u_a) + 1e-12)
    u_h, u_a = np.array([1.0, 2.0]), np.array([-3.0, 0.5])
    np.testing.assert_array_equal(blend(u_h, u_a, 0.0), u_h)
    np.testing.assert_array_equal(blend(u_h, u_a, 1.0), u_a)
    np.testing.assert_allclose(blend(u_h, u_a, 0.25), [0.0, 1.625])


@pytest.mark.parametrize("alpha", [-0.01, 1.01, math.nan, math.inf])
def test_blend_rejects_alpha_outside_the_unit_interval(alpha: float) -> None:
    with pytest.raises(ValueError, match="alpha"):
        blend(np.zeros(3), np.zeros(3), alpha)


def test_blend_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match="shape"):
        blend(np.zeros(3), np.zeros(6), 0.5)


# -- alpha(p(g*); rho) ---------------------------------------------------------------------


def test_chapter5_preset_by_hand() -> None:
    rho = Rho.chapter5(2)  # rho1 = 0.6, rho2 = 0.7, rho3 = 0.7
    assert (rho.rho1, rho.rho2, rho.rho3) == pytest.approx((0.6, 0.7, 0.7))
    assert alpha_rho(0.5, rho) == 0.0
    assert alpha_rho(0.6, rho) == 0.0  # at rho1: still 0 (p <= rho1)
    assert alpha_rho(0.65, rho) == pytest.approx(0.35)  # 0.7 * 0.05 / 0.1
    assert alpha_rho(0.7, rho) == pytest.approx(0.7)  # at rho2: the top of the ramp
    assert alpha_rho(1.0, rho) == 0.7
    three = Rho.chapter5(3)  # 0.4, 0.4667, 0.7
    assert alpha_rho(three.rho1, three) == 0.0
    assert alpha_rho(1.3 / 3, three) == pytest.approx(0.35)
    assert alpha_rho(1.4 / 3, three) == pytest.approx(0.7)


def test_chapter6_preset_by_hand() -> None:
    rho = Rho.chapter6(4)  # rho1 = 0.275, rho2 = 0.3, rho3 = 0.8
    assert (rho.rho1, rho.rho2, rho.rho3) == pytest.approx((0.275, 0.3, 0.8))
    assert alpha_rho(0.25, rho) == 0.0  # the uniform belief 1/n_g gives no assistance
    assert alpha_rho(0.275, rho) == 0.0
    assert alpha_rho(0.2875, rho) == pytest.approx(0.4)
    assert alpha_rho(0.3, rho) == pytest.approx(0.8)
    assert alpha_rho(0.9, rho) == 0.8
    assert Rho.chapter6(np.int64(4)) == rho  # n_g straight from an array's length
    with pytest.raises(ValueError, match="n_goals"):
        Rho.chapter6(4.0)  # type: ignore[arg-type]
    ten = Rho.chapter6(10)
    assert alpha_rho(0.115, ten) == pytest.approx(0.4)


@pytest.mark.parametrize("preset", [Rho.chapter5, Rho.chapter6])
def test_presets_need_two_goals(preset: object) -> None:
    with pytest.raises(ValueError, match="n_goals"):
        preset(1)  # type: ignore[operator]
    with pytest.raises(ValueError, match="n_goals"):
        preset(0)  # type: ignore[operator]


@pytest.mark.parametrize(
    ("values", "name"),
    [
        ((0.5, 0.5, 0.7), "rho2"),
        ((0.6, 0.5, 0.7), "rho2"),
        ((-0.1, 0.5, 0.7), "rho1"),
        ((0.1, 1.5, 0.7), "rho2"),
        ((0.1, 0.5, 1.2), "rho3"),
        ((0.1, 0.5, math.nan), "rho3"),
    ],
)
def test_rho_validation_names_the_parameter(values: tuple[float, float, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        Rho(*values)


def test_alpha_rho_bounded_and_monotone_for_random_parameters() -> None:
    rng = np.random.default_rng(11)
    for _ in range(200):
        lo, hi = np.sort(rng.uniform(size=2))
        if hi - lo < 1e-9:
            continue
        rho = Rho(float(lo), float(hi), float(rng.uniform()))
        p = np.sort(rng.uniform(-0.2, 1.2, size=50))
        alphas = np.array([alpha_rho(float(v), rho) for v in p])
        assert np.all(alphas >= 0.0)
        assert np.all(alphas <= rho.rho3)
        assert np.all(np.diff(alphas) >= 0.0)


def test_alpha_rho_rejects_nan() -> None:
    with pytest.raises(ValueError, match="p_star"):
        alpha_rho(math.nan, Rho.chapter5(3))


def test_rho_json_round_trip_and_presets() -> None:
    rho = Rho.chapter6(5)
    assert Rho.from_json(json.loads(json.dumps(rho.to_json()))) == rho
    assert Rho.from_json({"preset": "chapter5", "n_goals": 4}) == Rho.chapter5(4)
    with pytest.raises(ValueError, match="preset"):
        Rho.from_json({"preset": "chapter9", "n_goals": 4})


# -- alpha_theta(c) ------------------------------------------------------------------------


def test_alpha_theta_by_hand() -> None:
    theta = Theta(0.2, 0.6, 0.8)
    assert alpha_theta(0.0, theta) == 0.0
    assert alpha_theta(0.2, theta) == 0.0  # at theta1: blending has not started
    assert alpha_theta(0.4, theta) == pytest.approx(0.4)  # half way up the ramp
    assert alpha_theta(0.6, theta) == pytest.approx(0.8)  # at theta2: the maximum theta3
    assert alpha_theta(1.0, theta) == 0.8
    assert alpha_theta(-1.0, theta) == 0.0  # outside [0, 1]: clamps
    assert alpha_theta(2.0, theta) == 0.8


def test_alpha_theta_step_when_theta1_equals_theta2() -> None:
    theta = Theta(0.5, 0.5, 0.6)
    assert alpha_theta(0.5, theta) == 0.0
    assert alpha_theta(0.5 + 1e-9, theta) == 0.6
    assert alpha_theta(0.0, Theta(0.0, 0.0, 1.0)) == 0.0
    assert alpha_theta(1e-12, Theta(0.0, 0.0, 1.0)) == 1.0
    assert alpha_theta(1.0, Theta(1.0, 1.0, 1.0)) == 0.0  # never blends for c in [0, 1]


def test_theta3_zero_is_teleoperation() -> None:
    theta = Theta(0.1, 0.3, 0.0)
    assert all(alpha_theta(c, theta) == 0.0 for c in np.linspace(0, 1, 21))


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ((0.7, 0.6, 0.5), "theta1 .* must not exceed theta2"),
        ((-0.1, 0.6, 0.5), "theta1"),
        ((0.1, 1.1, 0.5), "theta2"),
        ((0.1, 0.6, 1.5), "theta3"),
        ((math.nan, 0.6, 0.5), "theta1"),
    ],
)
def test_theta_validation_names_the_parameter(
    values: tuple[float, float, float], message: str
) -> None:
    with pytest.raises(ValueError, match=message):
        Theta(*values)


def test_alpha_theta_bounded_and_monotone_for_random_parameters() -> None:
    rng = np.random.default_rng(3)
    for i in range(300):
        lo, hi = np.sort(rng.uniform(size=2))
        if i % 10 == 0:
            hi = lo  # include steps
        theta = Theta(float(lo), float(hi), float(rng.uniform()))
        c = np.sort(np.concatenate((rng.uniform(-0.1, 1.1, size=60), [lo, hi])))
        alphas = np.array([alpha_theta(float(v), theta) for v in c])
        assert np.all(alphas >= 0.0)
        assert np.all(alphas <= theta.theta3)
        assert np.all(np.diff(alphas) >= 0.0)


def test_alpha_theta_rejects_nan() -> None:
    with pytest.raises(ValueError, match="c must not be NaN"):
        alpha_theta(math.nan, Theta(0.2, 0.6, 0.8))
