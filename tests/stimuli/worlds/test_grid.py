"""Grid worlds: RemoteHRI's rules (blocked moves, obstacle motion, A* agent, win rules, modes,
SE(2) headings), determinism, snapshot/restore, and every grid trial of RemoteHRI's files."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from itertools import pairwise
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from stimuli.registry import REGISTRY
from stimuli.specs.active import GridWorldSpec
from stimuli.worlds.base import JSON, Command, StepResult
from stimuli.worlds.grid import (
    DEFAULT_TICK_MS,
    GRID_WORLDS,
    MAX_TICKS_PER_STEP,
    GridPose,
    GridWorld,
    GridWorldModes,
    GridWorldSE2Modes,
    Obstacle,
    angle_distance,
    normalize_angle,
    partition_modes,
)
from stimuli.worlds.planning import grid_astar
from tests.support import SHARED_EXPERIMENTS

TICK = 0.6  # seconds: tickTime 600 ms, as in RemoteHRI's files


def world(**trial: Any) -> GridWorld:
    """The world of a RemoteHRI trial, through the registry's spec model."""
    trial.setdefault("stimulusType", "grid-world")
    spec = REGISTRY[trial["stimulusType"]].spec.model_validate(trial)
    assert isinstance(spec, GridWorldSpec)
    return GRID_WORLDS[trial["stimulusType"]].from_spec(spec)


def act(w: GridWorld, *actions: str, dt: float = 0.0) -> StepResult:
    return w.step(Command(actions=actions), dt)


def kinds(result: StepResult, kind: str) -> list[JSON]:
    return [e for e in result.events if e["kind"] == kind]


def cell(pose: GridPose | None) -> tuple[int, int]:
    assert pose is not None
    return pose.cell


def obstacles(*cells: tuple[int, int], dx: int = 0, dy: int = 0) -> list[JSON]:
    return [{"locationX": x, "locationY": y, "deltaX": dx, "deltaY": dy} for x, y in cells]


# -- RemoteHRI's human moves ----------------------------------------------------------------


def test_moves_follow_remotehri_axes() -> None:
    """(0, 0) is the top left; up is y - 1; one cell per action, nothing on held velocity."""
    w = world(width=5, height=5, goalLocationX=4, goalLocationY=4, humanAgent={"x": 2, "y": 2})
    for action, expected in [("up", (2, 1)), ("left", (1, 1)), ("down", (1, 2)), ("right", (2, 2))]:
        before = cell(w.human)
        result = act(w, action)
        assert cell(w.human) == expected
        assert result.events == [
            {"kind": "move", "who": "human", "from": list(before), "to": list(expected)}
        ]
    w.step(Command(velocity=(1.0, 1.0)), 1.0)  # a held joystick moves nothing
    assert cell(w.human) == (2, 2)
    assert w.summary()["path_length_cells"] == 4
    assert w.snapshot()["moves"] == 4


def test_blocked_moves_are_reported_with_their_reason() -> None:
    """Wall, obstacle and the other agent block a move, which is logged and changes nothing."""
    w = world(
        width=3,
        height=3,
        goalLocationX=2,
        goalLocationY=2,
        obstacles=obstacles((1, 0)),
        humanAgent={"x": 0, "y": 0},
        autonomousAgent={"x": 0, "y": 1},
    )
    expected = [("up", "wall", [0, -1]), ("left", "wall", [-1, 0])]
    expected += [("right", "obstacle", [1, 0]), ("down", "agent", [0, 1])]
    for action, reason, target in expected:
        result = act(w, action)
        assert cell(w.human) == (0, 0)
        assert kinds(result, "blocked") == [
            {
                "kind": "blocked",
                "who": "human",
                "action": action,
                "reason": reason,
                "cell": [0, 0],
                "target": target,
            }
        ]
    summary = w.summary()
    assert summary["blocked"] == {"wall": 2, "obstacle": 1, "agent": 1}
    assert summary["collisions"] == 4
    assert summary["path_length_cells"] == 0


def test_human_may_join_the_autonomous_agent_on_the_goal() -> None:
    """RemoteHRI: the other agent blocks, unless it stands on the goal (both may share it)."""
    w = world(
        width=3,
        height=1,
        goalLocationX=1,
        goalLocationY=0,
        humanAgent={"x": 0, "y": 0},
        autonomousAgent={"x": 1, "y": 0},
    )
    result = act(w, "right")
    assert cell(w.human) == (1, 0) == cell(w.agent)
    assert result.done and result.success
    assert kinds(result, "goal")[0]["who"] == ["human", "autonomous"]


def test_unknown_actions_are_ignored_and_reported() -> None:
    w = world(width=2, height=2, goalLocationX=1, goalLocationY=1, humanAgent={"x": 0, "y": 0})
    result = act(w, "jump", "rotate_cw", "mode_next")
    assert [e["reason"] for e in kinds(result, "ignored")] == ["unknown_action"] * 3
    assert w.snapshot()["moves"] == 0


