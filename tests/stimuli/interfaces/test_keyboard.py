"""Keyboard interface: default maps from axis/action names, overrides, per-tick commands."""

from __future__ import annotations

import pytest

from stimuli.interfaces.keyboard import KeyMap


def test_held_keys_drive_axes_and_opposite_keys_cancel() -> None:
    keys = KeyMap.for_world(("linear", "angular"), ())
    assert keys.command(["w"], []).velocity == (1.0, 0.0)
    assert keys.command(["W", "ArrowUp"], []).velocity == (1.0, 0.0)  # clipped, case-insensitive
    assert keys.command(["w", "s", "a"], []).velocity == (0.0, 1.0)
    assert keys.command([], []).velocity == (0.0, 0.0)


def test_presses_fire_actions_once_per_tick_and_axes_win_key_conflicts() -> None:
    grid = KeyMap.for_world((), ("up", "down", "left", "right", "mode_next", "mode:1", "mode:2"))
    assert grid.command([], ["ArrowUp", "w", "d", "2"]).actions == ("up", "right", "mode:2")
    mixed = KeyMap.for_world(("x", "y"), ("up", "mode_next"))
    assert "w" in mixed.held and "w" not in mixed.pressed
    assert mixed.command([], [" "]).actions == ("mode_next",)


def test_trial_overrides_and_their_errors() -> None:
    keys = KeyMap.for_world(
        ("linear", "angular"), ("mode_next",), {"i": "+linear", "w": "mode_next"}
    )
    assert keys.command(["i"], ["w"]).velocity == (1.0, 0.0)
    assert keys.command(["i"], ["w"]).actions == ("mode_next",)
    assert keys.describe()["i"] == "+linear"
    with pytest.raises(ValueError, match=r"keyMap\['x'\]"):
        KeyMap.for_world(("linear",), (), {"x": "+jump"})
