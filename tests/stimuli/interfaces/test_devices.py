"""Interfaces (Table 4.1, Sec. 3.1.1) and their presets (Sec. 3.1.2, Fig. 5.5, Table 7.2)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import get_args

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
from stimuli.interfaces.modes import ControlMode, ModeSwitching
from stimuli.specs import arm6
from stimuli.specs.point_robot import PointRobotModesSpec

# The dissertation's control-mapping tables as printed, mode 1 first: v and omega are the end
# effector's translational and rotational velocities (Fig. 5.5's caption).
FIG_5_5 = {  # Sec. 5.5, "Control Mappings" of Fig. 5.5
    "head-array": ["v_x", "v_y", "v_z", "omega_z", "omega_y", "omega_x", "gripper"],
    "joystick-2axis": ["v_x, v_y", "v_x, v_z", "omega_z, omega_y", "omega_x", "gripper"],
}
TABLE_7_2 = {  # Sec. 7.2.6, "Operational paradigms for the teleoperation interface"
    "3d": ["v_x, v_y, v_z", "omega_x, omega_y, omega_z"],
    "2d": ["v_x, v_y", "v_x, v_z", "omega_x, omega_y", "omega_z"],
}
#: The dissertation's symbols as K's names (Sec. 5.5: "the 6D Cartesian velocity").
SYMBOLS = {
    "v_x": "x",
    "v_y": "y",
    "v_z": "z",
    "omega_x": "roll",
    "omega_y": "pitch",
    "omega_z": "yaw",
    "gripper": GRIPPER,
}
GOALS = [{"position": [0.4, 0.0, 0.2]}]


def printed(column: list[str]) -> list[tuple[str, ...]]:
    """A printed column of modes as tuples of K's names, in the printed order."""
    return [tuple(SYMBOLS[s.strip()] for s in row.split(",")) for row in column]


def axes(modes: Iterable[ControlMode | arm6.Arm6Mode]) -> list[tuple[str, ...]]:
    return [tuple(m.axes) for m in modes]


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
    assert head.modes.n_modes == 7  # Fig. 5.5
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
    assert stick.modes.n_modes == 5  # Fig. 5.5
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


def test_arm_presets_are_the_dissertations_tables() -> None:
    assert ROBOTS["arm-6dof"] == tuple(
        SYMBOLS[s] for s in ("v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z")
    )
    for interface, column in FIG_5_5.items():
        chosen = preset(interface, "arm-6dof", gripper=True)
        assert axes(chosen.modes.modes) == printed(column), interface
    for variant, column in TABLE_7_2.items():
        chosen = preset("joystick-3axis", "arm-6dof", variant=variant)
        assert axes(chosen.modes.modes) == printed(column), variant
    # Sec. 3.1.2 builds one 1-D mode per dimension for the sip-and-puff; no 6-D order is given.
    snp = preset("sip-and-puff", "arm-6dof", gripper=True)
    assert axes(snp.modes.modes) == printed(FIG_5_5["head-array"])


def test_default_paradigms_are_the_dissertations() -> None:
    # Sec. 3.1.1: "joysticks utilize this paradigm [direct], in which each control mode is
    # assigned to a single button"; Sec. 5.5: "The back switch was used to cycle between the
    # different control modes"; Sec. 3.1.2: hard puff/hard sip are modeNext/modePrev.
    assert INTERFACES["joystick-2axis"].default_paradigm == "direct"
    assert INTERFACES["joystick-3axis"].default_paradigm == "direct"
    assert INTERFACES["head-array"].default_paradigm == "unidirectional-cyclic"
    assert INTERFACES["sip-and-puff"].default_paradigm == "bidirectional-cyclic"


def test_the_arm_spec_takes_its_tables_and_paradigms_from_the_devices() -> None:
    expected = {
        "joystick-2axis": (printed(FIG_5_5["joystick-2axis"])[:-1], "direct"),
        "head-array": (printed(FIG_5_5["head-array"])[:-1], "unidirectional-cyclic"),
        "joystick-3axis-2d": (printed(TABLE_7_2["2d"]), "direct"),
        "joystick-3axis-3d": (printed(TABLE_7_2["3d"]), "direct"),
        "sip-and-puff": (printed(FIG_5_5["head-array"])[:-1], "bidirectional-cyclic"),
        "full": ([arm6.ARM6_AXES], "direct"),
    }
    assert set(expected) == set(get_args(arm6.Interface))
    for interface, (table, paradigm) in expected.items():
        spec = arm6.Arm6DofSpec.model_validate({"goals": GOALS, "interface": interface})
        assert axes(spec.control_modes()) == table, interface  # the gripper is left out
        assert spec.mode_switching() == paradigm, interface
    assert ROBOTS["arm-6dof"] == arm6.ARM6_AXES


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