def test_human_goal_ends_the_trial_and_later_steps_change_nothing() -> None:
    w = world(width=3, height=1, goalLocationX=2, goalLocationY=0, humanAgent={"x": 0, "y": 0})
    assert not act(w, "right", dt=0.1).done
    result = act(w, "right", "left", dt=0.1)  # the move after the goal is not applied
    assert result.done and result.success
    assert kinds(result, "goal") == [{"kind": "goal", "who": ["human"], "time": pytest.approx(0.2)}]
    before = w.snapshot()
    after = act(w, "left", dt=5.0)
    assert after.done and after.success and after.events == []
    assert w.snapshot() == before
    summary = w.summary()
    assert summary["success"] and summary["time_s"] == pytest.approx(0.2)
    assert summary["path_length_cells"] == 2 and summary["path_length"] == 2.0


def test_a_trial_that_starts_on_the_goal_ends_on_its_first_step() -> None:
    w = world(
        width=2, height=1, goalLocationX=0, goalLocationY=0, robotLocationX=0, robotLocationY=0
    )
    result = act(w, "right", dt=0.05)
    assert result.done and result.success
    assert cell(w.human) == (0, 0)
    assert w.summary()["time_s"] == pytest.approx(0.05)


def test_path_length_in_metres_uses_the_cell_size() -> None:
    w = GridWorld(4, 1, (3, 0), human=GridPose(0, 0), cell_size_m=0.5)
    act(w, "right", "right")
    summary = w.summary()
    assert summary["path_length_cells"] == 2
    assert summary["path_length"] == pytest.approx(1.0)
    assert summary["cell_size_m"] == 0.5
    assert w.scene()["cell_size_m"] == 0.5


# -- obstacles on their own clock ----------------------------------------------------------


def test_obstacles_move_every_tick_time_from_accumulated_dt() -> None:
    w = world(
        width=5,
        height=5,
        goalLocationX=4,
        goalLocationY=4,
        obstacles=obstacles((2, 2), dx=1),
        humanAgent={"x": 0, "y": 0},
        tickTime=600,
    )
    for _ in range(5):
        w.step(Command(), 0.1)
    assert w.snapshot()["moving_obstacles"] == [[2, 2]]
    w.step(Command(), 0.1)  # 6 x 0.1 s = one 600 ms tick (despite float rounding)
    assert w.snapshot()["moving_obstacles"] == [[3, 2]]
    assert w.snapshot()["ticks"] == 1
    w.step(Command(), 1.2)  # two ticks in one step
    assert w.snapshot()["moving_obstacles"] == [[0, 2]]  # wrapped at the right edge


@pytest.mark.parametrize(
    ("start", "delta", "after_one", "after_two"),
    [
        ((0, 0), (-1, 0), (4, 0), (3, 0)),  # RemoteHRI's wrap at the left edge
        ((4, 4), (1, 1), (0, 0), (1, 1)),  # both axes wrap
        ((1, 1), (7, 0), (3, 1), (0, 1)),  # larger than the grid: modulo
        ((1, 1), (-12, 3), (4, 4), (2, 2)),  # large negative
        ((1, 1), (5, -5), (1, 1), (1, 1)),  # a multiple of the size: static
        ((1, 1), (0, 0), (1, 1), (1, 1)),
    ],
)
def test_any_obstacle_delta_wraps_around_the_grid(
    start: tuple[int, int],
    delta: tuple[int, int],
    after_one: tuple[int, int],
    after_two: tuple[int, int],
) -> None:
    trial_obstacles = obstacles(start, dx=delta[0], dy=delta[1])
    w = world(
        width=5,
        height=5,
        goalLocationX=2,
        goalLocationY=4,
        obstacles=trial_obstacles,
        humanAgent={"x": 2, "y": 3},
        tickTime=600,
    )
    w.step(Command(), TICK)
    assert w.obstacle_cells() == [after_one]
    w.step(Command(), TICK)
    assert w.obstacle_cells() == [after_two]
    static = after_one == start
    assert w.scene()["obstacles"] == ([list(start)] if static else [])
    assert len(w.scene()["moving_obstacles"]) == (0 if static else 1)


def test_obstacles_wrap_in_list_order_and_stop_short_of_robots() -> None:
    """Each obstacle moves in the trial's order; one whose next cell holds a robot stays."""
    w = world(
        width=4,
        height=3,
        goalLocationX=3,
        goalLocationY=2,
        obstacles=[
            {"locationX": 3, "locationY": 0, "deltaX": 1},  # wraps to (0, 0)
            {"locationX": 3, "locationY": 1, "deltaX": 1},  # would land on the human at (0, 1)
            {"locationX": 0, "locationY": 0, "deltaX": 1},  # moves on to (1, 0): they overlap
            {"locationX": 2, "locationY": 2, "deltaX": 1},  # may enter the goal cell
        ],
        humanAgent={"x": 0, "y": 1},
        tickTime=600,
    )
    result = w.step(Command(), TICK)
    assert w.obstacle_cells() == [(0, 0), (3, 1), (1, 0), (3, 2)]
    assert kinds(result, "blocked") == [
        {
            "kind": "blocked",
            "who": "obstacle",
            "index": 1,
            "reason": "human",
            "cell": [3, 1],
            "target": [0, 1],
        }
    ]
    result = w.step(Command(), TICK)
    assert w.obstacle_cells() == [(1, 0), (3, 1), (2, 0), (0, 2)]
    assert act(w, "right").events[0]["kind"] == "move"
    assert cell(w.human) == (1, 1)


