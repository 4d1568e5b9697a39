"""``robot-arm-6dof``: reaching with a 6-DoF assistive arm through control modes (SI units).

The arm is a Kinova MICO-sized six-joint chain (``stimuli.specs.arm6_chain.ARM6_CHAIN``)
on a table, teleoperated in the Cartesian velocity of its end effector, "controlling the 6D
Cartesian velocity of the end-effector" (Sec. 5.5, Sec. 7.2.6). The six controllable
dimensions K are ``x, y, z`` (linear velocities v_x, v_y, v_z) and ``roll, pitch, yaw``
(angular velocities omega_x, omega_y, omega_z about the world axes), in that order. The
interface is lower-dimensional, so K is partitioned into control modes (Sec. 3.1.1-3.1.2)
and only the dimensions of the active mode move.

Frames and units: metres, radians, seconds; the base stands on the table top at the origin,
``z`` up, ``x`` forward (towards the objects), ``y`` to the robot's left. Quaternions are
``[w, x, y, z]``.

Control-mode tables by ``interface`` (the dissertation's tables, kept in
``stimuli.interfaces.devices``; a mode's axis order is the order in which the interface's axes
map onto it):

- ``joystick-2axis``, Fig. 5.5 (2-axis joystick, five modes "accessed via button presses"):
  {v_x, v_y}, {v_x, v_z}, {omega_z, omega_y}, {omega_x}; mode 5 (gripper) is left out, as the
  simulated task is reaching;
- ``head-array``, Fig. 5.5 (switch-based head array, seven 1-D modes cycled with the back
  switch): {v_x}, {v_y}, {v_z}, {omega_z}, {omega_y}, {omega_x}; mode 7 (gripper) left out;
- ``joystick-3axis-2d``, Table 7.2 "2D" paradigm (two of the three axes, no twist):
  {v_x, v_y}, {v_x, v_z}, {omega_x, omega_y}, {omega_z};
- ``joystick-3axis-3d``, Table 7.2 "3D" paradigm: {v_x, v_y, v_z}, {omega_x, omega_y,
  omega_z};
- ``sip-and-puff``: one dimension per mode, as Sec. 3.1.2 builds for a 1-D sip-and-puff;
  the dissertation gives no 6-D order, so the head array's order is used;
- ``full``: one mode with all six dimensions (an autonomy, or a 6-D input device).

Default mode-switching paradigms (Sec. 3.1.1): ``direct`` for joysticks ("each control mode is
assigned to a single button"), ``unidirectional-cyclic`` for the head array ("The back switch
was used to cycle between the different control modes", Sec. 5.5) and ``bidirectional-cyclic``
for the sip-and-puff (hard puff/hard sip as modeNext/modePrev, Sec. 3.1.2), the devices'
``default_paradigm``. As for ``point-robot-modes``, the paradigm is a hint for the interface;
the world executes any mode action it receives.

Dissertation values used as defaults: a maximum translational speed of 0.2 m/s per axis
("capped at 20 cm/s", Sec. 7.3); a randomised initial mode is available (``initialMode``
``null``; "All trials started in a randomized initial control mode and robot position",
Sec. 5.5, with ``startJitter`` for the position). The dissertation leaves the rest unstated;
this platform's choices: 0.6 rad/s angular speed, 1.0 rad/s joint speed, success within
0.03 m and 0.25 rad (about 14 degrees) of a goal pose, a 120 s time limit, and the workspace
box below.
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from stimuli.interfaces.devices import INTERFACES, mode_table
from stimuli.interfaces.modes import Paradigm, paradigm_actions
from stimuli.specs.arm6_chain import (
    ARM6_CHAIN,
    ARM6_REACH,
    ARM6_SHOULDER,
)
from stimuli.specs.base import AxesMode, SpecModel
from stimuli.specs.input_device import InputDevice, InputPart, fit_input
from stimuli.specs.limits import MAX_EXTENT_M, MAX_SIZE_M, MAX_TIME_LIMIT_S, LiveSpec
from stimuli.specs.shared_control import SharedControlSpec, check_fit

Arm6Axis = Literal["x", "y", "z", "roll", "pitch", "yaw"]

#: The controllable dimensions K, in ``Command.velocity`` order.
ARM6_AXES: tuple[Arm6Axis, ...] = ("x", "y", "z", "roll", "pitch", "yaw")
Interface = Literal[
    "joystick-2axis",
    "head-array",
    "joystick-3axis-2d",
    "joystick-3axis-3d",
    "sip-and-puff",
    "full",
]
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: A coordinate (m) of the base frame.
Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_EXTENT_M, le=MAX_EXTENT_M)]
Vec3 = Annotated[list[Coordinate], Field(min_length=3, max_length=3)]

#: Each ``interface`` but ``full`` as the device and table variant of
#: ``stimuli.interfaces.devices`` whose modes and default paradigm it takes.
DEVICES: dict[Interface, tuple[str, str | None]] = {
    "joystick-2axis": ("joystick-2axis", None),
    "head-array": ("head-array", None),
    "joystick-3axis-2d": ("joystick-3axis", "2d"),
    "joystick-3axis-3d": ("joystick-3axis", "3d"),
    "sip-and-puff": ("sip-and-puff", None),
}
#: The most modes a trial may define (the ``mode:<k>`` actions of the world).
MAX_MODES = 6

_AXIS_LABELS = {
    "x": "X",
    "y": "Y",
    "z": "Z",
    "roll": "Roll",
    "pitch": "Pitch",
    "yaw": "Yaw",
}


class Arm6Mode(AxesMode):
    """One control mode: an ordered subset of K. A bare list (``["x", "y"]``) is accepted."""

    axes: list[Arm6Axis] = Field(min_length=1, max_length=6)

    @property
    def label(self) -> str:
        if self.name is not None:
            return self.name
        if tuple(self.axes) == ("x", "y", "z"):
            return "Translation"
        if tuple(self.axes) == ("roll", "pitch", "yaw"):
            return "Rotation"
        return " + ".join(_AXIS_LABELS[a] for a in self.axes)


def _unit_quaternion(value: list[float]) -> list[float]:
    norm = math.sqrt(sum(v * v for v in value))
    if norm < 1e-9:
        raise ValueError("the quaternion [w, x, y, z] must not be zero")
    # A unit quaternion is kept as it is: dividing by a norm one ulp off 1 would move its last
    # bits, so a spec served as JSON and validated again would be another spec.
    unit = list(value) if abs(norm - 1.0) < 1e-12 else [v / norm for v in value]
    return [-v for v in unit] if unit[0] < 0 else unit


class GoalObject(SpecModel):
    """A goal: the end-effector pose that reaches it, and how to draw the object.

    ``position`` (m) is where the end effector (fingertip centre) must be, ``orientation``
    (quaternion [w, x, y, z], normalised on load) how the hand must be turned there (each
    object has "a pre-specified target orientation", Sec. 5.5). The object is drawn as a
    ``shape`` of outer dimensions ``size`` (m: box edges; a cylinder's [diameter, diameter,
    height]; a sphere's [d, d, d]) centred on ``position``, upright.
    """

    name: str | None = None
    position: Vec3
    orientation: Annotated[list[Finite], Field(min_length=4, max_length=4)] = Field(
        default_factory=lambda: [1.0, 0.0, 0.0, 0.0]
    )
    shape: Literal["box", "cylinder", "sphere"] = "cylinder"
    size: Vec3 = Field(default_factory=lambda: [0.08, 0.08, 0.12])
    color: str = "green"

    @field_validator("orientation")
    @classmethod
    def _normalise(cls, value: list[float]) -> list[float]:
        return _unit_quaternion(value)

    @field_validator("size")
    @classmethod
    def _positive(cls, value: list[float]) -> list[float]:
        if any(v <= 0 for v in value):
            raise ValueError("every size must be positive")
        if any(v > MAX_SIZE_M for v in value):
            raise ValueError(f"every size must be at most {MAX_SIZE_M:g} m")
        return value


class Workspace(SpecModel):
    """The box the end effector stays in (m, base frame). ``min[2]`` is the lowest the
    fingertips go above the table top (z = 0); every joint also stays above the table."""

    min: Vec3 = Field(default_factory=lambda: [-0.6, -0.6, 0.03])
    max: Vec3 = Field(default_factory=lambda: [0.6, 0.6, 0.9])

    @model_validator(mode="after")
    def _ordered(self) -> Workspace:
        if any(lo >= hi for lo, hi in zip(self.min, self.max, strict=True)):
            raise ValueError(f"workspace min {self.min} must be below max {self.max}")
        return self


class Arm6DofSpec(LiveSpec):
    """``robot-arm-6dof``: reach one of several goal objects with a 6-DoF arm (SI units).

    ``modes`` overrides the ``interface``'s table and ``modeSwitching`` its default paradigm.
    ``initialMode`` ``null`` draws the first mode from the trial's seed; ``initialJoints``
    ``null`` starts at the home pose, perturbed per joint by a uniform draw in
    ``[-startJitter, startJitter]`` rad. ``targetGoal`` ``null`` lets any goal end the
    trial; an index makes only that goal count. ``restrictToMode`` ``false`` lets every
    dimension of a command act whatever the mode (for an autonomy or a 6-D device). ``input``
    names the assistive device the trial is controlled with (``stimuli.specs.input_device``,
    e.g. a gamepad joystick on Fig. 5.5's or Table 7.2's modes); without it the keyboard
    drives the axes.
    """

    stimulusType: Literal["robot-arm-6dof"] = "robot-arm-6dof"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    interface: Interface = "joystick-3axis-3d"
    modes: list[Arm6Mode] | None = Field(default=None, min_length=1, max_length=MAX_MODES)
    modeSwitching: Paradigm | None = None
    initialMode: int | None = Field(default=0, ge=0)
    restrictToMode: bool = True
    goals: list[GoalObject] = Field(min_length=1, max_length=10)
    targetGoal: int | None = Field(default=None, ge=0)
    initialJoints: Annotated[list[Finite], Field(min_length=6, max_length=6)] | None = None
    startJitter: Finite = Field(default=0.0, ge=0, le=0.5, description="rad")
    maxLinearSpeed: Finite = Field(default=0.2, gt=0, le=2, description="m/s, per axis")
    maxAngularSpeed: Finite = Field(default=0.6, gt=0, le=6, description="rad/s, per axis")
    maxJointSpeed: Finite = Field(default=1.0, gt=0, le=10, description="rad/s")
    positionThreshold: Finite = Field(default=0.03, gt=0, le=MAX_EXTENT_M, description="m")
    orientationThreshold: Finite = Field(default=0.25, gt=0, le=math.pi, description="rad")
    timeLimit: Finite | None = Field(
        default=120.0, gt=0, le=MAX_TIME_LIMIT_S, description="s; null for none"
    )
    workspace: Workspace = Field(default_factory=Workspace)
    sharedControl: SharedControlSpec | None = Field(
        default=None, description="the shared-control back end that assists this trial"
    )
    input: InputDevice | None = Field(
        default=None,
        description="the assistive device and how its raw samples map "
        "(stimuli.specs.input_device); null: the keyboard (keyMap)",
    )

    def input_part(self) -> InputPart | None:
        return self.input

    def shared_control(self) -> SharedControlSpec | None:
        return self.sharedControl

    def target_goal(self) -> int | None:
        return self.targetGoal

    @model_validator(mode="after")
    def _consistent(self) -> Arm6DofSpec:
        modes = self.control_modes()
        covered = {axis for mode in modes for axis in mode.axes}
        missing = [axis for axis in ARM6_AXES if axis not in covered]
        if missing:
            # The union of the modes is the set of controllable dimensions (Sec. 3.1.2).
            raise ValueError(f"no control mode moves {', '.join(missing)}")
        if self.initialMode is not None and self.initialMode >= len(modes):
            raise ValueError(
                f"initialMode {self.initialMode} does not name one of the {len(modes)} modes"
            )
        check_fit(
            self.sharedControl,
            [list(m.axes) for m in modes],
            self.mode_switching(),
            len(self.goals),
            3,
        )
        if self.targetGoal is not None and self.targetGoal >= len(self.goals):
            raise ValueError(
                f"targetGoal {self.targetGoal} does not name one of the {len(self.goals)} goals"
            )
        self.input = fit_input(
            self.input, [list(m.axes) for m in modes], self.mode_switching(), self.sharedControl
        )
        box = self.workspace
        for i, goal in enumerate(self.goals):
            p = goal.position
            if not all(lo <= v <= hi for v, lo, hi in zip(p, box.min, box.max, strict=True)):
                raise ValueError(f"goals[{i}] {p} lies outside the workspace box")
            if math.dist(p, ARM6_SHOULDER) > ARM6_REACH:
                raise ValueError(
                    f"goals[{i}] {p} is out of reach: {math.dist(p, ARM6_SHOULDER):.3f} m from "
                    f"the shoulder {list(ARM6_SHOULDER)}, which reaches {ARM6_REACH:.2f} m"
                )
        if self.initialJoints is not None:
            for i, (angle, joint) in enumerate(zip(self.initialJoints, ARM6_CHAIN, strict=True)):
                lo, hi = joint.limits
                if not lo <= angle <= hi:
                    raise ValueError(
                        f"initialJoints[{i}] = {angle:g} rad is outside {joint.name}'s "
                        f"range [{lo:g}, {hi:g}]"
                    )
        return self

    def control_modes(self) -> list[Arm6Mode]:
        """``modes`` or the ``interface``'s table."""
        if self.modes is not None:
            return list(self.modes)
        if self.interface == "full":
            return [Arm6Mode(axes=list(ARM6_AXES))]
        device, variant = DEVICES[self.interface]
        return [Arm6Mode.model_validate(axes) for axes in mode_table(device, "arm-6dof", variant)]

    def mode_switching(self) -> Paradigm:
        """``modeSwitching`` or the ``interface``'s default paradigm (``full``: direct)."""
        if self.modeSwitching is not None:
            return self.modeSwitching
        if self.interface == "full":
            return "direct"
        return INTERFACES[DEVICES[self.interface][0]].default_paradigm

    def mode_actions(self) -> tuple[str, ...]:
        """The mode-switch actions the paradigm offers (Sec. 3.1.1)."""
        return paradigm_actions(self.mode_switching(), len(self.control_modes()))
