"""The stable dynamical-system policy x_dot = f_g(x) learned from demonstrations (Sec. 7.2.7)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stimuli.shared_control.autonomy.dynamical_system import (
    GoalPolicies,
    StableDS,
    StableDSEstimator,
    project_stable,
)

#: A stable linear system whose symmetric part is negative definite (a damped spiral).
A_TRUE = np.array([[-1.0, 0.8], [-0.8, -0.5]])
X_STAR = np.array([0.3, -0.2])
DT = 0.01


def rk4(f: object, x: np.ndarray, dt: float, steps: int) -> np.ndarray:
    out = [x]
    for _ in range(steps):
        k1 = f(x)  # type: ignore[operator]
        k2 = f(x + 0.5 * dt * k1)  # type: ignore[operator]
        k3 = f(x + 0.5 * dt * k2)  # type: ignore[operator]
        k4 = f(x + dt * k3)  # type: ignore[operator]
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x)
    return np.array(out)


def linear_demos(count: int = 5, steps: int = 600) -> tuple[list[np.ndarray], list[np.ndarray]]:
    rng = np.random.default_rng(1)
    demos = [
        rk4(lambda x: A_TRUE @ (x - X_STAR), X_STAR + rng.uniform(-1, 1, 2), DT, steps)
        for _ in range(count)
    ]
    return demos, [(d - X_STAR) @ A_TRUE.T for d in demos]


def curved_demos() -> list[np.ndarray]:
    """Four S-shaped reaches into the origin, from slightly different starts."""
    s = np.linspace(0.0, 1.0, 300)[:, None]
    return [
        np.hstack(((1 - s) * (1 + 0.05 * i), (1 - s) * (0.3 * np.sin(3 * np.pi * s) + 0.05 * i)))
        for i in range(4)
    ]


@pytest.fixture(scope="module")
def curved() -> StableDS:
    return StableDSEstimator(n_components=5).fit(curved_demos(), DT)


# -- reproduction ----------------------------------------------------------------------------


def test_reproduces_a_linear_system_from_exact_velocities() -> None:
    demos, velocities = linear_demos()
    one = StableDSEstimator(n_components=1, align_ends=False).fit(
        demos, DT, velocities=velocities, attractor=X_STAR
    )
    np.testing.assert_allclose(one.matrices[0], A_TRUE, atol=1e-8)
    three = StableDSEstimator(n_components=3, align_ends=False).fit(
        demos, DT, velocities=velocities, attractor=X_STAR
    )
    points, rates = np.concatenate(demos), np.concatenate(velocities)
    assert np.linalg.norm(three(points) - rates) / np.linalg.norm(rates) < 1e-5


def test_reproduces_a_linear_system_from_positions_alone() -> None:
    demos, velocities = linear_demos(steps=1500)  # 15 s: the demos end at the attractor
    model = StableDSEstimator(n_components=3).fit(demos, DT)
    np.testing.assert_allclose(model.attractor, X_STAR, atol=1e-3)
    points, rates = np.concatenate(demos), np.concatenate(velocities)
    assert np.linalg.norm(model(points) - rates) / np.linalg.norm(rates) < 2e-3
    # Simulated from a demonstration's start, the model retraces it.
    replay = rk4(model, demos[0][0], DT, 600)
    assert np.max(np.linalg.norm(replay - demos[0][:601], axis=1)) < 5e-3


def test_refinement_never_fits_worse(curved: StableDS) -> None:
    demos = curved_demos()
    points = np.concatenate(demos)
    rates = np.concatenate([np.gradient(d, DT, axis=0) for d in demos])
    local = StableDSEstimator(n_components=5, refine_iterations=0).fit(demos, DT)
    assert np.linalg.norm(curved(points) - rates) <= np.linalg.norm(local(points) - rates)


# -- stability ----------------------------------------------------------------------------------


def test_every_component_is_contracting(curved: StableDS) -> None:
    margin = StableDSEstimator().stability_margin
    for a in curved.matrices:
        assert np.linalg.eigvalsh(a + a.T).max() <= -2 * margin + 1e-9


def test_lyapunov_function_decreases_everywhere(curved: StableDS) -> None:
    # dV/dt = 2 (x - x*) . f(x) <= -2 margin ||x - x*||^2 for V = ||x - x*||^2.
    rng = np.random.default_rng(12)
    points = curved.attractor + rng.uniform(-10, 10, size=(2000, 2))
    y = points - curved.attractor
    dv = 2 * np.einsum("nd,nd->n", y, curved(points))
    assert np.all(dv <= -2 * 0.05 * np.einsum("nd,nd->n", y, y) + 1e-9)


def test_converges_to_the_attractor_from_random_starts(curved: StableDS) -> None:
    rng = np.random.default_rng(13)
    starts = curved.attractor + rng.uniform(-3, 3, size=(20, 2))
    paths = rk4(curved, starts, 0.02, 4000)  # all starts at once: (steps, 20, 2)
    v = np.sum((paths - curved.attractor) ** 2, axis=2)
    moving = v[:-1] > 1e-20
    assert np.all(np.diff(v, axis=0)[moving] < 0)
    assert np.all(v[-1] < 1e-6 * v[0])


def test_unstable_demonstrations_still_give_a_stable_model() -> None:
    # Demonstrations that spiral *away* from their end point: the data ask for instability.
    t = np.linspace(0, 3, 300)[:, None]
    outward = np.hstack((np.exp(0.5 * t) * np.cos(2 * t), np.exp(0.5 * t) * np.sin(2 * t)))
    model = StableDSEstimator(n_components=3).fit([outward[::-1], 1.5 * outward[::-1]], DT)
    rng = np.random.default_rng(0)
    points = model.attractor + rng.normal(scale=5, size=(500, 2))
    y = points - model.attractor
    assert np.all(np.einsum("nd,nd->n", y, model(points)) < 0)


def test_never_nan_far_away_and_at_the_attractor(curved: StableDS) -> None:
    for x in ([0.0, 0.0], [1e6, -1e6], [1e150, 1e150], [-1e-300, 0.0]):
        out = curved(np.array(x))
        assert np.all(np.isfinite(out)), x
    np.testing.assert_array_equal(curved(curved.attractor), [0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        curved(np.array([math.nan, 0.0]))
    with pytest.raises(ValueError, match="x must be"):
        curved(np.zeros(3))


def test_point_and_batch_agree(curved: StableDS) -> None:
    rng = np.random.default_rng(14)
    points = rng.uniform(-2, 2, size=(50, 2))
    batch = curved(points)
    for x, row in zip(points, batch, strict=True):
        np.testing.assert_allclose(curved(x), row, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(curved.responsibilities(points).sum(axis=1), 1.0)


# -- projection, determinism, JSON, several goals --------------------------------------------------


def test_projection_is_nearest_and_keeps_stable_matrices() -> None:
    rng = np.random.default_rng(15)
    for _ in range(100):
        a = rng.normal(size=(3, 3))
        p = project_stable(a, 0.1)
        assert np.linalg.eigvalsh(p + p.T).max() <= -0.2 + 1e-9
        np.testing.assert_allclose(p - p.T, a - a.T, atol=1e-12)  # skew part kept
        np.testing.assert_allclose(project_stable(p, 0.1), p, atol=1e-12)


def test_fit_is_deterministic_for_a_seed() -> None:
    demos = curved_demos()
    first = StableDSEstimator(n_components=4, seed=3).fit(demos, DT)
    second = StableDSEstimator(n_components=4, seed=3).fit(demos, DT)
    assert first.to_json() == second.to_json()


def test_json_round_trip(curved: StableDS) -> None:
    restored = StableDS.from_json(json.loads(json.dumps(curved.to_json())))
    points = np.random.default_rng(16).uniform(-2, 2, size=(20, 2))
    np.testing.assert_array_equal(restored(points), curved(points))
    estimator = StableDSEstimator(n_components=7, ridge=1e-3, align_ends=False)
    assert StableDSEstimator.from_json(json.loads(json.dumps(estimator.to_json()))) == estimator


def test_tampered_json_is_rejected(curved: StableDS) -> None:
    data = curved.to_json()
    data["matrices"][0] = [[1.0, 0.0], [0.0, -1.0]]
    with pytest.raises(ValueError, match=r"matrices\[0\].*negative definite"):
        StableDS.from_json(data)


def test_goal_policies_match_the_single_models(curved: StableDS) -> None:
    demos, _ = linear_demos(steps=1500)
    other = StableDSEstimator(n_components=2).fit(demos, DT)
    policies = GoalPolicies([curved, other, curved])
    x = np.array([0.4, 0.9])
    u = policies(x)
    assert u.shape == (3, 2)
    np.testing.assert_allclose(u, np.stack([curved(x), other(x), curved(x)]), atol=1e-14)
    restored = GoalPolicies.from_json(json.loads(json.dumps(policies.to_json())))
    np.testing.assert_array_equal(restored(x), u)


@pytest.mark.parametrize(
    ("demos", "match"),
    [
        ([], "at least one"),
        ([np.zeros((1, 2))], r"demos\[0\]"),
        ([np.zeros((5, 2)), np.zeros((5, 3))], r"demos\[1\]"),
        ([np.full((5, 2), math.nan)], "finite"),
    ],
)
def test_bad_demonstrations_raise(demos: list[np.ndarray], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        StableDSEstimator().fit(demos, DT)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"n_components": 0}, "n_components"), ({"stability_margin": 0.0}, "stability_margin")],
)
def test_estimator_validation(kwargs: dict[str, float], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        StableDSEstimator(**kwargs)  # type: ignore[arg-type]