def test_obstacles_check_the_agent_after_it_moved() -> None:
    """The agent moves first; an obstacle may not land on its new cell (RemoteHRI's stale check
    let it), and may enter the cell the agent left."""
    w = world(
        width=5,
        height=3,
        goalLocationX=4,
        goalLocationY=1,
        obstacles=[
            {
                "locationX": 1,
                "locationY": 0,
                "deltaY": 1,
            },  # heads for (1, 1): the agent's next cell
            {"locationX": 0, "locationY": 0, "deltaY": 1},  # heads for (0, 1): the cell it left
        ],
        autonomousAgent={"x": 0, "y": 1},
        tickTime=600,
    )
    act(w, "go")  # any key starts the autonomous agent
    w.step(Command(), TICK)
    assert cell(w.agent) == (1, 1)
    assert w.obstacle_cells() == [(1, 0), (0, 1)]


def test_human_is_blocked_by_a_moving_obstacle_where_it_is_now() -> None:
    w = world(
        width=3,
        height=1,
        goalLocationX=2,
        goalLocationY=0,
        obstacles=obstacles((2, 0), dx=1),
        humanAgent={"x": 0, "y": 0},
        tickTime=600,
    )
    w.step(Command(), TICK)  # its next cell (0, 0) holds the human: it stays
    assert w.obstacle_cells() == [(2, 0)]
    assert act(w, "right").events[0]["kind"] == "move"
    assert act(w, "right").events[0]["reason"] == "obstacle"
    w.step(Command(), TICK)  # wraps to (0, 0), leaving the goal free
    assert w.obstacle_cells() == [(0, 0)]
    assert act(w, "right").done


def test_missing_tick_time_uses_remotehri_default() -> None:
    w = world(
        width=5,
        height=1,
        goalLocationX=4,
        goalLocationY=0,
        obstacles=obstacles((1, 0), dx=1),
        humanAgent={"x": 0, "y": 0},
    )
    assert w.tick_s == DEFAULT_TICK_MS / 1000 == 0.6
    w.step(Command(), 0.59)
    assert w.obstacle_cells() == [(1, 0)]
    w.step(Command(), 0.01)
    assert w.obstacle_cells() == [(2, 0)]


def test_a_long_stall_replays_at_most_max_ticks() -> None:
    w = world(
        width=7,
        height=1,
        goalLocationX=6,
        goalLocationY=0,
        obstacles=obstacles((1, 0), dx=1),
        humanAgent={"x": 0, "y": 0},
        tickTime=100,
    )
    w.step(Command(), 3600.0)
    assert w.snapshot()["ticks"] == MAX_TICKS_PER_STEP
    assert w.snapshot()["clock"] < w.tick_s


def test_bad_dt_is_refused() -> None:
    w = world(width=2, height=1, goalLocationX=1, goalLocationY=0, humanAgent={"x": 0, "y": 0})
    for dt in (-0.1, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="dt"):
            w.step(Command(), dt)


# -- the autonomous agent --------------------------------------------------------------------


def test_agent_only_trial_completes_by_astar() -> None:
    """Experiment.json's maze with only an autonomous agent: it waits for a key, then takes one
    A* step per tick and wins alone."""
    trial = {
        "width": 5,
        "height": 5,
        "goalLocationX": 4,
        "goalLocationY": 4,
        "obstacles": obstacles((1, 0), (1, 1), (1, 2), (3, 4), (3, 3), (4, 1)),
        "autonomousAgent": {"x": 0, "y": 0},
        "tickTime": 600,
    }
    w = world(**trial)
    shortest = grid_astar(5, 5, (0, 0), (4, 4), {(1, 0), (1, 1), (1, 2), (3, 4), (3, 3), (4, 1)})
    assert shortest is not None and len(shortest) - 1 == 10
    w.step(Command(), 10 * TICK)
    assert cell(w.agent) == (0, 0)  # not started
    act(w, "up")  # any key starts it (there is no human to move)
    visited = [cell(w.agent)]
    result = StepResult()
    for _ in range(40):
        result = w.step(Command(), TICK)
        visited.append(cell(w.agent))
        if result.done:
            break
    assert result.done and result.success
    assert kinds(result, "goal")[0]["who"] == ["autonomous"]
    assert visited == shortest
    summary = w.summary()
    assert summary["agent_path_length_cells"] == 10
    assert summary["time_s"] == pytest.approx(10 * TICK + 10 * TICK)


