"""The interface-dependent MDP of Sec. 6.4.1: transitions, value iteration, eq. 6.1, Fig. 6.3."""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest

from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV
from stimuli.shared_control.autonomy.mdp import GridMDP, IntArray, MDPParameters, goal_cells
from stimuli.worlds.point_robot import PointRobotModes

#: Fig. 6.5's 15 x 30 grid as 30 columns (x) by 15 rows (y); goals A, B, C.
FIG65_SHAPE = (30, 15)
FIG65_GOALS = np.array([(8, 11), (15, 3), (22, 7)])


@pytest.fixture(scope="module")
def fig65() -> GridMDP:
    return GridMDP(FIG65_SHAPE, (0, 1), axis_names=("x", "y"), mode_names=("H", "V"))


@pytest.fixture(scope="module")
def robot() -> GridMDP:
    return GridMDP((10, 10, 8), (0, 1, 2), periodic=(False, False, True))


def minimal_switches(mdp: GridMDP, state: int, goal: np.ndarray) -> int:
    """Brute force: the fewest switches over every order of visiting the axes that must move."""
    q, mode = mdp.locations[state], int(mdp.modes[state])
    needed = [k for k in range(mdp.ndim) if q[k] != goal[k]]
    best = math.inf
    for order in itertools.permutations(needed):
        m, total = mode, 0
        for axis in order:
            target = mdp.mode_axes.index(axis)
            total += int(mdp.mode_distance[m, target])
            m = target
        best = min(best, total)
    return 0 if not needed else int(best)


def wrapped(delta: IntArray, mdp: GridMDP) -> IntArray:
    size = np.array(mdp.shape)
    d = np.abs(delta)
    distances: IntArray = np.where(np.array(mdp.periodic), np.minimum(d, size - d), d)
    return distances


# -- the state space and T ------------------------------------------------------------------


def test_states_and_actions(fig65: GridMDP) -> None:
    assert fig65.n_states == 30 * 15 * 2
    assert fig65.actions == (MOVE_POS, MOVE_NEG, MODE_NEXT, MODE_PREV)
    s = fig65.index((4, 7, 1))
    assert fig65.state(s) == (4, 7, 1)
    assert tuple(fig65.locations[s]) == (4, 7) and fig65.modes[s] == 1
    assert fig65.next_state.dtype == np.int64 and fig65.next_state.shape == (900, 4)


def test_transitions_move_along_the_active_axis_and_stop_at_walls(fig65: GridMDP) -> None:
    a = {name: i for i, name in enumerate(fig65.actions)}
    s = fig65.index((4, 7, 0))
    assert fig65.state(int(fig65.next_state[s, a[MOVE_POS]])) == (5, 7, 0)
    assert fig65.state(int(fig65.next_state[s, a[MOVE_NEG]])) == (3, 7, 0)
    # With two modes both cyclic switches reach the other mode (Fig. 6.2).
    assert fig65.state(int(fig65.next_state[s, a[MODE_NEXT]])) == (4, 7, 1)
    assert fig65.state(int(fig65.next_state[s, a[MODE_PREV]])) == (4, 7, 1)
    v = fig65.index((4, 7, 1))
    assert fig65.state(int(fig65.next_state[v, a[MOVE_POS]])) == (4, 8, 1)
    edge = fig65.index((29, 14, 0))
    assert fig65.next_state[edge, a[MOVE_POS]] == edge
    top = fig65.index((29, 14, 1))
    assert fig65.next_state[top, a[MOVE_POS]] == top


def test_periodic_heading_and_three_cyclic_modes(robot: GridMDP) -> None:
    a = {name: i for i, name in enumerate(robot.actions)}
    s = robot.index((3, 4, 7, 2))
    assert robot.state(int(robot.next_state[s, a[MOVE_POS]])) == (3, 4, 0, 2)
    assert robot.state(int(robot.next_state[s, a[MODE_NEXT]])) == (3, 4, 7, 0)
    assert robot.state(int(robot.next_state[s, a[MODE_PREV]])) == (3, 4, 7, 1)


