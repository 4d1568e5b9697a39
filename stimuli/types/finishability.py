"""Trials nobody can finish: checks of a live trial's world before anyone is sent into it.

Each check reads the world's parameters the way the world does (``GridWorld.from_spec``,
``DiffDriveParams.from_spec``), so defaults and units are the world's own. A finding is
*certain* (an error of ``remotehri validate``: no sequence of inputs wins the trial) or
*likely* (a warning: the check is coarse, e.g. an occupancy grid of the continuous world).

Grid worlds (``stimuli.worlds.grid``): a robot that starts on an obstacle's cell (a warning:
it can step off, but the trial was surely meant otherwise); a goal under a static obstacle or
walled in by static ones (breadth first over the cells; moving obstacles are ignored, so a
goal found unreachable is unreachable whatever they do); in SE(2), a ``goalAngle`` off the
heading lattice of a robot's start (it turns in ``heading_step_deg`` steps, 90 degrees here;
RemoteHRI's turned by 45).

Continuous worlds (``stimuli.worlds.diff_drive``): a robot that can never drive or never turn.
In the dynamic world each frame applies ``v <- F(v + u * A * h, M * h)`` with Coulomb friction
``F(x, f) = sign(x) * max(|x| - f, 0)`` and ``|u| <= 1``, so from rest the speed stays 0 for
every command exactly when the friction ``M`` (``linearMu * fps``) is at least the
acceleration ``A`` (``linearAcceleration * fps``); and from any speed it only decays. The same
holds for turning (``rotationMu * fps`` rad/s^2 against ``angularAcceleration * fps`` deg/s^2).
A zero speed limit stops a robot in both worlds. A robot that cannot drive and does not start
at the goal, or cannot turn and whose line of travel misses the goal (or whose fixed heading is
not the goal's), cannot finish; with an initial speed or turn rate (``lv``,
``angularVelocity``) it coasts a little, so that is a warning. A goal too narrow for the
robot's shorter side cannot hold it (``goalCriterion`` "inside"). Otherwise the goal is looked
for on a coarse occupancy grid of the static obstacles, optimistic (the robot's shorter side
is all it needs, less half a cell's diagonal), so a goal it does not reach is walled in for
any heading: a warning, since the grid is coarse.
"""

from __future__ import annotations

import math
from collections import deque
from typing import TYPE_CHECKING

from stimuli.json_path import child_path

if TYPE_CHECKING:
    from stimuli.specs.active import ContinuousWorldSpec, GridWorldSpec
    from stimuli.specs.base import TrialSpec
    from stimuli.worlds.diff_drive_geometry import Rect
    from stimuli.worlds.diff_drive_params import DiffDriveParams, RobotParams
    from stimuli.worlds.grid import GridPose, GridWorld

Problem = tuple[str, str]

#: The continuous worlds' coarse occupancy grid has at most this many cells along its longer
#: side (cells of at least the trial's ``gridApproximation``).
COARSE_CELLS = 150

_AGENT_KEYS = {"human": "humanAgent", "autonomous": "autonomousAgent"}
_CANNOT = "so nobody can finish this trial"


Findings = tuple[list[Problem], list[Problem]]


def grid_findings(spec: TrialSpec, path: str) -> Findings:
    """``(errors, warnings)`` of a validated grid-world trial at JSON path ``path``: errors
    where nobody can finish it, warnings where that is likely. A world that cannot be built
    (reported by the smoke run) gets none. The grid types' plugins name it."""
    try:
        return _grid(spec, path)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return [], []  # the world refuses the spec: its own problem, reported when smoke-run


def continuous_findings(spec: TrialSpec, path: str) -> Findings:
    """As ``grid_findings``, for the continuous worlds' types."""
    try:
        return _continuous(spec, path)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return [], []


# -- grid worlds ------------------------------------------------------------------------------


def _reachable_cells(world: GridWorld, start: tuple[int, int]) -> set[tuple[int, int]]:
    from stimuli.worlds.planning import GRID_MOVES

    blocked = set(world.static_cells)
    seen = {start}
    frontier = deque([start])
    while frontier:
        x, y = frontier.popleft()
        for _, dx, dy in GRID_MOVES:
            cell = (x + dx, y + dy)
            inside = 0 <= cell[0] < world.width and 0 <= cell[1] < world.height
            if inside and cell not in blocked and cell not in seen:
                seen.add(cell)
                frontier.append(cell)
    return seen


def _headings(start: float, step: float) -> list[float]:
    """The headings reachable from ``start`` by turns of ``step`` degrees either way."""
    from stimuli.worlds.grid import ANGLE_TOLERANCE_DEG, angle_distance, normalize_angle

    found = [normalize_angle(start)]
    for k in range(1, math.ceil(360.0 / step) + 1):
        heading = normalize_angle(start + k * step)
        if any(angle_distance(heading, h) <= ANGLE_TOLERANCE_DEG for h in found):
            break
        found.append(heading)
    return sorted(found)


