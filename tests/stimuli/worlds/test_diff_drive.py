"""Differential-drive worlds (pymunk): RemoteHRI's continuous-world and continuous-world-dynamic.

No tunnelling at 1x and 10x speed, goals with and without heading, one collision per contact,
the dynamic model's closed forms (RemoteHRI's per-frame formulas), limits, determinism, exact
snapshot round trips, moving obstacles, the A* agent, and every RemoteHRI continuous trial.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from stimuli.registry import REGISTRY
from stimuli.worlds.base import STOP, Command
from stimuli.worlds.diff_drive import (
    METRES_PER_PX,
    SUBSTEP_S,
    ContinuousWorld,
    ContinuousWorldDynamic,
)
from stimuli.worlds.diff_drive_geometry import Rect, box_corners
from stimuli.worlds.diff_drive_planning import GridMap, astar_grid, nearest_free, plan_path

DT = 1.0 / 60.0
EXPERIMENTS = Path(__file__).resolve().parents[4] / "shared" / "remotehri-experiments"
WORLDS: dict[str, type[ContinuousWorld]] = {
    "continuous-world": ContinuousWorld,
    "continuous-world-dynamic": ContinuousWorldDynamic,
}
FORWARD = Command(velocity=(1.0, 0.0))


def trial(kind: str = "continuous-world", **overrides: Any) -> dict[str, Any]:
    data: dict[str, Any] = {
        "stimulusType": kind,
        "worldWidth": 600,
        "worldHeight": 400,
        "goalLocationX": 400,
        "goalLocationY": 150,
        "goalWidth": 100,
        "goalHeight": 100,
        "obstacles": [],
        "humanAgent": {
            "x": 100,
            "y": 200,
            "angle": 0,
            "velocity": 250,
            "angularVelocity": 120,
            "width": 50,
            "height": 50,
        },
    }
    data.update(overrides)
    return data


def dynamic_agent(**overrides: Any) -> dict[str, Any]:
    """The human agent of Experiment_ContDyn.json's first trial."""
    agent: dict[str, Any] = {
        "x": 250,
        "y": 250,
        "angle": 90,
        "xv": 0.0,
        "yv": 0.0,
        "lv": 0.0,
        "angularVelocity": 0.0,
        "maxLinearVelocity": 100,
        "maxAngularVelocity": 50,
        "linearAcceleration": 10,
        "angularAcceleration": 10,
        "width": 50,
        "height": 50,
        "linearMu": 1,
        "rotationMu": 0.1,
    }
    agent.update(overrides)
    return agent


def build(data: dict[str, Any]) -> ContinuousWorld:
    kind = data["stimulusType"]
    return WORLDS[kind].from_spec(REGISTRY[kind].spec.model_validate(data))


def run(world: ContinuousWorld, command: Command, seconds: float) -> list[dict[str, Any]]:
    events: list[dict[str, Any]] = []
    for _ in range(round(seconds / DT)):
        events += world.step(command, DT).events
    return events


def remotehri_trials() -> list[tuple[str, int, dict[str, Any]]]:
    found: list[tuple[str, int, dict[str, Any]]] = []

    def walk(name: str, node: Any) -> None:
        if isinstance(node, dict):
            if str(node.get("stimulusType", "")).startswith("continuous-world"):
                found.append((name, len(found), node))
            for value in node.values():
                walk(name, value)
        elif isinstance(node, list):
            for value in node:
                walk(name, value)

    for path in sorted(EXPERIMENTS.glob("*.json")):
        walk(path.name, json.loads(path.read_text()))
    return found


TRIALS = remotehri_trials()


# -- RemoteHRI's files -------------------------------------------------------------------------


def test_the_files_hold_the_continuous_trials_we_expect() -> None:
    names = [name for name, _, _ in TRIALS]
    assert names.count("Experiment.json") == 2
    assert names.count("OldExperiment.json") == 1
    assert names.count("Experiment_ContDyn.json") == 2
    assert names.count("Experiment_ContDyn_awt.json") == 6