def test_pause_toggles_the_agent() -> None:
    w = world(width=4, height=1, goalLocationX=3, goalLocationY=0, autonomousAgent={"x": 0, "y": 0})
    act(w, "start")
    w.step(Command(), TICK)
    assert cell(w.agent) == (1, 0)
    assert kinds(act(w, "pause"), "pause") == [{"kind": "pause", "paused": True}]
    w.step(Command(), 5 * TICK)
    assert cell(w.agent) == (1, 0)
    act(w, "pause")
    w.step(Command(), TICK)
    assert cell(w.agent) == (2, 0)


def test_both_agents_must_reach_the_goal() -> None:
    """RemoteHRI's rule with both agents: the trial is won when both stand on the goal."""
    w = world(
        width=5,
        height=5,
        goalLocationX=4,
        goalLocationY=4,
        obstacles=obstacles((1, 0), (1, 1), (1, 2), (3, 4), (3, 3), (4, 1)),
        humanAgent={"x": 4, "y": 0},
        autonomousAgent={"x": 0, "y": 0},
        tickTime=600,
    )
    for action in ["left", "down", "down", "right", "down", "down"]:
        result = act(w, action)
    assert cell(w.human) == (4, 4)
    assert not result.done and kinds(result, "goal") == []
    assert w.summary()["human_at_goal"] and not w.summary()["success"]
    for _ in range(9):
        assert not w.step(Command(), TICK).done
    result = w.step(Command(), TICK)  # the agent's 10th step joins the human on the goal
    assert result.done and result.success
    assert kinds(result, "goal")[0]["who"] == ["human", "autonomous"]
    assert cell(w.agent) == (4, 4)


def test_agent_on_goal_waits_for_the_human() -> None:
    w = world(
        width=4,
        height=2,
        goalLocationX=3,
        goalLocationY=0,
        humanAgent={"x": 0, "y": 1},
        autonomousAgent={"x": 2, "y": 0},
    )
    act(w, "right")
    result = w.step(Command(), TICK)
    assert cell(w.agent) == (3, 0) and not result.done
    assert w.summary()["agent_at_goal"]
    act(w, "right")
    assert act(w, "right").done is False  # (3, 1)
    result = act(w, "up")
    assert result.done and result.success


def test_agent_plans_around_the_human_and_waits_when_walled_off() -> None:
    """The human's cell is avoided; where it closes the only corridor, the agent walks up to
    the human and waits beside them (reason ``human``) until the way is free."""
    w = world(
        width=5,
        height=1,
        goalLocationX=4,
        goalLocationY=0,
        humanAgent={"x": 2, "y": 0},
        autonomousAgent={"x": 0, "y": 0},
    )
    act(w, "pause")
    act(w, "pause")  # started (by no key yet) and unpaused
    assert not w.snapshot()["started"]
    act(w, "noop")
    w.step(Command(), TICK)
    assert cell(w.agent) == (1, 0)
    result = w.step(Command(), TICK)
    assert cell(w.agent) == (1, 0)
    assert kinds(result, "blocked") == [
        {
            "kind": "blocked",
            "who": "autonomous",
            "reason": "human",
            "cell": [1, 0],
            "target": [2, 0],
        }
    ]
    assert w.summary()["agent_waits"] == 1
    act(w, "right")
    act(w, "right")  # the human reaches the goal; the agent may now share it
    for _ in range(3):
        result = w.step(Command(), TICK)
    assert result.done and result.success


def test_agent_detours_around_the_human() -> None:
    w = world(
        width=3,
        height=2,
        goalLocationX=2,
        goalLocationY=0,
        humanAgent={"x": 1, "y": 0},
        autonomousAgent={"x": 0, "y": 0},
    )
    act(w, "noop")
    path = w.plan_agent()
    assert path is not None
    assert [p.cell for p in path] == [(0, 0), (0, 1), (1, 1), (2, 1), (2, 0)]


def test_agent_waits_when_the_goal_is_enclosed() -> None:
    w = world(
        width=3,
        height=3,
        goalLocationX=2,
        goalLocationY=2,
        obstacles=obstacles((1, 2), (2, 1)),
        autonomousAgent={"x": 0, "y": 0},
    )
    act(w, "go")
    result = w.step(Command(), TICK)
    assert kinds(result, "blocked")[0]["reason"] == "no_path"
    assert cell(w.agent) == (0, 0)
    assert w.summary()["shortest_path_cells"] is None


# -- modes ---------------------------------------------------------------------------------


def test_partition_modes() -> None:
    assert partition_modes(("x", "y"), 1) == (("x", "y"),)
    assert partition_modes(("x", "y"), 2) == (("x",), ("y",))
    assert partition_modes(("x", "y"), 3) == (("x",), ("y",), ("x",))
    assert partition_modes(("x", "y", "theta"), 2) == (("x", "y"), ("theta",))
    assert partition_modes(("x", "y", "theta"), 3) == (("x",), ("y",), ("theta",))
    with pytest.raises(ValueError):
        partition_modes(("x",), 0)