def test_direct_switching_offers_no_switch_to_the_active_mode() -> None:
    mdp = GridMDP((4, 4), paradigm="direct")
    assert mdp.actions == (MOVE_POS, MOVE_NEG, "mode:0", "mode:1")
    s = mdp.index((1, 1, 0))
    assert mdp.available[s].tolist() == [True, True, False, True]
    policies = mdp.solve([(3, 3)])
    assert policies.policy[0, s, 2] == 0.0
    np.testing.assert_allclose(policies.policy.sum(axis=2), 1.0)


def test_parameters_validate_and_round_trip() -> None:
    with pytest.raises(ValueError):
        MDPParameters(discount=1.0)
    with pytest.raises(ValueError):
        MDPParameters(epsilon=1.5)
    with pytest.raises(ValueError):
        MDPParameters(step_cost=-1.0)
    p = MDPParameters(discount=0.9, epsilon=0.2)
    assert MDPParameters.from_json(json.loads(json.dumps(p.to_json()))) == p
    with pytest.raises(ValueError):
        GridMDP((3, 3)).solve([(5, 0)])


# -- value iteration ------------------------------------------------------------------------


def test_value_iteration_converges_to_the_bellman_fixed_point(robot: GridMDP) -> None:
    goals = np.array([(1, 2, 3), (8, 8, 0), (5, 1, 7)])
    policies = robot.solve(goals)
    assert policies.converged and policies.iterations < 100 and policies.residual <= 1e-9
    is_goal = robot.goal_mask(goals)
    assert np.all(policies.values[is_goal] == 0.0)
    gamma = robot.parameters.discount
    backup = robot.rewards(goals) + gamma * policies.values[:, robot.next_state]
    backup = np.where(robot.available[None], backup, -np.inf).max(axis=2)
    np.testing.assert_allclose(policies.values[~is_goal], backup[~is_goal], atol=1e-9)
    assert json.loads(json.dumps(policies.to_json()))["converged"] is True


def test_the_iteration_cap_is_reported(fig65: GridMDP) -> None:
    capped = GridMDP(FIG65_SHAPE, parameters=MDPParameters(max_iterations=3))
    policies = capped.solve(FIG65_GOALS)
    assert policies.iterations == 3 and not policies.converged


def test_policies_are_eq_6_1(fig65: GridMDP) -> None:
    policies = fig65.solve(FIG65_GOALS)
    eps = fig65.parameters.epsilon
    np.testing.assert_allclose(policies.optimal.sum(axis=2), 1.0)
    np.testing.assert_allclose(policies.policy, (1 - eps) * policies.optimal + eps / 4)
    # Aligned with goal B's x in Horizontal mode: both switches are optimal, half each.
    s = fig65.index((15, 10, 0))
    np.testing.assert_allclose(policies.optimal[1, s], [0.0, 0.0, 0.5, 0.5])
    # In a goal state every action ties at value 0.
    np.testing.assert_allclose(policies.optimal[1, fig65.index((15, 3, 1))], 0.25)
    assert np.all(policies.policy >= 0.0)


def test_fig_6_3_straight_lines_with_fewest_switches_on_the_grid_world(fig65: GridMDP) -> None:
    policies = fig65.solve(FIG65_GOALS)
    for g, goal in enumerate(FIG65_GOALS):
        for start in range(fig65.n_states):
            path = fig65.rollout(policies, g, start)
            end = path[-1][0]
            assert tuple(fig65.locations[end]) == tuple(goal)
            actions = [a for _, a in path[:-1]]
            moves = [a for a in actions if a in (MOVE_POS, MOVE_NEG)]
            switches = len(actions) - len(moves)
            assert len(moves) == int(np.abs(fig65.locations[start] - goal).sum())
            assert switches == minimal_switches(fig65, start, goal)
            # One straight segment per axis: the moving axis changes at most once per switch
            # and never comes back, and the direction along an axis never reverses.
            axes = [
                fig65.mode_axes[fig65.modes[s]] for s, a in path[:-1] if a in (MOVE_POS, MOVE_NEG)
            ]
            segments = [k for k, _ in itertools.groupby(axes)]
            assert len(segments) == len(set(segments))
            for axis in set(axes):
                directions = {a for (s, a) in path[:-1] if a in (MOVE_POS, MOVE_NEG)
                              and fig65.mode_axes[fig65.modes[s]] == axis}  # fmt: skip
                assert len(directions) == 1