@pytest.mark.parametrize(("name", "index", "data"), TRIALS, ids=[f"{n}-{i}" for n, i, _ in TRIALS])
def test_every_remotehri_continuous_trial_builds_and_steps(
    name: str, index: int, data: dict[str, Any]
) -> None:
    kind = data["stimulusType"]
    world = WORLDS[kind].from_spec(REGISTRY[kind].spec.model_validate(data))
    assert world.kind == kind
    scene = json.loads(json.dumps(world.scene()))
    assert scene["width"] == data["worldWidth"]
    assert scene["goal"]["x"] == data["goalLocationX"]
    assert scene["goal"]["angle"] == data.get("goalLocationAngle")
    assert len(scene["obstacles"]) == len(data["obstacles"])
    first = json.loads(json.dumps(world.snapshot()))
    assert first["human"]["x"] == data["humanAgent"]["x"]
    assert first["human"]["angle"] == data["humanAgent"]["angle"]
    events = run(world, Command(velocity=(1.0, 0.5)), 0.5)
    assert json.loads(json.dumps(events)) == events
    moved = world.snapshot()["human"]
    assert (moved["x"], moved["y"]) != (first["human"]["x"], first["human"]["y"])
    assert world.summary()["path_length"] > 0


def test_the_two_agent_trial_autonomous_robot_reaches_the_goal() -> None:
    data = next(d for n, _, d in TRIALS if n == "Experiment.json" and "autonomousAgent" in d)
    world = build(data)
    assert world.scene()["goal"]["criterion"] == "overlap"  # two robots share the goal
    plan = world.snapshot()["autonomous"]["plan"]
    assert plan is not None and plan[0] == [150.0, 100.0]
    run(world, STOP, 1.0)
    assert world.snapshot()["autonomous"]["x"] == 150.0  # waits for the first input
    world.step(Command(velocity=(0.0, 0.01)), DT)  # RemoteHRI: the first key press starts it
    for _ in range(round(20 / DT)):
        world.step(STOP, DT)
        if world.robots["autonomous"].at_goal:
            break
    aa = world.summary()["agents"]["autonomous"]
    assert aa["at_goal"] and aa["goal_time_s"] < 15.0
    assert aa["collisions"] == 0
    parked = world.snapshot()["autonomous"]
    run(world, STOP, 0.5)
    assert world.snapshot()["autonomous"]["x"] == parked["x"]  # it stops at the goal


@pytest.mark.parametrize("goal_angle", [None, 270.0])
def test_the_autonomous_robot_alone_ends_inside_and_oriented(goal_angle: float | None) -> None:
    data = copy.deepcopy(
        next(d for n, _, d in TRIALS if n == "Experiment.json" and "autonomousAgent" in d)
    )
    del data["humanAgent"]
    if goal_angle is not None:
        data["goalLocationAngle"] = goal_angle
    # "inside" was this trial's default (one robot) until RemoteHRI's "overlap" became every
    # trial's; the test is that the autonomy can park the whole body in the goal, so it asks.
    data["goalCriterion"] = "inside"
    world = build(data)
    assert world.scene()["goal"]["criterion"] == "inside"
    for _ in range(round(25 / DT)):
        if world.step(STOP, DT).done:
            break
    summary = world.summary()
    assert summary["success"] and summary["time_s"] < 20.0
    assert summary["collisions"] == 0
    robot = world.robots["autonomous"]
    corners = box_corners(robot.x, robot.y, -math.radians(robot.angle), 50, 50)
    assert all(600 <= x <= 700 and 50 <= y <= 150 for x, y in corners)
    if goal_angle is not None:
        assert abs((robot.angle - goal_angle + 180) % 360 - 180) <= 10


def test_a_dynamic_autonomous_robot_turns_to_an_oriented_goal() -> None:
    # Experiment_ContDyn_awt.json's "fwr_cw" trial, its robot driven by the autonomy: from
    # a = -90 (facing up on screen) to the goal on its right, ending at a = 90 (facing down).
    data = copy.deepcopy(
        next(d for n, _, d in TRIALS if d.get("trial_type") == "fwr_cw" and n.endswith("awt.json"))
    )
    data["autonomousAgent"] = data.pop("humanAgent")
    world = build(data)
    for _ in range(round(15 / DT)):
        if world.step(STOP, DT).done:
            break
    robot = world.robots["autonomous"]
    assert world.done and world.summary()["time_s"] < 10.0
    assert abs(robot.angle - 90.0) <= 10.0
    assert robot.x - 25 >= 525 and robot.x + 25 <= 605  # inside the 80 px goal
    assert abs(robot.v) <= 150 and abs(robot.w) <= 100


# -- no tunnelling -----------------------------------------------------------------------------

WALL_X = 400.0
SLOP = 0.1  # px pymunk lets bodies overlap before pushing them apart