def _grid(spec: GridWorldSpec, path: str) -> tuple[list[Problem], list[Problem]]:
    from stimuli.worlds.grid import ANGLE_TOLERANCE_DEG, GRID_WORLDS, angle_distance

    world = GRID_WORLDS[spec.stimulusType].from_spec(spec)
    errors: list[Problem] = []
    warnings: list[Problem] = []
    goal = world.goal
    starts: list[tuple[str, GridPose]] = [
        (key, pose)
        for key, pose in (("humanAgent", world.human_start), ("autonomousAgent", world.agent_start))
        if pose is not None
    ]
    for key, pose in starts:
        for i, o in enumerate(world.obstacles):
            if (o.x, o.y) == pose.cell:
                warnings.append(
                    (
                        f"{path}.obstacles[{i}]",
                        f"lies on the start cell {pose.cell} of the {key}: the robot starts "
                        "inside an obstacle",
                    )
                )
    under = [i for i, o in enumerate(world.obstacles) if (o.x, o.y) == goal]
    for key, pose in starts:
        if pose.cell == goal:
            continue
        if goal in world.static_cells:
            which = ", ".join(f"obstacles[{i}]" for i in under)
            errors.append(
                (
                    f"{path}.goalLocationX",
                    f"the goal cell {goal} lies under an obstacle that never moves ({which}): "
                    f"the {key} can never enter it, {_CANNOT}",
                )
            )
        elif goal not in _reachable_cells(world, pose.cell):
            errors.append(
                (
                    path,
                    f"the goal cell {goal} cannot be reached from the {key}'s start {pose.cell}: "
                    f"obstacles that never move wall it in, {_CANNOT}",
                )
            )
    if world.goal_angle is not None and world.heading_step_deg is not None:
        for key, pose in starts:
            headings = _headings(pose.angle, world.heading_step_deg)
            if not any(
                angle_distance(h, world.goal_angle) <= ANGLE_TOLERANCE_DEG for h in headings
            ):
                listed = ", ".join(f"{h:g}" for h in headings)
                errors.append(
                    (
                        f"{path}.goalAngle",
                        f"{world.goal_angle:g} cannot be reached: the {key} starts at heading "
                        f"{pose.angle:g} and turns in steps of {world.heading_step_deg:g} "
                        f"degrees (reachable headings: {listed}; RemoteHRI turned by 45), "
                        f"{_CANNOT}",
                    )
                )
    return errors, warnings


# -- continuous worlds ------------------------------------------------------------------------


def _goal_region(params: DiffDriveParams, robot: RobotParams, slack: float) -> Rect | None:
    """Where the robot's centre may be at the goal, optimistically (any heading), widened by
    ``slack``; None when the robot cannot fit inside the goal at any heading."""
    from stimuli.worlds.diff_drive_geometry import Rect

    rect = params.goal.rect
    if params.goal.criterion == "centre":
        margin = 0.0
    elif params.goal.criterion == "overlap":
        margin = robot.radius_px
    else:
        # The robot's extent along any axis is at least its shorter side.
        margin = -0.5 * min(robot.length_px, robot.breadth_px)
        if rect.width + 2 * margin < 0 or rect.height + 2 * margin < 0:
            return None
    margin += slack
    return Rect(rect.x - margin, rect.y - margin, rect.width + 2 * margin, rect.height + 2 * margin)


def _line_meets(rect: Rect, x: float, y: float, angle_deg: float) -> bool:
    """Whether the line through ``(x, y)`` along spec heading ``angle_deg`` (screen direction
    ``(cos a, -sin a)``, driven either way) meets ``rect``."""
    dx, dy = math.cos(math.radians(angle_deg)), -math.sin(math.radians(angle_deg))
    low, high = -math.inf, math.inf
    for p, d, lo, hi in ((x, dx, rect.x, rect.x_max), (y, dy, rect.y, rect.y_max)):
        if abs(d) < 1e-12:
            if not lo <= p <= hi:
                return False
            continue
        t1, t2 = (lo - p) / d, (hi - p) / d
        low, high = max(low, min(t1, t2)), min(high, max(t1, t2))
    return low <= high


