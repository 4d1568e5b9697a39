"""Information-theoretic disambiguation (Sec. 6.4.3): eqs. 6.13-6.16, Monte Carlo, Fig. 6.4."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from stimuli.interfaces.devices import SIP_AND_PUFF_ACTIONS, default_mapping
from stimuli.interfaces.user_models import ConditionalModel, UserModel
from stimuli.shared_control.autonomy.mdp import GridMDP
from stimuli.shared_control.disambiguation.information import (
    Disambiguation,
    expected_margin,
    goal_distances,
    mutual_information,
    mutual_information_mc,
    plugin_bias,
)
from stimuli.shared_control.inference.interface_bayes import interface_likelihoods

FIG65_SHAPE = (30, 15)
A, B, C = (8, 11), (15, 3), (22, 7)
FIG65_GOALS = np.array([A, B, C])
H, V = 0, 1


def snp_user(mdp: GridMDP, w_internal: float = 0.1, w_distortion: float = 0.1) -> UserModel:
    return UserModel.mixture(
        default_mapping("sip-and-puff", mdp.switching), w_internal, w_distortion
    )


def random_user(mdp: GridMDP, rng: np.random.Generator) -> UserModel:
    internal = ConditionalModel(mdp.actions, SIP_AND_PUFF_ACTIONS, rng.dirichlet(np.ones(4), 4))
    distortion = ConditionalModel(
        SIP_AND_PUFF_ACTIONS, SIP_AND_PUFF_ACTIONS, rng.dirichlet(np.ones(4), 4)
    )
    return UserModel(internal, distortion)


def brute_force_mi(
    policy: np.ndarray,
    user: UserModel,
    actions: tuple[str, ...],
    belief: np.ndarray,
    transition: np.ndarray,
    s: int,
) -> float:
    """Eq. 6.13 term by term, in bits, from the generative model's factors."""
    n = len(belief)

    def p_phi(g: int, phi_m: str) -> float:
        return sum(
            user.distortion.p(phi_i, phi_m) * user.internal.p(a, phi_i) * policy[g, s, j]
            for j, a in enumerate(actions)
            for phi_i in user.intended_actions
        )

    total = 0.0
    for g_prev in range(n):
        for g in range(n):
            for phi_m in user.measured_actions:
                own = p_phi(g, phi_m)
                marginal = sum(
                    belief[h] * transition[h, k] * p_phi(k, phi_m)
                    for h in range(n)
                    for k in range(n)
                )
                if own > 0:
                    total += (
                        belief[g_prev] * transition[g_prev, g] * own * math.log2(own / marginal)
                    )
    return total


@pytest.fixture(scope="module")
def fig65() -> tuple[GridMDP, Disambiguation]:
    mdp = GridMDP(FIG65_SHAPE, (0, 1))
    return mdp, Disambiguation.from_policies(mdp, mdp.solve(FIG65_GOALS), snp_user(mdp), lam=0.0)


# -- eq. 6.13 ----------------------------------------------------------------------------------


def test_exact_mi_equals_a_brute_force_computation() -> None:
    rng = np.random.default_rng(0)
    mdp = GridMDP((5, 4), (0, 1))
    for trial in range(4):
        n_goals = 2 + trial
        cells = rng.choice(20, n_goals, replace=False)
        goals = np.stack(np.unravel_index(cells, (5, 4)), axis=1)
        policy = (
            rng.dirichlet(np.ones(4), (n_goals, mdp.n_states))
            if trial % 2
            else (mdp.solve(goals).policy)
        )
        user = random_user(mdp, rng)
        belief = rng.dirichlet(np.ones(n_goals))
        transition = rng.dirichlet(np.ones(n_goals), n_goals)
        likelihoods = interface_likelihoods(policy, user, mdp.actions)
        exact = mutual_information(likelihoods, belief, transition)
        plain = mutual_information(likelihoods, belief)
        for s in rng.choice(mdp.n_states, 6, replace=False):
            expected = brute_force_mi(policy, user, mdp.actions, belief, transition, int(s))
            assert exact[s] == pytest.approx(expected, abs=1e-12)
            identity = brute_force_mi(policy, user, mdp.actions, belief, np.eye(n_goals), int(s))
            assert plain[s] == pytest.approx(identity, abs=1e-12)
        nats = mutual_information(likelihoods, belief, transition, unit="nats")
        np.testing.assert_allclose(nats, exact * math.log(2), atol=1e-15)