def wall_trial(kind: str, speed: float, y: float, angle: float) -> dict[str, Any]:
    """A 10 px wall across the whole world at x = 400..410, the robot 75 px before it."""
    agent: dict[str, Any] = {"x": 300, "y": y, "angle": angle, "width": 50, "height": 50}
    if kind == "continuous-world":
        agent |= {"velocity": speed, "angularVelocity": 120}
    else:
        agent |= dynamic_agent(
            maxLinearVelocity=speed, linearAcceleration=speed, linearMu=1, x=300, y=y, angle=angle
        )
    return trial(
        kind,
        worldWidth=700,
        worldHeight=400,
        goalLocationX=600,
        goalLocationY=0,
        goalWidth=100,
        goalHeight=100,
        humanAgent=agent,
        obstacles=[{"locationX": WALL_X, "locationY": 0, "width": 10, "height": 400}],
    )


# Start heights and headings that meet the wall within the run (a > 0 heads to smaller y).
WALL_CASES = [
    (y, a)
    for y in (60.0, 200.0, 340.0)
    for a in (0.0, 30.0, -30.0, 50.0, -50.0)
    if not (a > 0 and y < 100) and not (a < 0 and y > 300)
]


@pytest.mark.parametrize("scale", [1, 10])
@pytest.mark.parametrize(
    ("kind", "speed"), [("continuous-world", 250.0), ("continuous-world-dynamic", 150.0)]
)
def test_no_tunnelling_through_a_thin_wall(kind: str, speed: float, scale: int) -> None:
    """Full speed (and 10x) into a 10 px wall at several heights and headings, then, still
    pushing, turning against it: no corner of the body ever gets past the wall's near face by
    more than one sub-step's bound."""
    speed *= scale
    for y, angle in WALL_CASES:
        for turn in (0.0, 1.0):
            world = build(wall_trial(kind, speed, y, angle))
            assert world.max_step_px == 2.5  # a quarter of the wall's thickness
            reached = -math.inf
            command = FORWARD
            for _ in range(round(0.8 / DT)):
                if world.step(command, DT).events:
                    command = Command(velocity=(1.0, turn))  # first contact: now turn too
                r = world.robots["human"]
                xs = [p[0] for p in box_corners(r.x, r.y, -math.radians(r.angle), 50, 50)]
                reached = max(reached, max(xs))
                assert max(xs) <= WALL_X + world.max_step_px + SLOP, (y, angle, turn)
                assert r.x < WALL_X
            assert reached > WALL_X - 1.0, (y, angle, turn)  # it did hit the wall
            # One contact while pushing straight; turning away may swing a corner back in.
            assert world.collisions_by["obstacle"] == 1 or (
                turn and world.collisions_by["obstacle"] > 1
            )


def test_sub_steps_grow_with_speed() -> None:
    slow = build(wall_trial("continuous-world", 250, 200, 0))
    fast = build(wall_trial("continuous-world", 2500, 200, 0))
    assert slow.max_step_px == fast.max_step_px == 2.5

    def per_tick(world: ContinuousWorld) -> int:
        return math.ceil(world._reach_px * DT / world.max_step_px)

    assert max(math.ceil(DT / SUBSTEP_S), per_tick(slow)) == 4
    assert per_tick(fast) >= 17


# -- kinematics and dynamics -------------------------------------------------------------------


def test_kinematic_speeds_are_remotehris_px_per_second_and_degrees_per_second() -> None:
    world = build(
        trial(humanAgent={"x": 300, "y": 300, "angle": 90, "velocity": 250, "angularVelocity": 120})
    )
    run(world, FORWARD, 0.5)
    r = world.robots["human"]
    # a = 90 moves by (cos a, -sin a): towards smaller y; one sub-step of latency.
    assert r.x == pytest.approx(300, abs=1e-9)
    assert 300 - r.y == pytest.approx(125 - 250 * SUBSTEP_S, abs=1e-6)
    run(world, Command(velocity=(0.0, 1.0)), 0.5)  # A: turn left, the spec angle decreases
    assert world.robots["human"].angle == pytest.approx(90 - 60, abs=0.6)
    assert world.robots["human"].w == pytest.approx(-120)