def _angle_off(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def _motion(
    robot: RobotParams, dynamic: bool, where: str, given: set[str]
) -> tuple[tuple[str, str] | None, tuple[str, str] | None]:
    """Why the robot can never drive and never turn (with the path to blame), or None each."""
    from stimuli.worlds.diff_drive_params import METRES_PER_PX

    drive = turn = None
    if robot.max_speed <= 0:
        drive = (where, "its linear speed limit is 0")
    elif dynamic and robot.friction >= robot.acceleration:
        px = METRES_PER_PX
        drive = (
            child_path(where, "linearMu" if "linearMu" in given else "linearAcceleration"),
            f"its friction linearMu * fps = {robot.friction / px:.4g} px/s^2 is at least its "
            f"acceleration linearAcceleration * fps = {robot.acceleration / px:.4g} px/s^2, "
            "so friction cancels a full command every frame",
        )
    if robot.max_turn <= 0:
        turn = (where, "its turn rate limit is 0")
    elif dynamic and robot.turn_friction >= robot.turn_acceleration:
        turn = (
            child_path(where, "rotationMu" if "rotationMu" in given else "angularAcceleration"),
            f"its turning friction rotationMu * fps = {robot.turn_friction:.4g} rad/s^2 "
            f"({math.degrees(robot.turn_friction):.4g} deg/s^2) is at least its turning "
            "acceleration angularAcceleration * fps = "
            f"{math.degrees(robot.turn_acceleration):.4g} deg/s^2, so friction cancels a "
            "full command every frame",
        )
    return drive, turn


def _continuous(spec: ContinuousWorldSpec, path: str) -> tuple[list[Problem], list[Problem]]:
    from stimuli.worlds.diff_drive_params import DiffDriveParams

    dynamic = str(spec.stimulusType) == "continuous-world-dynamic"
    params = DiffDriveParams.from_spec(spec, dynamic=dynamic)
    errors: list[Problem] = []
    warnings: list[Problem] = []
    for name, robot in params.robots().items():
        key = _AGENT_KEYS[name]
        where = child_path(path, key)
        agent = spec.humanAgent if name == "human" else spec.autonomousAgent
        assert agent is not None  # params.robots() has the agents the spec has
        given = set(agent.model_fields_set) | set(agent.model_extra or {})
        drive, turn = _motion(robot, dynamic, where, given)
        region = _goal_region(params, robot, 0.0)
        if region is None:
            errors.append(
                (
                    child_path(path, "goalWidth"),
                    f"the goal ({params.goal.rect.width:g} x {params.goal.rect.height:g} px) is "
                    f"narrower than the {key}'s shorter side "
                    f"({min(robot.length_px, robot.breadth_px):g} px): the robot can never lie "
                    f"inside it, {_CANNOT}",
                )
            )
            continue
        if drive is not None:
            if not region.contains((robot.x, robot.y)):
                coasts = robot.speed != 0
                (warnings if coasts else errors).append(
                    (
                        drive[0],
                        f"the {key} can never drive: {drive[1]}; it does not start at the "
                        f"goal, {'so it can only coast there' if coasts else _CANNOT}",
                    )
                )
            continue
        if turn is not None:
            goal_angle = params.goal.angle
            if not _line_meets(region, robot.x, robot.y, robot.angle):
                reason = (
                    f"the goal lies off its line of travel (heading {robot.angle:g} through "
                    f"({robot.x:g}, {robot.y:g}))"
                )
            elif (
                goal_angle is not None
                and _angle_off(robot.angle, goal_angle) > params.goal.tolerance
            ):
                reason = f"its heading {robot.angle:g} is not the goal's {goal_angle:g}"
            else:
                warnings.append((turn[0], f"the {key} can never turn: {turn[1]}"))
                continue
            coasts = robot.turn != 0
            (warnings if coasts else errors).append(
                (
                    turn[0],
                    f"the {key} can never turn: {turn[1]}; {reason}, "
                    f"{'so it can only coast round' if coasts else _CANNOT}",
                )
            )
            continue
        walled = _walled_in(params, robot)
        if walled is not None:
            warnings.append((path, f"the goal looks walled in for the {key}: {walled}"))
    return errors, warnings


def _walled_in(params: DiffDriveParams, robot: RobotParams) -> str | None:
    """Why the goal looks unreachable for ``robot`` on a coarse occupancy grid, or None."""
    import numpy as np

    from stimuli.worlds.diff_drive_planning import GridMap

    cell = max(params.grid_cell, max(params.width, params.height) / COARSE_CELLS)
    half_diagonal = cell / math.sqrt(2.0)
    side = min(robot.length_px, robot.breadth_px)
    clearance = max(0.0, 0.5 * side - half_diagonal)
    static = [o.rect for o in params.obstacles if not o.moving]
    # GridMap keeps cell centres ``radius + cell`` from obstacles and edges.
    grid = GridMap(params.width, params.height, cell, static, clearance - cell)
    blocked = grid.static
    region = _goal_region(params, robot, half_diagonal)
    assert region is not None
    xs = (np.arange(grid.nx) + 0.5) * cell
    ys = (np.arange(grid.ny) + 0.5) * cell
    target = ((xs >= region.x) & (xs <= region.x_max))[None, :] & (
        (ys >= region.y) & (ys <= region.y_max)
    )[:, None]
    target &= ~blocked
    if not target.any():
        return (
            "no place for its centre at the goal is clear of the static obstacles and the "
            f"world's edges (its shorter side is {side:g} px)"
        )
    start = grid.cell_of((robot.x, robot.y))
    seen = np.zeros_like(blocked)
    seen[start[1], start[0]] = True
    frontier = deque([start])
    while frontier:
        i, j = frontier.popleft()
        if target[j, i]:
            return None
        for ni, nj in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
            if 0 <= ni < grid.nx and 0 <= nj < grid.ny and not seen[nj, ni] and not blocked[nj, ni]:
                seen[nj, ni] = True
                frontier.append((ni, nj))
    return (
        f"on a grid of {cell:g} px cells no way from its start ({robot.x:g}, {robot.y:g}) "
        f"passes between the static obstacles, even for its shorter side ({side:g} px); "
        "check the obstacles"
    )