def test_modes_restrict_moves() -> None:
    """RemoteHRI: mode 1 moves along x (left/right), mode 2 along y (up/down)."""
    w = world(
        stimulusType="grid-world-modes",
        width=4,
        height=4,
        goalLocationX=3,
        goalLocationY=3,
        humanAgent={"x": 0, "y": 0},
        numModes=2,
        currentMode=1,
    )
    assert isinstance(w, GridWorldModes)
    result = act(w, "down")
    assert kinds(result, "blocked") == [
        {
            "kind": "blocked",
            "who": "human",
            "action": "down",
            "reason": "mode",
            "cell": [0, 0],
            "mode": 1,
        }
    ]
    act(w, "right")
    assert cell(w.human) == (1, 0)
    assert kinds(act(w, "mode:2"), "mode_switch") == [
        {"kind": "mode_switch", "who": "human", "from": 1, "to": 2}
    ]
    assert act(w, "right").events[0]["reason"] == "mode"
    act(w, "down")
    assert cell(w.human) == (1, 1)
    assert w.snapshot()["mode"] == 2
    summary = w.summary()
    assert summary["mode_switches"] == 1
    assert summary["blocked"] == {"mode": 2}
    assert summary["collisions"] == 0  # a mode refusal is not a collision
    assert w.scene()["modes"] == [["x"], ["y"]] and w.scene()["num_modes"] == 2


def test_mode_actions_cycle_and_report_ignored_switches() -> None:
    w = GridWorldModes(3, 3, (2, 2), human=GridPose(0, 0), num_modes=3, mode=3)
    assert kinds(act(w, "mode_next"), "mode_switch")[0]["to"] == 1  # wraps
    assert kinds(act(w, "mode_prev"), "mode_switch")[0]["to"] == 3  # wraps back
    for action, reason in [
        ("mode:3", "same_mode"),
        ("mode:4", "no_such_mode"),
        ("mode:0", "no_such_mode"),
        ("mode:x", "no_such_mode"),
    ]:
        assert kinds(act(w, action), "ignored") == [
            {"kind": "ignored", "action": action, "reason": reason}
        ]
    assert w.summary()["mode_switches"] == 2


@pytest.mark.parametrize(("current", "expected"), [(0, 1), (1, 1), (2, 2), (7, 2)])
def test_starting_mode_is_clamped(current: int, expected: int) -> None:
    w = world(
        stimulusType="grid-world-modes",
        width=2,
        height=2,
        goalLocationX=1,
        goalLocationY=1,
        humanAgent={"x": 0, "y": 0},
        currentMode=current,
    )
    assert w.mode == expected


def test_one_mode_moves_in_both_axes() -> None:
    w = GridWorldModes(3, 3, (2, 2), human=GridPose(0, 0), num_modes=1)
    act(w, "right", "down", "right")
    assert act(w, "down").done


def test_agent_is_not_bound_by_the_human_modes() -> None:
    w = GridWorldModes(3, 3, (2, 2), agent=GridPose(0, 0), num_modes=2)
    act(w, "go")
    result = StepResult()
    for _ in range(4):
        result = w.step(Command(), TICK)
    assert result.done and result.success


# -- SE(2) -----------------------------------------------------------------------------------


def se2(**trial: Any) -> GridWorldSE2Modes:
    w = world(stimulusType="grid-world-se2-modes", **trial)
    assert isinstance(w, GridWorldSE2Modes)
    return w


def test_se2_goal_needs_the_heading() -> None:
    w = se2(
        width=3,
        height=1,
        goalLocationX=2,
        goalLocationY=0,
        goalAngle=90,
        humanAgent={"x": 0, "y": 0, "angle": 0},
        numModes=3,
        currentMode=1,
    )
    act(w, "right")
    result = act(w, "right")
    assert cell(w.human) == (2, 0) and not result.done
    assert act(w, "rotate_cw").events[0]["reason"] == "mode"  # mode 1 moves along x only
    act(w, "mode:3")
    result = act(w, "rotate_cw")
    assert w.human is not None and w.human.angle == 90.0
    assert result.done and result.success
    summary = w.summary()
    assert summary["rotations"] == 1 and summary["moves"] == 3
    assert summary["path_length_cells"] == 2  # turns are not path length
    assert w.scene()["goal"] == {"x": 2, "y": 0, "angle": 90.0}
    assert w.scene()["heading_step_deg"] == 90.0
    assert w.snapshot()["human"] == {"x": 2, "y": 0, "angle": 90.0}


