"""User-driven tuning of theta (Sec. 7.2.4, table 7.1) and the presets tel/min/mid/max."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from stimuli.shared_control.arbitration.blending import alpha_theta
from stimuli.shared_control.arbitration.tuning import (
    DEFAULT_MIN_DELTA,
    INITIAL_DELTA,
    MAX,
    MID,
    MIN,
    PRESETS,
    TABLE_CORRECTED,
    TABLE_PRINTED,
    TEL,
    Cue,
    Theta,
    Tuner,
    preset,
    repair,
)

CUES = list(Cue)
GRID = np.linspace(0.0, 1.0, 201)


def corrected(**kwargs: object) -> Tuner:
    return Tuner(table="corrected", **kwargs)  # type: ignore[arg-type]


def approx(theta: Theta) -> object:
    return pytest.approx(theta.as_tuple(), abs=1e-12)


def alphas(theta: Theta) -> np.ndarray:
    return np.array([alpha_theta(float(c), theta) for c in GRID])


# -- presets ----------------------------------------------------------------------------------


def test_presets_are_this_platforms_values_and_ordered() -> None:
    assert TEL.as_tuple() == (0.8, 1.0, 0.0)
    assert MIN.as_tuple() == (0.6, 0.9, 0.3)
    assert MID.as_tuple() == (0.4, 0.7, 0.5)
    assert MAX.as_tuple() == (0.2, 0.5, 0.7)
    assert [preset(n) for n in ("tel", "min", "mid", "max")] == [TEL, MIN, MID, MAX]
    assert np.all(alphas(TEL) == 0.0)  # constant teleoperation
    # Each level assists at least as much as the one below it, for every confidence c.
    levels = [alphas(PRESETS[n]) for n in ("tel", "min", "mid", "max")]
    for lower, higher in itertools.pairwise(levels):
        assert np.all(higher >= lower)
    with pytest.raises(ValueError, match="preset"):
        preset("custom")


def test_tuner_starts_at_mid_with_the_initial_delta() -> None:
    tuner = Tuner()
    assert tuner.theta == MID
    assert tuner.delta == INITIAL_DELTA == 0.1
    assert tuner.last_direction == 0
    assert tuner.history == ()
    assert Tuner.from_preset("max").theta == MAX


# -- single cues (corrected table 7.1) -------------------------------------------------------------


def test_more_and_less_by_hand() -> None:
    more = corrected().apply("More")
    assert more.theta.as_tuple() == approx(Theta(0.3, 0.6, 0.6))
    assert more.delta == 0.1
    assert more.last_direction == 1
    less = corrected().apply(Cue.LESS)
    assert less.theta.as_tuple() == approx(Theta(0.5, 0.8, 0.4))
    assert less.last_direction == -1


def test_little_cues_use_half_the_step_and_keep_delta() -> None:
    little = corrected().apply("little more")
    assert little.theta.as_tuple() == approx(Theta(0.35, 0.65, 0.55))
    assert little.delta == 0.1
    assert little.history[-1].step == pytest.approx(0.05)
    little_less = corrected().apply("Little Less")
    assert little_less.theta.as_tuple() == approx(Theta(0.45, 0.75, 0.45))


def test_reversal_halves_delta_before_the_step() -> None:
    tuner = corrected().apply(Cue.MORE).apply(Cue.LESS)
    # mid + (-0.1, -0.1, +0.1) + (0.05, 0.05, -0.05)
    assert tuner.theta.as_tuple() == approx(Theta(0.35, 0.65, 0.55))
    assert tuner.delta == pytest.approx(0.05)
    assert [h.halved for h in tuner.history] == [False, True]
    assert [h.step for h in tuner.history] == pytest.approx([0.1, 0.05])
    again = tuner.apply(Cue.MORE)  # and vice versa
    assert again.delta == pytest.approx(0.025)
    assert again.history[-1].halved


def test_same_direction_keeps_delta() -> None:
    tuner = corrected().apply(Cue.MORE).apply(Cue.MORE).apply(Cue.LITTLE_MORE)
    assert tuner.delta == 0.1
    assert not any(h.halved for h in tuner.history)
    assert tuner.theta.as_tuple() == approx(Theta(0.15, 0.45, 0.75))


def test_little_cues_count_as_reversals() -> None:
    tuner = corrected().apply(Cue.MORE).apply(Cue.LITTLE_LESS)
    assert tuner.delta == pytest.approx(0.05)
    assert tuner.history[-1].step == pytest.approx(0.025)


def test_delta_floor_and_the_literal_halving() -> None:
    floored = corrected()
    unfloored = corrected(min_delta=0.0)
    for i in range(10):
        cue = Cue.MORE if i % 2 == 0 else Cue.LESS
        floored, unfloored = floored.apply(cue), unfloored.apply(cue)
    assert floored.delta == DEFAULT_MIN_DELTA
    assert unfloored.delta == pytest.approx(0.1 / 2**9)


# -- the table decision -----------------------------------------------------------------------


def test_corrected_cues_move_alpha_in_their_direction_for_every_confidence() -> None:
    rng = np.random.default_rng(21)
    for _ in range(200):
        lo, hi = np.sort(rng.uniform(size=2))
        start = Theta(float(lo), float(hi), float(rng.uniform()))
        before = alphas(start)
        for cue in CUES:
            after = alphas(corrected(theta=start).apply(cue).theta)
            if cue.direction > 0:
                assert np.all(after >= before - 1e-12), cue
            else:
                assert np.all(after <= before + 1e-12), cue


def test_the_default_is_table_7_1_as_printed() -> None:
    # Table 7.1's twelve cells, (theta1, theta2, theta3), 0 for "(no change)"
    assert TABLE_PRINTED == {
        Cue.MORE: (-1, -1, 1),
        Cue.LESS: (-1, 1, -1),
        Cue.LITTLE_MORE: (1, -1, 1),
        Cue.LITTLE_LESS: (0, 1, -1),
    }
    assert Tuner().table == "printed"
    assert Tuner().apply(Cue.LITTLE_LESS).theta.as_tuple() == approx(Theta(0.4, 0.75, 0.45))
    assert Tuner.from_json({"theta": MID.to_json()}).table == "printed"
    # the old name of the printed table is still read
    assert Tuner(table="literal").table == "printed"  # type: ignore[arg-type]
    assert Tuner.from_json({"theta": MID.to_json(), "table": "literal"}).table == "printed"


def test_the_corrected_table_differs_in_three_cells() -> None:
    cells = [
        (cue, i)
        for cue in CUES
        for i in range(3)
        if TABLE_PRINTED[cue][i] != TABLE_CORRECTED[cue][i]
    ]
    assert cells == [(Cue.LESS, 0), (Cue.LITTLE_MORE, 0), (Cue.LITTLE_LESS, 0)]


def test_printed_table_shows_why_it_was_corrected() -> None:
    assert TABLE_PRINTED[Cue.LESS] == (-1, 1, -1)
    literal = Tuner(table="printed")
    less = literal.apply(Cue.LESS)
    assert less.theta.as_tuple() == approx(Theta(0.3, 0.8, 0.4))
    # The printed "Less" raises alpha for some confidences: theta1 moved down.
    assert np.any(alphas(less.theta) > alphas(MID) + 1e-9)
    little_more = literal.apply(Cue.LITTLE_MORE)
    assert little_more.theta.as_tuple() == approx(Theta(0.45, 0.65, 0.55))
    little_less = literal.apply(Cue.LITTLE_LESS)
    assert little_less.theta.as_tuple() == approx(Theta(0.4, 0.75, 0.45))


# -- bounds -----------------------------------------------------------------------------------


def test_repair_clips_then_meets_at_the_midpoint() -> None:
    assert repair(-0.2, 1.3, 0.5).as_tuple() == (0.0, 1.0, 0.5)
    assert repair(0.55, 0.47, 0.5).as_tuple() == approx(Theta(0.51, 0.51, 0.5))
    assert repair(1.2, 0.9, 1.1).as_tuple() == approx(Theta(0.95, 0.95, 1.0))


def test_literal_little_more_crossing_is_repaired() -> None:
    tuner = Tuner(theta=Theta(0.5, 0.52, 0.5), table="printed").apply(Cue.LITTLE_MORE)
    assert tuner.theta.as_tuple() == approx(Theta(0.51, 0.51, 0.55))


def test_saturating_cues_stay_in_bounds() -> None:
    tuner = Tuner.from_preset("max")
    for _ in range(20):
        tuner = tuner.apply(Cue.MORE)
    assert tuner.theta.as_tuple() == (0.0, 0.0, 1.0)
    tuner = Tuner.from_preset("tel", table="corrected")
    for _ in range(20):
        tuner = tuner.apply(Cue.LESS)
    assert tuner.theta.as_tuple() == (1.0, 1.0, 0.0)
    tuner = Tuner.from_preset("tel")  # the printed "Less" lowers theta1
    for _ in range(20):
        tuner = tuner.apply(Cue.LESS)
    assert tuner.theta.as_tuple() == (0.0, 1.0, 0.0)


@pytest.mark.parametrize("table", ["corrected", "printed"])
@pytest.mark.parametrize("start", ["tel", "min", "mid", "max"])
def test_random_cue_sequences_never_leave_the_bounds(table: str, start: str) -> None:
    rng = np.random.default_rng([list(PRESETS).index(start), table == "printed"])
    tuner = Tuner.from_preset(start, table=table)
    for index in rng.integers(len(CUES), size=1000):
        tuner = tuner.apply(CUES[int(index)])
        t1, t2, t3 = tuner.theta.as_tuple()
        assert 0.0 <= t1 <= t2 <= 1.0
        assert 0.0 <= t3 <= 1.0
        assert DEFAULT_MIN_DELTA <= tuner.delta <= INITIAL_DELTA
    assert len(tuner.history) == 1000


# -- cues, validation, JSON -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "cue"),
    [
        ("More", Cue.MORE),
        (" less ", Cue.LESS),
        ("Little More", Cue.LITTLE_MORE),
        ("little-less", Cue.LITTLE_LESS),
        ("little_more", Cue.LITTLE_MORE),
    ],
)
def test_cue_parse(text: str, cue: Cue) -> None:
    assert Cue.parse(text) is cue


def test_unknown_cue_raises() -> None:
    with pytest.raises(ValueError, match="unknown cue"):
        Tuner().apply("much more")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"delta": 0.0}, "delta"),
        ({"delta": 0.01}, "delta"),  # below the floor
        ({"min_delta": -0.1}, "min_delta"),
        ({"last_direction": 2}, "last_direction"),
        ({"table": "typo"}, "table"),
    ],
)
def test_tuner_validation(kwargs: dict[str, object], name: str) -> None:
    with pytest.raises(ValueError, match=name):
        Tuner(**kwargs)  # type: ignore[arg-type]


def test_json_round_trip_keeps_the_session_state() -> None:
    tuner = Tuner.from_preset("mid", table="corrected")
    for cue in ("more", "little less", "less", "little more"):
        tuner = tuner.apply(cue)
    text = json.dumps(tuner.to_json())
    restored = Tuner.from_json(json.loads(text))
    assert restored == tuner
    # The restored state continues exactly as the original would.
    assert restored.apply(Cue.MORE) == tuner.apply(Cue.MORE)
    assert Theta.from_json(MID.to_json()) == MID
    assert Tuner.from_json({"theta": MAX.to_json()}) == Tuner(theta=MAX)
