"""Control modes (Sec. 3.1.2: union = K, |m| <= d) and the three paradigms (Sec. 3.1.1)."""

from __future__ import annotations

import pytest

from stimuli.interfaces.modes import (
    MODE_NEXT,
    MODE_PREV,
    PARADIGMS,
    ModeSet,
    ModeSwitching,
    NoSuchModeError,
    is_mode_action,
    mode_actions,
    mode_target,
    paradigm_actions,
    parse_direct,
)
from stimuli.worlds.base import Command
from stimuli.worlds.grid import GridPose, GridWorldModes
from stimuli.worlds.point_robot import PointRobotModes

K = ("x", "y", "theta")


def test_modes_must_cover_k_and_fit_the_interface() -> None:
    snp = ModeSet.one_per_dimension(K)
    assert snp.n_modes == 3 and snp.is_partition and snp.dimensionality == 1
    with pytest.raises(ValueError, match="no mode moves"):
        ModeSet.from_axes(K, [["x"], ["y"]])
    with pytest.raises(ValueError, match="d = 1"):
        ModeSet.from_axes(K, [["x", "y"], ["theta"]], dimensionality=1)
    with pytest.raises(ValueError, match="not in K"):
        ModeSet.from_axes(K, [["x"], ["y"], ["theta"], ["z"]])
    with pytest.raises(ValueError, match="twice"):
        ModeSet.from_axes(K, [["x", "x"], ["y"], ["theta"]])


def test_overlapping_modes_are_a_cover_unless_a_partition_is_required() -> None:
    # Fig. 5.5's 2-axis joystick: v_x is in two modes.
    table = [["x", "y"], ["x", "z"], ["yaw", "pitch"], ["roll"]]
    arm = ("x", "y", "z", "roll", "pitch", "yaw")
    cover = ModeSet.from_axes(arm, table, dimensionality=2)
    assert not cover.is_partition
    assert cover.modes_with("x") == (0, 1)
    assert cover.axis_indices(2) == (5, 4)  # mode order: joystick axis 0 drives yaw
    with pytest.raises(ValueError, match="not a partition"):
        ModeSet.from_axes(arm, table, dimensionality=2, partition=True)
    assert ModeSet.from_json(cover.to_json()) == cover


def test_available_actions_per_paradigm() -> None:
    direct = ModeSwitching(3, "direct")
    assert direct.available_actions(1) == ("mode:0", "mode:2")
    assert direct.actions == ("mode:0", "mode:1", "mode:2")
    assert ModeSwitching(3, "unidirectional-cyclic").available_actions(1) == (MODE_NEXT,)
    assert ModeSwitching(3, "bidirectional-cyclic").available_actions(0) == (MODE_NEXT, MODE_PREV)
    assert ModeSwitching(1, "bidirectional-cyclic").available_actions(0) == ()
    assert ModeSwitching(1, "direct").available_actions(0) == ()


def test_wraparound_both_ways_and_from_one_based_modes() -> None:
    bi = ModeSwitching(3, "bidirectional-cyclic")
    assert [bi.apply(m, MODE_NEXT) for m in range(3)] == [1, 2, 0]
    assert [bi.apply(m, MODE_PREV) for m in range(3)] == [2, 0, 1]
    uni = ModeSwitching(4, "unidirectional-cyclic")
    assert [uni.apply(m, MODE_NEXT) for m in range(4)] == [1, 2, 3, 0]
    grid = ModeSwitching(3, "bidirectional-cyclic", first=1)  # RemoteHRI's 1-based modes
    assert [grid.apply(m, MODE_NEXT) for m in (1, 2, 3)] == [2, 3, 1]
    assert [grid.apply(m, MODE_PREV) for m in (1, 2, 3)] == [3, 1, 2]


def test_apply_enforces_the_paradigm_but_mode_target_does_not() -> None:
    with pytest.raises(ValueError, match="not available"):
        ModeSwitching(3, "unidirectional-cyclic").apply(0, MODE_PREV)
    with pytest.raises(ValueError, match="not available"):
        ModeSwitching(3, "direct").apply(2, "mode:2")  # switching to the active mode
    with pytest.raises(ValueError, match="not available"):
        ModeSwitching(3, "bidirectional-cyclic").apply(0, "mode:1")
    assert ModeSwitching(3, "direct").apply(0, "mode:2") == 2
    assert mode_target(0, MODE_PREV, 3) == 2
    assert mode_target(0, "mode:0", 3) == 0
    for bad in ("mode:3", "mode:-1", "mode:x", "jump"):
        with pytest.raises(ValueError):
            mode_target(0, bad, 3)
    assert (
        parse_direct("mode:12") == 12 and parse_direct("mode:\uff11") is None
    )  # a full-width digit


