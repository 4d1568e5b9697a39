"""Pressure -> soft/hard sip/puff: thresholds at their boundaries, and the hysteresis band."""

from __future__ import annotations

import math

import pytest

from stimuli.interfaces.sip_and_puff import Bands, SipPuffClassifier, SipPuffThresholds, classify

DEFAULT = SipPuffThresholds()  # soft 0.1, soft_limit 0.4, hard 0.6 in both directions


def test_boundaries_from_neutral() -> None:
    below = math.nextafter(0.1, 0.0)
    assert classify(0.0, DEFAULT) == "none"
    assert classify(below, DEFAULT) == "none"
    assert classify(-below, DEFAULT) == "none"
    assert classify(0.1, DEFAULT) == "soft_puff"
    assert classify(-0.1, DEFAULT) == "soft_sip"
    assert classify(math.nextafter(0.4, 0.0), DEFAULT) == "soft_puff"
    assert classify(0.4, DEFAULT) == "soft_puff"  # hysteresis band, entered from neutral
    assert classify(math.nextafter(0.6, 0.0), DEFAULT) == "soft_puff"
    assert classify(0.6, DEFAULT) == "hard_puff"
    assert classify(-0.6, DEFAULT) == "hard_sip"
    assert classify(-5.0, DEFAULT) == "hard_sip"


def test_the_band_between_soft_and_hard_keeps_the_previous_classification() -> None:
    assert classify(0.5, DEFAULT, previous="hard_puff") == "hard_puff"
    assert classify(0.5, DEFAULT, previous="soft_puff") == "soft_puff"
    assert classify(0.5, DEFAULT, previous="hard_sip") == "soft_puff"  # the other direction
    assert classify(0.39, DEFAULT, previous="hard_puff") == "soft_puff"  # below the band


def test_a_hovering_pressure_does_not_flicker() -> None:
    classifier = SipPuffClassifier()
    rising = classifier.classify_series([0.05, 0.3, 0.55, 0.59, 0.61, 0.58, 0.62, 0.45, 0.41])
    assert rising == [
        "none",
        "soft_puff",
        "soft_puff",
        "soft_puff",
        "hard_puff",
        "hard_puff",
        "hard_puff",
        "hard_puff",
        "hard_puff",
    ]
    assert classifier.classify_series([0.2, 0.5, 0.0]) == ["soft_puff", "soft_puff", "none"]
    classifier.update(-0.7)
    assert classifier.state == "hard_sip"
    classifier.reset()
    assert classifier.state == "none"


def test_sip_and_puff_thresholds_are_separate() -> None:
    weak_sip = SipPuffThresholds(puff=Bands(), sip=Bands(soft=0.05, soft_limit=0.2, hard=0.3))
    assert classify(-0.3, weak_sip) == "hard_sip"
    assert classify(0.3, weak_sip) == "soft_puff"
    assert SipPuffThresholds.from_json(weak_sip.to_json()) == weak_sip


def test_invalid_thresholds_and_samples() -> None:
    with pytest.raises(ValueError, match="soft <= soft_limit <= hard"):
        Bands(soft=0.5, soft_limit=0.4, hard=0.6)
    with pytest.raises(ValueError):
        Bands(soft=0.0)
    with pytest.raises(ValueError, match="finite"):
        classify(math.nan, DEFAULT)
