"""Chapter 4 in a live trial (``stimuli.shared_control.interface_layer``): the user policy's a*,
the measured phi_m from emulated keys or analog pressure, Algorithm 2 on it under the policy
prior, and the user model fitted from calibration trials or the mixture."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from stimuli.interfaces.calibration import PromptedTrial
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS, NONE
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV, ModeSwitching, Paradigm
from stimuli.registry import REGISTRY
from stimuli.shared_control.interface_layer import (
    InterfaceAssist,
    axis_errors,
    optimal_action,
    policy,
    user_model,
)
from stimuli.shared_control.task import TaskView
from stimuli.specs.shared_control import InterfaceSpec
from stimuli.worlds.base import Command, World

BIDIRECTIONAL: Paradigm = "bidirectional-cyclic"
UNIDIRECTIONAL: Paradigm = "unidirectional-cyclic"
SIP_AND_PUFF_TASK = (MOVE_POS, MOVE_NEG, MODE_NEXT, MODE_PREV)
# The corrective case: a user who knows f (internal wUniform 0.05) but whose breath slips
# (distortion wUniform 0.6), under a policy that is 95 % sure of a*.
SLIPPING = {
    "internalModel": {"wUniform": 0.05},
    "distortionModel": {"wUniform": 0.6},
    "policyRationality": 0.95,
}


def world(
    start: tuple[float, float, float] = (0.2, 0.5, 0.0),
    goal: tuple[float, float, float] = (0.6, 0.5, 0.0),
    mode: int = 0,
    **overrides: Any,
) -> World:
    entry = REGISTRY["point-robot-modes"]
    assert entry.world is not None
    data = {
        "stimulusType": "point-robot-modes",
        "start": dict(zip(("x", "y", "theta"), start, strict=True)),
        "goals": [dict(zip(("x", "y", "theta"), goal, strict=True))],
        "initialMode": mode,
        "timeLimit": None,
        **overrides,
    }
    return entry.world(entry.spec.model_validate(data))


def view_of(w: World) -> TaskView:
    view: TaskView = w.task_view()  # type: ignore[attr-defined]
    return view


def view(
    start: tuple[float, float, float] = (0.2, 0.5, 0.0),
    goal: tuple[float, float, float] = (0.6, 0.5, 0.0),
    mode: int = 0,
    **overrides: Any,
) -> TaskView:
    return view_of(world(start, goal, mode, **overrides))


def assist(
    config: dict[str, Any] | None = None,
    paradigm: Paradigm = BIDIRECTIONAL,
    target_goal: int | None = 0,
    internal: list[PromptedTrial] | None = None,
    distortion: list[PromptedTrial] | None = None,
) -> InterfaceAssist:
    return InterfaceAssist(
        InterfaceSpec.model_validate(config or {}),
        3,
        paradigm,
        target_goal,
        internal or [],
        distortion or [],
    )


# -- the user policy ---------------------------------------------------------------------------


def test_a_star_moves_along_the_active_axis_by_the_sign_of_its_error() -> None:
    bi = ModeSwitching(3, BIDIRECTIONAL)
    assert optimal_action(view(start=(0.2, 0.5, 0.0)), bi, 0) == MOVE_POS  # goal 0.4 m to +x
    assert optimal_action(view(start=(0.9, 0.5, 0.0)), bi, 0) == MOVE_NEG  # goal 0.3 m to -x
    # Off in y too: the active x axis comes first.
    assert optimal_action(view(start=(0.9, 0.1, 0.0)), bi, 0) == MOVE_NEG
    # Theta: -150 deg to +150 deg is -60 deg the short way (beyond the pi/8 tolerance), so
    # moveNeg in the theta mode.
    turned = view(start=(0.6, 0.5, math.radians(-150)), goal=(0.6, 0.5, math.radians(150)), mode=2)
    assert axis_errors(turned, 0)[2] == pytest.approx(-math.radians(60))
    assert optimal_action(turned, bi, 0) == MOVE_NEG


@pytest.mark.parametrize(
    ("mode", "goal", "bidirectional", "direct"),
    [
        (0, (0.6, 0.8, 0.0), MODE_NEXT, "mode:1"),  # y off, from x: 0 -> 1 either way
        (2, (0.6, 0.8, 0.0), MODE_PREV, "mode:1"),  # y off, from theta: back one (2 -> 1)
        (0, (0.6, 0.5, 1.0), MODE_PREV, "mode:2"),  # theta off, from x: back one (0 -> 2)
        (1, (0.6, 0.5, 1.0), MODE_NEXT, "mode:2"),  # theta off, from y: 1 -> 2
        # y and theta off from x: both one switch away, the lower mode index wins.
        (0, (0.6, 0.8, 1.0), MODE_NEXT, "mode:1"),
    ],
)
def test_with_the_active_axis_done_a_star_is_the_first_switch_of_the_shortest_path(
    mode: int, goal: tuple[float, float, float], bidirectional: str, direct: str
) -> None:
    state = view(start=(0.6, 0.5, 0.0), goal=goal, mode=mode)  # x is done
    assert optimal_action(state, ModeSwitching(3, BIDIRECTIONAL), 0) == bidirectional
    # Unidirectional switching has modeNext only, the first step of every path.
    assert optimal_action(state, ModeSwitching(3, UNIDIRECTIONAL), 0) == MODE_NEXT
    assert optimal_action(state, ModeSwitching(3, "direct"), 0) == direct


def test_errors_within_the_tolerance_count_as_done() -> None:
    # positionThreshold 0.05 m: per axis 0.05 / sqrt(2) = 0.0354 m; 0.03 m off is done.
    near = view(start=(0.63, 0.47, 0.1), goal=(0.6, 0.5, 0.0))
    assert optimal_action(near, ModeSwitching(3, BIDIRECTIONAL), 0) is None
    # 0.04 m off in x is not.
    assert optimal_action(view(start=(0.64, 0.5, 0.0)), ModeSwitching(3, BIDIRECTIONAL), 0) == (
        MOVE_NEG
    )


def test_at_the_target_there_is_no_optimal_action_and_the_policy_is_uniform() -> None:
    there = view(start=(0.6, 0.5, 0.0))
    switching = ModeSwitching(3, BIDIRECTIONAL)
    assert optimal_action(there, switching, 0) is None
    np.testing.assert_allclose(policy(there, switching, SIP_AND_PUFF_TASK, 0, 0.9), [0.25] * 4)


def test_a_turn_location_is_targeted_before_the_goal() -> None:
    turn: dict[str, Any] = {"turnLocations": [{"x": 0.2, "y": 0.8}]}
    switching = ModeSwitching(3, BIDIRECTIONAL)
    # The goal is 0.4 m to +x, but the turn is straight up: x is done, switch to the y mode.
    assert optimal_action(view(), switching, 0) == MOVE_POS
    assert optimal_action(view(**turn), switching, 0) == MODE_NEXT
    assert optimal_action(view(mode=1, **turn), switching, 0) == MOVE_POS  # +0.3 m in y
    # Once the robot has visited the turn, the goal is the target again.
    at_turn = world(start=(0.2, 0.8, 0.0), **turn)
    at_turn.step(Command(), 1 / 60)
    assert view_of(at_turn).waypoint is None
    assert optimal_action(view_of(at_turn), switching, 0) == MOVE_POS


@pytest.mark.parametrize("rationality", [0.5, 0.9, 1.0])
def test_the_policy_puts_its_rationality_on_a_star(rationality: float) -> None:
    state = view(start=(0.6, 0.5, 0.0), goal=(0.6, 0.5, 1.0))  # a* = modePrev (see above)
    p = policy(state, ModeSwitching(3, BIDIRECTIONAL), SIP_AND_PUFF_TASK, 0, rationality)
    assert p.sum() == pytest.approx(1.0)
    rest = (1.0 - rationality) / 3  # spread over the other three actions
    np.testing.assert_allclose(p, [rest, rest, rest, rationality])


def test_the_prior_weighs_each_goals_policy_by_the_belief() -> None:
    two_goals = world(goals=[{"x": 0.6, "y": 0.5}, {"x": 0.0, "y": 0.5}])  # +x and -x
    layer = assist({"policyRationality": 0.9}, target_goal=None)
    state = view_of(two_goals)
    # p(a) = 0.75 p(a | g0) + 0.25 p(a | g1): movePos 0.75 * 0.9 + 0.25 * 0.1/3, moveNeg
    # 0.75 * 0.1/3 + 0.25 * 0.9, the mode actions 0.1/3 each.
    expected = [0.675 + 0.025 / 3, 0.075 / 3 + 0.225, 0.1 / 3, 0.1 / 3]
    np.testing.assert_allclose(layer.prior(state, np.array([0.75, 0.25])), expected)
    np.testing.assert_allclose(layer.prior(state, None), [0.9 / 2 + 0.1 / 6] * 2 + [0.1 / 3] * 2)
    # A target goal overrides the belief.
    fixed = assist({"policyRationality": 0.9}, target_goal=1)
    np.testing.assert_allclose(
        fixed.prior(state, np.array([1.0, 0.0])), [0.1 / 3, 0.9, 0.1 / 3, 0.1 / 3]
    )


# -- measuring phi_m -------------------------------------------------------------------------


def test_keys_emulate_the_sip_and_puff() -> None:
    layer = assist()
    assert layer.measure(["ArrowUp"], [], None) == "soft_puff"
    assert layer.measure(["w"], [], None) == "soft_puff"
    assert layer.measure(["ArrowDown"], [], None) == "soft_sip"
    assert layer.measure([], [" "], None) == "hard_puff"
    assert layer.measure([], ["n"], None) == "hard_sip"
    assert layer.measure([], [], None) == NONE
    assert layer.measure(["d", "x"], ["Enter"], None) == NONE  # not the device's keys
    # A discrete (pressed) action wins over a held one.
    assert layer.measure(["ArrowUp"], [" "], None) == "hard_puff"
    assert layer.keys()["ArrowDown"] == "soft sip" and layer.keys()[" "] == "hard puff"


def test_keys_emulate_the_head_array() -> None:
    layer = assist({"device": "head-array"}, paradigm=UNIDIRECTIONAL)
    assert layer.measure(["ArrowLeft"], [], None) == "left"
    assert layer.measure(["d"], [], None) == "right"
    assert layer.measure([], ["b"], None) == "back"
    assert layer.measure(["ArrowLeft"], [" "], None) == "back"
    assert layer.measure(["ArrowUp"], [], None) == NONE  # a sip-and-puff key
    assert layer.measure([], [], 0.9) == NONE  # no pressure sensor on a head array
    assert layer.keys() == {
        "ArrowLeft": "left switch",
        "a": "left switch",
        "ArrowRight": "right switch",
        "d": "right switch",
        " ": "back switch",
        "b": "back switch",
    }


def test_keys_of_actions_f_does_not_use_are_ignored() -> None:
    # Unidirectional switching has no modePrev, so f leaves the hard sip unused.
    layer = assist(paradigm=UNIDIRECTIONAL)
    assert "hard_sip" not in dict(layer.mapping.pairs).values()
    assert layer.measure([], ["n"], None) == NONE
    assert layer.measure([], ["PageDown"], None) == NONE
    assert layer.measure(["ArrowUp"], ["n"], None) == "soft_puff"  # the held key still counts
    assert layer.measure([], [], -0.9) == NONE  # nor a hard sip by pressure
    keys = layer.keys()
    assert "n" not in keys and "PageDown" not in keys
    assert keys[" "] == "hard puff"
    # Under bidirectional switching the same key is modePrev.
    assert assist().measure([], ["n"], None) == "hard_sip"


def test_pressure_gives_soft_actions_continuously_and_a_hard_action_on_its_edge() -> None:
    layer = assist()
    # Default bands: soft from 0.1, the hysteresis band 0.4-0.6, hard from 0.6.
    samples = [0.2, 0.2, 0.8, 0.8, 0.5, 0.8, 0.0, 0.8, -0.2, -0.7, -0.7, 0.05]
    expected = [
        "soft_puff",
        "soft_puff",  # soft: every sample
        "hard_puff",  # the first hard sample: one mode switch
        NONE,
        NONE,  # 0.5 in the hysteresis band keeps the hard puff: no new event
        NONE,
        NONE,  # released
        "hard_puff",  # a new breath: a new event
        "soft_sip",
        "hard_sip",
        NONE,
        NONE,  # under the 0.1 noise floor
    ]
    assert [layer.measure([], [], p) for p in samples] == expected


def test_stale_input_means_no_pressure_and_falls_back_to_the_keys() -> None:
    layer = assist()
    assert layer.measure([], [], 0.2) == "soft_puff"
    # The loop passes None for stale input: nothing is measured from the last pressure.
    assert layer.measure([], [], None) == NONE
    assert layer.measure(["ArrowDown"], [], None) == "soft_sip"


# -- Algorithm 2 in a tick ---------------------------------------------------------------------


def test_corrective_assistance_turns_a_slipped_sip_into_the_puff_the_task_needs() -> None:
    layer = assist({**SLIPPING, "assistance": "corrective"})
    step = layer.step(view(), "soft_sip", None)  # the goal is to +x, in the x mode
    # p(soft_sip | a) = sum_phi_i p(soft_sip | phi_i) p(phi_i | a): distortion 0.4 + 0.6/4 =
    # 0.55 on the identity, 0.15 elsewhere; internal 0.95 + 0.05/4 = 0.9625 on f(a), 0.0125
    # elsewhere. movePos: 0.9625 * 0.15 + 0.0125 * 0.55 + 2 * 0.0125 * 0.15 = 0.155; moveNeg:
    # 0.9625 * 0.55 + 3 * 0.0125 * 0.15 = 0.535; the mode actions 0.155 each.
    # Prior (0.95, 0.05/3, 0.05/3, 0.05/3); posterior proportional to (0.14725, 0.0089167,
    # 0.0025833, 0.0025833), total 0.1613333.
    posterior = step.internals["posterior"]
    assert posterior["move_pos"] == pytest.approx(0.14725 / 0.1613333, abs=1e-6)
    assert posterior["move_neg"] == pytest.approx(0.0089167 / 0.1613333, abs=1e-6)
    assert step.internals["entropy"] < 1.0  # the default epsilon: 1 bit
    assert step.internals["reason"] == "corrected" and step.internals["intervened"] is True
    assert step.internals["phi_m"] == "soft_sip"
    assert step.internals["phi_out"] == step.internals["phi_inferred"] == "soft_puff"
    assert step.command == Command((1.0, 0.0, 0.0))
    # A soft puff agrees with the inference and passes.
    agrees = layer.step(view(), "soft_puff", None)
    assert agrees.internals["reason"] == "agrees" and agrees.command == Command((1.0, 0.0, 0.0))


def test_filtered_assistance_blocks_the_slip() -> None:
    step = assist({**SLIPPING, "assistance": "filtered"}).step(view(), "soft_sip", None)
    assert step.internals["reason"] == "filtered"
    assert step.internals["phi_out"] == NONE and step.internals["phi_inferred"] == "soft_puff"
    assert step.command == Command((0.0, 0.0, 0.0))


def test_no_assistance_passes_phi_m_but_logs_what_it_would_have_done() -> None:
    step = assist({**SLIPPING, "assistance": "none"}).step(view(), "soft_sip", None)
    assert step.internals["reason"] == "unassisted" and step.internals["intervened"] is False
    assert step.internals["phi_out"] == "soft_sip"
    assert step.internals["phi_inferred"] == "soft_puff"
    assert step.command == Command((-1.0, 0.0, 0.0))


def test_high_noise_in_the_internal_model_leaves_phi_m_alone() -> None:
    noisy = {
        "internalModel": {"wUniform": 1.0},
        "distortionModel": {"wUniform": 0.05},
        "policyRationality": 0.6,
    }
    step = assist({**noisy, "assistance": "corrective"}).step(view(), "soft_sip", None)
    # A uniform p(phi_i | a) makes p(soft_sip | a) the same for every a, so the posterior is
    # the prior (0.6, 0.4/3, 0.4/3, 0.4/3): H = -0.6 log2 0.6 - 0.4 log2(0.4/3) = 0.44218 +
    # 1.16276 = 1.60494 bits, above epsilon = 1 bit.
    assert step.internals["posterior"]["move_pos"] == pytest.approx(0.6, abs=1e-6)
    assert step.internals["entropy"] == pytest.approx(1.60494, abs=1e-5)
    assert step.internals["reason"] == "uncertain"
    assert step.internals["phi_inferred"] == "soft_puff"  # what it would have been
    assert step.internals["phi_out"] == "soft_sip"
    assert step.command == Command((-1.0, 0.0, 0.0))


def test_mode_actions_become_world_actions_and_no_input_nothing() -> None:
    layer = assist({"assistance": "none"})
    assert layer.step(view(), "hard_puff", None).command == Command((0.0, 0.0, 0.0), (MODE_NEXT,))
    assert layer.step(view(), "hard_sip", None).command == Command((0.0, 0.0, 0.0), (MODE_PREV,))
    idle = layer.step(view(), NONE, None)
    assert idle.command == Command((0.0, 0.0, 0.0))
    assert idle.internals["reason"] == "no_input" and "posterior" not in idle.internals
    # In the y mode movePos drives y.
    assert layer.step(view(mode=1), "soft_puff", None).command == Command((0.0, 1.0, 0.0))


# -- the user model ------------------------------------------------------------------------------


def _internal_trials() -> list[PromptedTrial]:
    """Six movePos prompts (5 soft puffs, 1 timeout), six moveNeg (all soft sips), two modePrev
    (both hard sips), no modeNext."""
    return [
        *[PromptedTrial(MOVE_POS, "soft_puff")] * 5,
        PromptedTrial(MOVE_POS, None),
        *[PromptedTrial(MOVE_NEG, "soft_sip")] * 6,
        *[PromptedTrial(MODE_PREV, "hard_sip")] * 2,
    ]


def test_a_calibrated_internal_model_reproduces_the_counts_proportions() -> None:
    layer = assist(
        {"internalModel": {"calibration": "internal-model"}}, internal=_internal_trials()
    )
    assert layer.fitted == {"internal": True, "distortion": False}
    internal = layer.user.internal
    assert internal.outcomes == ("soft_puff", "soft_sip", "hard_puff", "hard_sip", NONE)
    # (count + 0.5) / (n + 0.5 * 5 outcomes): movePos (5.5, 0.5, 0.5, 0.5, 1.5) / 8.5.
    np.testing.assert_allclose(internal.row(MOVE_POS), np.array([5.5, 0.5, 0.5, 0.5, 1.5]) / 8.5)
    np.testing.assert_allclose(internal.row(MOVE_NEG), np.array([0.5, 6.5, 0.5, 0.5, 0.5]) / 8.5)
    np.testing.assert_allclose(internal.row(MODE_PREV), np.array([0.5, 0.5, 0.5, 2.5, 0.5]) / 4.5)
    np.testing.assert_allclose(internal.row(MODE_NEXT), [0.2] * 5)  # never prompted: 0.5 / 2.5
    # The mixture distortion model gains the silent "none" row (nothing intended, nothing
    # measured) so the chain is defined.
    assert layer.user.distortion.row(NONE).tolist() == [0.0, 0.0, 0.0, 0.0, 1.0]


def test_the_smoothing_and_a_calibrated_distortion_model() -> None:
    distortion = [
        *[PromptedTrial("soft_puff", "soft_puff")] * 3,
        PromptedTrial("soft_puff", "soft_sip"),
    ]
    model, fitted = user_model(
        InterfaceSpec.model_validate(
            {
                "internalModel": {"calibration": "internal-model", "smoothing": 1.0},
                "distortionModel": {"calibration": "input-distortion"},
            }
        ),
        assist().mapping,
        _internal_trials(),
        distortion,
    )
    assert fitted == {"internal": True, "distortion": True}
    # Laplace: (5 + 1) / (6 + 1 * 5) = 6/11.
    assert model.internal.p(MOVE_POS, "soft_puff") == pytest.approx(6 / 11)
    # p(phi_m | soft_puff): (3.5, 1.5, 0.5, 0.5, 0.5) / 6.5.
    np.testing.assert_allclose(
        model.distortion.row("soft_puff"), np.array([3.5, 1.5, 0.5, 0.5, 0.5]) / 6.5
    )


def test_without_a_calibration_or_its_trials_the_model_is_the_mixture() -> None:
    # No calibration named: the trials are not used.
    plain = assist({"internalModel": {"wUniform": 0.2}}, internal=_internal_trials())
    assert plain.fitted == {"internal": False, "distortion": False}
    # (1 - 0.2) + 0.2/4 = 0.85 on f(movePos) = soft puff, 0.2/4 = 0.05 elsewhere.
    np.testing.assert_allclose(plain.user.internal.row(MOVE_POS), [0.85, 0.05, 0.05, 0.05])
    # A calibration named but the participant has no such results yet: the mixture too.
    waiting = assist({"internalModel": {"calibration": "internal-model", "wUniform": 0.2}})
    assert waiting.fitted == {"internal": False, "distortion": False}
    np.testing.assert_allclose(waiting.user.internal.row(MOVE_POS), [0.85, 0.05, 0.05, 0.05])
    # Default distortion wUniform 0.1: 0.9 + 0.1/4 = 0.925 on the identity.
    assert waiting.user.distortion.p("soft_sip", "soft_sip") == pytest.approx(0.925)


def test_a_calibration_with_actions_the_trial_lacks_still_fits() -> None:
    # The calibration prompted modePrev; a unidirectional trial has no modePrev.
    layer = assist(
        {"internalModel": {"calibration": "internal-model"}},
        paradigm=UNIDIRECTIONAL,
        internal=_internal_trials(),
    )
    assert layer.user.task_actions == (MOVE_POS, MOVE_NEG, MODE_NEXT)
    assert layer.fitted["internal"] is True
    np.testing.assert_allclose(
        layer.user.internal.row(MOVE_POS), np.array([5.5, 0.5, 0.5, 0.5, 1.5]) / 8.5
    )


# -- the unit of entropyThreshold (issue 13) ----------------------------------------------------


def _documented_unit() -> str:
    description = InterfaceSpec.model_fields["entropyThreshold"].description or ""
    units = [unit for unit in ("bits", "nats") if unit in description]
    assert len(units) == 1, f"entropyThreshold's description names no single unit: {description}"
    return units[0]


def test_the_spec_describes_entropy_threshold_in_the_unit_the_code_uses() -> None:
    assert _documented_unit() == "bits"
    assert assist().assistance.unit == "bits"


def test_an_entropy_threshold_in_the_documented_unit_acts_as_that_unit_implies() -> None:
    # The slipped sip of the corrective case has an entropy of H bits. A threshold x with
    # x < H < x / ln 2 (H between x bits and x nats) must intervene if x is in nats, and must
    # not if x is in bits.
    h_bits = assist(SLIPPING).step(view(), "soft_sip", None).internals["entropy"]
    threshold = h_bits / math.sqrt(1.0 / math.log(2.0))  # x bits < H < x nats
    assert threshold < h_bits < threshold / math.log(2.0)
    step = assist({**SLIPPING, "entropyThreshold": threshold}).step(view(), "soft_sip", None)
    expected = {"bits": "uncertain", "nats": "corrected"}[_documented_unit()]
    assert step.internals["reason"] == expected
    # Described and read as bits, a threshold just above H does intervene.
    above = assist({**SLIPPING, "entropyThreshold": h_bits * 1.01}).step(view(), "soft_sip", None)
    assert above.internals["reason"] == "corrected"
