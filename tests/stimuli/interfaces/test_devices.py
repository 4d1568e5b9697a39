"""Interfaces (Table 4.1, Sec. 3.1.1) and their presets (Sec. 3.1.2, Table 5.5, Table 7.2)."""

from __future__ import annotations

import pytest

from stimuli.interfaces.devices import (
    GRIPPER,
    HEAD_ARRAY_ACTIONS,
    INTERFACES,
    ROBOTS,
    SIP_AND_PUFF_ACTIONS,
    default_mapping,
    preset,
)
from stimuli.interfaces.modes import ModeSwitching
from stimuli.specs import arm6
from stimuli.specs.point_robot import PointRobotModesSpec


def test_dimensionality_and_interface_level_actions() -> None:
    assert INTERFACES["sip-and-puff"].dimensionality == 1
    assert set(INTERFACES["sip-and-puff"].discrete_actions) == {
        "soft_puff",
        "soft_sip",
        "hard_puff",
        "hard_sip",
    }
    assert INTERFACES["head-array"].discrete_actions == ("left", "right", "back")
    assert INTERFACES["joystick-2axis"].dimensionality == 2
    assert INTERFACES["joystick-2axis"].proportional_axes == 2
    assert INTERFACES["joystick-3axis"].proportional_axes == 3
    assert INTERFACES["keyboard"].dimensionality is None


def test_sip_and_puff_mapping_of_section_3_1_2() -> None:
    snp = preset("sip-and-puff", "point-robot")
    assert dict(snp.mapping.pairs) == {
        "move_pos": "soft_puff",
        "move_neg": "soft_sip",
        "mode_next": "hard_puff",
        "mode_prev": "hard_sip",
    }
    assert snp.switching.paradigm == "bidirectional-cyclic"
    assert [m.axes for m in snp.modes.modes] == [("x",), ("y",), ("theta",)]
    # Unidirectional switching leaves hard sip without a meaning.
    uni = default_mapping("sip-and-puff", ModeSwitching(3, "unidirectional-cyclic"))
    assert uni.inverse("hard_sip") is None and uni.interface_actions == SIP_AND_PUFF_ACTIONS


def test_head_array_cycles_with_the_back_switch() -> None:
    head = preset("head-array", "arm-6dof", gripper=True)
    assert head.switching.paradigm == "unidirectional-cyclic"
    assert head.modes.n_modes == 7  # Table 5.5
    assert head.modes.modes[-1].axes == (GRIPPER,)
    assert dict(head.mapping.pairs) == {
        "move_pos": "left",
        "move_neg": "right",
        "mode_next": "back",
    }
    assert head.mapping.interface_actions == HEAD_ARRAY_ACTIONS
    with pytest.raises(ValueError, match="no switch"):
        preset("head-array", "point-robot", paradigm="bidirectional-cyclic")


def test_joysticks_switch_modes_with_one_button_each() -> None:
    stick = preset("joystick-2axis", "arm-6dof", gripper=True)
    assert stick.modes.n_modes == 5  # Table 5.5
    assert stick.switching.paradigm == "direct"
    assert stick.mapping.f("mode:4") == "button:4"
    assert stick.proportional is not None and stick.proportional.n_axes == 2
    three_d = preset("joystick-3axis", "arm-6dof")
    two_d = preset("joystick-3axis", "arm-6dof", variant="2d")
    assert [m.axes for m in three_d.modes.modes] == [("x", "y", "z"), ("roll", "pitch", "yaw")]
    assert two_d.modes.n_modes == 4  # Table 7.2
    single = preset("joystick-3axis", "point-robot")
    assert single.modes.n_modes == 1 and single.mapping.pairs == ()
    cyclic = default_mapping("joystick-2axis", ModeSwitching(4, "bidirectional-cyclic"))
    assert dict(cyclic.pairs) == {"mode_next": "button:0", "mode_prev": "button:1"}


def test_arm_presets_are_the_arm_specs_tables() -> None:
    names = {
        ("joystick-2axis", None): "joystick-2axis",
        ("head-array", None): "head-array",
        ("sip-and-puff", None): "sip-and-puff",
        ("joystick-3axis", "3d"): "joystick-3axis-3d",
        ("joystick-3axis", "2d"): "joystick-3axis-2d",
    }
    for (interface, variant), spec_name in names.items():
        chosen = preset(interface, "arm-6dof", variant=variant)
        assert chosen.modes.dimensions == arm6.ARM6_AXES
        assert tuple(m.axes for m in chosen.modes.modes) == arm6.MODE_TABLES[spec_name]
        assert chosen.switching.paradigm == arm6.DEFAULT_SWITCHING[spec_name], spec_name


def test_point_robot_presets_follow_the_spec_defaults() -> None:
    spec = PointRobotModesSpec.model_validate({"goals": [{"x": 0.5, "y": 0.5}]})
    for interface in ("sip-and-puff", "keyboard"):
        chosen = preset(interface, "point-robot")
        assert chosen.modes.dimensions == ROBOTS["point-robot"]
        assert [list(m.axes) for m in chosen.modes.modes] == [m.axes for m in spec.modes]
        assert chosen.switching.paradigm == spec.modeSwitching
        assert chosen.switching.actions == spec.mode_actions()


def test_every_preset_respects_d_and_builds_a_command_mapper() -> None:
    for interface, device in INTERFACES.items():
        for robot in ROBOTS:
            chosen = preset(interface, robot)
            if device.dimensionality is not None:
                assert all(len(m.axes) <= device.dimensionality for m in chosen.modes.modes)
            chosen.command_mapper()  # validates f against M and Delta


def test_preset_errors() -> None:
    with pytest.raises(ValueError, match="gripper"):
        preset("sip-and-puff", "point-robot", gripper=True)
    with pytest.raises(ValueError, match="variants"):
        preset("joystick-3axis", "arm-6dof", variant="4d")
    with pytest.raises(ValueError, match="unknown interface"):
        preset("brain", "arm-6dof")
    with pytest.raises(ValueError, match="direct"):
        preset("sip-and-puff", "point-robot", paradigm="direct")
