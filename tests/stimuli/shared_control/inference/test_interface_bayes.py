"""Recursive Bayesian goal inference over interface-level actions (Sec. 6.4.2, eqs. 6.4-6.7)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from stimuli.interfaces.devices import SIP_AND_PUFF_ACTIONS, default_mapping
from stimuli.interfaces.mapping import NONE
from stimuli.interfaces.user_models import ConditionalModel, UserModel
from stimuli.shared_control.autonomy.mdp import GridMDP, MDPParameters
from stimuli.shared_control.inference.interface_bayes import (
    InterfaceBayes,
    interface_likelihoods,
    measured_given_action,
)

GOALS = np.array([(1, 6), (6, 1), (4, 4)])


@pytest.fixture(scope="module")
def mdp() -> GridMDP:
    return GridMDP((8, 8), (0, 1))


def snp_user(mdp: GridMDP, w_internal: float = 0.1, w_distortion: float = 0.2) -> UserModel:
    return UserModel.mixture(
        default_mapping("sip-and-puff", mdp.switching), w_internal, w_distortion
    )


def shuffled_user(mdp: GridMDP, rng: np.random.Generator) -> UserModel:
    """Random p(phi_i | a) (rows in a different order from the MDP's A) and p(phi_m | phi_i)."""
    tasks = tuple(reversed(mdp.actions))
    internal = ConditionalModel(tasks, SIP_AND_PUFF_ACTIONS, rng.dirichlet(np.ones(4), 4))
    distortion = ConditionalModel(
        SIP_AND_PUFF_ACTIONS, SIP_AND_PUFF_ACTIONS, rng.dirichlet(np.ones(4), 4)
    )
    return UserModel(internal, distortion)


def test_likelihood_is_eq_6_4s_double_sum(mdp: GridMDP) -> None:
    rng = np.random.default_rng(1)
    user = shuffled_user(mdp, rng)
    policy = mdp.solve(GOALS).policy
    got = interface_likelihoods(policy, user, mdp.actions)
    for g in range(3):
        for s in rng.choice(mdp.n_states, 20, replace=False):
            for k, phi_m in enumerate(user.measured_actions):
                total = 0.0
                for j, a in enumerate(mdp.actions):
                    for phi_i in user.intended_actions:
                        total += (
                            user.distortion.p(phi_i, phi_m)
                            * user.internal.p(a, phi_i)
                            * (policy[g, s, j])
                        )
                assert got[g, s, k] == pytest.approx(total, abs=1e-14)
    np.testing.assert_allclose(got.sum(axis=2), 1.0)
    assert measured_given_action(user, mdp.actions).shape == (4, 4)


def test_one_update_by_hand(mdp: GridMDP) -> None:
    user = snp_user(mdp)
    policy = mdp.solve(GOALS).policy
    bayes = InterfaceBayes(policy, user, mdp.actions, prior=[0.5, 0.3, 0.2])
    s = mdp.index((4, 1, 0))
    likelihood = interface_likelihoods(policy, user, mdp.actions)[:, s, 1]
    expected = np.array([0.5, 0.3, 0.2]) * likelihood
    np.testing.assert_allclose(bayes.update(s, "soft_sip"), expected / expected.sum())
    np.testing.assert_allclose(bayes.likelihood(s, "soft_sip"), likelihood)


def test_posterior_invariants_with_and_without_transitions(mdp: GridMDP) -> None:
    rng = np.random.default_rng(2)
    policy = mdp.solve(GOALS).policy
    user = shuffled_user(mdp, rng)
    transition = rng.dirichlet(np.ones(3), 3)
    for matrix in (None, transition):
        bayes = InterfaceBayes(policy, user, mdp.actions, transition=matrix)
        assert bayes.belief.sum() == pytest.approx(1.0)
        for _ in range(500):
            phi = str(rng.choice([*user.measured_actions, NONE]))
            b = bayes.update(int(rng.integers(mdp.n_states)), phi)
            assert np.all(b >= 0.0) and b.sum() == pytest.approx(1.0, abs=1e-12)
        assert bayes.updates == 500 and bayes.unexplained == 0


def test_eq_6_7_is_eq_6_6_with_the_identity(mdp: GridMDP) -> None:
    rng = np.random.default_rng(3)
    policy = mdp.solve(GOALS).policy
    user = snp_user(mdp)
    plain = InterfaceBayes(policy, user, mdp.actions)
    identity = InterfaceBayes(policy, user, mdp.actions, transition=np.eye(3))
    for _ in range(50):
        s, phi = int(rng.integers(mdp.n_states)), str(rng.choice(user.measured_actions))
        np.testing.assert_allclose(plain.update(s, phi), identity.update(s, phi), atol=1e-12)


def test_no_action_only_applies_the_goal_transitions(mdp: GridMDP) -> None:
    policy = mdp.solve(GOALS).policy
    transition = np.full((3, 3), 0.1) + 0.7 * np.eye(3)
    bayes = InterfaceBayes(policy, snp_user(mdp), mdp.actions, transition, prior=[1, 0, 0])
    np.testing.assert_allclose(bayes.update(0, None), [0.8, 0.1, 0.1])
    np.testing.assert_allclose(bayes.update(0, NONE), np.array([0.8, 0.1, 0.1]) @ transition)
    for _ in range(200):
        bayes.update(0, None)
    np.testing.assert_allclose(bayes.belief, 1 / 3)  # P is doubly stochastic


def test_an_impossible_action_leaves_the_belief(mdp: GridMDP) -> None:
    exact = GridMDP((8, 8), (0, 1), parameters=MDPParameters(epsilon=0.0))
    user = snp_user(exact, 0.0, 0.0)
    bayes = InterfaceBayes(exact.solve(GOALS).policy, user, exact.actions, prior=[0.6, 0.4, 0.0])
    # At (0, 1) in Horizontal mode goals 0 and 1 both move right (soft puff): a soft sip
    # (move left) is impossible for both; goal 2 has no mass.
    b = bayes.update(exact.index((0, 1, 0)), "soft_sip")
    np.testing.assert_allclose(b, [0.6, 0.4, 0.0])
    assert bayes.unexplained == 1


def test_the_belief_finds_a_simulated_users_goal(mdp: GridMDP) -> None:
    rng = np.random.default_rng(4)
    policies = mdp.solve(GOALS)
    user = snp_user(mdp)
    bayes = InterfaceBayes(policies.policy, user, mdp.actions)
    hits = 0
    for trial in range(30):
        goal = trial % 3
        bayes.reset()
        s = mdp.index((0, 0, 1)) if goal != 1 else mdp.index((7, 7, 0))
        for _ in range(12):
            a = int(rng.choice(4, p=policies.policy[goal, s]))
            _, phi_m = user.sample(mdp.actions[a], rng)
            bayes.update(s, phi_m)
            s = int(mdp.next_state[s, a])
        hits += int(np.argmax(bayes.belief)) == goal
    assert hits >= 25


def test_reset_json_and_errors(mdp: GridMDP) -> None:
    policy = mdp.solve(GOALS).policy
    user = snp_user(mdp)
    bayes = InterfaceBayes(policy, user, mdp.actions)
    bayes.update(3, "hard_puff")
    data = json.loads(json.dumps(bayes.to_json()))
    assert data["kind"] == "interface-bayes" and data["updates"] == 1
    np.testing.assert_allclose(bayes.reset([2, 1, 1]), [0.5, 0.25, 0.25])
    assert bayes.updates == 0
    with pytest.raises(ValueError):
        bayes.update(mdp.n_states, "soft_puff")
    with pytest.raises(KeyError):
        bayes.update(0, "blink")
    with pytest.raises(ValueError):
        InterfaceBayes(policy, user, mdp.actions, transition=np.ones((3, 3)))
    with pytest.raises(ValueError):
        InterfaceBayes(policy, user, mdp.actions, prior=[1, -1, 1])
    with pytest.raises(ValueError):
        InterfaceBayes(policy, user, ("move_pos", "move_neg", "mode:0", "mode:1"))
