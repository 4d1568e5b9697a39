"""The precomputed disambiguation table: exact at grid points, interpolating between them,
nearest belief bins, save/load."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stimuli.shared_control.disambiguation.heuristic import Disambiguator, modes_for
from stimuli.shared_control.disambiguation.lookup import LookupTable, belief_bins
from stimuli.shared_control.inference.confidence import DirectednessConfidence

GOALS = np.array([[0.2, 0.45, 0.15], [0.6, 0.46, 0.55], [1.0, 0.44, 0.15]])
LOWER, UPPER = [0.0, 0.0, 0.0], [1.2, 0.6, 0.7]


@pytest.fixture(scope="module")
def field_table() -> tuple[Disambiguator, LookupTable]:
    dis = Disambiguator(((0, 1), (0, 2), (1, 2)), speeds=[0.2] * 3)
    beliefs = belief_bins(3)
    return dis, LookupTable.build(dis, GOALS, LOWER, UPPER, 0.2, beliefs=beliefs)


def grid_points(table: LookupTable) -> np.ndarray:
    return np.stack(np.meshgrid(*table.axes, indexing="ij"), axis=-1).reshape(-1, 3)


def test_the_grid_covers_the_box(field_table: tuple[Disambiguator, LookupTable]) -> None:
    _, table = field_table
    assert table.shape == (7, 4, 5)  # ceil(extent / 0.2) + 1 points per axis
    assert [a[0] for a in table.axes] == LOWER and [a[-1] for a in table.axes] == UPPER
    assert table.d_plus.shape == (4, 7, 4, 5, 3) and table.beliefs.shape == (4, 3)
    assert table.nbytes > table.d_plus.nbytes + table.d_minus.nbytes
    assert table.build_seconds > 0.0


@pytest.mark.parametrize("method", ["trilinear", "nearest"])
def test_the_table_agrees_with_direct_requests_at_grid_points(
    field_table: tuple[Disambiguator, LookupTable], method: str
) -> None:
    dis, table = field_table
    for b, belief in enumerate(table.beliefs):
        for x in grid_points(table)[b::7]:
            looked = table.query(x, belief, current_mode=1, method=method)  # type: ignore[arg-type]
            direct = dis.evaluate(belief, x, GOALS, current_mode=1)
            np.testing.assert_allclose(looked.d_plus, direct.d_plus, rtol=1e-12)
            np.testing.assert_allclose(looked.d_minus, direct.d_minus, rtol=1e-12)
            np.testing.assert_allclose(looked.d_m, direct.d_m, rtol=1e-12)
            assert (looked.mode, looked.dimension) == (direct.mode, direct.dimension)
            assert looked.source == "lookup" and looked.plus is None


def test_trilinear_interpolates_between_grid_points(
    field_table: tuple[Disambiguator, LookupTable],
) -> None:
    _, table = field_table
    a, b = np.array([0.2, 0.2, 0.35]), np.array([0.4, 0.2, 0.35])  # grid neighbours along x
    plus_a, _ = table.interpolate(a[None])
    plus_b, _ = table.interpolate(b[None])
    plus_mid, _ = table.interpolate(((a + b) / 2)[None])
    np.testing.assert_allclose(plus_mid, (plus_a + plus_b) / 2, rtol=1e-12)
    near, _ = table.interpolate((a + 0.04)[None], method="nearest")
    np.testing.assert_allclose(near, plus_a)
    # outside the grid: clamped onto it
    clamped, _ = table.interpolate(np.array([[5.0, -1.0, 0.3]]))
    corner, _ = table.interpolate(np.array([[1.2, 0.0, 0.3]]))
    np.testing.assert_allclose(clamped, corner)


def test_a_belief_uses_the_nearest_prototype(
    field_table: tuple[Disambiguator, LookupTable],
) -> None:
    _, table = field_table
    assert table.belief_bin(None) == 0  # uniform first
    assert table.belief_bin([0.1, 0.8, 0.1]) == 2  # leaning towards goal 1
    assert table.belief_bin([3.0, 1.0, 1.0]) == 1  # normalised first
    with pytest.raises(ValueError):
        table.belief_bin([0.5, 0.5])
    np.testing.assert_allclose(
        belief_bins(2, (0.5, 1.0)), [[0.5, 0.5], [0.75, 0.25], [0.25, 0.75], [1.0, 0.0], [0.0, 1.0]]
    )


def test_save_and_load_round_trip(
    tmp_path: Path, field_table: tuple[Disambiguator, LookupTable]
) -> None:
    _, table = field_table
    path = tmp_path / "table.npz"
    table.save(path)
    loaded = LookupTable.load(path)
    assert loaded.shape == table.shape and loaded.modes == table.modes
    np.testing.assert_array_equal(loaded.d_plus, table.d_plus)
    np.testing.assert_array_equal(loaded.beliefs, table.beliefs)
    assert loaded.parameters == table.parameters and loaded.orientation is None
    x = np.array([0.33, 0.21, 0.47])
    assert loaded.query(x).to_json() == table.query(x).to_json()
    assert loaded.matches(GOALS) and not loaded.matches(GOALS + 0.01)


def test_a_6d_table_with_a_reference_orientation(tmp_path: Path) -> None:
    rng = np.random.default_rng(2)
    goals = rng.uniform([0.2, -0.3, 0.1], [0.5, 0.3, 0.3], (3, 3))
    quats = rng.normal(size=(3, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    q_ref = np.array([1.0, 0.0, 0.0, 0.0])
    dis = Disambiguator(
        modes_for("joystick-2axis"), rotational=3, speeds=[0.2, 0.2, 0.2, 0.6, 0.6, 0.6]
    )
    table = LookupTable.build(
        dis,
        goals,
        [0.1, -0.4, 0.05],
        [0.6, 0.4, 0.45],
        0.1,
        orientation=q_ref,
        goal_orientations=quats,
    )
    point = grid_points(table)[11]
    direct = dis.evaluate([1 / 3] * 3, point, goals, q_ref, quats)
    np.testing.assert_allclose(table.query(point).d_m, direct.d_m, rtol=1e-12)
    table.save(tmp_path / "arm.npz")
    loaded = LookupTable.load(tmp_path / "arm.npz")
    np.testing.assert_array_equal(loaded.orientation, q_ref)
    assert loaded.matches(goals, quats) and not loaded.matches(goals)


def test_a_memoryless_confidence_needs_one_bin() -> None:
    dis = Disambiguator(((0,), (1,), (2,)), DirectednessConfidence(), speeds=[0.2] * 3)
    table = LookupTable.build(dis, GOALS, LOWER, UPPER, 0.3)
    x = grid_points(table)[5]
    skewed = [0.7, 0.2, 0.1]
    np.testing.assert_allclose(table.query(x, skewed).d_k, dis.evaluate(skewed, x, GOALS).d_k)
