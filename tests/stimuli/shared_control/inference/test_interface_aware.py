"""Eq. 4.6, entropy, Algorithms 1 and 2, and the Sec. 4.3 reproduction's trends."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from stimuli.interfaces.devices import preset
from stimuli.interfaces.mapping import ControlMapping
from stimuli.interfaces.user_models import ConditionalModel, UserModel
from stimuli.shared_control.inference.interface_aware import (
    InterfaceAwareAssistance,
    action_posterior,
    action_posterior_eq46,
    action_prior,
    entropy,
    intended_posterior,
)
from tests.support import load_benchmark

REPO = Path(__file__).resolve().parents[4]
SNP = preset("sip-and-puff", "point-robot").mapping
MOVE_POS_ONLY = np.array([1.0, 0.0, 0.0, 0.0])  # known state, deterministic policy: p(a|s)

# A 2-action, 2-phi example worked by hand. f: a1 -> p1, a2 -> p2.
#   p(phi_i|a):     a1: (0.8, 0.2)   a2: (0.3, 0.7)
#   p(phi_m|phi_i): p1: (0.9, 0.1)   p2: (0.2, 0.8)
#   p(a|s):         s1: (0.6, 0.4)   s2: (0.1, 0.9);   p(s) = (0.7, 0.3)
# Eq. 4.5: p(a) = 0.7 (0.6, 0.4) + 0.3 (0.1, 0.9) = (0.45, 0.55).
# Eq. 4.3: p(p1|a1) = 0.9*0.8 + 0.2*0.2 = 0.76,  p(p1|a2) = 0.9*0.3 + 0.2*0.7 = 0.41,
#          p(p2|a1) = 0.1*0.8 + 0.8*0.2 = 0.24,  p(p2|a2) = 0.1*0.3 + 0.8*0.7 = 0.59.
# Eq. 4.6, phi_m = p1: (0.45*0.76, 0.55*0.41) = (0.342, 0.2255) / 0.5675 = (684, 451) / 1135.
#          phi_m = p2: (0.45*0.24, 0.55*0.59) = (0.108, 0.3245) / 0.4325 = (216, 649) / 865.
# Known state s1 (p(a) = (0.6, 0.4)), phi_m = p1: (0.456, 0.164) / 0.62 = (114, 41) / 155.
# p(phi_i|phi_m = p1): p(phi_i) = (0.45*0.8 + 0.55*0.3, 0.45*0.2 + 0.55*0.7) = (0.525, 0.475);
#          times p(p1|phi_i) = (0.9, 0.2): (0.4725, 0.095) / 0.5675 = (189, 38) / 227.
TWO = ("a1", "a2")
PHIS = ("p1", "p2")
HAND_USER = UserModel(
    ConditionalModel(TWO, PHIS, np.array([[0.8, 0.2], [0.3, 0.7]])),
    ConditionalModel(PHIS, PHIS, np.array([[0.9, 0.1], [0.2, 0.8]])),
)
HAND_F = ControlMapping.from_dict({"a1": "p1", "a2": "p2"})
POLICY = np.array([[0.6, 0.4], [0.1, 0.9]])
P_S = np.array([0.7, 0.3])


def _fractions(values: np.ndarray, denominator: int) -> list[Fraction]:
    return [Fraction(float(v)).limit_denominator(10 * denominator) for v in values]


def test_eq_4_6_by_hand() -> None:
    assert action_prior(POLICY, P_S) == pytest.approx([0.45, 0.55])
    p1 = action_posterior_eq46("p1", HAND_USER, POLICY, P_S)
    assert _fractions(p1, 1135) == [Fraction(684, 1135), Fraction(451, 1135)]
    p2 = action_posterior_eq46("p2", HAND_USER, POLICY, P_S)
    assert _fractions(p2, 865) == [Fraction(216, 865), Fraction(649, 865)]
    known = action_posterior("p1", HAND_USER, POLICY[0])
    assert _fractions(known, 155) == [Fraction(114, 155), Fraction(41, 155)]
    intended = intended_posterior("p1", HAND_USER, action_prior(POLICY, P_S))
    assert _fractions(intended, 227) == [Fraction(189, 227), Fraction(38, 227)]


def test_known_state_is_the_delta_state_distribution() -> None:
    helper = InterfaceAwareAssistance(HAND_USER, HAND_F)
    by_state = helper.handle_known_state("p2", POLICY, 0)
    by_distribution = helper.handle_state_distribution("p2", POLICY, np.array([1.0, 0.0]))
    assert by_state == by_distribution
    # p(a|p2, s1) = (0.6*0.24, 0.4*0.59) = (0.144, 0.236): a2 wins, f(a2) = p2 = phi_m.
    assert by_state.a_inferred == "a2" and by_state.reason == "agrees"


def test_entropy_units_and_bounds() -> None:
    assert entropy([0.25] * 4) == pytest.approx(2.0)
    assert entropy([0.25] * 4, "nats") == pytest.approx(math.log(4))
    assert entropy([0.5, 0.5, 0.0]) == 1.0
    assert entropy([1.0, 0.0]) == 0.0
    rng = np.random.default_rng(0)
    for _ in range(50):
        user = UserModel(
            ConditionalModel(SNP.task_actions, SNP.interface_actions, rng.dirichlet(np.ones(4), 4)),
            ConditionalModel(
                SNP.interface_actions, SNP.interface_actions, rng.dirichlet(np.ones(4), 4)
            ),
        )
        prior = rng.dirichlet(np.ones(4))
        for phi_m in SNP.interface_actions:
            for posterior in (
                action_posterior(phi_m, user, prior),
                intended_posterior(phi_m, user, prior),
            ):
                assert posterior.sum() == pytest.approx(1.0) and np.all(posterior >= 0)
                assert 0.0 <= entropy(posterior) <= math.log2(4) + 1e-12


def test_task_target_with_a_deterministic_policy_always_corrects_to_the_policy() -> None:
    user = UserModel.mixture(SNP, 0.3, 0.3)
    results = {
        kind: InterfaceAwareAssistance(user, SNP, kind).handle("hard_puff", MOVE_POS_ONLY)
        for kind in ("corrective", "filtered", "none")
    }
    assert results["corrective"].entropy == 0.0
    assert (results["corrective"].output, results["corrective"].reason) == (
        "soft_puff",
        "corrected",
    )
    assert (results["filtered"].output, results["filtered"].reason) == ("none", "filtered")
    assert results["filtered"].intervened and results["corrective"].intervened
    none = results["none"]
    assert (none.output, none.reason, none.intervened) == ("hard_puff", "unassisted", False)
    agrees = InterfaceAwareAssistance(user, SNP).handle("soft_puff", MOVE_POS_ONLY)
    assert (agrees.output, agrees.reason, agrees.intervened) == ("soft_puff", "agrees", False)


def test_interface_target_weighs_distortion_against_the_internal_model() -> None:
    # phi_m = hard puff while the policy says movePos (f: soft puff). Posterior over phi_i
    # (w_i = 0.1, w_m = 0.3): soft puff 0.075 * 0.925, hard puff 0.775 * 0.025, the other two
    # 0.075 * 0.025, over 0.0925: (0.75, 0.02027, 0.20946, 0.02027), so H = 0.75 * 0.41504
    # + 0.20946 * 2.25523 + 2 * 0.02027 * 5.62454 = 1.0117 bits, just above epsilon = 1 bit.
    distorted = UserModel.mixture(SNP, 0.1, 0.3)
    uncertain = InterfaceAwareAssistance(distorted, SNP, target="interface").handle(
        "hard_puff", MOVE_POS_ONLY
    )
    assert uncertain.posterior[0] == pytest.approx(0.75)
    assert uncertain.entropy == pytest.approx(1.0117, abs=1e-4)
    assert (uncertain.phi_inferred, uncertain.reason, uncertain.output) == (
        "soft_puff",
        "uncertain",
        "hard_puff",
    )
    looser = InterfaceAwareAssistance(distorted, SNP, epsilon=1.1, target="interface")
    assert looser.handle("hard_puff", MOVE_POS_ONLY).output == "soft_puff"
    # A worse internal model than interface (w_i > w_m): phi_m was most likely intended.
    confused = UserModel.mixture(SNP, 0.3, 0.1)
    helper = InterfaceAwareAssistance(confused, SNP, epsilon=2.0, target="interface")
    assert helper.handle("hard_puff", MOVE_POS_ONLY).reason == "agrees"
    # w_i = w_m: soft puff and hard puff tie; the tie goes to phi_m.
    tied_user = UserModel.mixture(SNP, 0.2, 0.2)
    tied = InterfaceAwareAssistance(tied_user, SNP, epsilon=2.0, target="interface")
    result = tied.handle("hard_puff", MOVE_POS_ONLY)
    assert result.posterior[0] == pytest.approx(result.posterior[2])
    assert result.reason == "agrees"


def test_ties_first_breaks_ties_by_the_support_order() -> None:
    # The tie above (soft puff = hard puff) under a plain argmax: the first in Phi's order wins.
    tied_user = UserModel.mixture(SNP, 0.2, 0.2)  # Phi: soft puff, soft sip, hard puff, ...
    first = InterfaceAwareAssistance(tied_user, SNP, epsilon=2.0, target="interface", ties="first")
    corrected = first.handle("hard_puff", MOVE_POS_ONLY)
    assert (corrected.phi_inferred, corrected.reason, corrected.output) == (
        "soft_puff",
        "corrected",
        "soft_puff",
    )
    # f listed with the mode switches first: hard puff now precedes soft puff, phi_m stays.
    listed = ControlMapping.from_dict({a: SNP.f(a) for a in reversed(SNP.task_actions)})
    user = UserModel.mixture(listed, 0.2, 0.2)
    helper = InterfaceAwareAssistance(user, listed, epsilon=2.0, target="interface", ties="first")
    prior = np.array([0.0, 0.0, 0.0, 1.0])  # movePos, last in this A
    assert helper.handle("hard_puff", prior).reason == "agrees"
    # Without a tie the rule does not matter.
    clear = UserModel.mixture(SNP, 0.1, 0.3)
    for ties in ("first", "measured"):
        helper = InterfaceAwareAssistance(clear, SNP, epsilon=1.1, target="interface", ties=ties)
        assert helper.handle("hard_puff", MOVE_POS_ONLY).output == "soft_puff"
    again = InterfaceAwareAssistance.from_json(first.to_json())
    assert again.ties == "first" and again.handle("hard_puff", MOVE_POS_ONLY) == corrected
    with pytest.raises(ValueError, match="ties"):
        InterfaceAwareAssistance(tied_user, SNP, ties="random")  # type: ignore[arg-type]


def test_entropy_equal_to_epsilon_passes_through() -> None:
    # A uniform internal model makes phi_m uninformative: the posterior is the prior
    # (0.5, 0.5, 0, 0), exactly 1 bit; argmax movePos, so phi_inferred = soft puff != phi_m.
    user = UserModel.mixture(SNP, 1.0, 0.0)
    prior = np.array([0.5, 0.5, 0.0, 0.0])
    at = InterfaceAwareAssistance(user, SNP, epsilon=1.0).handle("hard_puff", prior)
    assert (at.entropy, at.phi_inferred, at.reason) == (1.0, "soft_puff", "uncertain")
    above = InterfaceAwareAssistance(user, SNP, epsilon=1.0 + 1e-9).handle("hard_puff", prior)
    assert above.reason == "corrected"


def test_no_input_and_unexplained_input_pass_through() -> None:
    perfect = InterfaceAwareAssistance(UserModel.mixture(SNP, 0.0, 0.0), SNP)
    silent = perfect.handle("none", MOVE_POS_ONLY)
    assert (silent.output, silent.reason, silent.intervened) == ("none", "no_input", False)
    # A perfect user under movePos cannot produce a hard puff: p(phi_m) = 0.
    odd = perfect.handle("hard_puff", MOVE_POS_ONLY)
    assert (odd.output, odd.reason) == ("hard_puff", "unexplained")
    assert odd.entropy == pytest.approx(2.0) and sum(odd.posterior) == pytest.approx(1.0)


def test_validation_and_json() -> None:
    user = UserModel.mixture(SNP, 0.1, 0.5)
    helper = InterfaceAwareAssistance(user, SNP, "filtered", 0.8, "nats", "interface")
    again = InterfaceAwareAssistance.from_json(helper.to_json())
    prior = np.array([0.7, 0.1, 0.1, 0.1])
    assert again.handle("soft_sip", prior) == helper.handle("soft_sip", prior)
    assert helper.handle("soft_sip", prior).to_json()["posterior"].keys() == set(
        SNP.interface_actions
    )
    with pytest.raises(ValueError, match="prior"):
        helper.handle("soft_sip", np.array([0.5, 0.5]))
    with pytest.raises(ValueError, match="probability vector"):
        helper.handle("soft_sip", np.array([0.5, 0.5, 0.5, 0.5]))
    with pytest.raises(ValueError, match="task-level actions"):
        InterfaceAwareAssistance(HAND_USER, SNP)
    with pytest.raises(ValueError, match="assistance"):
        InterfaceAwareAssistance(user, SNP, "shared")  # type: ignore[arg-type]


def _reproduction() -> ModuleType:
    return load_benchmark("reproduce_ch4_assistance")


def test_the_reproduction_shows_the_dissertations_trends() -> None:
    repro = _reproduction()
    results = repro.simulate(trials=6, seed=1)
    noise = (0.1, 0.3, 0.5, 0.7)
    for w_m in noise:  # Table 4.4: accuracy falls as p(phi_i|a) noise grows
        accuracy = [results.accuracy(w_i, w_m) for w_i in noise]
        assert accuracy == sorted(accuracy, reverse=True), (w_m, accuracy)
        assert accuracy[-1] < accuracy[0] - 20.0, (w_m, accuracy)
    for w_m in noise:  # Table 4.3: interventions never rise with p(phi_i|a) noise
        interventions = [results.interventions(w_i, w_m) for w_i in noise]
        assert interventions == sorted(interventions, reverse=True), (w_m, interventions)
    row = [results.interventions(0.1, w_m) for w_m in noise]
    assert row == sorted(row) and row[-1] > 40.0  # and rise with p(phi_m|phi_i) noise
    # Figure 4.2: Corrective < Filtered < None where the assistance acts, and the gap closes.
    low = [results.transitions(0.1, 0.7, kind) for kind in ("corrective", "filtered", "none")]
    assert low == sorted(low) and low[0] < low[2] / 2
    gap = {
        w_i: results.transitions(w_i, 0.7, "none") - results.transitions(w_i, 0.7, "corrective")
        for w_i in (0.1, 0.7)
    }
    assert abs(gap[0.7]) < gap[0.1]
    assert all(holds for _, holds in repro.check_trends(results))
    # The literal reading of Algorithm 1 (posterior over a, eq. 4.6) always finds f(pi(s)).
    literal = repro.simulate(trials=2, seed=1, target="task")
    assert all(literal.accuracy(w_i, w_m) == 100.0 for w_i in noise for w_m in noise)


def test_the_reproduction_lands_near_tables_4_3_and_4_4() -> None:
    repro = _reproduction()
    results = repro.simulate(trials=20, seed=2)
    # Cells the pooled thresholds and the first-in-order ties give within a few points.
    for w_i, w_m in [(0.1, 0.1), (0.1, 0.3), (0.1, 0.7), (0.3, 0.3), (0.5, 0.5), (0.7, 0.7)]:
        index = repro.NOISE.index(w_m)
        ours, paper = results.interventions(w_i, w_m), repro.PAPER_INTERVENTIONS[w_i][index]
        assert abs(ours - paper) < 3.0, (w_i, w_m, ours, paper)
        ours, paper = results.accuracy(w_i, w_m), repro.PAPER_ACCURACY[w_i][index]
        assert abs(ours - paper) < 4.0, (w_i, w_m, ours, paper)
    # The old reading: one threshold of 1 bit, ties to phi_m: all-or-nothing cells.
    old = repro.simulate(
        trials=4, seed=2, epsilons=(1.0,), ties="measured", rotations="every", backtrack=True
    )
    assert old.interventions(0.1, 0.3) == 0.0 and old.interventions(0.1, 0.1) == 0.0
    assert old.accuracy(0.7, 0.7) < 40.0


def test_the_reproduction_is_seeded() -> None:
    repro = _reproduction()
    first, second = repro.simulate(trials=2, seed=4), repro.simulate(trials=2, seed=4)
    assert {k: v.steps for k, v in first.tallies.items()} == {
        k: v.steps for k, v in second.tallies.items()
    }
