"""Heuristic disambiguation (Sec. 5.2, Algorithm 3, eqs. 5.1-5.5) against hand computations, a
slow one-direction-at-a-time reference, the Fig. 5.1 case and Sec. 5.3.2's qualitative claims."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from stimuli.geometry import quat_from_axis_angle, quat_mul
from stimuli.registry import REGISTRY
from stimuli.shared_control.autonomy.potential_field import PotentialField
from stimuli.shared_control.disambiguation.heuristic import (
    ALL_EQUAL,
    TIED,
    UNIQUE,
    BatchedConfidence,
    BatchedField,
    Disambiguator,
    Inference,
    batched_inference,
    choose,
    direction_features,
    modes_for,
    orientation_autonomy,
    pairwise_spread,
    simplex_rows,
)
from stimuli.shared_control.inference.base import FloatArray
from stimuli.shared_control.inference.confidence import (
    ConfidenceBelief,
    DirectednessConfidence,
    ProximityConfidence,
)
from stimuli.shared_control.inference.dynamic_field import (
    DynamicField,
    clip_renormalise,
    project_to_simplex,
)
from stimuli.shared_control.inference.memory_based import MemoryBased
from tests.support import load_benchmark

REPO = Path(__file__).resolve().parents[4]
ARM_SPEEDS = np.array([0.2, 0.2, 0.2, 0.6, 0.6, 0.6])
SIDE = [math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0]


def unit_quats(rng: np.random.Generator, n: int) -> FloatArray:
    q = rng.normal(size=(n, 4))
    result: FloatArray = q / np.linalg.norm(q, axis=1, keepdims=True)
    return result


# -- the features by hand --------------------------------------------------------------------


def test_features_by_hand() -> None:
    # p(t_b) = (0.5, 0.3, 0.2), p(t_c) = (0.7, 0.2, 0.1), x_k(t_c) - x_k(t_b) = 0.2 m:
    #   Gamma   = max p = 0.5                                                     (eq. 5.1)
    #   Lambda  = |0.5-0.3| + |0.5-0.2| + |0.3-0.2| = 0.2 + 0.3 + 0.1 = 0.6        (eq. 5.2)
    #   Omega   = 0.5 - 0.3 = 0.2                                                 (eq. 5.3)
    #   dp/dx   = (0.2, -0.1, -0.1) / 0.2 = (1, -0.5, -0.5)
    #   Upsilon = |1+0.5| + |1+0.5| + |-0.5+0.5| = 3                              (eq. 5.4)
    #   D       = 0.5 (0.5 * 0.6 * 0.2) + 0.5 * 3 = 0.03 + 1.5 = 1.53             (eq. 5.5)
    # and the mirrored direction with travel -0.2 m gives the same Upsilon.
    p_b = np.array([[0.5, 0.3, 0.2], [0.5, 0.3, 0.2]])
    p_c = np.array([[0.7, 0.2, 0.1], [0.7, 0.2, 0.1]])
    f = direction_features(p_b, p_c, np.array([0.2, -0.2]), np.array([False, False]), 0.5)
    np.testing.assert_allclose(f.gamma, [0.5, 0.5])
    np.testing.assert_allclose(f.lam, [0.6, 0.6])
    np.testing.assert_allclose(f.omega, [0.2, 0.2])
    np.testing.assert_allclose(f.upsilon, [3.0, 3.0])
    np.testing.assert_allclose(f.d, [1.53, 1.53])


def test_omega_treats_the_belief_as_a_multiset_and_one_goal_has_no_second() -> None:
    tie = direction_features(
        np.array([[0.4, 0.4, 0.2]]), np.array([[0.4, 0.4, 0.2]]), np.ones(1), np.zeros(1, bool), 0.5
    )
    assert tie.omega[0] == pytest.approx(0.0)  # two goals share the maximum
    assert tie.d[0] == pytest.approx(0.0)  # and nothing changes: Upsilon = 0
    single = direction_features(
        np.ones((1, 1)), np.ones((1, 1)), np.ones(1), np.zeros(1, bool), 0.5
    )
    assert (single.gamma[0], single.omega[0], single.lam[0], single.d[0]) == (1.0, 1.0, 0.0, 0.0)


def test_blocked_directions_score_zero_without_dividing_by_zero() -> None:
    f = direction_features(
        np.array([[0.9, 0.1]]), np.array([[0.2, 0.8]]), np.zeros(1), np.ones(1, bool), 0.5
    )
    assert f.upsilon[0] == 0.0 and f.d[0] == 0.0 and f.gamma[0] == pytest.approx(0.9)


def test_pairwise_spread_and_simplex_rows_match_the_plain_versions() -> None:
    rng = np.random.default_rng(3)
    values = rng.normal(size=(50, 6))
    brute = [sum(abs(v[i] - v[j]) for i in range(6) for j in range(i, 6)) for v in values]
    np.testing.assert_allclose(pairwise_spread(values), brute)
    rows = np.concatenate((rng.normal(size=(40, 5)), rng.dirichlet(np.ones(5), 10)))
    expected = np.array([project_to_simplex(r.copy()) for r in rows])
    np.testing.assert_allclose(simplex_rows(rows), expected, atol=1e-15)
    rows[0] = -1.0 - rows[0] ** 2  # nothing positive: the projection's fallback
    clipped = np.array([clip_renormalise(r.copy()) for r in rows])
    np.testing.assert_allclose(simplex_rows(rows, "clip-renormalise"), clipped, atol=1e-15)


def test_orientation_autonomy_matches_the_potential_field() -> None:
    rng = np.random.default_rng(4)
    goals = unit_quats(rng, 5)
    goals[3] = goals[1]  # coincident goals do not repel each other
    field = PotentialField()
    currents = unit_quats(rng, 9)
    expected = np.stack([field.orientation(q, goals) for q in currents])
    np.testing.assert_allclose(orientation_autonomy(field, currents, goals), expected, atol=1e-14)


# -- the reference: one direction at a time, the classes' own update --------------------------


def reference(
    dis: Disambiguator,
    inference: Any,
    belief: FloatArray,
    x0: FloatArray,
    goals: FloatArray,
    q0: FloatArray | None = None,
    goal_quats: FloatArray | None = None,
) -> dict[str, FloatArray]:
    """Algorithm 3 written out plainly: for each direction a fresh copy of the scheme started
    at p(t_a), stepped with its own ``update``, the robot moved and turned step by step, the
    autonomy from ``PotentialField.orientation`` as the live pipeline scales it, and the
    features by double loops over the goals."""
    n, n_dims, d = len(goals), dis.n_dims, dis.translational
    out: dict[str, FloatArray] = {
        key: np.zeros((2, n_dims)) for key in ("gamma", "lam", "omega", "upsilon", "d")
    }
    for s, sign in enumerate((1.0, -1.0)):
        for k in range(n_dims):
            scheme = inference()
            scheme.reset(n)
            if isinstance(scheme, DynamicField):
                scheme._belief = belief / belief.sum()  # the protocol has no setter
            u = np.zeros(n_dims)
            u[k] = sign
            x, q = x0.copy(), None if q0 is None else q0.copy()
            history, where = [], [x.copy()]
            for _ in range(dis.n_c):
                u_a = None
                if q is not None and goal_quats is not None:
                    u_a = np.zeros((n, n_dims))
                    u_a[:, d:] = np.clip(
                        dis.autonomy.orientation(q, goal_quats) / dis.speeds[d:], -1.0, 1.0
                    )
                observed = u if isinstance(scheme, DynamicField) else u[:d]
                history.append(scheme.update(x, observed, goals, dis.dt, u_a).copy())
                x = x + u[:d] * dis.speeds[:d] * dis.dt
                if q is not None and k >= d:
                    axis = np.eye(3)[k - d]
                    q = quat_mul(quat_from_axis_angle(axis, sign * dis.speeds[k] * dis.dt), q)
                where.append(x.copy())
            p_b, p_c = history[dis.n_b - 1], history[dis.n_c - 1]
            travel = (
                where[dis.n_c][k] - where[dis.n_b][k]
                if k < d
                else sign * dis.speeds[k] * (dis.t_c - dis.t_b)
            )
            ordered = sorted(p_b, reverse=True)
            gamma, omega = ordered[0], ordered[0] - ordered[1]
            lam = sum(abs(p_b[i] - p_b[j]) for i in range(n) for j in range(i, n))
            grad = (p_c - p_b) / travel
            upsilon = sum(abs(grad[i] - grad[j]) for i in range(n) for j in range(i, n))
            values = {
                "gamma": gamma,
                "lam": lam,
                "omega": omega,
                "upsilon": upsilon,
                "d": dis.w * gamma * lam * omega + (1 - dis.w) * upsilon,
            }
            for key, value in values.items():
                out[key][s, k] = value
    return out


def assert_matches(result: Any, expected: dict[str, FloatArray], rtol: float = 1e-9) -> None:
    for s, features in enumerate((result.plus, result.minus)):
        for key in ("gamma", "lam", "omega", "upsilon", "d"):
            np.testing.assert_allclose(
                getattr(features, key), expected[key][s], rtol=rtol, atol=1e-12, err_msg=key
            )


def test_batched_field_equals_the_reference_for_the_6d_arm() -> None:
    rng = np.random.default_rng(5)
    goals = rng.uniform([0.2, -0.4, 0.05], [0.6, 0.4, 0.4], (5, 3))
    goal_quats = unit_quats(rng, 5)
    belief = rng.dirichlet(np.ones(5))
    x0, q0 = np.array([0.35, 0.05, 0.25]), unit_quats(rng, 1)[0]

    def make() -> DynamicField:
        return DynamicField(translational_dims=3, switch_probability=0.1)

    dis = Disambiguator(modes_for("head-array"), make, rotational=3, speeds=ARM_SPEEDS)
    result = dis.evaluate(belief, x0, goals, q0, goal_quats)
    assert_matches(result, reference(dis, make, belief, x0, goals, q0, goal_quats))

    def clipping() -> DynamicField:
        field = make()
        field.simplex = "clip-renormalise"
        field.excitation = 40.0  # strong enough that goals are clipped
        return field

    dis = Disambiguator(modes_for("head-array"), clipping, rotational=3, speeds=ARM_SPEEDS)
    clipped = dis.evaluate(belief, x0, goals, q0, goal_quats)
    assert_matches(clipped, reference(dis, clipping, belief, x0, goals, q0, goal_quats))
    # the agreement term mattered: without it the rotational directions score differently
    plain = Disambiguator(
        modes_for("head-array"), make, rotational=3, speeds=ARM_SPEEDS, agreement=False
    ).evaluate(belief, x0, goals, q0, goal_quats)
    np.testing.assert_allclose(plain.d_k[:3], result.d_k[:3])
    assert not np.allclose(plain.d_k[3:], result.d_k[3:])


@pytest.mark.parametrize(
    "confidence", [lambda: ProximityConfidence(0.3), lambda: DirectednessConfidence()]
)
def test_batched_confidences_equal_the_reference(confidence: Any) -> None:
    rng = np.random.default_rng(6)
    goals = rng.uniform(0.0, 0.6, (4, 3))
    x0 = np.array([0.3, 0.2, 0.25])
    dis = Disambiguator(((0,), (1,), (2,)), confidence(), speeds=[0.2] * 3, dt=0.1)
    result = dis.evaluate(np.full(4, 0.25), x0, goals)
    expected = reference(dis, lambda: ConfidenceBelief(confidence()), np.full(4, 0.25), x0, goals)
    assert_matches(result, expected)


def test_evaluate_many_equals_evaluate_across_chunks() -> None:
    rng = np.random.default_rng(7)
    goals = rng.uniform(0.0, 1.0, (3, 3))
    dis = Disambiguator(((0, 1), (0, 2), (1, 2)), chunk=3)
    positions = rng.uniform(0.0, 1.0, (7, 3))
    beliefs = rng.dirichlet(np.ones(3), 7)
    batch = dis.evaluate_many(beliefs, positions, goals, current_mode=1)
    assert len(batch) == 7
    for i in range(7):
        single = dis.evaluate(beliefs[i], positions[i], goals, current_mode=1)
        np.testing.assert_allclose(batch.d_k[i], single.d_k, rtol=1e-12)
        np.testing.assert_allclose(batch.d_m[i], single.d_m, rtol=1e-12)
        assert batch.result(i).mode == single.mode


# -- the metric's behaviour ------------------------------------------------------------------


@pytest.mark.parametrize("inference", ["field", "c1", "c2"])
def test_fig_5_1_motion_along_the_goals_axis_disambiguates(inference: str) -> None:
    # Goals A and B apart along x, the robot midway between them and in front: moving along y
    # approaches both alike, moving along x tells them apart.
    goals = np.array([[-0.2, 0.3, 0.0], [0.2, 0.3, 0.0]])
    models: dict[str, Inference] = {
        "field": DynamicField(),
        "c1": ProximityConfidence(0.3),
        "c2": DirectednessConfidence(),
    }
    dis = Disambiguator(((0,), (1,), (2,)), models[inference], speeds=[0.2] * 3)
    result = dis.evaluate([0.5, 0.5], [0.0, 0.1, 0.0], goals)
    assert result.d_k[0] > result.d_k[1]
    assert result.d_k[1] == pytest.approx(0.0, abs=1e-12)
    assert result.dimension == 0 and result.mode == 0


def test_mirrored_goals_give_mirrored_d() -> None:
    rng = np.random.default_rng(8)
    goals = rng.uniform(-0.5, 0.5, (4, 3))
    x0 = rng.uniform(-0.2, 0.2, 3)
    belief = rng.dirichlet(np.ones(4))
    dis = Disambiguator(((0,), (1,), (2,)))
    result = dis.evaluate(belief, x0, goals)
    flip = np.array([-1.0, 1.0, 1.0])  # x -> -x swaps +e_x and -e_x
    mirrored = dis.evaluate(belief, x0 * flip, goals * flip)
    np.testing.assert_allclose(mirrored.d_plus[0], result.d_minus[0], rtol=1e-10)
    np.testing.assert_allclose(mirrored.d_minus[0], result.d_plus[0], rtol=1e-10)
    np.testing.assert_allclose(mirrored.d_k, result.d_k, rtol=1e-10)
    swap = [1, 0, 2]  # exchanging x and y exchanges D_x and D_y
    swapped = dis.evaluate(belief, x0[swap], goals[:, swap])
    np.testing.assert_allclose(swapped.d_k, result.d_k[swap], rtol=1e-10)


def test_d_m_sums_d_k_over_overlapping_modes() -> None:
    rng = np.random.default_rng(9)
    goals = rng.uniform([0.2, -0.4, 0.05], [0.6, 0.4, 0.4], (3, 3))
    dis = Disambiguator(modes_for("joystick-2axis"), rotational=3, speeds=ARM_SPEEDS)
    assert dis.modes == ((0, 1), (0, 2), (5, 4), (3,))
    r = dis.evaluate(np.full(3, 1 / 3), [0.4, 0.0, 0.2], goals, SIDE, unit_quats(rng, 3))
    np.testing.assert_allclose(r.d_k, r.d_plus + r.d_minus)
    expected = [r.d_k[0] + r.d_k[1], r.d_k[0] + r.d_k[2], r.d_k[5] + r.d_k[4], r.d_k[3]]
    np.testing.assert_allclose(r.d_m, expected)
    assert r.mode == int(np.argmax(expected)) and r.dimension == int(np.argmax(r.d_k))


def test_ties_and_all_equal() -> None:
    values = np.array([[1.0, 3.0, 3.0], [2.0, 2.0, 2.0], [0.0, 5.0, 1.0]])
    choice, status = choose(values, 1e-9)
    assert choice.tolist() == [1, -1, 1] and status.tolist() == [TIED, ALL_EQUAL, UNIQUE]
    choice, status = choose(values, 1e-9, current=2)
    assert choice.tolist() == [2, 2, 1]
    choice, _ = choose(values, 1e-9, current=0)
    assert choice.tolist() == [1, 0, 1]  # the current mode only wins among the maxima


def test_c1_far_from_every_goal_is_null_and_keeps_the_current_mode() -> None:
    goals = np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]])
    dis = Disambiguator(((0,), (1,), (2,)), ProximityConfidence(0.3), speeds=[0.2] * 3)
    far = [2.0, 2.0, 2.0]
    result = dis.evaluate([0.5, 0.5], far, goals)
    assert np.all(result.d_k == 0.0)
    assert result.dimension is None and result.mode is None
    assert "all D_m equal" in result.reason
    kept = dis.evaluate([0.5, 0.5], far, goals, current_mode=2)
    assert kept.mode == 2 and "kept the current mode" in kept.reason


def test_the_workspace_blocks_directions_that_would_leave_it() -> None:
    goals = np.array([[0.2, 0.5, 0.3], [0.8, 0.5, 0.3]])
    box = ([0.0, 0.0, 0.0], [1.0, 1.0, 1.0])
    dis = Disambiguator(((0,), (1,), (2,)), speeds=[0.2] * 3, workspace=box)
    at_wall = dis.evaluate([0.5, 0.5], [1.0, 0.5, 0.5], goals)
    assert at_wall.plus is not None and at_wall.minus is not None
    assert at_wall.plus.blocked[0] and at_wall.plus.d[0] == 0.0
    assert not at_wall.minus.blocked[0] and at_wall.minus.d[0] > 0.0
    assert np.all(np.isfinite(at_wall.d_k))
    # a start outside the box is clipped onto it first
    outside = dis.evaluate([0.5, 0.5], [1.5, 0.5, 0.5], goals)
    np.testing.assert_allclose(outside.d_k, at_wall.d_k)


def test_to_json_logs_the_metric_the_mode_and_d_m() -> None:
    dis = Disambiguator(((0,), (1,), (2,)))
    result = dis.evaluate([0.5, 0.5], [0.0, 0.1, 0.0], [[-0.2, 0.3, 0.0], [0.2, 0.3, 0.0]])
    logged = json.loads(json.dumps(result.to_json()))
    assert logged["metric"] == "disambiguation-heuristic" and logged["mode"] == result.mode
    assert logged["d_m"] == pytest.approx(result.d_m.tolist(), rel=1e-5)
    assert set(logged["features"]["plus"]) >= {"gamma", "lambda", "omega", "upsilon", "d"}
    params = json.loads(json.dumps(dis.to_json()))
    assert params["inference"]["kind"] == "dynamic-field" and params["w"] == 0.5


def test_inference_dispatch() -> None:
    assert isinstance(batched_inference(None), BatchedField)
    assert isinstance(batched_inference(DynamicField), BatchedField)  # a factory
    c1 = batched_inference(ConfidenceBelief(ProximityConfidence(0.2)))
    assert isinstance(c1, BatchedConfidence) and (c1.kind, c1.radius) == ("c1", 0.2)
    custom = BatchedConfidence("c2")
    assert batched_inference(custom) is custom
    with pytest.raises(TypeError):
        batched_inference(MemoryBased())  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        batched_inference(DynamicField(translational_dims=2), translational=3)


def test_invalid_parameters_are_refused() -> None:
    with pytest.raises(ValueError):
        Disambiguator(((0,), (3,)))  # no dimension 3 in K
    with pytest.raises(ValueError):
        Disambiguator(((0,),), dt=0.05, t_b=0.52)  # not a multiple of dt
    with pytest.raises(ValueError):
        Disambiguator(((0,),), t_b=1.0, t_c=0.5)
    dis = Disambiguator(((0,), (1,), (2,)))
    with pytest.raises(ValueError):
        dis.evaluate([0.5, -0.5], [0.0, 0.0, 0.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def test_a_live_arm_view() -> None:
    entry = REGISTRY["robot-arm-6dof"]
    assert entry.world is not None
    goals = [
        {"position": [0.45, 0.20, 0.10], "orientation": SIDE},
        {"position": [0.40, -0.20, 0.10]},
    ]
    spec = entry.spec.model_validate(
        {"stimulusType": "robot-arm-6dof", "goals": goals, "interface": "head-array"}
    )
    world = entry.world(spec)
    world.reset(seed=0)
    view = world.task_view()  # type: ignore[attr-defined]
    dis = Disambiguator.for_task(view)
    assert dis.modes == view.modes and dis.speeds.tolist() == view.speed_limits.tolist()
    result = dis.evaluate_view(view, [0.5, 0.5])
    assert result.mode is not None and len(result.d_m) == 6
    # the goals differ in y (and orientation), not in x: y or a rotation beats x
    assert max(result.d_k[1], *result.d_k[3:]) > result.d_k[0]


# -- Sec. 5.3.2 and 5.3.3, at small sample counts --------------------------------------------


def load_reproduction() -> ModuleType:
    return load_benchmark("reproduce_ch5_disambiguation")


def test_the_reproduction_shows_sec_5_3_2s_claims() -> None:
    reproduction = load_reproduction()
    best = reproduction.table_5_1(samples=300, seed=3)
    c1, c2 = best["C1"], best["C2"]
    assert sum(c1.counts) == sum(c2.counts) == 300
    # C2 favours one dimension heavily (x, along which the goals spread most) and is never NULL
    assert c2.counts[0] > 0.6 * 300 and c2.counts[3] == 0
    # C1 spreads its choices over the dimensions and has null spaces far from every goal
    assert max(c1.counts[:3]) < 0.5 * 300
    assert c1.zero.any()
    goals = reproduction.GOALS[4]
    nearest = np.linalg.norm(c1.samples[c1.zero][:, None] - goals[None], axis=-1).min(axis=1)
    assert np.all(nearest > reproduction.RADIUS)


def test_the_reproduction_of_table_5_2_beats_chance() -> None:
    reproduction = load_reproduction()
    modes = reproduction.MODE_SETS["pairs"]
    for n in (3, 5):
        result = reproduction.table_5_2(n, 32, 10, 1, modes)
        assert result.trials > 0 and 100.0 / len(modes) < result.percent <= 100.0