def test_fig_6_3_on_the_point_robot_grid(robot: GridMDP) -> None:
    goals = np.array([(1, 8, 2), (7, 3, 6), (4, 4, 0)])
    policies = robot.solve(goals)
    rng = np.random.default_rng(5)
    for start in rng.choice(robot.n_states, 300, replace=False):
        for g, goal in enumerate(goals):
            path = robot.rollout(policies, g, int(start))
            assert tuple(robot.locations[path[-1][0]]) == tuple(goal)
            actions = [a for _, a in path[:-1]]
            moves = sum(a in (MOVE_POS, MOVE_NEG) for a in actions)
            assert moves == int(wrapped(robot.locations[start] - goal, robot).sum())
            assert len(actions) - moves == minimal_switches(robot, int(start), goal)


def test_from_point_robot_matches_the_world_discretisation() -> None:
    world = PointRobotModes.from_spec(
        {
            "stimulusType": "point-robot-modes",
            "start": {"x": 0.12, "y": 0.93, "theta": 1.6},
            "goals": [{"x": 0.8, "y": 0.5, "theta": 0.0}, {"x": 0.5, "y": 0.9, "theta": 3.1}],
            "initialMode": 1,
        }
    )
    mdp = GridMDP.from_point_robot(world)
    assert mdp.state_shape == tuple(world.discretisation["shape"]) == (10, 10, 8, 3)
    assert mdp.periodic == (False, False, True) and mdp.mode_axes == (0, 1, 2)
    assert mdp.state(mdp.index(world.discrete_state())) == (1, 9, 2, 1)
    np.testing.assert_array_equal(goal_cells(world), [[8, 5, 0], [5, 9, 4]])
    assert mdp.solve(goal_cells(world)).converged
    assert json.loads(json.dumps(mdp.to_json()))["shape"] == [10, 10, 8]


def test_neighbourhood_is_3x3_at_the_current_heading_in_every_mode(robot: GridMDP) -> None:
    s = robot.index((4, 4, 3, 1))
    cells = {robot.state(int(i)) for i in robot.neighbourhood(s)}
    expected = {(x, y, 3, m) for x in (3, 4, 5) for y in (3, 4, 5) for m in range(3)}
    assert cells == expected
    corner = {robot.state(int(i)) for i in robot.neighbourhood(robot.index((0, 9, 7, 0)), 1)}
    assert corner == {(x, y, t, m) for x in (0, 1) for y in (8, 9) for t in (6, 7, 0)
                      for m in range(3)}  # fmt: skip
    own = robot.neighbourhood(s, (1, 1), all_modes=False)
    assert {robot.state(int(i))[3] for i in own} == {1} and own.size == 9
    with pytest.raises(ValueError):
        robot.neighbourhood(s, (1, 1, 1, 1))


def test_idle_at_goals_leaves_only_the_epsilon_part_in_a_goals_own_states(robot: GridMDP) -> None:
    goals = np.array([(2, 3, 0), (7, 7, 4)])
    policies = robot.solve(goals)
    idle = robot.idle_at_goals(policies)
    is_goal = robot.goal_mask(goals)
    eps = robot.parameters.epsilon
    uniform = robot.available / robot.available.sum(axis=1, keepdims=True)
    assert np.allclose(idle[is_goal], eps * uniform[np.nonzero(is_goal)[1]])
    assert np.allclose(idle[is_goal].sum(axis=-1), eps)
    # Everywhere else (other goals' states included) eq. 6.1 as it was.
    assert np.array_equal(idle[~is_goal], policies.policy[~is_goal])
    # policy itself is unchanged: uniform in a goal state (every action ties).
    assert np.allclose(policies.policy[is_goal], uniform[np.nonzero(is_goal)[1]])