def test_dynamic_closed_form_from_remotehris_per_frame_formulas() -> None:
    # linearAcceleration 10 and linearMu 1 at fps 60: A = 600, M = 60 px/s^2; vmax 100 px/s.
    world = build(trial("continuous-world-dynamic", humanAgent=dynamic_agent()))
    scene = world.scene()["agents"]["human"]
    assert scene["acceleration"] == pytest.approx(600)
    assert scene["friction"] == pytest.approx(60)
    assert scene["turn_acceleration"] == pytest.approx(600)
    assert scene["turn_friction"] == pytest.approx(math.degrees(0.1 * 60))
    run(world, FORWARD, 0.1)
    assert world.robots["human"].v == pytest.approx(540 * 0.1, abs=1e-6)
    run(world, FORWARD, 0.4)
    assert world.robots["human"].v == pytest.approx(100, abs=1e-9)  # capped
    run(world, STOP, 1.0)
    assert world.robots["human"].v == pytest.approx(100 - 60, abs=1e-6)  # Coulomb decay


def test_dynamic_friction_brings_the_robot_to_rest() -> None:
    world = build(trial("continuous-world-dynamic", humanAgent=dynamic_agent()))
    run(world, Command(velocity=(1.0, 1.0)), 0.5)
    r = world.robots["human"]
    assert r.v == pytest.approx(100) and r.w == pytest.approx(-50)
    run(world, STOP, 0.2)  # 50 deg/s / (0.1 rad * 60 /s^2) = 0.15 s
    assert world.robots["human"].w == 0.0
    run(world, STOP, 100 / 60 - 0.2 + 0.05)  # 100 px/s / 60 px/s^2
    rest = world.snapshot()["human"]
    assert rest["v"] == 0.0 and rest["w"] == 0.0
    run(world, STOP, 1.0)
    after = world.snapshot()["human"]
    assert (after["x"], after["y"], after["angle"]) == (rest["x"], rest["y"], rest["angle"])


def test_a_wall_stops_the_dynamic_robot() -> None:
    world = build(wall_trial("continuous-world-dynamic", 150.0, 200.0, 0.0))
    run(world, FORWARD, 0.7)  # at 150 px/s after 5 ms; the wall is 75 px away
    r = world.robots["human"]
    assert r.contact and r.v == 0.0  # the solver's velocity along the heading: none
    assert r.x + 25 == pytest.approx(400, abs=0.5)
    run(world, Command(velocity=(-1.0, 0.0)), 0.2)
    assert world.robots["human"].v < 0 and not world.robots["human"].contact


@pytest.mark.parametrize("kind", ["continuous-world", "continuous-world-dynamic"])
def test_velocity_limits_hold(kind: str) -> None:
    agent = (
        {"x": 300, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120}
        if kind == "continuous-world"
        else dynamic_agent(
            x=300,
            y=200,
            maxLinearVelocity=150,
            maxAngularVelocity=100,
            linearAcceleration=50,
            angularAcceleration=15,
        )
    )
    world = build(trial(kind, worldWidth=2000, worldHeight=2000, humanAgent=agent))
    v_max = 250 if kind == "continuous-world" else 150
    w_max = 120 if kind == "continuous-world" else 100
    rng = np.random.default_rng(3)
    for _ in range(180):
        before = world.robots["human"]
        x, y = before.x, before.y
        command = Command(velocity=(float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1))))
        world.step(command, DT)
        r = world.robots["human"]
        assert abs(r.v) <= v_max + 1e-9 and abs(r.w) <= w_max + 1e-9
        assert math.hypot(r.x - x, r.y - y) <= v_max * DT + 1e-6


# -- goal ----------------------------------------------------------------------------------------


def test_goal_criterion_inside_needs_the_whole_body_inside() -> None:
    # The option, no longer the default (RemoteHRI's overlap is, test below).
    world = build(trial(goalCriterion="inside"))  # the centre travels from x = 100; goal 400..500
    events = run(world, FORWARD, 1.2)  # centre at about 395: overlapping, not inside
    assert not world.done and not any(e["kind"] == "goal" for e in events)
    for _ in range(12):
        result = world.step(FORWARD, DT)
        if result.done:
            break
    assert result.done and result.success
    assert next(e for e in result.events if e["kind"] == "goal")["agent"] == "human"
    assert world.robots["human"].x == pytest.approx(425, abs=2.0)  # rear edge at x = 400
    summary = world.summary()
    assert summary["success"] and summary["time_s"] == pytest.approx(1.3, abs=0.02)
    assert summary["path_length"] == pytest.approx(325, abs=2.0)
    frozen = world.snapshot()
    assert world.step(FORWARD, DT).done and world.snapshot() == frozen


