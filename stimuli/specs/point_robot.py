"""``point-robot-modes``: the mode-switching point robot (x, y, theta) of chapters 4 and 6.

A continuous point robot with position and heading, teleoperated one control mode at a time:
only the axes of the active mode move (Sec. 4.4.1, "Motion was restricted only along those
dimensions that belong to the currently active control mode"). Unlike RemoteHRI's active
stimuli, every quantity here is in SI units: metres, radians, seconds, m/s and rad/s. The
workspace is the rectangle ``[0, workspaceWidth] x [0, workspaceHeight]`` with ``x`` to the
right and ``y`` up; ``theta`` is measured counter-clockwise from ``+x``.

Dissertation values used as defaults:

- three 1-D control modes ``{x}, {y}, {theta}`` named Horizontal, Vertical, Rotational
  (Sec. 6.7.1, "M = {Horizontal, Vertical, Rotational}"; Sec. 4.4.1);
- a bidirectional cyclic mode-switching paradigm (Sec. 3.1.1; Fig. 6.6, "Both clockwise as
  well as counter-clockwise mode switches are possible");
- a time limit of 50 s (Sec. 4.4.3, "within the allotted time limit (50 seconds)");
- a 10 x 10 x 8 discretisation of (x, y, theta) (Sec. 6.7.1), times the number of modes.

The dissertation leaves the workspace size, speeds and success thresholds unstated ("within a
predefined threshold", Sec. 6.7.3); the defaults below are this platform's choices: a 1 m
square (so a default cell is 0.1 m), 0.2 m/s, pi/4 rad/s, 0.05 m (half a cell) and pi/8 rad
(half an orientation bin).
"""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import AliasChoices, Field, model_validator

from stimuli.interfaces.modes import Paradigm, paradigm_actions
from stimuli.specs.base import AxesMode, SpecModel, refuse
from stimuli.specs.input_device import InputDevice, InputPart, fit_input
from stimuli.specs.limits import (
    MAX_ANGLE_RAD,
    MAX_EXTENT_M,
    MAX_SPEED_M_S,
    MAX_TIME_LIMIT_S,
    MAX_TURN_RAD_S,
    MAX_TURN_TAKING_STATES,
    MIN_SIZE_M,
    LiveSpec,
)
from stimuli.specs.shared_control import SharedControlSpec, check_fit

#: The controllable dimensions K of the point robot (Sec. 3.1.2), in ``Command.velocity`` order.
AXES: tuple[str, str, str] = ("x", "y", "theta")

Axis = Literal["x", "y", "theta"]
Finite = Annotated[float, Field(allow_inf_nan=False)]
#: An angle (rad; the worlds wrap it).
Radians = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE_RAD, le=MAX_ANGLE_RAD)]

DEFAULT_MODE_NAMES: dict[tuple[str, ...], str] = {
    ("x",): "Horizontal",
    ("y",): "Vertical",
    ("theta",): "Rotational",
}


class Pose(SpecModel):
    """A pose in the workspace: metres and radians (any angle; worlds wrap it to (-pi, pi])."""

    x: Finite
    y: Finite
    theta: Radians = 0.0


class PointGoal(Pose):
    """A goal pose (position and orientation, Sec. 6.7.3); ``name`` labels it in data and UI."""

    name: str | None = None


class TurnLocation(SpecModel):
    """A waypoint the task requires (the path's turn locations p_1..p_N, Sec. 4.3.1).

    ``theta`` (rad), when given, must be matched too: the robot has to be rotated to that
    orientation at the corner (Sec. 4.4.3). Same thresholds as the goals.
    """

    x: Finite
    y: Finite
    theta: Radians | None = None
    name: str | None = None


class ControlMode(AxesMode):
    """One control mode m, a subset of K = {x, y, theta} (Sec. 3.1.2).

    A bare list of axes (``["x", "y"]``) is accepted for ``{"axes": ["x", "y"]}``.
    """

    axes: list[Axis] = Field(min_length=1, max_length=3)

    @property
    def label(self) -> str:
        """``name`` or, for the three 1-D modes, the dissertation's names (Sec. 6.7.1)."""
        if self.name is not None:
            return self.name
        return DEFAULT_MODE_NAMES.get(tuple(self.axes), "+".join(self.axes))


def default_modes() -> list[ControlMode]:
    """The three 1-D modes {x}, {y}, {theta} (Sec. 4.4.1, Sec. 6.7.1)."""
    return [ControlMode(axes=[axis]) for axis in AXES]


class Discretisation(SpecModel):
    """Grid sizes of the discretised state space the algorithms reason over.

    Default 10 x 10 x 8 (x, y, theta), as in Sec. 6.7.1 ("discretized into a 10 x 10 x 8 grid
    that represented 10 x 10 x-y grid locations and eight discrete orientations for each
    cell"); the mode is the fourth, exact index. It does not affect the simulation, which stays
    continuous ("this discretization was for the computation of D(s) only", Sec. 6.7.1).
    """

    nx: int = Field(default=10, ge=1, le=1000)
    ny: int = Field(default=10, ge=1, le=1000)
    ntheta: int = Field(default=8, ge=1, le=360)


