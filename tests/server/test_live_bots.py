"""The live types' bots' policies (``stimuli/types/<type>/bot.py``) steer the replicas' worlds
the way a person would."""

from __future__ import annotations

from typing import Any

from stimuli.registry import REGISTRY
from stimuli.types.point_robot_modes.bot import point_robot_policy
from stimuli.types.robot_arm_6dof.bot import arm6_policy
from stimuli.worlds.base import Command, World


def _world(trial: dict[str, Any]) -> World:
    entry = REGISTRY[trial["stimulusType"]]
    assert entry.world is not None
    world = entry.world(entry.spec.model_validate(trial))
    world.reset(seed=0)
    return world


def _drive(world: World, policy: Any, ticks: int) -> dict[str, Any]:
    """Run ``policy`` on ``world`` for up to ``ticks`` (3 ticks per decision, as a bot holds
    its keys, its presses on the first); the last snapshot, with ``success`` once done."""
    scene = world.scene()
    keys = {"+": 1.0, "-": -1.0}
    for _ in range(0, ticks, 3):
        held, pressed = policy(world, scene, world.snapshot())
        # A mode action the trial's paradigm does not offer has no key: the press goes nowhere.
        pressed = [a for a in pressed if not a.startswith("mode") or a in scene["mode_actions"]]
        velocity = [0.0] * len(world.control_axes)
        for meaning in held:
            velocity[world.control_axes.index(meaning[1:])] = keys[meaning[0]]
        for tick in range(3):
            result = world.step(
                Command(tuple(velocity), tuple(pressed) if tick == 0 else ()), 1 / 60
            )
            if result.done:
                return {**world.snapshot(), "success": result.success}
    return world.snapshot()


def test_the_point_robot_bot_visits_the_turn_location_before_the_goal() -> None:
    # Chapter 4's L-shaped path: the goal counts only after the corner.
    trial = {
        "stimulusType": "point-robot-modes",
        "start": {"x": 0.15, "y": 0.15, "theta": 1.570796},
        "goals": [{"x": 0.85, "y": 0.85, "theta": 0.0, "name": "goal"}],
        "turnLocations": [{"x": 0.15, "y": 0.85, "theta": 0.0, "name": "corner"}],
        "modeSwitching": "bidirectional-cyclic",
        "maxLinearSpeed": 0.3,
        "timeLimit": 60,
    }
    last = _drive(_world(trial), point_robot_policy, 60 * 60)
    assert last["success"] is True and last["waypoints_visited"] == 1


def test_the_arm_bot_presses_the_mode_button_under_direct_switching() -> None:
    # Fig. 5.5's 2-axis joystick: no mode_next, a button per mode; the goal needs x, y and z.
    trial = {
        "stimulusType": "robot-arm-6dof",
        "interface": "joystick-2axis",
        "goals": [{"position": [0.52, 0.12, 0.18], "orientation": [0.707107, 0.0, 0.707107, 0.0]}],
        "timeLimit": 60,
    }
    world = _world(trial)
    assert "mode_next" not in world.scene()["mode_actions"]
    last = _drive(world, arm6_policy, 60 * 60)
    assert last["success"] is True
