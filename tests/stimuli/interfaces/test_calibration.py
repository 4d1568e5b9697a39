"""Fitting p(phi_i|a) and p(phi_m|phi_i) from Sec. 4.4.2's prompted trials."""

from __future__ import annotations

import json

import numpy as np
import pytest

from stimuli.interfaces.calibration import (
    PromptedTrial,
    UserCalibration,
    calibrate,
    final_attempt,
    fit_conditional,
    fit_distortion_model,
)
from stimuli.interfaces.devices import SIP_AND_PUFF_ACTIONS, preset
from stimuli.interfaces.user_models import ConditionalModel
from stimuli.shared_control.inference.interface_aware import InterfaceAwareAssistance

F = preset("sip-and-puff", "point-robot").mapping
PHI = SIP_AND_PUFF_ACTIONS


def _sample_trials(model: ConditionalModel, per_row: int, seed: int) -> list[PromptedTrial]:
    rng = np.random.default_rng(seed)
    return [
        PromptedTrial(condition, model.sample(condition, rng))
        for condition in model.conditions
        for _ in range(per_row)
    ]


def test_enough_samples_recover_a_known_matrix() -> None:
    rng = np.random.default_rng(11)
    truth = ConditionalModel(PHI, PHI, rng.dirichlet(np.ones(4), size=4))
    fitted = fit_distortion_model(_sample_trials(truth, 5000, seed=12), PHI, timeouts="drop")
    assert fitted.model.outcomes == PHI
    assert np.max(np.abs(fitted.model.matrix - truth.matrix)) < 0.02
    assert fitted.n_trials == 20000 and fitted.counts.sum() == 20000


def test_additive_smoothing_by_hand() -> None:
    trials = [PromptedTrial("a", "x")] * 3 + [PromptedTrial("a", "y")]
    laplace = fit_conditional(trials, ("a", "b"), ("x", "y", "z", "w"), 1.0, "drop")
    # (3 + 1) / (4 + 4), (1 + 1) / 8, 1 / 8, 1 / 8; the unprompted row b is uniform.
    assert laplace.model.row("a").tolist() == [0.5, 0.25, 0.125, 0.125]
    assert laplace.model.row("b").tolist() == [0.25] * 4
    raw = fit_conditional(trials[:3], ("a",), ("x", "y"), 0.0, "drop")
    assert raw.model.row("a").tolist() == [1.0, 0.0]
    with pytest.raises(ValueError, match="no trials for"):
        fit_conditional(trials, ("a", "b"), ("x", "y", "z", "w"), 0.0, "drop")


def test_timeouts_are_an_outcome_or_dropped() -> None:
    trials = [PromptedTrial("move_pos", "soft_puff")] * 4 + [PromptedTrial("move_pos", None)] * 2
    kept = fit_conditional(trials, F.task_actions, PHI, 0.5, "none")
    assert kept.model.outcomes == (*PHI, "none")
    # (2 + 0.5) / (6 + 0.5 * 5) for the timeouts.
    assert kept.model.p("move_pos", "none") == pytest.approx(2.5 / 8.5)
    dropped = fit_conditional(trials, F.task_actions, PHI, 0.5, "drop")
    assert dropped.model.outcomes == PHI
    assert dropped.n_dropped == 2 and dropped.n_trials == 4
    assert dropped.model.p("move_pos", "soft_puff") == pytest.approx(4.5 / 6.0)


def test_prompts_and_responses_outside_the_sets_are_errors() -> None:
    with pytest.raises(ValueError, match="prompt"):
        fit_conditional([PromptedTrial("fly", "soft_puff")], F.task_actions, PHI)
    with pytest.raises(ValueError, match="response"):
        fit_conditional([PromptedTrial("move_pos", "blink")], F.task_actions, PHI)


def test_a_stored_calibration_gives_the_same_assistance_later_in_the_session() -> None:
    rng = np.random.default_rng(5)
    internal = [
        PromptedTrial(a, F.f(a) if rng.random() < 0.8 else None) for a in F.task_actions * 6
    ]
    distortion = [PromptedTrial(phi, phi if rng.random() < 0.7 else "soft_puff") for phi in PHI * 6]
    calibration = calibrate(internal, distortion, F.task_actions, PHI)
    user = calibration.user_model()
    assert user.intended_actions == (*PHI, "none")
    assert user.distortion.p("none", "none") == 1.0  # nothing intended, nothing measured
    assert np.allclose(user.measured_given_task().matrix.sum(axis=1), 1.0)

    stored = json.dumps(calibration.to_json())
    restored = UserCalibration.from_json(json.loads(stored))
    assert np.array_equal(restored.internal.counts, calibration.internal.counts)
    again = restored.user_model()
    assert np.array_equal(again.internal.matrix, user.internal.matrix)
    assert np.array_equal(again.distortion.matrix, user.distortion.matrix)
    prior = np.array([0.1, 0.2, 0.3, 0.4])
    before = InterfaceAwareAssistance(user, F).handle("hard_sip", prior)
    after = InterfaceAwareAssistance(again, F).handle("hard_sip", prior)
    assert before == after


def test_only_the_final_attempts_test_trials_are_fitted() -> None:
    first = [{"prompt": "move_pos", "response": "soft_sip", "rt_ms": 900}]
    final = [
        {"prompt": "move_pos", "response": "soft_puff", "rt_ms": 800, "samples": [0.2, 0.3]},
        {"prompt": "move_neg", "response": None, "rt_ms": 5000},
    ]
    response = {
        "trials": final,
        "attempts": [{"trials": first, "accuracy": 0.0}, {"trials": final, "accuracy": 0.5}],
        "training": [{"prompt": "mode_next", "response": "hard_puff", "attempt": 1}],
    }
    expected = [PromptedTrial("move_pos", "soft_puff"), PromptedTrial("move_neg", None)]
    assert final_attempt(response) == expected
    assert final_attempt({"trials": final}) == expected  # the old shape: its one attempt
    assert final_attempt({"trials": [*final, "x", {"response": "soft_puff"}]}) == expected
    assert final_attempt(None) == [] and final_attempt({"trials": {}}) == []