@pytest.mark.parametrize("given", [None, "overlap"])
def test_goal_overlap_criterion_is_remotehris_and_the_default(given: str | None) -> None:
    world = build(trial() if given is None else trial(goalCriterion=given))
    assert world.scene()["goal"]["criterion"] == "overlap"
    run(world, FORWARD, 1.0)  # front edge at about 349
    assert not world.done
    run(world, FORWARD, 0.25)  # front edge past 400
    assert world.done


def test_every_remotehri_continuous_trial_defaults_to_overlap() -> None:
    for name, _, data in TRIALS:
        if "goalCriterion" not in data:
            assert build(copy.deepcopy(data)).scene()["goal"]["criterion"] == "overlap", name


def test_goal_with_orientation_needs_the_heading_within_tolerance() -> None:
    world = build(trial(goalLocationAngle=90))
    run(world, FORWARD, 1.4)  # centre at 450, the goal's centre, heading 0
    assert world.robots["human"].x == pytest.approx(450, abs=2.0)
    assert not world.done and world.robots["human"].contact is False
    right = Command(velocity=(0.0, -1.0))  # D: clockwise on screen, the spec angle grows
    run(world, right, 0.5)  # 60 degrees: 30 off the goal's 90
    assert world.robots["human"].angle == pytest.approx(60, abs=0.6)
    assert not world.done
    for _ in range(20):
        if world.step(right, DT).done:
            break
    assert world.done
    assert abs(world.robots["human"].angle - 90) <= 10.0
    assert world.robots["human"].angle < 85  # ended as soon as it was within 10 degrees


def test_goal_tolerance_is_a_trial_key() -> None:
    world = build(trial(goalLocationAngle=90, goalAngleTolerance=2))
    assert world.scene()["goal"]["angle_tolerance"] == 2
    run(world, FORWARD, 1.4)
    for _ in range(60):
        if world.step(Command(velocity=(0.0, -1.0)), DT).done:
            break
    assert world.done and abs(world.robots["human"].angle - 90) <= 2.0


def test_two_robots_end_when_both_are_at_the_goal() -> None:
    data = trial(
        humanAgent={"x": 450, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120},
        autonomousAgent={"x": 100, "y": 80, "angle": 0, "velocity": 250, "angularVelocity": 120},
        autonomousStart="immediately",
    )
    world = build(data)
    world.step(STOP, DT)
    assert world.robots["human"].at_goal and not world.done
    for _ in range(round(10 / DT)):
        if world.step(STOP, DT).done:
            break
    assert world.done and world.robots["autonomous"].at_goal
    assert world.summary()["goal_time_s"] == world.robots["autonomous"].goal_t


# -- collisions ----------------------------------------------------------------------------------


def wall_world(**agent: Any) -> ContinuousWorld:
    human = {"x": 300, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120} | agent
    return build(
        trial(
            worldWidth=700,
            goalLocationX=600,
            goalLocationY=0,
            humanAgent=human,
            obstacles=[{"locationX": 400, "locationY": 50, "width": 10, "height": 300}],
        )
    )


def collisions(events: list[dict[str, Any]]) -> list[dict[str, Any]]:
    return [e for e in events if e["kind"] == "collision"]


def test_a_collision_counts_once_per_contact() -> None:
    world = wall_world()
    hits = collisions(run(world, FORWARD, 1.0))  # hits at 0.3 s, then keeps pushing
    assert len(hits) == 1
    assert hits[0] | {"t": 0} == {
        "kind": "collision",
        "agent": "human",
        "with": "obstacle",
        "index": 0,
        "t": 0,
    }
    assert world.snapshot()["contact"] and world.snapshot()["human"]["contact"]
    assert not collisions(run(world, STOP, 0.5))  # resting against the wall
    assert not collisions(run(world, Command(velocity=(-1.0, 0.0)), 0.5))  # backing off
    assert not world.snapshot()["contact"]
    assert len(collisions(run(world, FORWARD, 1.0))) == 1  # a new contact
    assert world.summary()["collisions"] == 2
    assert world.summary()["collisions_by"] == {"boundary": 0, "obstacle": 2, "agent": 0}


def test_sliding_along_a_wall_is_one_collision() -> None:
    world = wall_world(x=340, y=100, angle=-70)  # heading (0.34, 0.94): down the wall's face
    events = run(world, FORWARD, 1.0)
    r = world.robots["human"]
    assert r.y > 250  # it slid along
    assert r.x < 400
    assert [e["with"] for e in collisions(events)] == ["obstacle"]


