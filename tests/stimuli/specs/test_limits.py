"""The bounds on live trials' physical parameters (``stimuli.specs.limits``): each spec's own
units agree with the SI bounds, and a value beyond one is refused at its JSON path."""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest

from server.core.experiment_file import ExperimentFileError, parse_experiment
from stimuli.specs import limits
from stimuli.specs.point_robot import PointRobotModesSpec
from stimuli.worlds.arm_planar import CANVAS_PIXELS, METRES_PER_PIXEL, REMOTEHRI_TICKS_PER_SECOND
from stimuli.worlds.diff_drive_params import METRES_PER_PX

POINT_ROBOT: dict[str, Any] = {
    "stimulusType": "point-robot-modes",
    "start": {"x": 0.2, "y": 0.5},
    "goals": [{"x": 0.8, "y": 0.5}],
}
ARM6: dict[str, Any] = {
    "stimulusType": "robot-arm-6dof",
    "goals": [{"position": [0.4, 0.1, 0.2], "size": [0.08, 0.08, 0.12]}],
    "workspace": {"min": [-0.6, -0.6, 0.03], "max": [0.6, 0.6, 0.9]},
}
CONTINUOUS: dict[str, Any] = {
    "stimulusType": "continuous-world",
    "worldWidth": 750,
    "worldHeight": 750,
    "humanAgent": {"x": 50, "y": 700, "angle": 90, "velocity": 250},
    "obstacles": [{"locationX": 250, "locationY": 10, "width": 20, "height": 300}],
    "goalLocationX": 600,
    "goalLocationY": 50,
}
GRID: dict[str, Any] = {
    "stimulusType": "grid-world",
    "width": 8,
    "height": 8,
    "goalLocationX": 6,
    "goalLocationY": 4,
    "humanAgent": {"x": 2, "y": 4},
    "obstacles": [{"locationX": 1, "locationY": 1}],
}
ARM: dict[str, Any] = {
    "stimulusType": "robot-arm",
    "links": [{"color": "red"}, {"color": "blue"}],
    "goal": {"x": 80, "y": 60},
}
TURN_TAKING = {
    "sharedControl": {"turnTaking": {}},
    "goals": [{"x": 0.8, "y": 0.5}, {"x": 0.2, "y": 0.9}],
}


def test_each_spec_unit_bound_lies_within_the_si_bound() -> None:
    px, arm_px, per_tick = METRES_PER_PX, METRES_PER_PIXEL, REMOTEHRI_TICKS_PER_SECOND
    fps = limits.MAX_TICK_HZ
    assert limits.CONTINUOUS_MIN_SIZE_PX * px == pytest.approx(limits.MIN_SIZE_M)
    assert limits.CONTINUOUS_MAX_SIZE_PX * px == pytest.approx(limits.MAX_SIZE_M)
    assert limits.CONTINUOUS_MAX_EXTENT_PX * px == pytest.approx(limits.MAX_EXTENT_M)
    assert limits.CONTINUOUS_MAX_SPEED_PX_S * px <= limits.MAX_SPEED_M_S
    assert math.radians(limits.CONTINUOUS_MAX_TURN_DEG_S) <= limits.MAX_TURN_RAD_S
    assert limits.CONTINUOUS_MAX_LINEAR_RATE * fps * px <= limits.MAX_ACCELERATION_M_S2
    angular = math.radians(limits.CONTINUOUS_MAX_ANGULAR_ACCELERATION) * fps
    assert angular <= limits.MAX_ANGULAR_ACCELERATION_RAD_S2
    assert limits.CONTINUOUS_MAX_ROTATION_MU * fps <= limits.MAX_ANGULAR_ACCELERATION_RAD_S2
    assert limits.ARM_MIN_SIZE_PX * arm_px == pytest.approx(limits.MIN_SIZE_M)
    assert limits.ARM_MAX_SIZE_PX == 10 * CANVAS_PIXELS
    assert limits.ARM_MAX_JOINT_RATE * per_tick <= limits.MAX_TURN_RAD_S
    assert limits.ARM_MAX_HAND_RATE * per_tick * arm_px <= limits.MAX_SPEED_M_S
    assert limits.MAX_GRID_TICK_MS / 1000 == limits.MAX_TIME_LIMIT_S


def test_the_real_files_and_the_dissertation_values_lie_well_inside() -> None:
    # The dissertation's 10 x 10 x 8 x 3 turn-taking MDP, with room for ten times as many states.
    assert limits.MAX_TURN_TAKING_STATES >= 10 * 10 * 8 * 3 * 10
    # RemoteHRI's maze: 750 px at 3 px per cell.
    assert limits.CONTINUOUS_MAX_PLAN_CELLS >= 250 * 250