class PointRobotModesSpec(LiveSpec):
    """``point-robot-modes``: a 3-DoF point robot controlled through control modes (SI units).

    ``start`` ``None`` draws a start pose from the trial's seed (uniform over the workspace and
    heading, outside every goal's position threshold; Sec. 4.4.3 randomised the start), and
    ``initialMode`` ``None`` draws the first mode from the seed ("The initial control mode was
    selected at random", Sec. 4.4.3). ``targetGoal`` ``None`` lets any goal end the trial; an
    index makes only that goal count (g_true among distractors, Sec. 6.7.3). ``modeSwitching``
    is a hint for the interface (which mode actions to offer, Sec. 3.1.1); the world itself
    executes any mode action it receives. ``input`` names the assistive device the trial is
    controlled with (``stimuli.specs.input_device``); without it the keyboard drives the axes.
    """

    stimulusType: Literal["point-robot-modes"] = "point-robot-modes"
    continueWith: Literal["button", "anyKey"] = "anyKey"
    workspaceWidth: Finite = Field(default=1.0, ge=MIN_SIZE_M, le=MAX_EXTENT_M, description="m")
    workspaceHeight: Finite = Field(default=1.0, ge=MIN_SIZE_M, le=MAX_EXTENT_M, description="m")
    start: Pose | None = None
    goals: list[PointGoal] = Field(min_length=1, max_length=100)
    targetGoal: int | None = Field(default=None, ge=0)
    positionThreshold: Finite = Field(default=0.05, gt=0, le=MAX_EXTENT_M, description="m")
    angleThreshold: Finite = Field(default=math.pi / 8, gt=0, le=math.pi, description="rad")
    timeLimit: Finite | None = Field(
        default=50.0, gt=0, le=MAX_TIME_LIMIT_S, description="s; null for none"
    )
    modes: list[ControlMode] = Field(default_factory=default_modes, min_length=1, max_length=10)
    initialMode: int | None = Field(default=0, ge=0)
    modeSwitching: Paradigm = "bidirectional-cyclic"
    maxLinearSpeed: Finite = Field(default=0.2, gt=0, le=MAX_SPEED_M_S, description="m/s, per axis")
    maxAngularSpeed: Finite = Field(
        default=math.pi / 4, gt=0, le=MAX_TURN_RAD_S, description="rad/s"
    )
    turnLocations: list[TurnLocation] = Field(default_factory=list, max_length=100)
    discretisation: Discretisation = Field(
        default_factory=Discretisation,
        validation_alias=AliasChoices("discretisation", "discretization"),
    )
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
    def _consistent(self) -> PointRobotModesSpec:
        covered = {axis for mode in self.modes for axis in mode.axes}
        missing = [axis for axis in AXES if axis not in covered]
        if missing:
            # The union of the modes is the set of controllable dimensions (Sec. 3.1.2).
            raise ValueError(f"no control mode moves {', '.join(missing)}")
        if self.targetGoal is not None and self.targetGoal >= len(self.goals):
            raise ValueError(
                f"targetGoal {self.targetGoal} does not name one of the {len(self.goals)} goals"
            )
        check_fit(
            self.sharedControl,
            [list(m.axes) for m in self.modes],
            self.modeSwitching,
            len(self.goals),
            2,
        )
        if self.initialMode is not None and self.initialMode >= len(self.modes):
            raise ValueError(
                f"initialMode {self.initialMode} does not name one of the {len(self.modes)} modes"
            )
        self.input = fit_input(
            self.input, [list(m.axes) for m in self.modes], self.modeSwitching, self.sharedControl
        )
        grid = self.discretisation
        states = grid.nx * grid.ny * grid.ntheta * len(self.modes)
        turns = self.sharedControl is not None and self.sharedControl.turnTaking is not None
        if turns and states > MAX_TURN_TAKING_STATES:
            # Turn taking solves an MDP over every state when the trial opens.
            refuse(
                [
                    (
                        ("discretisation",),
                        f"turn taking would solve an MDP of {grid.nx} x {grid.ny} x "
                        f"{grid.ntheta} x {len(self.modes)} modes = {states} states, more "
                        f"than {MAX_TURN_TAKING_STATES}",
                    )
                ],
                grid.model_dump(),
            )
        places: list[tuple[str, float, float]] = [
            (f"goals[{i}]", goal.x, goal.y) for i, goal in enumerate(self.goals)
        ]
        places += [(f"turnLocations[{i}]", t.x, t.y) for i, t in enumerate(self.turnLocations)]
        if self.start is not None:
            places.append(("start", self.start.x, self.start.y))
        for name, x, y in places:
            if not (0 <= x <= self.workspaceWidth and 0 <= y <= self.workspaceHeight):
                raise ValueError(
                    f"{name} ({x:g}, {y:g}) lies outside the "
                    f"{self.workspaceWidth:g} m x {self.workspaceHeight:g} m workspace"
                )
        return self

    def mode_actions(self) -> tuple[str, ...]:
        """The mode-switch actions the paradigm offers (Sec. 3.1.1): every ``mode:<k>`` for
        direct, ``mode_next`` for unidirectional cyclic, both neighbours for bidirectional."""
        return paradigm_actions(self.modeSwitching, len(self.modes))
