"""The mode-switching point robot (x, y, theta): modes, limits, grid, success, JSON round trips."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from pydantic import ValidationError

from stimuli.geometry import wrap_pi
from stimuli.specs.point_robot import PointRobotModesSpec
from stimuli.worlds.base import STOP, Command
from stimuli.worlds.point_robot import (
    Grid,
    PointRobotModes,
    angle_error,
    cell_centre,
    pose_to_cell,
)

DT = 0.05
ROOT = Path(__file__).resolve().parents[3]


def spec(**overrides: Any) -> PointRobotModesSpec:
    data: dict[str, Any] = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.5, "y": 0.5, "theta": 0.0},
        "goals": [{"x": 0.9, "y": 0.8, "theta": math.pi / 2, "name": "A"}],
        **overrides,
    }
    return PointRobotModesSpec.model_validate(data)


def world(**overrides: Any) -> PointRobotModes:
    return PointRobotModes.from_spec(spec(**overrides))


def move(velocity: tuple[float, float, float], *actions: str) -> Command:
    return Command(velocity=velocity, actions=actions)


# -- spec ----------------------------------------------------------------------------------


def test_spec_defaults_are_the_dissertations() -> None:
    s = spec()
    assert [m.axes for m in s.modes] == [["x"], ["y"], ["theta"]]  # Sec. 4.4.1
    assert [m.label for m in s.modes] == ["Horizontal", "Vertical", "Rotational"]  # Sec. 6.7.1
    assert (s.discretisation.nx, s.discretisation.ny, s.discretisation.ntheta) == (10, 10, 8)
    assert s.timeLimit == 50.0  # Sec. 4.4.3
    assert s.modeSwitching == "bidirectional-cyclic"
    assert s.mode_actions() == ("mode_next", "mode_prev")
    assert spec(modeSwitching="direct").mode_actions() == ("mode:0", "mode:1", "mode:2")
    assert spec(modeSwitching="unidirectional-cyclic").mode_actions() == ("mode_next",)


def test_spec_accepts_partitions_extra_keys_and_the_american_spelling() -> None:
    s = spec(modes=[["x", "y"], {"axes": ["theta"], "name": "Turn"}], note="kept")
    assert [m.axes for m in s.modes] == [["x", "y"], ["theta"]]
    assert [m.label for m in s.modes] == ["x+y", "Turn"]
    assert s.model_extra == {"note": "kept"}
    assert spec(discretization={"nx": 5}).discretisation.nx == 5


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"modes": [["x"], ["y"]]}, "no control mode moves theta"),
        ({"modes": [["x", "x"], ["y", "theta"]]}, "appears twice"),
        ({"goals": [{"x": 1.5, "y": 0.5}]}, "goals[0] (1.5, 0.5) lies outside"),
        ({"start": {"x": 0.5, "y": -0.1}}, "start (0.5, -0.1) lies outside"),
        ({"turnLocations": [{"x": 2, "y": 0}]}, "turnLocations[0]"),
        ({"targetGoal": 1}, "targetGoal 1"),
        ({"initialMode": 3}, "initialMode 3"),
        ({"positionThreshold": 0}, "greater than 0"),
        ({"angleThreshold": 4}, "less than or equal"),
        ({"maxLinearSpeed": float("nan")}, "finite"),
        ({"goals": []}, "at least 1"),
    ],
)
def test_spec_rejects_inconsistent_trials(overrides: dict[str, Any], message: str) -> None:
    with pytest.raises(ValidationError, match=re.escape(message)):
        spec(**overrides)


# -- motion --------------------------------------------------------------------------------


def test_only_the_axes_of_the_active_mode_move() -> None:
    w = world()  # mode 0 = {x}
    w.step(move((0.0, 1.0, 1.0)), DT)
    assert w.pose == (0.5, 0.5, 0.0)  # y and theta are outside the mode: nothing moves
    w.step(move((1.0, 1.0, 1.0)), DT)
    assert w.pose == pytest.approx((0.5 + 0.2 * DT, 0.5, 0.0))
    w.step(move((0.0, 0.0, 0.0), "mode:2"), DT)
    w.step(move((1.0, 1.0, -1.0)), DT)
    assert w.pose == pytest.approx((0.5 + 0.2 * DT, 0.5, -math.pi / 4 * DT))


def test_a_two_axis_mode_moves_both_axes() -> None:
    w = world(modes=[["x", "y"], ["theta"]])
    w.step(move((1.0, -0.5, 1.0)), DT)
    assert w.pose == pytest.approx((0.5 + 0.2 * DT, 0.5 - 0.1 * DT, 0.0))


def test_velocity_saturates_per_axis_at_the_limits() -> None:
    w = world(modes=[["x", "y", "theta"]], maxLinearSpeed=0.1, maxAngularSpeed=1.0)
    w.step(move((5.0, -3.0, 100.0)), 0.5)
    assert w.pose == pytest.approx((0.55, 0.45, 0.5))
    assert w.path_length == pytest.approx(math.hypot(0.05, 0.05))
    assert w.rotation == pytest.approx(0.5)


def test_an_empty_command_stops_and_a_malformed_one_is_refused() -> None:
    w = world()
    w.step(STOP, DT)
    assert w.pose == (0.5, 0.5, 0.0)
    with pytest.raises(ValueError, match="expected 3"):
        w.step(Command(velocity=(1.0,)), DT)
    with pytest.raises(ValueError, match="not finite"):
        w.step(Command(velocity=(math.nan, 0.0, 0.0)), DT)
    with pytest.raises(ValueError, match="unknown action 'jump'"):
        w.step(Command(actions=("jump",)), DT)
    with pytest.raises(ValueError, match="unknown action 'mode:3'"):
        w.step(Command(actions=("mode:3",)), DT)
    with pytest.raises(ValueError, match="dt"):
        w.step(STOP, 0.0)
    assert w.steps == 1 and w.mode == 0  # a refused command changes nothing


def test_angles_wrap_to_minus_pi_exclusive_pi_inclusive() -> None:
    assert wrap_pi(math.pi) == math.pi
    assert wrap_pi(-math.pi) == math.pi
    assert wrap_pi(3 * math.pi) == pytest.approx(math.pi)
    assert wrap_pi(-3 * math.pi / 2) == pytest.approx(math.pi / 2)
    assert wrap_pi(7.0) == pytest.approx(7.0 - 2 * math.pi)
    assert angle_error(math.pi - 0.1, -math.pi + 0.1) == pytest.approx(0.2)
    w = world(initialMode=2, start={"x": 0.5, "y": 0.5, "theta": 3.0}, maxAngularSpeed=1.0)
    w.step(move((0.0, 0.0, 1.0)), 0.5)  # 3.5 rad is past pi
    assert w.theta == pytest.approx(3.5 - 2 * math.pi)
    assert -math.pi < w.theta <= math.pi


def test_the_workspace_clips_the_pose_and_reports_the_boundary() -> None:
    w = world(start={"x": 0.98, "y": 0.5})
    result = w.step(move((1.0, 0.0, 0.0)), 1.0)
    assert w.x == 1.0
    assert result.events == [{"kind": "boundary", "axes": ["x"], "x": 1.0, "y": 0.5}]
    w.step(move((1.0, 0.0, 0.0)), 1.0)  # still pushing: same contact
    w.step(move((-0.5, 0.0, 0.0)), DT)  # free again
    w.step(move((1.0, 0.0, 0.0)), 1.0)  # a second contact
    assert (w.boundary_ticks, w.collisions) == (3, 2)
    assert w.path_length == pytest.approx(0.02 + 2 * 0.005)
    both = world(modes=[["x", "y"], ["theta"]], start={"x": 0.01, "y": 0.01})
    events = both.step(move((-1.0, -1.0, 0.0)), 1.0).events
    assert events[0]["axes"] == ["x", "y"] and both.pose[:2] == (0.0, 0.0)


# -- mode switching ------------------------------------------------------------------------


def test_mode_switches_wrap_around_and_are_counted() -> None:
    w = world()
    kinds = []
    for action in ("mode_next", "mode_next", "mode_next", "mode_prev", "mode:1", "mode:1"):
        result = w.step(Command(actions=(action,)), DT)
        kinds.append([(e["from"], e["to"]) for e in result.events if e["kind"] == "mode_switch"])
    assert kinds == [[(0, 1)], [(1, 2)], [(2, 0)], [(0, 2)], [(2, 1)], []]
    assert w.mode_switches == 5  # switching to the active mode is no transition
    result = w.step(Command(actions=("mode_next", "mode_next")), DT)  # applied in order
    assert [(e["from"], e["to"]) for e in result.events] == [(1, 2), (2, 0)]
    assert w.summary()["mode_switches"] == 7


def test_motion_uses_the_mode_active_at_the_start_of_the_tick() -> None:
    w = world()
    w.step(move((1.0, 1.0, 0.0), "mode_next"), DT)
    assert w.pose == pytest.approx((0.5 + 0.2 * DT, 0.5, 0.0)) and w.mode == 1


# -- discretisation ------------------------------------------------------------------------


def test_discretisation_defaults_and_metadata() -> None:
    w = world()
    meta = w.discretisation
    assert meta["shape"] == [10, 10, 8, 3]
    assert meta["cell_width"] == pytest.approx(0.1)
    assert meta["theta_centres"] == pytest.approx(
        [k * math.pi / 4 for k in range(5)] + [-3 * math.pi / 4, -math.pi / 2, -math.pi / 4]
    )
    assert w.discrete_state() == (5, 5, 0, 0)
    assert w.scene()["discretisation"] == meta


def test_cell_boundaries() -> None:
    grid = Grid(2.0, 1.0, nx=8, ny=4, ntheta=8)  # cells 0.25 m wide and high: exact in binary
    assert pose_to_cell((0.0, 0.0, 0.0), grid) == (0, 0, 0)
    assert pose_to_cell((0.25, 0.25, 0.0), grid) == (1, 1, 0)  # lower edge belongs to the cell
    assert pose_to_cell((0.25 - 1e-12, 0.25 - 1e-12, 0.0), grid) == (0, 0, 0)
    assert pose_to_cell((2.0, 1.0, 0.0), grid) == (7, 3, 0)  # far edge: last cell
    assert pose_to_cell((-1.0, 5.0, 0.0), grid) == (0, 3, 0)  # outside: clamped
    half = math.pi / 8  # orientation bins are centred on k * pi / 4
    assert pose_to_cell((0, 0, half - 1e-9), grid).itheta == 0
    assert pose_to_cell((0, 0, half), grid).itheta == 1  # ties go to the upper bin
    assert pose_to_cell((0, 0, -half), grid).itheta == 0
    assert pose_to_cell((0, 0, -half - 1e-9), grid).itheta == 7
    assert pose_to_cell((0, 0, math.pi), grid).itheta == 4
    assert pose_to_cell((0, 0, -math.pi + 1e-9), grid).itheta == 4
    assert pose_to_cell((0, 0, 2 * math.pi + 0.1), grid).itheta == 0
    with pytest.raises(ValueError, match="outside"):
        cell_centre((8, 0, 0), grid)


def test_discretisation_round_trip() -> None:
    grid = Grid(1.0, 1.0)  # the default 10 x 10 x 8
    for ix in range(grid.nx):
        for iy in range(grid.ny):
            for it in range(grid.ntheta):
                centre = cell_centre((ix, iy, it), grid)
                assert pose_to_cell(centre, grid) == (ix, iy, it)
    x, y, theta = cell_centre((3, 7, 6), grid)
    assert (x, y, theta) == pytest.approx((0.35, 0.75, -math.pi / 2))
    # Any pose lies within half a cell of its cell's centre.
    for pose in [(0.123, 0.987, 2.9), (0.999, 0.0, -3.1), (0.55, 0.45, 0.39)]:
        cx, cy, ct = cell_centre(pose_to_cell(pose, grid), grid)
        assert abs(cx - pose[0]) <= 0.05 + 1e-12 and abs(cy - pose[1]) <= 0.05 + 1e-12
        assert angle_error(ct, pose[2]) <= math.pi / 8 + 1e-12


# -- success and failure -------------------------------------------------------------------


def test_success_needs_position_and_angle_within_the_thresholds() -> None:
    goal = {"x": 0.5, "y": 0.5, "theta": 0.3, "name": "G"}
    far = world(goals=[goal], start={"x": 0.5 + 0.051, "y": 0.5, "theta": 0.3})
    assert not far.step(STOP, DT).done  # 5.1 cm > 5 cm
    turned = world(goals=[goal], start={"x": 0.5, "y": 0.5, "theta": 0.3 + math.pi / 8 + 1e-6})
    assert not turned.step(STOP, DT).done  # heading off by more than pi/8
    w = world(goals=[goal], start={"x": 0.5 + 0.049, "y": 0.5, "theta": 0.3 - math.pi / 8 + 1e-6})
    result = w.step(STOP, DT)
    assert (result.done, result.success) == (True, True)
    assert result.events == [{"kind": "goal", "goal": 0, "name": "G"}]
    assert w.summary()["goal_name"] == "G"
    pose = w.pose
    assert w.step(move((1.0, 0.0, 0.0)), DT).done and w.pose == pose  # a done trial stays put


def test_the_nearest_goal_reached_is_reported_and_target_goal_restricts() -> None:
    goals = [{"x": 0.5, "y": 0.5}, {"x": 0.52, "y": 0.5}]
    w = world(goals=goals, start={"x": 0.515, "y": 0.5}, positionThreshold=0.05)
    w.step(STOP, DT)
    assert w.summary()["goal"] == 1
    only = world(goals=goals, targetGoal=0, start={"x": 0.56, "y": 0.5}, positionThreshold=0.05)
    only.step(STOP, DT)
    assert not only.done  # within goal 1's threshold but not goal 0's
    only.step(move((-1.0, 0.0, 0.0)), 0.25)
    assert only.success and only.goal == 0


def test_time_limit_ends_the_trial_without_success() -> None:
    w = world(timeLimit=1.0)
    results = [w.step(STOP, 0.1) for _ in range(10)]
    assert [r.done for r in results] == [False] * 9 + [True]  # 10 x 0.1 s, despite rounding
    assert results[-1].success is False
    assert results[-1].events == [{"kind": "timeout", "time_limit": 1.0}]
    summary = w.summary()
    assert summary["success"] is False and summary["timed_out"] is True
    assert summary["time_s"] == pytest.approx(1.0)
    assert not world(timeLimit=None).step(STOP, 1000.0).done


# -- turn locations ------------------------------------------------------------------------


def drive_to(w: PointRobotModes, target: tuple[float | None, ...]) -> list[str]:
    """A scripted participant: axis by axis (x, y, theta), cycle with ``mode_next`` to a mode
    that holds the axis, then drive it home (proportionally, so it never overshoots).

    Returns the kinds of the events on the way; ``None`` leaves an axis as it is.
    """
    kinds: list[str] = []
    for k, goal in enumerate(target):
        if goal is None:
            continue
        while k not in w.mode_axes[w.mode] and not w.done:
            kinds += [e["kind"] for e in w.step(Command(actions=("mode_next",)), DT).events]
        for _ in range(2000):
            error = goal - w.pose[k] if k < 2 else wrap_pi(goal - w.theta)
            if abs(error) < 1e-9 or w.done:
                break
            v = [0.0, 0.0, 0.0]
            v[k] = max(-1.0, min(1.0, error / (w.speed_limits[k] * DT)))
            kinds += [e["kind"] for e in w.step(Command(velocity=tuple(v)), DT).events]
    return kinds


def test_turn_locations_must_be_visited_in_order() -> None:
    turns = [{"x": 0.2, "y": 0.2, "name": "first"}, {"x": 0.8, "y": 0.2, "theta": math.pi / 2}]
    goal = {"x": 0.8, "y": 0.8, "theta": math.pi / 2}
    args = {"turnLocations": turns, "goals": [goal], "timeLimit": None}
    skipped = world(**args)
    drive_to(skipped, (0.8, 0.2, math.pi / 2))  # the second corner before the first
    drive_to(skipped, (0.8, 0.8, math.pi / 2))  # then the goal
    assert skipped.waypoints_visited == 0 and not skipped.done
    w = world(**args)
    events = drive_to(w, (0.2, 0.2, None))
    assert w.waypoints_visited == 1 and "waypoint" in events
    drive_to(w, (0.8, 0.2, 0.0))  # at the corner with the wrong heading: not yet visited
    assert w.waypoints_visited == 1
    drive_to(w, (None, None, math.pi / 2))
    assert w.waypoints_visited == 2
    events = drive_to(w, (0.8, 0.8, math.pi / 2))
    assert w.success and events[-1] == "goal"
    assert w.scene()["turn_locations"][0] == {"x": 0.2, "y": 0.2, "theta": None, "name": "first"}


# -- determinism and JSON --------------------------------------------------------------------


def test_random_start_and_mode_come_from_the_seed() -> None:
    w = world(start=None, initialMode=None)
    first = w.reset(seed=7)
    again = w.reset(seed=7)
    assert first == again
    starts = {json.dumps(w.reset(seed=seed)["pose"]) for seed in range(20)}
    modes = {w.reset(seed=seed)["mode"] for seed in range(20)}
    assert len(starts) == 20 and modes == {0, 1, 2}
    for seed in range(20):
        w.reset(seed=seed)
        assert math.hypot(w.x - 0.9, w.y - 0.8) > 0.05  # never inside a goal
        assert 0 <= w.x <= 1 and 0 <= w.y <= 1 and -math.pi < w.theta <= math.pi


def scripted_commands() -> list[Command]:
    return [
        move((1.0, 0.3, 0.0)),
        move((0.5, 0.0, 0.0), "mode_next"),
        move((0.0, -1.0, 0.0)),
        move((0.0, 0.7, 0.0), "mode:2"),
        move((0.0, 0.0, -1.0)),
        move((0.0, 0.0, 0.4), "mode_prev"),
        move((0.0, 1.0, 0.0)),
    ] * 5


def test_seeded_runs_are_identical() -> None:
    runs = []
    for _ in range(2):
        w = world(start=None, initialMode=None)
        w.reset(seed=3)
        runs.append([(w.step(c, DT).events, w.snapshot()) for c in scripted_commands()])
    assert runs[0] == runs[1]


def test_snapshot_restore_round_trip_then_identical_steps() -> None:
    a = world(start={"x": 0.995, "y": 0.1, "theta": 3.0}, turnLocations=[{"x": 0.99, "y": 0.1}])
    for command in scripted_commands()[:9]:
        a.step(command, DT)
    saved = json.loads(json.dumps(a.snapshot()))
    assert saved["discrete"] == list(a.discrete_state())
    assert saved["waypoints_visited"] == 1 and saved["collisions"] >= 1
    b = world(start={"x": 0.1, "y": 0.9}, turnLocations=[{"x": 0.99, "y": 0.1}])
    b.restore(saved)
    assert b.snapshot() == a.snapshot() and b.summary() == a.summary()
    for command in scripted_commands():
        ra, rb = a.step(command, DT), b.step(command, DT)
        assert (ra.events, ra.done, ra.success) == (rb.events, rb.done, rb.success)
        assert a.snapshot() == b.snapshot()
    with pytest.raises(ValueError, match="snapshot"):
        b.restore({"pose": {"x": 0.0}})
    with pytest.raises(ValueError, match="mode 5"):
        b.restore({**saved, "mode": 5})


def test_scene_describes_the_trial() -> None:
    scene = world(modes=[["x", "y"], ["theta"]], modeSwitching="direct").scene()
    assert scene["workspace"] == {"width": 1.0, "height": 1.0}
    assert scene["goals"] == [{"x": 0.9, "y": 0.8, "theta": math.pi / 2, "name": "A"}]
    assert scene["modes"] == [
        {"name": "x+y", "axes": ["x", "y"]},
        {"name": "Rotational", "axes": ["theta"]},
    ]
    assert scene["mode_actions"] == ["mode:0", "mode:1"]
    assert (scene["position_threshold"], scene["angle_threshold"]) == (0.05, math.pi / 8)
    assert scene["control_axes"] == ["x", "y", "theta"]
    json.dumps(scene)


# -- a scripted participant reaches every goal -------------------------------------------------


@pytest.mark.parametrize("modes", [[["x"], ["y"], ["theta"]], [["x", "y"], ["theta"]]])
def test_a_scripted_policy_reaches_each_goal(modes: list[list[str]]) -> None:
    goals: list[dict[str, Any]] = [
        {"x": 0.1, "y": 0.9, "theta": math.pi, "name": "A"},
        {"x": 0.9, "y": 0.9, "theta": -math.pi / 2, "name": "B"},
        {"x": 0.9, "y": 0.1, "theta": math.pi / 4, "name": "C"},
        {"x": 0.2, "y": 0.15, "theta": -3.0, "name": "D"},
    ]
    for index, goal in enumerate(goals):
        w = world(goals=goals, targetGoal=index, modes=modes, initialMode=1)
        drive_to(w, (goal["x"], goal["y"], goal["theta"]))
        summary = w.summary()
        assert summary["success"] and summary["goal"] == index, (index, w.snapshot())
        assert summary["time_s"] < 50 and summary["mode_switches"] >= 1
        assert summary["collisions"] == 0


def test_the_world_module_imports_without_the_registry_first() -> None:
    """``stimuli.specs`` (the registry) imports the worlds; the world must not need it first."""
    code = "import stimuli.worlds.point_robot as w, stimuli.specs.point_robot as s; assert w.AXES == s.AXES"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
