"""benchmarks/reproduce_ch7_tuning.py: Table 7.1 as printed is the default, the corrected table
the option, and the script prints what each does (issue 13)."""

from __future__ import annotations

import sys
from types import ModuleType

import pytest

from tests.support import load_benchmark


@pytest.fixture(scope="module")
def ch7() -> ModuleType:
    return load_benchmark("reproduce_ch7_tuning")


def test_both_tables_are_printed_and_the_checks_pass(
    ch7: ModuleType, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "argv", ["reproduce_ch7_tuning.py", "--starts", "100"])
    assert ch7.main() == 0
    out = capsys.readouterr().out
    assert "| Less        | down, up, down           | up*, up, down" in out
    assert "| Little Less | no change, up, down      | up*, up, down" in out
    # from mid, the printed "Less" raises alpha for some c; the corrected one never does
    assert "| printed   | Less        | (0.300, 0.800, 0.400) |" in out
    assert "| corrected | Less        | (0.500, 0.800, 0.400) |" in out
    assert "all checks passed" in out


def test_the_printed_less_and_little_more_move_alpha_against_the_cue(ch7: ModuleType) -> None:
    starts = ch7.random_starts(200, 1)
    printed = [ch7.against_share("printed", cue, starts) for cue in ch7.Cue]
    corrected = [ch7.against_share("corrected", cue, starts) for cue in ch7.Cue]
    assert printed[0] == printed[3] == 0.0  # More, Little Less: with the cue
    assert printed[1] > 50.0 and printed[2] > 50.0  # Less, Little More: often against it
    assert corrected == [0.0, 0.0, 0.0, 0.0]
