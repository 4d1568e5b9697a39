"""The true mapping f, its inverse, and phi_m -> Command (Sec. 3.1.2, Fig. 4.1)."""

from __future__ import annotations

import pytest

from stimuli.interfaces.devices import preset
from stimuli.interfaces.mapping import (
    NONE,
    CommandMapper,
    ControlMapping,
    ProportionalMapping,
    task_actions,
)
from stimuli.interfaces.modes import ModeSet, ModeSwitching
from stimuli.worlds.base import Command
from stimuli.worlds.point_robot import PointRobotModes

SNP = preset("sip-and-puff", "point-robot")


def test_f_and_its_inverse() -> None:
    f = SNP.mapping
    for a in f.task_actions:
        assert f.inverse(f.f(a)) == a
    assert f.inverse(NONE) is None and f.inverse(None) is None
    with pytest.raises(KeyError):
        f.inverse("blink")
    with pytest.raises(KeyError):
        f.f("jump")
    assert ControlMapping.from_json(f.to_json()) == f
    # A = A_q x A_m of Sec. 3.1.2 for the 1-D sip-and-puff under bidirectional switching.
    assert task_actions(SNP.switching) == f.task_actions
    uni = ModeSwitching(3, "unidirectional-cyclic")
    assert task_actions(uni) == ("move_pos", "move_neg", "mode_next")


def test_f_must_be_injective_and_keep_none_free() -> None:
    with pytest.raises(ValueError, match="injective"):
        ControlMapping.from_dict({"move_pos": "soft_puff", "move_neg": "soft_puff"})
    with pytest.raises(ValueError, match="not in Phi"):
        ControlMapping.from_dict({"move_pos": "soft_puff"}, ("soft_sip",))
    with pytest.raises(ValueError, match="reserved"):
        ControlMapping.from_dict({"move_pos": NONE})


def test_proportional_mapping_round_trip_and_dead_zone() -> None:
    stick = ProportionalMapping(2, deadzone=0.1, gain=1.0)
    for v in (-1.0, -0.5, -0.01, 0.0, 0.3, 1.0):
        (back, other) = stick.to_task(stick.to_interface([v]))
        assert back == pytest.approx(v) and other == 0.0
    assert stick.to_task([0.1, -0.05]) == (0.0, 0.0)  # inside the dead zone
    assert stick.to_task([0.55, -1.0]) == pytest.approx((0.5, -1.0))  # rescaled past it
    assert stick.to_interface([3.0]) == (1.0, 0.0)  # beyond what full deflection gives
    with pytest.raises(ValueError, match="2 axes"):
        stick.to_task([0.0, 0.0, 0.0])


def test_measured_actions_become_world_commands() -> None:
    mapper = SNP.command_mapper(speed=0.5)
    assert mapper.command("soft_puff", 2) == Command((0.0, 0.0, 0.5), ())
    assert mapper.command("soft_sip", 0) == Command((-0.5, 0.0, 0.0), ())
    assert mapper.command("hard_puff", 1) == Command((0.0, 0.0, 0.0), ("mode_next",))
    assert mapper.command("hard_sip", 1) == Command((0.0, 0.0, 0.0), ("mode_prev",))
    assert mapper.command(NONE, 1) == Command((0.0, 0.0, 0.0), ())


def test_joystick_deflection_drives_the_active_modes_dimensions_in_order() -> None:
    stick = preset("joystick-2axis", "arm-6dof")  # mode 2 is (yaw, pitch), Fig. 5.5
    mapper = stick.command_mapper()
    command = mapper.command("button:3", 2, deflection=(1.0, -1.0))
    assert command.velocity == (0.0, 0.0, 0.0, 0.0, -1.0, 1.0)
    assert command.actions == ("mode:3",)
    one_d = mapper.command(None, 3, deflection=(1.0, 1.0))  # mode 3 is roll only
    assert one_d.velocity == (0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="proportional"):
        SNP.command_mapper().command("soft_puff", 0, deflection=(1.0,))


def test_mapper_checks_f_against_the_modes_and_the_paradigm() -> None:
    wide = ModeSet.from_axes(("x", "y"), [["x", "y"]])
    with pytest.raises(ValueError, match="1-D modes"):
        CommandMapper(wide, ModeSwitching(1), ControlMapping.from_dict({"move_pos": "soft_puff"}))
    uni = ModeSwitching(3, "unidirectional-cyclic")
    with pytest.raises(ValueError, match="does not offer"):
        CommandMapper(SNP.modes, uni, SNP.mapping)


def test_sip_and_puff_drives_the_point_robot_world() -> None:
    world = PointRobotModes.from_spec(
        {"goals": [{"x": 0.9, "y": 0.9}], "start": {"x": 0.5, "y": 0.5}, "initialMode": 0}
    )
    mapper = SNP.command_mapper()
    world.step(mapper.command("soft_puff", world.mode), 1.0)
    assert world.x == pytest.approx(0.5 + world.spec.maxLinearSpeed) and world.y == 0.5
    world.step(mapper.command("hard_sip", world.mode), 0.1)  # modePrev wraps to {theta}
    assert world.mode == 2
    world.step(mapper.command("soft_sip", world.mode), 1.0)
    assert world.theta == pytest.approx(-world.spec.maxAngularSpeed)