def test_se2_headings_wrap_modulo_360() -> None:
    """RemoteHRI compared raw degrees, so turning from 0 to -90 never matched a goal of 270."""
    w = se2(
        width=1,
        height=1,
        goalLocationX=0,
        goalLocationY=0,
        goalAngle=270,
        humanAgent={"x": 0, "y": 0, "angle": 0},
        numModes=3,
        currentMode=3,
    )
    assert not w.done
    result = act(w, "rotate_ccw")
    assert w.human is not None and w.human.angle == 270.0
    assert result.done
    assert normalize_angle(-90) == 270.0 and normalize_angle(720.0) == 0.0
    assert normalize_angle(-1e-12) == 0.0
    assert angle_distance(350, 10) == pytest.approx(20)


def test_se2_left_right_turn_in_the_rotation_mode() -> None:
    """RemoteHRI's keys: in the rotation mode the left/right arrows turn the robot."""
    w = se2(
        width=3,
        height=3,
        goalLocationX=2,
        goalLocationY=2,
        goalAngle=0,
        humanAgent={"x": 1, "y": 1},
        currentMode=3,
    )
    act(w, "right")
    assert w.human == GridPose(1, 1, 90.0)
    act(w, "left", "left")
    assert w.human == GridPose(1, 1, 270.0)
    assert act(w, "up").events[0]["reason"] == "mode"
    two = GridWorldSE2Modes(3, 3, (2, 2), human=GridPose(1, 1), num_modes=2, mode=2)
    assert two.modes == (("x", "y"), ("theta",))
    act(two, "left")
    assert two.human == GridPose(1, 1, 270.0)


def test_se2_heading_step_is_configurable() -> None:
    w = GridWorldSE2Modes(
        2, 1, (1, 0), human=GridPose(0, 0), goal_angle=45, heading_step_deg=45, num_modes=1
    )
    assert w.plan_human() == ["right", "rotate_cw"]
    act(w, "right")
    assert act(w, "rotate_cw").done


def test_se2_autonomous_agent_turns_to_the_goal_heading() -> None:
    w = GridWorldSE2Modes(3, 1, (2, 0), agent=GridPose(0, 0, 0.0), goal_angle=180)
    act(w, "go")
    result = StepResult()
    for _ in range(4):
        result = w.step(Command(), TICK)
    assert result.done and result.success
    assert w.agent == GridPose(2, 0, 180.0)


def test_se2_goal_angle_off_the_lattice_is_unreachable() -> None:
    w = GridWorldSE2Modes(2, 1, (1, 0), human=GridPose(0, 0), goal_angle=45)
    assert w.plan_human() is None
    assert w.planned_action() is None


# -- determinism, snapshot and restore ----------------------------------------------------


MOVING_TRIAL: JSON = {
    "stimulusType": "grid-world",
    "width": 5,
    "height": 5,
    "goalLocationX": 0,
    "goalLocationY": 0,
    "obstacles": [
        {"locationX": 1, "locationY": 0, "deltaX": -1, "deltaY": 0},
        {"locationX": 2, "locationY": 0},
        {"locationX": 2, "locationY": 2},
        {"locationX": 0, "locationY": 4, "deltaX": -1, "deltaY": -1},
        {"locationX": 4, "locationY": 1, "deltaX": 1, "deltaY": 1},
        {"locationX": 0, "locationY": 2},
        {"locationX": 1, "locationY": 2},
    ],
    "humanAgent": {"x": 3, "y": 3},
    "autonomousAgent": {"x": 4, "y": 4},
    "tickTime": 600,
}  # OldExperiment.json's pre-experiment trial

SCRIPT = ["up", "left", "left", "up", "down", "right", "up", "up", "left", "left", "up", "up"]


def run(w: GridWorld, script: list[str], dt: float = 0.25) -> list[JSON]:
    trace = []
    for action in script:
        result = w.step(Command(actions=(action,)), dt)
        trace.append({"events": result.events, "done": result.done, "snapshot": w.snapshot()})
    return trace


def test_seeded_runs_are_identical() -> None:
    a, b = world(**MOVING_TRIAL), world(**MOVING_TRIAL)
    first = a.reset(seed=7)
    assert first == b.reset(seed=7)
    assert run(a, SCRIPT) == run(b, SCRIPT)
    assert a.summary() == b.summary()
    a.reset(seed=7)
    assert a.snapshot() == first
    fresh = GridWorld.from_spec(GridWorldSpec.model_validate(MOVING_TRIAL))
    assert run(a, SCRIPT) == run(fresh, SCRIPT)


def test_snapshot_restore_round_trip() -> None:
    """A world restored from a (JSON-serialised) snapshot continues exactly as the original."""
    original = world(**MOVING_TRIAL)
    run(original, SCRIPT[:5], dt=0.35)
    snap = json.loads(json.dumps(original.snapshot()))
    assert snap == original.snapshot()
    resumed = world(**MOVING_TRIAL)
    resumed.restore(snap)
    assert resumed.snapshot() == original.snapshot()
    assert resumed.summary() == original.summary()
    assert run(resumed, SCRIPT[5:], dt=0.35) == run(original, SCRIPT[5:], dt=0.35)