def _with(base: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    trial = copy.deepcopy(base)
    parts = path.replace("[", ".").replace("]", "").split(".")
    target: Any = trial
    for part in parts[:-1]:
        target = target[int(part)] if part.isdigit() else target.setdefault(part, {})
    last = parts[-1]
    if last.isdigit():
        target[int(last)] = value
    else:
        target[last] = value
    return trial


CASES: list[tuple[dict[str, Any], str, Any]] = [
    (POINT_ROBOT, "maxLinearSpeed", 1e3),
    (POINT_ROBOT, "maxAngularSpeed", 1e4),
    (POINT_ROBOT, "timeLimit", 1e6),
    (POINT_ROBOT, "fps", 1e-3),
    (POINT_ROBOT, "goals[0].theta", 1e9),
    (POINT_ROBOT, "workspaceWidth", 1e-9),
    (POINT_ROBOT, "positionThreshold", 1e9),
    ({**POINT_ROBOT, **TURN_TAKING}, "discretisation", {"nx": 100, "ny": 100, "ntheta": 8}),
    ({**POINT_ROBOT, "sharedControl": {}}, "sharedControl.inference.tau", 1e-320),
    ({**POINT_ROBOT, "sharedControl": {}}, "sharedControl.inference.maxSubsteps", 10**9),
    ({**POINT_ROBOT, "sharedControl": {}}, "sharedControl.autonomy.mu", 1e300),
    ({**POINT_ROBOT, **TURN_TAKING}, "sharedControl.turnTaking.options.gain", 1e300),
    ({**POINT_ROBOT, **TURN_TAKING}, "sharedControl.turnTaking.kappa", 1e9),
    (ARM6, "goals[0].size[0]", 1e4),
    (ARM6, "workspace.max[0]", 1e9),
    (ARM6, "timeLimit", 1e5),
    (ARM6, "fps", 1000),
    (CONTINUOUS, "humanAgent.lv", 1e9),
    (CONTINUOUS, "humanAgent.angularVelocity", 1e9),
    (CONTINUOUS, "humanAgent.linearAcceleration", 1e9),
    (CONTINUOUS, "obstacles[0].velocityX", 1e9),
    (CONTINUOUS, "obstacles[0].locationX", 1e18),
    (CONTINUOUS, "goalAngleTolerance", 0),
    (CONTINUOUS, "goalLocationAngle", 1e300),
    (CONTINUOUS, "timeLimit", -1),
    (CONTINUOUS, "fps", 0.01),
    (CONTINUOUS, "obstacles", [CONTINUOUS["obstacles"][0]] * 201),
    (CONTINUOUS, "obstacles", [{**CONTINUOUS["obstacles"][0], "velocityY": 5}] * 17),
    (
        {
            **CONTINUOUS,
            "worldWidth": 1e5,
            "worldHeight": 1e5,
            "gridApproximation": 400,
            "autonomousAgent": {"x": 100, "y": 100},
        },
        "gridApproximation",
        1,
    ),
    (GRID, "width", 201),
    (GRID, "tickTime", 50),
    (
        {**GRID, "width": 200, "height": 200},
        "obstacles",
        [{"locationX": i % 200, "locationY": i // 200, "deltaX": 1} for i in range(1001)],
    ),
    (GRID, "obstacles[0].deltaX", 10**6),
    (GRID, "humanAgent.angle", 1e9),
    (GRID, "timeLimit", "soon"),
    (GRID, "fps", 0),
    ({**GRID, "stimulusType": "grid-world-modes"}, "currentMode", 11),
    (ARM, "wallWidth", 600),
    (ARM, "handVelocity", 1e4),
    (ARM, "jointAngularVelocity", 10),
    (ARM, "robotA", 0),
    (ARM, "linkHeight", 1e9),
    (ARM, "links[0].length", 1e-9),
    (ARM, "winAngleThreshold", 10),
    (ARM, "handFrame", "yes"),
    (ARM, "goal.x", 1e9),
]


@pytest.mark.parametrize(
    ("base", "path", "value"), CASES, ids=[f"{b['stimulusType']}.{p}" for b, p, _ in CASES]
)
def test_a_value_beyond_a_bound_is_refused_at_its_path(
    base: dict[str, Any], path: str, value: Any
) -> None:
    parse_experiment({"blocks": [{"trials": [base]}]}, "base.json")  # the base is fine
    with pytest.raises(ExperimentFileError) as refused:
        parse_experiment({"blocks": [{"trials": [_with(base, path, value)]}]}, "bad.json")
    where = f"blocks[0].trials[0].{path}"
    assert any(p == where for p, _ in refused.value.problems), refused.value.problems


def test_the_loops_rate_and_limit_come_bounded_even_from_an_unchecked_spec() -> None:
    spec = PointRobotModesSpec.model_validate(POINT_ROBOT)
    for fps, rate in ((None, 60.0), (0.001, 10.0), (1e9, 240.0), (float("nan"), 60.0), (30, 30.0)):
        unchecked = spec.model_copy(update={"fps": fps})
        assert limits.tick_rate(unchecked) == rate
    for limit, seconds in ((None, 600.0), (-5, 600.0), (1e12, 3600.0), (float("nan"), 600.0)):
        assert limits.time_limit(spec.model_copy(update={"timeLimit": limit})) == seconds
    assert limits.time_limit(spec) == 50.0