def test_the_world_edges_are_walls() -> None:
    world = build(
        trial(
            humanAgent={"x": 100, "y": 200, "angle": 180, "velocity": 250, "angularVelocity": 120}
        )
    )
    hits = collisions(run(world, FORWARD, 1.0))
    assert [(e["with"], e["side"]) for e in hits] == [("boundary", "x_min")]
    assert world.robots["human"].x == pytest.approx(25, abs=0.5)


def test_robots_collide_once_between_themselves() -> None:
    data = trial(
        humanAgent={"x": 100, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120},
        autonomousAgent={"x": 250, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120},
        goalLocationX=500,
        goalLocationY=0,
    )
    world = build(data)
    world.robots["autonomous"].plan = None  # keep the autonomous robot where it is
    world.robots["autonomous"].replan_at = math.inf
    hits = collisions(run(world, FORWARD, 1.0))
    assert [(e["agent"], e["with"]) for e in hits] == [("human", "autonomous")]
    assert world.summary()["collisions"] == 1
    assert world.summary()["agents"]["autonomous"]["collisions"] == 1


# -- moving obstacles ----------------------------------------------------------------------------


def test_moving_obstacles_bounce_at_the_world_edges() -> None:
    data = trial(
        worldWidth=400,
        humanAgent={"x": 50, "y": 350, "angle": 0, "velocity": 250, "angularVelocity": 120},
        goalLocationX=300,
        goalLocationY=300,
        obstacles=[{"locationX": 0, "locationY": 100, "width": 20, "height": 20, "velocityX": 300}],
    )
    world = build(data)
    assert world.scene()["obstacles"][0]["moving"]
    xs = []
    for _ in range(round(2.0 / DT)):
        world.step(STOP, DT)
        (moving,) = world.snapshot()["obstacles"]
        xs.append(moving["x"])
        assert -1e-9 <= moving["x"] <= 380 + 1e-9 and moving["y"] == 100
    assert max(xs) == pytest.approx(380, abs=5.1) and moving["vx"] == -300
    assert xs[-1] == pytest.approx(380 - (600 - 380), abs=5.1)  # 600 px travelled in 2 s


def test_a_moving_obstacle_pauses_rather_than_push_a_robot() -> None:
    data = trial(
        worldWidth=400,
        humanAgent={"x": 200, "y": 110, "angle": 90, "velocity": 250, "angularVelocity": 120},
        goalLocationX=300,
        goalLocationY=300,
        obstacles=[{"locationX": 0, "locationY": 100, "width": 20, "height": 20, "deltaX": 300}],
    )
    world = build(data)
    events = run(world, STOP, 1.0)
    (moving,) = world.snapshot()["obstacles"]
    assert moving["x"] + 20 <= 175 + 0.2  # waiting at the robot's side
    assert world.robots["human"].x == 200 and not collisions(events)
    run(world, FORWARD, 0.5)  # the robot drives out of its lane (towards smaller y)
    run(world, STOP, 0.5)
    assert world.snapshot()["obstacles"][0]["x"] > 200


def test_obstacle_velocity_keys_must_be_numbers() -> None:
    with pytest.raises(ValueError, match="velocityX"):
        build(
            trial(
                obstacles=[
                    {"locationX": 0, "locationY": 0, "width": 5, "height": 5, "velocityX": "fast"}
                ]
            )
        )


# -- determinism and round trips -----------------------------------------------------------------


