"""p(phi_i|a) and p(phi_m|phi_i): row-stochastic, the delta-plus-uniform mixture (footnote 2 of
Sec. 4.3.1), eq. 4.3's chaining and seeded sampling."""

from __future__ import annotations

import numpy as np
import pytest

from stimuli.interfaces.devices import SIP_AND_PUFF_ACTIONS, preset
from stimuli.interfaces.user_models import (
    ConditionalModel,
    UserModel,
    distortion_model,
    internal_model,
)

F = preset("sip-and-puff", "point-robot").mapping


def test_w_zero_is_the_delta_and_w_one_the_uniform() -> None:
    delta = internal_model(F, 0.0)
    for a in F.task_actions:
        assert delta.p(a, F.f(a)) == 1.0
    assert np.array_equal(distortion_model(SIP_AND_PUFF_ACTIONS, 0.0).matrix, np.eye(4))
    assert np.array_equal(internal_model(F, 1.0).matrix, np.full((4, 4), 0.25))


def test_mixture_rows_are_stochastic_with_the_right_mass_on_the_delta() -> None:
    for w in (0.1, 0.3, 0.5, 0.7):
        model = internal_model(F, w)
        assert np.allclose(model.matrix.sum(axis=1), 1.0)
        assert model.p("mode_next", "hard_puff") == pytest.approx(1 - w + w / 4)
        assert model.p("mode_next", "soft_sip") == pytest.approx(w / 4)


def test_invalid_matrices_are_rejected() -> None:
    names = ("a", "b")
    with pytest.raises(ValueError, match="sum to 1"):
        ConditionalModel(names, names, np.array([[0.5, 0.4], [0.0, 1.0]]))
    with pytest.raises(ValueError, match=">= 0"):
        ConditionalModel(names, names, np.array([[1.5, -0.5], [0.0, 1.0]]))
    with pytest.raises(ValueError, match="shape"):
        ConditionalModel(names, ("a",), np.eye(2))
    with pytest.raises(ValueError, match="w_uniform"):
        ConditionalModel.delta_uniform(names, names, 1.5)
    model = ConditionalModel(names, names, np.eye(2))
    with pytest.raises(ValueError):
        model.matrix[0, 0] = 0.0  # read-only


def test_chaining_is_eq_4_3() -> None:
    w_i, w_m = 0.3, 0.5
    user = UserModel.mixture(F, w_i, w_m)
    chained = user.measured_given_task()
    # Both mixtures compose to one with delta weight c = (1 - w_i)(1 - w_m).
    c = (1 - w_i) * (1 - w_m)
    assert chained.p("move_pos", "soft_puff") == pytest.approx(c + (1 - c) / 4)
    assert chained.p("move_pos", "hard_sip") == pytest.approx((1 - c) / 4)
    assert np.allclose(user.likelihood("hard_sip"), chained.column("hard_sip"))
    with pytest.raises(ValueError, match="conditions"):
        UserModel(internal_model(F), distortion_model(reversed(SIP_AND_PUFF_ACTIONS)))


def test_seeded_sampling_matches_the_rows_and_repeats() -> None:
    model = ConditionalModel(("c",), ("x", "y", "z"), np.array([[0.2, 0.5, 0.3]]))
    rng = np.random.default_rng(7)
    draws = [model.sample("c", rng) for _ in range(20000)]
    freq = [draws.count(o) / len(draws) for o in model.outcomes]
    assert freq == pytest.approx([0.2, 0.5, 0.3], abs=0.015)
    user = UserModel.mixture(F, 0.4, 0.4)
    first = [user.sample("move_neg", np.random.default_rng(3)) for _ in range(3)]
    again = [user.sample("move_neg", np.random.default_rng(3)) for _ in range(3)]
    assert first == again
    never = ConditionalModel(("c",), ("x", "y"), np.array([[0.0, 1.0]]))
    assert {never.sample("c", rng) for _ in range(200)} == {"y"}


def test_json_round_trip() -> None:
    user = UserModel.mixture(F, 0.2, 0.6)
    back = UserModel.from_json(user.to_json())
    assert back.task_actions == user.task_actions
    assert np.array_equal(back.internal.matrix, user.internal.matrix)
    assert np.array_equal(back.distortion.matrix, user.distortion.matrix)
    assert back.internal.name == "p(phi_i|a)"