def test_snapshot_restore_round_trip_with_modes_and_heading() -> None:
    w = GridWorldSE2Modes(4, 4, (3, 3), human=GridPose(0, 0, 90), goal_angle=180)
    act(w, "right", "mode:3", "rotate_cw", "mode:2", "down", dt=0.3)
    snap = w.snapshot()
    assert snap["mode"] == 2 and snap["mode_switches"] == 2 and snap["rotations"] == 1
    other = GridWorldSE2Modes(4, 4, (3, 3), human=GridPose(0, 0, 90), goal_angle=180)
    other.restore(json.loads(json.dumps(snap)))
    assert other.snapshot() == snap
    assert other.plan_human() == w.plan_human()


def test_restore_refuses_a_snapshot_of_another_world() -> None:
    w = world(**MOVING_TRIAL)
    snap = w.snapshot()
    snap["moving_obstacles"] = []
    with pytest.raises(ValueError, match="moving obstacles"):
        w.restore(snap)


def test_scene_describes_the_static_world() -> None:
    w = world(**MOVING_TRIAL, visualizeGridLines=False)
    assert w.scene() == {
        "stimulus_type": "grid-world",
        "width": 5,
        "height": 5,
        "goal": {"x": 0, "y": 0},
        "obstacles": [[2, 0], [2, 2], [0, 2], [1, 2]],
        "moving_obstacles": [{"dx": -1, "dy": 0}, {"dx": -1, "dy": -1}, {"dx": 1, "dy": 1}],
        "gridlines": False,
        "tick_s": 0.6,
        "cell_size_m": 1.0,
        "has_human": True,
        "has_agent": True,
    }
    snap = w.snapshot()
    assert snap["moving_obstacles"] == [[1, 0], [0, 4], [4, 1]]
    assert snap["human"] == {"x": 3, "y": 3} and snap["agent"] == {"x": 4, "y": 4}
    assert "mode" not in snap


def test_constructor_refuses_impossible_worlds() -> None:
    with pytest.raises(ValueError, match="needs a human"):
        GridWorld(3, 3, (2, 2))
    with pytest.raises(ValueError, match="outside"):
        GridWorld(3, 3, (3, 2), human=GridPose(0, 0))
    with pytest.raises(ValueError, match="outside"):
        GridWorld(3, 3, (2, 2), human=GridPose(0, 5))
    with pytest.raises(ValueError, match="tick_ms"):
        GridWorld(3, 3, (2, 2), human=GridPose(0, 0), tick_ms=0)
    w = GridWorld(3, 3, (2, 2), human=GridPose(0, 0), obstacles=[Obstacle(4, -1)])
    assert w.obstacle_cells() == [(1, 2)]  # wrapped onto the grid


def test_action_lists() -> None:
    assert GridWorld.control_axes == () == GridWorldSE2Modes.control_axes
    assert set(GridWorld.actions) == {"up", "down", "left", "right", "pause"}
    assert {"mode_next", "mode_prev", "mode:1", "mode:10"} <= set(GridWorldModes.actions)
    assert "rotate_cw" not in GridWorldModes.actions
    assert {"rotate_cw", "rotate_ccw"} <= set(GridWorldSE2Modes.actions)


# -- A* ----------------------------------------------------------------------------------------


def test_grid_astar() -> None:
    assert grid_astar(3, 1, (0, 0), (2, 0)) == [(0, 0), (1, 0), (2, 0)]
    assert grid_astar(3, 1, (0, 0), (0, 0)) == [(0, 0)]
    assert grid_astar(3, 1, (0, 0), (2, 0), {(1, 0)}) is None
    path = grid_astar(4, 4, (0, 0), (3, 3), {(1, 0), (1, 1), (1, 2)})
    assert path is not None and len(path) - 1 == 6
    assert all(abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1 for a, b in pairwise(path))


def test_plan_human_includes_mode_switches() -> None:
    w = GridWorldModes(3, 3, (2, 2), human=GridPose(0, 0), num_modes=2, mode=1)
    plan = w.plan_human()
    assert plan is not None and len(plan) == 5
    assert plan.count("mode:2") == 1
    assert w.planned_action() in ("right", "mode:2")


# -- every grid trial of RemoteHRI's experiment files ------------------------------------------

REMOTEHRI_FILES = [
    "Experiment.json",
    "Experiment_GW.json",
    "ExperimentOld.json",
    "OldExperiment.json",
    "Experiment_GWModes.json",
    "Experiment_GWSE2Modes.json",
]


def grid_trials(node: Any) -> Iterator[JSON]:
    if isinstance(node, dict):
        if str(node.get("stimulusType", "")).startswith("grid-world"):
            yield node
            return
        for value in node.values():
            yield from grid_trials(value)
    elif isinstance(node, list):
        for value in node:
            yield from grid_trials(value)


def remotehri_grid_trials() -> list[Any]:
    cases = []
    for name in REMOTEHRI_FILES:
        path: Path = SHARED_EXPERIMENTS / name
        trials = list(grid_trials(json.loads(path.read_text())))
        assert trials, f"{name} has no grid trials"
        cases += [pytest.param(t, id=f"{name}-{i}") for i, t in enumerate(trials)]
    return cases


