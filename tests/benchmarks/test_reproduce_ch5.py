"""benchmarks/reproduce_ch5_disambiguation.py's layout search: the 54 layouts Table 5.1's goal
layout was chosen among are in the script, and the chosen one is scored on seeds the choice
never saw (issue 13)."""

from __future__ import annotations

from types import ModuleType

import numpy as np
import pytest

from tests.support import load_benchmark


@pytest.fixture(scope="module")
def ch5() -> ModuleType:
    return load_benchmark("reproduce_ch5_disambiguation")


def test_the_54_layouts_contain_the_chosen_one_unchanged(ch5: ModuleType) -> None:
    assert len(ch5.LAYOUTS) == len(set(ch5.LAYOUTS)) == 54
    assert ch5.CHOSEN in ch5.LAYOUTS
    depths = np.array([0.0, 2.0 / 3.0, 1.0 / 3.0, 1.0])
    expected = np.stack(
        (np.linspace(0.10, 1.10, 4), 0.45 + 0.01 * depths, [0.15, 0.55, 0.15, 0.55]), axis=1
    )
    np.testing.assert_allclose(ch5.GOALS[4], np.round(expected, 4))
    assert not set(ch5.HELD_OUT_SEEDS) & {0}  # the choice seed is not held out


def test_the_distance_is_zero_for_table_5_1_itself(ch5: ModuleType) -> None:
    best = ch5.table_5_1(200, 0)
    assert ch5.distance_to_table_5_1(best) > 0.0
    for name, result in best.items():
        result.best = np.repeat(np.array([0, 1, 2, -1]), ch5.TABLE_5_1[name])
        result.samples = np.zeros((2000, 3))
    assert ch5.distance_to_table_5_1(best) == 0.0


def test_the_search_reports_the_chosen_layout_held_out(
    ch5: ModuleType, capsys: pytest.CaptureFixture[str]
) -> None:
    search = ch5.search_layouts(100, 0, [1, 2], every_layout=False)
    assert len(search.choice) == 54
    chosen = search.chosen_index
    assert len(search.held_out[chosen]) == 2
    assert all(not h for i, h in enumerate(search.held_out) if i != chosen)
    assert len(search.chosen_counts["C1"]) == 2
    ch5.print_layout_search(search, every_layout=False)
    out = capsys.readouterr().out
    assert "| chosen, held out | 1-2 |" in out
    assert "| the other 53 layouts | 0 |" in out