def test_mi_is_non_negative_and_bounded() -> None:
    rng = np.random.default_rng(1)
    mdp = GridMDP((6, 6), (0, 1))
    for n_goals in (2, 3, 7):
        policy = rng.dirichlet(np.full(4, 0.3), (n_goals, mdp.n_states))
        likelihoods = interface_likelihoods(policy, random_user(mdp, rng), mdp.actions)
        belief = rng.dirichlet(np.ones(n_goals))
        mi = mutual_information(likelihoods, belief)
        entropy = -np.sum(belief * np.log2(belief))
        assert np.all(mi >= 0.0)
        assert np.all(mi <= min(entropy, 2.0) + 1e-12)


def test_mi_is_zero_where_every_goal_picks_the_same_action() -> None:
    rng = np.random.default_rng(2)
    mdp = GridMDP((6, 6), (0, 1))
    row = rng.dirichlet(np.ones(4), mdp.n_states)
    policy = np.stack([row, row, row])
    likelihoods = interface_likelihoods(policy, random_user(mdp, rng), mdp.actions)
    assert np.all(mutual_information(likelihoods, rng.dirichlet(np.ones(3))) <= 1e-12)
    # A belief on one goal carries no uncertainty to resolve.
    assert np.all(mutual_information(likelihoods, [0.0, 1.0, 0.0]) <= 1e-12)


# -- Fig. 6.4 ----------------------------------------------------------------------------------


def _grid(mdp: GridMDP, values: np.ndarray) -> np.ndarray:
    return values.reshape(mdp.state_shape)