@pytest.mark.parametrize("trial", remotehri_grid_trials())
def test_remotehri_trial_builds_and_a_scripted_human_reaches_the_goal(trial: JSON) -> None:
    spec = REGISTRY[trial["stimulusType"]].spec.model_validate(trial)
    assert isinstance(spec, GridWorldSpec)
    w = GRID_WORLDS[trial["stimulusType"]].from_spec(spec)
    assert type(w).stimulus_type == trial["stimulusType"]
    json.dumps(w.scene())
    json.dumps(w.snapshot())
    result = StepResult()
    for _ in range(1000):
        action = w.planned_action()
        result = w.step(Command(actions=(action,) if action else ()), 0.1)
        if result.done:
            break
    assert result.done and result.success, w.snapshot()
    summary = w.summary()
    json.dumps(summary)
    shortest = summary["shortest_path_cells"]
    assert shortest is not None
    if not w.scene()["moving_obstacles"] and w.agent is None:
        assert summary["path_length_cells"] == shortest  # A* is optimal: no detour, no bump
        assert summary["collisions"] == 0


# -- bounded cost ----------------------------------------------------------------------------


def _walled_off(moving: bool) -> GridWorld:
    """The largest grid, the agent walled off from the goal (no plan, however long it looks),
    with an obstacle moving on the far side or not."""
    wall = [{"locationX": 100, "locationY": y} for y in range(200)]
    mover = [{"locationX": 150, "locationY": 0, "deltaX": 1}] if moving else []
    return world(
        width=200,
        height=200,
        goalLocationX=199,
        goalLocationY=199,
        obstacles=wall + mover,
        humanAgent={"x": 0, "y": 0},
        autonomousAgent={"x": 1, "y": 1},
        tickTime=100,
    )


class Searches(list[int]):
    """Every search's allowance, and the states all of them expanded."""

    expanded = 0


def _count_searches(monkeypatch: pytest.MonkeyPatch) -> Searches:
    """The agent's searches from now on."""
    import stimuli.worlds.grid as grid
    from stimuli.worlds.planning import astar as search  # the function grid imports

    searches = Searches()

    def counted(start: Any, is_goal: Any, neighbors: Any, *args: Any, **kwargs: Any) -> Any:
        searches.append(kwargs["max_expansions"])

        def expand(state: Any) -> Any:
            searches.expanded += 1
            return neighbors(state)

        return search(start, is_goal, expand, *args, **kwargs)

    monkeypatch.setattr(grid, "astar", counted)
    return searches


def test_the_agents_search_is_bounded_and_a_failed_one_is_not_repeated(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    from stimuli.worlds.grid import MAX_AGENT_EXPANSIONS

    searches = _count_searches(monkeypatch)
    w = _walled_off(moving=False)
    act(w, "down")  # the first human action starts the agent
    started = time.perf_counter()
    result = w.step(Command(), 0.1)
    assert time.perf_counter() - started < 0.5
    assert searches == [MAX_AGENT_EXPANSIONS] * 2  # around the human, then through
    assert any(e.get("reason") == "no_path" for e in result.events)
    w.step(Command(), 0.1)
    assert len(searches) == 2  # nothing moved: the failure is remembered, not searched again
    act(w, "down")
    w.step(Command(), 0.1)
    assert len(searches) == 4  # the human moved: both searches run again


def test_the_searches_of_one_step_share_one_budget(monkeypatch: pytest.MonkeyPatch) -> None:
    from stimuli.worlds.grid import MAX_STEP_EXPANSIONS

    searches = _count_searches(monkeypatch)
    w = _walled_off(moving=True)
    act(w, "down")
    started = time.perf_counter()
    w.step(Command(), 1.0)  # a second's stall: ten world ticks, each searching twice
    assert time.perf_counter() - started < 0.5
    assert len(searches) == 20 and w.snapshot()["ticks"] == 10
    assert searches.expanded <= MAX_STEP_EXPANSIONS  # not 20 x MAX_AGENT_EXPANSIONS
    assert w._budget is None  # outside a step a search has no step's budget
    assert w.plan_agent() is None


def test_the_initial_shortest_path_is_a_stars() -> None:
    from stimuli.worlds.planning import grid_astar

    rng = np.random.default_rng(11)
    for _ in range(30):
        cells = {(int(x), int(y)) for x, y in rng.integers(0, 12, size=(40, 2))}
        cells -= {(0, 0), (11, 11)}
        w = world(
            width=12,
            height=12,
            goalLocationX=11,
            goalLocationY=11,
            obstacles=[{"locationX": x, "locationY": y} for x, y in sorted(cells)],
            humanAgent={"x": 0, "y": 0},
        )
        path = grid_astar(12, 12, (0, 0), (11, 11), cells)
        assert w._shortest == (None if path is None else len(path) - 1)
