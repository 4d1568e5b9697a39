"""benchmarks/reproduce_ch6_disambiguation.py's Sec. 6.4.3 validation: the result is s*
against the dissertation's ground truth, kept apart from eq. 6.13 against itself (issue 13)."""

from __future__ import annotations

from types import ModuleType

import pytest

from tests.support import load_benchmark


@pytest.fixture(scope="module")
def ch6() -> ModuleType:
    return load_benchmark("reproduce_ch6_disambiguation")


def test_the_result_is_the_ground_truth_and_the_tautology_is_labelled(
    ch6: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    result = ch6.validation(ch6.Models(), 2, [3, 12], seed=0, side=6)
    out = capsys.readouterr().out
    # eq. 6.13 against itself is 100 % by construction; the dissertation's ground truth is not.
    assert result.consistency == 100.0 and result.consistent
    assert max(result.gap_uniform, result.gap_dirichlet) < 100.0 - result.tolerance
    assert [row.n_goals for row in result.rows] == [3, 12]
    assert "eq. 6.13 against itself (consistency check)" in out
    result_line = next(line for line in out.splitlines() if line.startswith("Result"))
    assert f"{result.gap_uniform:.1f} % (uniform b)" in result_line
    assert f"{result.gap_dirichlet:.1f} % (Dirichlet b)" in result_line
    assert "100.0" not in result_line.split("dissertation's")[0]


def test_the_exit_check_compares_the_ground_truth_with_the_dissertation(
    ch6: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    strict = ch6.validation(ch6.Models(), 2, [3, 12], seed=0, side=6, tolerance=5.0)
    assert strict.consistent and not strict.reproduced and not strict.ok
    assert not ch6.part2(ch6.Models(), 2, [3, 12], 0, 6, 5.0)
    # The same numbers pass once the tolerance covers the gap to the dissertation's 100 %.
    lenient = ch6.validation(ch6.Models(), 2, [3, 12], seed=0, side=6, tolerance=100.0)
    assert lenient.ok
    assert ch6.DISSERTATION_MATCH == 100.0
    capsys.readouterr()