def test_fig_6_4_uniform_prior(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    d = _grid(mdp, dis.metric(np.full(3, 1 / 3)))
    x = np.arange(30)[:, None] * np.ones((1, 15), dtype=int)
    y = np.ones((30, 1), dtype=int) * np.arange(15)[None, :]
    horizontal, vertical = d[:, :, H], d[:, :, V]
    # Horizontal: the maxima are the states aligned with goal B (x = x_B), B's cell aside.
    top = np.argwhere(horizontal >= horizontal.max() - 1e-9)
    assert {tuple(c) for c in top} == {(B[0], j) for j in range(15) if j != B[1]}
    # Vertical: the maxima are aligned with goal C (y = y_C), C's cell aside.
    top = np.argwhere(vertical >= vertical.max() - 1e-9)
    assert {tuple(c) for c in top} == {(i, C[1]) for i in range(30) if i != C[0]}
    # Three goals, three distinct intended actions: about log2(3) less the noise.
    assert 0.6 < horizontal.max() < math.log2(3)
    # Zero outside the goal region's span, positive inside.
    outside_x = (x < A[0]) | (x > C[0])
    outside_y = (y < B[1]) | (y > A[1])
    assert np.all(horizontal[outside_x] <= 1e-12) and np.all(horizontal[~outside_x] > 1e-3)
    assert np.all(vertical[outside_y] <= 1e-12) and np.all(vertical[~outside_y] > 1e-3)


def test_fig_6_4_prior_without_goal_c_ignores_it(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    d = dis.metric([0.5, 0.5, 0.0])
    only_ab = Disambiguation.from_policies(
        mdp, mdp.solve(FIG65_GOALS[:2]), snp_user(mdp), lam=0.0
    ).metric([0.5, 0.5])
    np.testing.assert_allclose(d, only_ab, atol=1e-12)
    grid = _grid(mdp, d)
    assert np.all(grid[: A[0], :, H] <= 1e-12) and np.all(grid[B[0] + 1 :, :, H] <= 1e-12)
    assert np.all(grid[:, : B[1], V] <= 1e-12) and np.all(grid[:, A[1] + 1 :, V] <= 1e-12)
    assert np.all(grid[A[0] : B[0] + 1, :, H] > 1e-3)


# -- Monte Carlo -------------------------------------------------------------------------------


def test_monte_carlo_estimators_against_the_exact_value(
    fig65: tuple[GridMDP, Disambiguation],
) -> None:
    mdp, dis = fig65
    policy = mdp.solve(FIG65_GOALS).policy
    user = snp_user(mdp)
    belief = np.array([0.5, 0.3, 0.2])
    # Max-information, intermediate and zero-information states.
    states = np.array([mdp.index((15, 9, H)), mdp.index((10, 9, H)), mdp.index((2, 9, H))])
    exact = dis.mutual_information(belief, states)
    assert exact[2] <= 1e-12 < exact[1] < exact[0]
    rng = np.random.default_rng(3)
    n, repeats = 400, 300
    runs = {
        name: np.array([
            mutual_information_mc(policy, user, mdp.actions, belief, rng, n, None, states, name)
            for _ in range(repeats)
        ])
        for name in ("plugin", "miller-madow", "density")
    }  # fmt: skip
    bias = plugin_bias(12, 3, 4, n)  # every cell has mass: (3 - 1)(4 - 1) / 2N nats
    assert bias == pytest.approx(3 / n / math.log(2))
    for name, expected_offset in (("plugin", bias), ("miller-madow", 0.0), ("density", 0.0)):
        mean = runs[name].mean(axis=0)
        se = runs[name].std(axis=0) / math.sqrt(repeats)
        assert np.all(np.abs(mean - exact - expected_offset) < 4 * se + 2e-4), name
    assert np.all(runs["plugin"] >= 0.0)
    # Plug-in bias at I = 0: 2 N ln2 I_hat is chi-square with 6 degrees of freedom.
    assert runs["plugin"][:, 2].mean() == pytest.approx(bias, rel=0.15)
    # The density estimator is exact where no sample can disagree.
    np.testing.assert_allclose(runs["density"][:, 2], 0.0, atol=1e-12)


def test_monte_carlo_is_reproducible_and_checks_its_arguments(
    fig65: tuple[GridMDP, Disambiguation],
) -> None:
    mdp, _ = fig65
    policy = mdp.solve(FIG65_GOALS).policy
    user = snp_user(mdp)
    a = mutual_information_mc(policy, user, mdp.actions, [1, 1, 1], np.random.default_rng(7), 50)
    b = mutual_information_mc(policy, user, mdp.actions, [1, 1, 1], np.random.default_rng(7), 50)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (mdp.n_states,)
    # A goal without belief is never drawn: the same draws as without it.
    three = mutual_information_mc(
        policy, user, mdp.actions, [1, 1, 0], np.random.default_rng(8), 30
    )
    two = mutual_information_mc(policy[:2], user, mdp.actions, [1, 1], np.random.default_rng(8), 30)
    np.testing.assert_allclose(three, two, atol=1e-12)
    with pytest.raises(ValueError):
        mutual_information_mc(policy, user, mdp.actions, [1, 1, 1], np.random.default_rng(), 0)
    with pytest.raises(ValueError):
        mutual_information_mc(
            policy,
            user,
            mdp.actions,
            [1, 1, 1],
            np.random.default_rng(),
            5,
            estimator="knn",  # type: ignore[arg-type]  # deliberately not an Estimator
        )


# -- D(s) and s* -------------------------------------------------------------------------------


def brute_force_best(
    dis: Disambiguation, state: int, belief: np.ndarray, candidates: list[int]
) -> tuple[int, float]:
    """argmax D over the candidates by a plain loop; ties to the fewest steps, then index."""
    mdp = dis.mdp
    best: tuple[float, int, int] | None = None
    values = {}
    for s in candidates:
        mi = float(dis.mutual_information(belief, [s])[0])
        distance = sum(
            belief[g] * math.dist(
                [min(abs(gq - q), n - abs(gq - q)) if p else abs(gq - q)
                 for gq, q, n, p in zip(dis.goals[g], mdp.locations[s], mdp.shape, mdp.periodic,
                                        strict=True)],
                [0.0] * mdp.ndim,
            )
            for g in range(len(belief))
        )  # fmt: skip
        values[s] = mi - dis.lam * distance
    top = max(values.values())
    for s, value in values.items():
        if value >= top - 1e-9:
            steps = int(mdp.step_distance(state, np.array([s]))[0])
            key = (float(steps), s, s)
            if best is None or key < best:
                best = key
    assert best is not None
    return best[1], values[best[1]]


@pytest.mark.parametrize("lam", [0.0, 0.05, 1.0])
def test_local_s_star_equals_a_brute_force_loop(lam: float) -> None:
    rng = np.random.default_rng(4)
    mdp = GridMDP((10, 10, 8), (0, 1, 2), periodic=(False, False, True))
    goals = np.array([(1, 8, 2), (7, 3, 6), (4, 4, 0), (9, 9, 5)])
    dis = Disambiguation.from_policies(mdp, mdp.solve(goals), snp_user(mdp), lam=lam)
    for _ in range(40):
        state = int(rng.integers(mdp.n_states))
        belief = rng.dirichlet(np.ones(4))
        choice = dis.best_state(state, belief, turn=3)
        neighbourhood = []
        x, y, theta, _ = mdp.state(state)
        for i in range(x - 1, x + 2):
            for j in range(y - 1, y + 2):
                if 0 <= i < 10 and 0 <= j < 10:
                    neighbourhood += [mdp.index((i, j, theta, m)) for m in range(3)]
        assert choice.candidates == len(neighbourhood)
        expected, value = brute_force_best(dis, state, belief, neighbourhood)
        assert choice.state == expected
        assert choice.metric == pytest.approx(value, abs=1e-12)
        assert choice.turn == 3


def test_global_s_star_is_the_argmax_over_all_states(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    start = mdp.index((3, 3, H))
    choice = dis.best_state(start, np.full(3, 1 / 3), "global")
    d = dis.metric(np.full(3, 1 / 3))
    assert choice.metric == pytest.approx(d.max())
    assert choice.candidates == mdp.n_states
    # The nearest of the maxima: Vertical mode on row y_C (one switch and 4 moves away).
    assert mdp.state(choice.state) == (3, C[1], V)
    assert choice.nudge == "both" and choice.steps == 5
    assert json.loads(json.dumps(choice.to_json()))["domain"] == "global"


def test_ties_keep_the_current_state(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    s = mdp.index((15, 9, H))  # already maximal
    choice = dis.best_state(s, np.full(3, 1 / 3))
    assert choice.state == s and choice.nudge == "none" and choice.steps == 0
    assert choice.ties >= 2
    # Outside the goal region D is 0 everywhere nearby: stay.
    far = mdp.index((1, 1, V))
    assert dis.best_state(far, np.full(3, 1 / 3)).nudge == "none"
    # One cell short of goal B's column the best local nudge is the move there.
    near = dis.best_state(mdp.index((14, 9, H)), np.full(3, 1 / 3))
    assert mdp.state(near.state) == (15, 9, H) and near.nudge == "location"


def test_regulariser_distances() -> None:
    mdp = GridMDP((10, 10, 8), (0, 1, 2), periodic=(False, False, True))
    goals = np.array([(0, 0, 7)])
    d = goal_distances(mdp, goals)
    assert d[0, mdp.index((3, 4, 0, 1))] == pytest.approx(math.sqrt(9 + 16 + 1))
    scaled = goal_distances(mdp, goals, axes=(0, 1), scale=(0.1, 0.1))
    assert scaled[0, mdp.index((3, 4, 0, 1))] == pytest.approx(0.5)


def test_expected_margin_by_hand(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    belief = np.array([0.5, 0.3, 0.2])
    states = np.array([mdp.index((15, 9, H)), mdp.index((2, 2, V))])
    got = expected_margin(dis.likelihoods, belief, None, states)
    for k, s in enumerate(states):
        total = 0.0
        for f in range(4):
            joint = belief * dis.likelihoods[:, s, f]
            posterior = np.sort(joint / joint.sum())
            total += joint.sum() * (posterior[-1] - posterior[-2])
        assert got[k] == pytest.approx(total)
    assert got[1] == pytest.approx(0.2)  # uninformative: the prior's gap


def test_construction_errors_and_json(fig65: tuple[GridMDP, Disambiguation]) -> None:
    mdp, dis = fig65
    assert json.loads(json.dumps(dis.to_json()))["lambda"] == 0.0
    with pytest.raises(ValueError):
        Disambiguation(mdp, FIG65_GOALS, dis.likelihoods[:, :10])
    with pytest.raises(ValueError):
        Disambiguation(mdp, FIG65_GOALS[:2], dis.likelihoods)
    with pytest.raises(ValueError):
        Disambiguation(mdp, FIG65_GOALS, dis.likelihoods, lam=-1.0)
    with pytest.raises(ValueError):
        dis.best_state(mdp.n_states, [1, 1, 1])
    with pytest.raises(ValueError):
        dis.metric([1, 1])