def test_a_missing_mode_is_told_apart_from_a_non_mode_action() -> None:
    for missing in ("mode:3", "mode:x", "mode:", "mode:\uff11", "mode: 1"):
        assert is_mode_action(missing)
        with pytest.raises(NoSuchModeError, match="names no mode"):
            mode_target(0, missing, 3)
    assert not is_mode_action("jump") and not is_mode_action("joint_next")
    with pytest.raises(ValueError, match="not a mode action") as error:
        mode_target(0, "jump", 3)
    assert not isinstance(error.value, NoSuchModeError)
    with pytest.raises(ValueError, match="not one of the modes"):
        mode_target(3, MODE_NEXT, 3)


def test_one_based_modes_of_the_grid_worlds() -> None:
    # RemoteHRI's keys 1/2 chose modes 1 and 2, so mode:0 names no mode there.
    assert mode_target(3, MODE_NEXT, 3, first=1) == 1
    assert mode_target(1, MODE_PREV, 3, first=1) == 3
    assert mode_target(1, "mode:3", 3, first=1) == 3
    for missing in ("mode:0", "mode:4"):
        with pytest.raises(NoSuchModeError):
            mode_target(1, missing, 3, first=1)
    assert mode_actions(2, first=1) == (MODE_NEXT, MODE_PREV, "mode:1", "mode:2")


def test_world_and_paradigm_action_lists() -> None:
    assert mode_actions(3) == (MODE_NEXT, MODE_PREV, "mode:0", "mode:1", "mode:2")
    assert paradigm_actions("direct", 3) == ("mode:0", "mode:1", "mode:2")
    assert paradigm_actions("unidirectional-cyclic", 3) == (MODE_NEXT,)
    assert paradigm_actions("bidirectional-cyclic", 3) == (MODE_NEXT, MODE_PREV)
    for paradigm in PARADIGMS:
        assert ModeSwitching(4, paradigm).actions == paradigm_actions(paradigm, 4)
        # With one mode the paradigm still names its actions; ModeSwitching offers none.
        assert paradigm_actions(paradigm, 1) and ModeSwitching(1, paradigm).actions == ()
    with pytest.raises(ValueError, match="unknown paradigm"):
        paradigm_actions("random", 3)  # type: ignore[arg-type]


def test_shortest_switch_paths() -> None:
    bi = ModeSwitching(4, "bidirectional-cyclic")
    assert bi.path(0, 3) == (MODE_PREV,)
    assert bi.path(0, 2) == (MODE_NEXT, MODE_NEXT)  # a tie: modeNext first
    assert ModeSwitching(4, "unidirectional-cyclic").path(0, 3) == (MODE_NEXT,) * 3
    assert ModeSwitching(4, "direct").path(0, 3) == ("mode:3",)
    # Sec. 4.5.1: with three modes, two counter-clockwise switches equal one clockwise one.
    three = ModeSwitching(3, "bidirectional-cyclic")
    assert all(three.distance(s, t) == (s != t) for s in range(3) for t in range(3))
    assert ModeSwitching.from_json(three.to_json()) == three


def test_mode_arithmetic_matches_the_point_robot_world() -> None:
    world = PointRobotModes.from_spec(
        {"goals": [{"x": 0.9, "y": 0.9}], "start": {"x": 0.1, "y": 0.1}, "initialMode": 0}
    )
    for start in range(world.n_modes):
        for action in world.mode_actions:
            world.reset(seed=0)
            world.mode = start
            world.step(Command((), (action,)), 0.05)
            assert world.mode == mode_target(start, action, world.n_modes), (start, action)


def test_mode_arithmetic_matches_the_grid_worlds() -> None:
    for start in (1, 2, 3):
        for action in mode_actions(3, first=1):
            world = GridWorldModes(3, 3, (2, 2), human=GridPose(0, 0), num_modes=3, mode=start)
            world.step(Command((), (action,)), 0.0)
            assert world.mode == mode_target(start, action, 3, first=1), (start, action)