def scripted(k: int) -> Command:
    return Command(velocity=(1.0, 0.8 if (k // 40) % 2 else -0.6))


def two_agent_trial() -> dict[str, Any]:
    data = copy.deepcopy(
        next(d for n, _, d in TRIALS if n == "Experiment.json" and "autonomousAgent" in d)
    )
    data["obstacles"].append(
        {
            "locationX": 300,
            "locationY": 560,
            "width": 30,
            "height": 30,
            "velocityX": 120,
            "velocityY": -40,
        }
    )
    return data


def test_seeded_runs_are_identical() -> None:
    a, b = build(two_agent_trial()), build(two_agent_trial())
    assert a.reset(seed=7) == b.reset(seed=7)
    for k in range(240):
        assert a.step(scripted(k), DT).events == b.step(scripted(k), DT).events
    assert a.snapshot() == b.snapshot()
    assert a.summary() == b.summary()


@pytest.mark.parametrize("kind", ["continuous-world", "continuous-world-dynamic"])
def test_snapshot_restore_resumes_exactly(kind: str) -> None:
    data = two_agent_trial()
    data["stimulusType"] = kind
    if kind == "continuous-world-dynamic":
        data["humanAgent"] |= dynamic_agent(
            x=400, y=300, maxLinearVelocity=250, linearAcceleration=40
        )
    original = build(data)
    for k in range(150):
        original.step(scripted(k), DT)
    assert any(r.contacts for r in original.robots.values())  # mid-contact is the hard case
    saved = json.loads(json.dumps(original.snapshot()))
    resumed = build(data)
    resumed.restore(saved)
    assert resumed.snapshot() == saved
    for k in range(150, 330):
        assert original.step(scripted(k), DT).events == resumed.step(scripted(k), DT).events
        assert original.snapshot() == resumed.snapshot()
    assert original.summary() == resumed.summary()


def test_restore_refuses_a_snapshot_of_another_trial() -> None:
    world = build(two_agent_trial())
    snap = world.snapshot()
    del snap["autonomous"]
    with pytest.raises(ValueError, match="autonomous"):
        world.restore(snap)


# -- the autonomous agent's planner --------------------------------------------------------------


def test_the_autonomous_robot_goes_round_a_human_in_its_way() -> None:
    data = trial(
        humanAgent={"x": 300, "y": 340, "angle": 0, "velocity": 250, "angularVelocity": 120},
        autonomousAgent={"x": 100, "y": 200, "angle": 0, "velocity": 250, "angularVelocity": 120},
        autonomousStart="immediately",
    )
    world = build(data)
    assert len(world.robots["autonomous"].plan or []) == 2  # straight at first
    snap = world.snapshot()
    snap["human"]["y"] = 200.0  # the human robot steps into the way
    world.restore(snap)
    events: list[dict[str, Any]] = []
    for _ in range(round(10 / DT)):
        result = world.step(STOP, DT)
        events += result.events
        if world.robots["autonomous"].at_goal:
            break
    assert world.robots["autonomous"].at_goal
    assert [e["ok"] for e in events if e["kind"] == "plan"] == [True]
    assert not collisions(events)


def test_grid_astar_is_optimal_and_does_not_cut_corners() -> None:
    blocked = np.zeros((5, 5), dtype=np.bool_)
    blocked[1:4, 2] = True  # a wall in column 2, rows 1..3
    path = astar_grid(blocked, (0, 2), (4, 2))
    assert path is not None and path[0] == (0, 2) and path[-1] == (4, 2)
    cost = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    # (0,2) -> (1,1) -> (1,0) -> (2,0) -> (3,0) -> (3,1) -> (4,2): the diagonals past the wall's
    # ends would cut its corners.
    assert cost == pytest.approx(4 + 2 * math.sqrt(2))
    for a, b in itertools.pairwise(path):
        if a[0] != b[0] and a[1] != b[1]:
            assert not blocked[a[1], b[0]] and not blocked[b[1], a[0]]
    blocked[:, 2] = True
    assert astar_grid(blocked, (0, 2), (4, 2)) is None
    assert nearest_free(blocked, (2, 2), 3) in {(1, 2), (3, 2)}


def test_planned_segments_keep_the_robot_clear() -> None:
    wall = Rect(2.0, 0.0, 0.1, 3.0)
    grid = GridMap(5.0, 4.0, 0.03, [wall], radius=0.354)
    path = plan_path(grid, grid.static, (0.6, 0.6), (4.4, 0.6))
    assert path is not None and path[0] == (0.6, 0.6) and path[-1] == (4.4, 0.6)
    assert len(path) <= 8  # up, a few short segments round the wall's inflated end, down
    for a, b in itertools.pairwise(path):
        for t in np.linspace(0, 1, 200):
            p = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
            assert wall.distance_to(p) > 0.354
            assert 0.354 < p[0] < 5.0 - 0.354 and 0.354 < p[1] < 4.0 - 0.354


@pytest.mark.parametrize("gap", [0.79, 0.84, 0.70])
def test_a_passage_narrower_than_a_search_block_is_found_or_refused(gap: float) -> None:
    # A 4 m x 4 m world on 3 cm cells is searched on 3 x 3 blocks first. A 0.79 m gap leaves
    # one or two free cells for the robot's centre, no free block: the cell grid finds it.
    # 0.84 m holds a free block; 0.70 m is narrower than the robot's clearance.
    radius, y0 = 0.354, 1.6
    walls = [Rect(2.0, 0.0, 0.1, y0), Rect(2.0, y0 + gap, 0.1, 4.0 - y0 - gap)]
    grid = GridMap(4.0, 4.0, 0.03, walls, radius=radius)
    path = plan_path(grid, grid.static, (0.6, 0.6), (3.4, 0.6))
    if gap < 2 * grid.clearance:  # no free cell in the gap at all
        assert path is None
        return
    assert path is not None
    crossing = [
        (a[1] + (b[1] - a[1]) * (2.05 - a[0]) / (b[0] - a[0]))
        for a, b in itertools.pairwise(path)
        if (a[0] - 2.05) * (b[0] - 2.05) < 0
    ]
    assert len(crossing) == 1 and y0 + radius < crossing[0] < y0 + gap - radius


# -- contract details ----------------------------------------------------------------------------


def test_scene_reports_the_frame_and_the_scale() -> None:
    world = build(trial())
    scene = world.scene()
    assert scene["metres_per_px"] == METRES_PER_PX == 0.01
    assert scene["frame"]["y_axis"] == "up"
    assert scene["control_axes"] == ["linear", "angular"] and scene["actions"] == []
    assert ContinuousWorld.control_axes == ("linear", "angular")
    assert ContinuousWorldDynamic.actions == ()


def test_from_spec_takes_json_and_refuses_other_specs() -> None:
    world = ContinuousWorldDynamic.from_spec(
        trial("continuous-world-dynamic", humanAgent=dynamic_agent())
    )
    assert isinstance(world, ContinuousWorldDynamic) and world.kind == "continuous-world-dynamic"
    grid = REGISTRY["grid-world"].spec.model_validate(
        {
            "stimulusType": "grid-world",
            "width": 3,
            "height": 3,
            "goalLocationX": 2,
            "goalLocationY": 2,
            "humanAgent": {"x": 0, "y": 0},
        }
    )
    with pytest.raises(TypeError, match="continuous-world"):
        ContinuousWorld.from_spec(grid)


def test_bad_commands_and_keys_are_refused() -> None:
    world = build(trial())
    with pytest.raises(ValueError, match="components"):
        world.step(Command(velocity=(1.0,)), DT)
    with pytest.raises(ValueError, match="finite"):
        world.step(Command(velocity=(math.nan, 0.0)), DT)
    with pytest.raises(ValueError, match="unknown action"):
        world.step(Command(actions=("up",)), DT)
    with pytest.raises(ValueError, match="dt"):
        world.step(STOP, 0.0)
    with pytest.raises(ValueError, match="goalCriterion"):
        build(trial(goalCriterion="near"))
    with pytest.raises(ValueError, match="goalAngleTolerance"):
        build(trial(goalAngleTolerance=-1))
    with pytest.raises(ValueError, match="autonomousStart"):
        build(trial(autonomousStart="later"))


# -- bounded cost ------------------------------------------------------------------------------


def test_a_step_takes_at_most_max_substeps_whatever_its_dt() -> None:
    from stimuli.worlds.diff_drive import MAX_SUBSTEPS

    world = build(trial())
    assert world.substeps(DT) == 4
    assert world.substeps(10.0) == world.substeps(1e300) == MAX_SUBSTEPS
    steps: list[float] = []
    live_step = world._substep

    def counted(live: Any, u: tuple[float, float], h: float, events: list[Any]) -> None:
        steps.append(h)
        live_step(live, u, h, events)

    world._substep = counted  # type: ignore[method-assign]
    world.step(STOP, 10.0)  # standing still: nothing ends the step early
    assert len(steps) == MAX_SUBSTEPS and sum(steps) == pytest.approx(10.0)


def test_a_trial_whose_ticks_would_need_more_substeps_is_refused_when_built() -> None:
    from stimuli.worlds.diff_drive import MAX_SUBSTEPS, DiffDriveParams

    # A 1 mm robot at 100 m/s: each tick would cross a quarter of it thousands of times.
    fast = trial(humanAgent={"x": 100, "y": 200, "velocity": 10_000, "width": 0.1, "height": 0.1})
    spec = REGISTRY["continuous-world"].spec.model_validate(fast)
    with pytest.raises(ValueError, match=f"more than the {MAX_SUBSTEPS} a tick may take"):
        ContinuousWorld(DiffDriveParams.from_spec(spec, dynamic=False))  # type: ignore[arg-type]
    # The same robot ten thousand times slower needs few.
    slow = trial(humanAgent={"x": 100, "y": 200, "velocity": 1, "width": 0.1, "height": 0.1})
    assert build(slow).substeps(DT) <= MAX_SUBSTEPS
