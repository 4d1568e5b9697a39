"""Raw device samples -> the world's command or phi_m (Table 4.1, Fig. 5.5, Table 7.2): the
radial dead zone, axis inversion, mode order, one hard action per breath, button edges and
remapped keys."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import pytest

from stimuli.interfaces.device_input import (
    Breath,
    JoystickInput,
    Sample,
    SwitchInput,
    radial_dead_zone,
)
from stimuli.interfaces.devices import ROBOTS, mode_table
from stimuli.interfaces.mapping import NONE
from stimuli.interfaces.modes import Paradigm
from stimuli.interfaces.sip_and_puff import SipPuffThresholds
from stimuli.specs.input_device import DEVICES, fit_input

POINT = ROBOTS["point-robot"]
ARM = ROBOTS["arm-6dof"]
POINT_1D: list[list[str]] = [["x"], ["y"], ["theta"]]


def reader(
    spec: dict[str, Any],
    modes: Sequence[Sequence[str]],
    paradigm: Paradigm,
    dimensions: Sequence[str] = POINT,
) -> Any:
    device = DEVICES[spec["device"]].model_validate(spec)
    return device.reader(dimensions, modes, paradigm)


def velocity(reading: Any) -> tuple[float, ...]:
    return tuple(round(v, 6) for v in reading.command.velocity)


# -- the joystick --------------------------------------------------------------------------------


def test_the_dead_zone_is_radial_and_rescaled_beyond_its_rim() -> None:
    assert radial_dead_zone((0.1, 0.1), 0.15) == (0.0, 0.0)  # |a| = 0.141: the centre
    # A push along the diagonal keeps its direction (a per-axis dead zone of 0.15 would read
    # (0.12, 0.14) as (0, 0) on x and move y alone).
    x, y = radial_dead_zone((0.12, 0.5), 0.15)
    assert x > 0 and y / x == pytest.approx(0.5 / 0.12)
    magnitude = (math.hypot(0.12, 0.5) - 0.15) / 0.85
    assert math.hypot(x, y) == pytest.approx(magnitude)
    # Continuous from 0 at the rim to 1 at full deflection; a square pad's corner is capped.
    assert math.hypot(*radial_dead_zone((0.15 + 1e-9, 0.0), 0.15)) == pytest.approx(0.0, abs=1e-8)
    assert radial_dead_zone((0.0, -1.0), 0.15) == pytest.approx((0.0, -1.0))
    assert math.hypot(*radial_dead_zone((1.0, 1.0), 0.15)) == pytest.approx(1.0)
    assert radial_dead_zone((0.1,), 0.15) == (0.0,)  # a twist axis on its own
    assert radial_dead_zone((-0.575,), 0.15) == pytest.approx((-0.5,))


def test_the_gamepads_y_axis_is_inverted_so_forward_is_positive() -> None:
    stick = reader(
        {"device": "gamepad-joystick", "deadZone": 0.0}, [["x", "y"], ["theta"]], "direct"
    )
    # The Gamepad API reads a stick pushed forward and right as (+, -).
    forward_right = stick.read(Sample(axes=[0.6, -0.8]), 0)
    assert velocity(forward_right) == (0.6, 0.8, 0.0)
    flipped = reader(
        {"device": "gamepad-joystick", "deadZone": 0.0, "invert": [True, False]},
        [["x", "y"], ["theta"]],
        "direct",
    )
    assert velocity(flipped.read(Sample(axes=[0.6, -0.8]), 0)) == (-0.6, -0.8, 0.0)


@pytest.mark.parametrize(
    ("interface", "variant", "mode", "raw", "expected"),
    [
        # Fig. 5.5, 2-axis joystick: {v_x, v_y}, {v_x, v_z}, {omega_z, omega_y}, {omega_x}.
        ("joystick-2axis", None, 0, [0.5, -0.25], {"x": 0.5, "y": 0.25}),
        ("joystick-2axis", None, 1, [0.5, -0.25], {"x": 0.5, "z": 0.25}),
        ("joystick-2axis", None, 2, [0.5, -0.25], {"yaw": 0.5, "pitch": 0.25}),
        ("joystick-2axis", None, 3, [0.5, -0.25], {"roll": 0.5}),  # axis 1 drives nothing
        # Table 7.2, 2D paradigm: {v_x, v_y}, {v_x, v_z}, {omega_x, omega_y}, {omega_z}.
        ("joystick-3axis", "2d", 2, [0.5, -0.25], {"roll": 0.5, "pitch": 0.25}),
        ("joystick-3axis", "2d", 3, [-0.5, 0.0], {"yaw": -0.5}),
        # Table 7.2, 3D paradigm: {v_x, v_y, v_z}, {omega_x, omega_y, omega_z}; the twist last.
        ("joystick-3axis", "3d", 0, [0.5, -0.25, 0.75], {"x": 0.5, "y": 0.25, "z": 0.75}),
        ("joystick-3axis", "3d", 1, [0.0, 0.0, -0.75], {"yaw": -0.75}),
    ],
)
def test_the_axes_drive_the_active_modes_dimensions_in_mode_order(
    interface: str, variant: str | None, mode: int, raw: list[float], expected: dict[str, float]
) -> None:
    modes = [list(m) for m in mode_table(interface, "arm-6dof", variant)]
    axes = [0, 1, 2] if interface == "joystick-3axis" and variant == "3d" else [0, 1]
    stick = reader(
        {"device": "gamepad-joystick", "deadZone": 0.0, "axes": axes}, modes, "direct", ARM
    )
    reading = stick.read(Sample(axes=raw), mode)
    assert velocity(reading) == tuple(expected.get(axis, 0.0) for axis in ARM)
    assert reading.command.actions == ()


def test_the_gamepad_axis_indices_pick_the_joysticks_axes() -> None:
    stick = reader(
        {"device": "gamepad-joystick", "deadZone": 0.0, "axes": [3, 2, 5], "invert": [False] * 3},
        [["x", "y", "theta"]],
        "direct",
    )
    assert velocity(stick.read(Sample(axes=[0.9, 0.9, 0.1, 0.2, 0.0, -0.3]), 0)) == (0.2, 0.1, -0.3)
    # A short or non-finite message reads as the centre on the missing axes.
    assert velocity(stick.read(Sample(axes=[0.0, 0.0, 0.1, math.nan]), 0)) == (0.0, 0.1, 0.0)


def test_mode_buttons_are_edge_triggered_and_frozen_while_input_is_stale() -> None:
    modes = [list(m) for m in mode_table("joystick-2axis", "arm-6dof")]
    stick = reader({"device": "gamepad-joystick"}, modes, "direct", ARM)
    up, one = [False, False], [False, True]
    actions = [stick.read(Sample(buttons=b), 0).command.actions for b in (up, one, one, one, up)]
    assert actions == [(), ("mode:1",), (), (), ()]
    assert stick.read(Sample(buttons=one), 0).measured == "button:1"
    # Held through a stale stretch (no input, robot stopped) and still held after: no repeat.
    stale = stick.read(Sample(axes=[1.0, 0.0], buttons=up, stale=True), 0)
    assert stale.command.actions == () and velocity(stale) == (0.0,) * 6
    assert stick.read(Sample(buttons=one), 0).command.actions == ()
    assert stick.read(Sample(buttons=[True, False]), 0).command.actions == ("mode:0",)


def test_cyclic_mode_buttons_and_keyboard_stand_ins() -> None:
    stick = reader({"device": "gamepad-joystick"}, [["x", "y"], ["theta"]], "bidirectional-cyclic")
    assert stick.read(Sample(buttons=[True]), 0).command.actions == ("mode_next",)
    assert stick.read(Sample(buttons=[False, True]), 0).command.actions == ("mode_prev",)
    held = stick.read(Sample(held=["ArrowUp", "A"]), 0)  # letters match whatever the case
    assert velocity(held) == (-1.0, 1.0, 0.0)
    assert stick.read(Sample(pressed=[" "]), 0).command.actions == ("mode_next",)
    remapped = reader(
        {"device": "gamepad-joystick", "keys": {"j": "+1", "Enter": "mode_prev"}},
        [["x", "y"], ["theta"]],
        "bidirectional-cyclic",
    )
    assert velocity(remapped.read(Sample(held=["j", "ArrowUp"]), 0)) == (0.0, 1.0, 0.0)
    assert remapped.read(Sample(pressed=["Enter", " "]), 0).command.actions == ("mode_prev",)
    assert remapped.keys() == {"j": "+axis 1", "Enter": "mode_prev"}


def test_a_joystick_reader_checks_its_wiring() -> None:
    stick = reader({"device": "gamepad-joystick"}, [["x", "y"], ["theta"]], "direct")
    assert isinstance(stick, JoystickInput)
    with pytest.raises(ValueError, match="3 axes"):
        JoystickInput(stick.mapper, [0, 1, 2], [False] * 3, 0.1, {}, {})
    with pytest.raises(ValueError, match="1 inversions"):
        JoystickInput(stick.mapper, [0, 1], [False], 0.1, {}, {})


# -- the sip-and-puff on a pressure axis ---------------------------------------------------------


def breath(peak: float) -> list[float]:
    """One breath (a puff for a positive ``peak``, a sip for a negative one): rise through the
    soft band, hold above hard, release through the soft band to rest."""
    size, sign = abs(peak), math.copysign(1.0, peak)
    return [sign * p for p in (0.02, 0.2, 0.45, size, size, 0.9 * size, 0.5, 0.3, 0.12, 0.06, 0)]


def test_one_hard_breath_gives_one_hard_action_and_no_soft_tail() -> None:
    gate = Breath(0, False, SipPuffThresholds(), release=0.05)
    measured = [gate.update(p)[1] for p in breath(0.8)]
    assert measured.count("hard_puff") == 1
    # The rise reads soft (the classifier cannot know yet); the fall is the same breath.
    assert measured == [NONE, "soft_puff", "soft_puff", "hard_puff", *[NONE] * 7]
    bands = [gate.update(p)[0] for p in breath(-0.8)]
    assert bands[3:5] == ["hard_sip", "hard_sip"] and bands[7] == "soft_sip"


def test_a_breath_must_fall_below_the_release_level_before_the_next_hard_action() -> None:
    gate = Breath(0, False, SipPuffThresholds(), release=0.05)
    # Up to hard, down to 0.2 (soft, above the release level), up again: still one breath.
    measured = [gate.update(p)[1] for p in (0.3, 0.7, 0.2, 0.7, 0.2, 0.04, 0.3, 0.7)]
    assert measured == ["soft_puff", "hard_puff", NONE, NONE, NONE, NONE, "soft_puff", "hard_puff"]
    with pytest.raises(ValueError, match="release"):
        Breath(0, False, SipPuffThresholds(), release=0.2)


def test_a_pressure_trial_moves_on_soft_breaths_and_switches_once_per_hard_one() -> None:
    snp = reader({"device": "gamepad-pressure", "axis": 2}, POINT_1D, "bidirectional-cyclic")
    assert isinstance(snp, SwitchInput)
    soft = snp.read(Sample(axes=[0.0, 0.0, 0.25]), 1)
    assert soft.measured == "soft_puff" and velocity(soft) == (0.0, 1.0, 0.0)
    assert soft.log == {"classified": "soft_puff", "measured": "soft_puff"}
    sip = snp.read(Sample(axes=[0.0, 0.0, -0.25]), 2)
    assert velocity(sip) == (0.0, 0.0, -1.0)
    readings = [snp.read(Sample(axes=[0.0, 0.0, p]), 0) for p in breath(-0.9)]
    assert [r.command.actions for r in readings].count(("mode_prev",)) == 1
    hard = next(r for r in readings if r.command.actions)
    assert velocity(hard) == (0.0, 0.0, 0.0)  # a mode switch moves nothing
    # Stale: the last message's pressure is not read; the robot stops.
    stale = snp.read(Sample(axes=[0.0, 0.0, 0.25], stale=True), 0)
    assert stale.measured == NONE and velocity(stale) == (0.0, 0.0, 0.0)
    assert "classified" not in stale.log


def test_an_inverted_pressure_axis_and_the_pressure_field() -> None:
    snp = reader({"device": "gamepad-pressure", "invert": True}, POINT_1D, "bidirectional-cyclic")
    assert snp.read(Sample(axes=[0.25]), 0).measured == "soft_sip"
    # A message without axes may carry the signed pressure itself.
    assert snp.read(Sample(pressure=0.25), 0).measured == "soft_puff"
    custom = reader(
        {
            "device": "gamepad-pressure",
            "thresholds": {"sip": {"soft": 0.05, "softLimit": 0.15, "hard": 0.3}, "release": 0.02},
        },
        POINT_1D,
        "bidirectional-cyclic",
    )
    assert custom.read(Sample(axes=[-0.35]), 0).measured == "hard_sip"  # sips are weaker
    assert custom.read(Sample(axes=[0.35]), 0).measured == NONE  # still the same breath?
    assert custom.read(Sample(axes=[0.01]), 0).measured == NONE
    assert custom.read(Sample(axes=[0.35]), 0).measured == "soft_puff"


# -- buttons and keys ----------------------------------------------------------------------------


def test_head_array_buttons_hold_to_move_and_press_to_switch() -> None:
    head = reader({"device": "buttons"}, POINT_1D, "unidirectional-cyclic")
    left, back, both = [True], [False, False, True], [True, False, True]
    assert velocity(head.read(Sample(buttons=left), 0)) == (1.0, 0.0, 0.0)
    assert velocity(head.read(Sample(buttons=left), 0)) == (1.0, 0.0, 0.0)  # a level
    assert velocity(head.read(Sample(buttons=[False, True]), 0)) == (-1.0, 0.0, 0.0)
    switched = [head.read(Sample(buttons=b), 0) for b in (back, back, both, both)]
    assert [r.command.actions for r in switched] == [("mode_next",), (), (), ()]
    assert [r.measured for r in switched] == ["back", NONE, "left", "left"]


def test_events_in_one_tick_are_measured_on_the_ticks_after() -> None:
    snp = reader(
        {
            "device": "buttons",
            "interface": "sip-and-puff",
            "map": {"button:0": "soft_puff", "button:1": "soft_sip", "button:3": "hard_puff"},
        },
        POINT_1D,
        "unidirectional-cyclic",
    )
    first = snp.read(Sample(buttons=[False, False, False, True], pressed=[" "]), 0)
    second = snp.read(Sample(buttons=[False, False, False, True], held=["ArrowUp"]), 0)
    third = snp.read(Sample(held=["ArrowUp"]), 0)
    assert [r.measured for r in (first, second, third)] == ["hard_puff", "hard_puff", "soft_puff"]
    assert first.command.actions == second.command.actions == ("mode_next",)
    # Hard sip triggers nothing under unidirectional switching, and has no key in the help.
    assert snp.read(Sample(pressed=["n"]), 0).command == snp.read(Sample(), 0).command
    shown = snp.keys()
    assert "n" not in shown and shown[" "] == "hard puff"


def test_remapped_keys_replace_the_emulation() -> None:
    keys = reader(
        {"device": "keys", "keys": {"J": "soft_puff", "k": "soft_sip", "l": "hard_puff"}},
        POINT_1D,
        "unidirectional-cyclic",
    )
    assert keys.read(Sample(held=["j"]), 0).measured == "soft_puff"
    assert keys.read(Sample(held=["ArrowUp"]), 0).measured == NONE  # the emulation's key
    assert keys.read(Sample(held=["k"]), 1).command.velocity == (0.0, -1.0, 0.0)
    assert keys.read(Sample(pressed=["L"]), 0).command.actions == ("mode_next",)
    assert keys.read(Sample(held=["l"]), 0).measured == NONE  # an event is a press, not a hold
    assert keys.keys() == {"j": "soft puff", "k": "soft sip", "l": "hard puff"}


def test_the_reader_fills_the_same_defaults_as_the_trial() -> None:
    spec = DEVICES["buttons"].model_validate({"device": "buttons", "interface": "sip-and-puff"})
    fitted = fit_input(spec, POINT_1D, "bidirectional-cyclic", None)  # type: ignore[arg-type]
    assert fitted is not None and fitted.model_dump()["map"] == {
        "button:0": "soft_puff",
        "button:1": "soft_sip",
        "button:2": "hard_puff",
        "button:3": "hard_sip",
    }
    snp = spec.reader(POINT, POINT_1D, "bidirectional-cyclic")
    assert snp.read(Sample(buttons=[False, False, False, True]), 0).command.actions == (
        "mode_prev",
    )
    with pytest.raises(ValueError, match=r"input\.interface: a head array has no switch"):
        DEVICES["buttons"].model_validate({"device": "buttons"}).reader(
            POINT, POINT_1D, "bidirectional-cyclic"
        )


def test_chapter_4s_layer_takes_phi_m_from_an_attached_device() -> None:
    from stimuli.shared_control.interface_layer import InterfaceAssist
    from stimuli.specs.shared_control import InterfaceSpec

    snp = reader(
        {"device": "gamepad-pressure", "keys": {"j": "soft_puff"}},
        POINT_1D,
        "unidirectional-cyclic",
    )
    layer = InterfaceAssist(InterfaceSpec(), 3, "unidirectional-cyclic", None)
    layer.attach(snp)
    assert layer.keys() == {"j": "soft puff"}
    snp.read(Sample(axes=[-0.25]), 0)
    # The device's measurement, not the emulation keys or the message's pressure field.
    assert layer.measure(["ArrowUp"], [" "], 0.9) == "soft_sip"
    for p in breath(-0.8):  # hard sip: Phi holds it, but f does not use it (unidirectional)
        snp.read(Sample(axes=[p]), 0)
        assert layer.measure([], [], None) in ("soft_sip", NONE)
