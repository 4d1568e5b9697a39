"""The control interfaces and their presets per robot (dissertation Sec. 3.1.1, Table 4.1,
Fig. 5.5, Table 7.2).

Each interface is characterised by its dimensionality d ("the maximum number of controllable
dimensions that can be simultaneously activated") and its interface-level actions Phi
(Sec. 3.1.1, Table 4.1):

- ``sip-and-puff``: d = 1; soft puff, soft sip, hard puff, hard sip (the analog pressure
  behind them is classified by ``stimuli.interfaces.sip_and_puff``);
- ``head-array``: switch-based head array, d = 1; left, right and back switches (Sec. 5.5);
- ``joystick-2axis``: d = 2; a proportional deflection (Table 4.1's "push joystick at an angle
  theta_joy") plus one button per mode;
- ``joystick-3axis``: d = 3 (deflection and twist) plus buttons (Sec. 7.2.6);
- ``keyboard``: this platform's stand-in for the others in crowdsourced trials: held keys
  drive any number of axes (``stimuli.interfaces.keyboard.KeyMap``), pressed keys switch modes.

``preset(interface, robot)`` gives an interface's default control modes M, paradigm Delta and
true mapping f for a robot: the point robot, K = (x, y, theta) (chapters 4 and 6), or the 6-DoF
arm's end effector, K = (x, y, z, roll, pitch, yaw) = (v_x, v_y, v_z, omega_x, omega_y,
omega_z) (Sec. 5.5, Sec. 7.2.6), with ``gripper=True`` adding the gripper dimension of
Fig. 5.5. This module is the one home of the dissertation's mode tables (``mode_table``) and
default paradigms (``ControlInterface.default_paradigm``): ``stimuli.specs.arm6`` takes its
``interface`` tables from here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from stimuli.interfaces.mapping import (
    MOVE_NEG,
    MOVE_POS,
    CommandMapper,
    ControlMapping,
    ProportionalMapping,
)
from stimuli.interfaces.modes import (
    MODE_NEXT,
    MODE_PREV,
    ModeSet,
    ModeSwitching,
    Paradigm,
    parse_direct,
)

SOFT_PUFF = "soft_puff"
SOFT_SIP = "soft_sip"
HARD_PUFF = "hard_puff"
HARD_SIP = "hard_sip"
#: Phi of the sip-and-puff, in Table 4.1's order.
SIP_AND_PUFF_ACTIONS: tuple[str, str, str, str] = (SOFT_PUFF, SOFT_SIP, HARD_PUFF, HARD_SIP)
HEAD_LEFT = "left"
HEAD_RIGHT = "right"
HEAD_BACK = "back"
#: Phi of the switch-based head array (Table 4.1).
HEAD_ARRAY_ACTIONS: tuple[str, str, str] = (HEAD_LEFT, HEAD_RIGHT, HEAD_BACK)
BUTTON_PREFIX = "button:"
#: Keyboard keys for the cyclic mode switches (``stimuli.interfaces.keyboard.ACTION_KEYS``).
KEY_MODE_NEXT = " "
KEY_MODE_PREV = "n"

InterfaceName = Literal[
    "sip-and-puff", "head-array", "joystick-2axis", "joystick-3axis", "keyboard"
]
RobotName = Literal["point-robot", "arm-6dof"]
#: K per robot, in ``Command.velocity`` order (``stimuli.worlds.point_robot.AXES``,
#: ``stimuli.specs.arm6.ARM6_AXES``).
ROBOTS: dict[str, tuple[str, ...]] = {
    "point-robot": ("x", "y", "theta"),
    "arm-6dof": ("x", "y", "z", "roll", "pitch", "yaw"),
}
GRIPPER = "gripper"


def button(k: int) -> str:
    """The interface-level action of pressing button ``k`` (``"button:<k>"``)."""
    return f"{BUTTON_PREFIX}{k}"


@dataclass(frozen=True)
class ControlInterface:
    """An interface's d, its fixed discrete interface-level actions and its proportional axes.

    ``dimensionality`` ``None`` means no limit (the keyboard). ``discrete_actions`` are the
    switches an interface always has; joysticks' buttons (one per mode, ``button:<k>``) and the
    keyboard's mode keys are added by each preset's f. ``proportional_axes`` counts the axes
    that deflect continuously (0 for switch interfaces).
    """

    name: str
    dimensionality: int | None
    discrete_actions: tuple[str, ...]
    proportional_axes: int
    default_paradigm: Paradigm
    source: str


INTERFACES: dict[str, ControlInterface] = {
    "sip-and-puff": ControlInterface(
        "sip-and-puff",
        1,
        SIP_AND_PUFF_ACTIONS,
        0,
        "bidirectional-cyclic",
        "Sec. 3.1.2 (hard puff/hard sip as modeNext/modePrev), Table 4.1",
    ),
    "head-array": ControlInterface(
        "head-array",
        1,
        HEAD_ARRAY_ACTIONS,
        0,
        "unidirectional-cyclic",
        "Sec. 5.5 ('The back switch was used to cycle between the different control modes')",
    ),
    "joystick-2axis": ControlInterface(
        "joystick-2axis",
        2,
        (),
        2,
        "direct",
        "Sec. 5.5 (five modes 'accessed via button presses'), Sec. 3.1.1",
    ),
    "joystick-3axis": ControlInterface(
        "joystick-3axis", 3, (), 3, "direct", "Sec. 7.2.6, Table 7.2"
    ),
    "keyboard": ControlInterface(
        "keyboard",
        None,
        (KEY_MODE_NEXT, KEY_MODE_PREV),
        0,
        "bidirectional-cyclic",
        "this platform (stimuli.interfaces.keyboard)",
    ),
}

ModeTable = tuple[tuple[str, ...], ...]
_POINT_1D: ModeTable = (("x",), ("y",), ("theta",))
#: Fig. 5.5, head array: v_x, v_y, v_z, omega_z, omega_y, omega_x (mode 7, the gripper, is
#: ``gripper=True``).
_ARM_HEAD_ARRAY: ModeTable = (("x",), ("y",), ("z",), ("yaw",), ("pitch",), ("roll",))
#: Fig. 5.5, 2-axis joystick: {v_x, v_y}, {v_x, v_z}, {omega_z, omega_y}, {omega_x} (mode 5,
#: the gripper, is ``gripper=True``).
_ARM_JOYSTICK_2AXIS: ModeTable = (("x", "y"), ("x", "z"), ("yaw", "pitch"), ("roll",))
#: Table 7.2, 3D paradigm: {v_x, v_y, v_z}, {omega_x, omega_y, omega_z}.
_ARM_3D: ModeTable = (("x", "y", "z"), ("roll", "pitch", "yaw"))
#: Table 7.2, 2D paradigm (two of the three axes, no twist): {v_x, v_y}, {v_x, v_z},
#: {omega_x, omega_y}, {omega_z}.
_ARM_2D: ModeTable = (("x", "y"), ("x", "z"), ("roll", "pitch"), ("yaw",))
# Per (interface, robot): variant -> modes without the gripper; the first variant is the
# default. The point robot's rows other than the 1-D ones are this platform's choices.
_MODE_TABLES: dict[tuple[str, str], dict[str, ModeTable]] = {
    ("sip-and-puff", "point-robot"): {"": _POINT_1D},
    ("head-array", "point-robot"): {"": _POINT_1D},
    ("joystick-2axis", "point-robot"): {"": (("x", "y"), ("theta",))},
    ("joystick-3axis", "point-robot"): {"": (("x", "y", "theta"),)},
    ("keyboard", "point-robot"): {"": _POINT_1D},
    ("head-array", "arm-6dof"): {"": _ARM_HEAD_ARRAY},
    # The dissertation gives no 6-D order for the sip-and-puff: the head array's, both being
    # 1-D interfaces.
    ("sip-and-puff", "arm-6dof"): {"": _ARM_HEAD_ARRAY},
    ("joystick-2axis", "arm-6dof"): {"": _ARM_JOYSTICK_2AXIS},
    ("joystick-3axis", "arm-6dof"): {"3d": _ARM_3D, "2d": _ARM_2D},
    ("keyboard", "arm-6dof"): {"": _ARM_3D},
}


def mode_table(interface: str, robot: str, variant: str | None = None) -> ModeTable:
    """The control modes of ``interface`` for ``robot`` as tuples of K's names, without the
    gripper: the dissertation's tables for the arm (Fig. 5.5 for the head array and the 2-axis
    joystick, Table 7.2 for the 3-axis joystick's ``"3d"`` (default) and ``"2d"`` variants),
    one mode per dimension for the 1-D interfaces on the point robot (Sec. 4.4.1, Sec. 6.7.1).
    ``ValueError`` for an unknown interface, robot or variant."""
    if interface not in INTERFACES:
        raise ValueError(f"unknown interface {interface!r}; expected one of {list(INTERFACES)}")
    if robot not in ROBOTS:
        raise ValueError(f"unknown robot {robot!r}; expected one of {list(ROBOTS)}")
    variants = _MODE_TABLES[(interface, robot)]
    chosen = next(iter(variants)) if variant is None else variant
    if chosen not in variants:
        raise ValueError(f"{interface} on the {robot} has the variants {list(variants)}")
    return variants[chosen]


@dataclass(frozen=True)
class InterfacePreset:
    """An interface's default M, Delta and f for one robot, and what to build a
    ``CommandMapper`` from."""

    interface: ControlInterface
    robot: str
    modes: ModeSet
    switching: ModeSwitching
    mapping: ControlMapping
    proportional: ProportionalMapping | None

    def command_mapper(self, speed: float = 1.0) -> CommandMapper:
        """phi_m -> ``Command`` for this preset; ``speed`` is the normalised speed of a
        discrete movePos/moveNeg (default 1.0, the trial's speed limit)."""
        return CommandMapper(self.modes, self.switching, self.mapping, self.proportional, speed)


def default_mapping(interface: str, switching: ModeSwitching) -> ControlMapping:
    """The true mapping f of ``interface`` under ``switching``.

    - sip-and-puff: soft puff -> movePos, soft sip -> moveNeg, hard puff -> modeNext, hard sip
      -> modePrev (Sec. 3.1.2; hard sip triggers nothing under unidirectional switching);
    - head array: left -> movePos, right -> moveNeg ("the switches to the left and right
      controlled the motion ... in the positive and negative directions", Sec. 5.5, in the
      order the text lists them), back -> modeNext;
    - joysticks: ms_k -> ``button:<k>``; under cyclic switching button 0 is modeNext and
      button 1 modePrev (motion is the proportional deflection, not in f's table);
    - keyboard: modeNext -> space, modePrev -> ``n``, ms_k -> digit key ``k`` (k <= 9), as
      ``stimuli.interfaces.keyboard`` binds them; motion comes from held keys.

    ``ValueError`` where the interface cannot offer the paradigm's actions (a direct paradigm
    on a 1-D switch interface, or bidirectional switching on the head array).
    """
    paradigm = switching.paradigm
    actions = switching.actions
    if interface == "sip-and-puff":
        if paradigm == "direct" and switching.n_modes > 1:
            raise ValueError("a sip-and-puff has no actions for direct mode switching")
        table = {MOVE_POS: SOFT_PUFF, MOVE_NEG: SOFT_SIP, MODE_NEXT: HARD_PUFF, MODE_PREV: HARD_SIP}
        return ControlMapping.from_dict(
            {a: phi for a, phi in table.items() if a in (MOVE_POS, MOVE_NEG, *actions)},
            SIP_AND_PUFF_ACTIONS,
        )
    if interface == "head-array":
        if MODE_PREV in actions or (paradigm == "direct" and switching.n_modes > 1):
            raise ValueError(f"a head array has no switch for {paradigm} mode switching")
        table = {MOVE_POS: HEAD_LEFT, MOVE_NEG: HEAD_RIGHT, MODE_NEXT: HEAD_BACK}
        return ControlMapping.from_dict(
            {a: phi for a, phi in table.items() if a in (MOVE_POS, MOVE_NEG, *actions)},
            HEAD_ARRAY_ACTIONS,
        )
    if interface in ("joystick-2axis", "joystick-3axis"):
        if paradigm == "direct":
            pairs = {a: button(_index(a) - switching.first) for a in actions}
        else:
            pairs = {a: button(i) for i, a in enumerate(actions)}
        return _mode_only(pairs)
    if interface == "keyboard":
        if paradigm == "direct":
            too_many = [a for a in actions if _index(a) > 9]
            if too_many:
                raise ValueError(f"the keyboard has no digit key for {too_many}")
            return _mode_only({a: str(_index(a)) for a in actions})
        keys = {MODE_NEXT: KEY_MODE_NEXT, MODE_PREV: KEY_MODE_PREV}
        return _mode_only({a: keys[a] for a in actions})
    raise ValueError(f"unknown interface {interface!r}; expected one of {list(INTERFACES)}")


def preset(
    interface: str,
    robot: str,
    *,
    variant: str | None = None,
    gripper: bool = False,
    paradigm: Paradigm | None = None,
) -> InterfacePreset:
    """The default modes, paradigm and f of ``interface`` for ``robot``.

    Point robot: {x}, {y}, {theta} for the 1-D interfaces and the keyboard (Sec. 4.4.1,
    Sec. 6.7.1); {x, y}, {theta} for the 2-axis joystick and one mode {x, y, theta} for the
    3-axis joystick (d >= |K|; this platform's choices). Arm: Fig. 5.5 for the head array and
    the 2-axis joystick, Table 7.2 for the 3-axis joystick (``variant`` ``"3d"``, the
    default, or ``"2d"``), the head array's order for the sip-and-puff and Table 7.2's 3D
    paradigm for the keyboard (``mode_table``). ``gripper`` appends Fig. 5.5's gripper as a
    last 1-D mode (arm only). ``paradigm`` overrides the interface's default Delta.
    """
    table = mode_table(interface, robot, variant)
    device = INTERFACES[interface]
    dimensions = ROBOTS[robot]
    if gripper:
        if robot != "arm-6dof":
            raise ValueError("only the arm has a gripper")
        dimensions = (*dimensions, GRIPPER)
        table = (*table, (GRIPPER,))
    modes = ModeSet.from_axes(dimensions, table, device.dimensionality)
    switching = ModeSwitching(modes.n_modes, paradigm or device.default_paradigm)
    proportional = (
        ProportionalMapping(device.proportional_axes) if device.proportional_axes else None
    )
    return InterfacePreset(
        device, robot, modes, switching, default_mapping(interface, switching), proportional
    )


def _index(action: str) -> int:
    k = parse_direct(action)
    if k is None:
        raise ValueError(f"{action!r} is not a direct mode switch")
    return k


def _mode_only(table: dict[str, str]) -> ControlMapping:
    # Motion through a proportional interface or held keys is not in f's table.
    return ControlMapping.from_dict(table)
