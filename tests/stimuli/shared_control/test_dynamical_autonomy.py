"""The stable-DS autonomy (Sec. 7.2.7) inside the shared-control tick of a 6-DoF arm trial."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from stimuli.registry import REGISTRY
from stimuli.shared_control.pipeline import SharedControl
from stimuli.worlds.arm_6dof import Arm6Dof
from stimuli.worlds.base import Command

GOALS = [[0.4, 0.15, 0.25], [0.45, -0.2, 0.2]]


def _demonstrations(rng: np.random.Generator) -> list[list[list[list[float]]]]:
    """Three smooth reaches per goal from around the home pose (minimum-jerk-like profile)."""
    out = []
    for goal in GOALS:
        reaches = []
        for _ in range(3):
            start = np.array([0.45, 0.0, 0.4]) + rng.normal(0.0, 0.03, 3)
            s = np.linspace(0.0, 1.0, 30)[:, None]
            path = start + (np.array(goal) - start) * (3 * s**2 - 2 * s**3)
            reaches.append(path.round(5).tolist())
        out.append(reaches)
    return out


def _trial(demos: Any) -> dict[str, Any]:
    return {
        "stimulusType": "robot-arm-6dof",
        "goals": [{"position": g} for g in GOALS],
        "targetGoal": 0,
        "sharedControl": {
            "autonomy": {"type": "dynamical-system", "demonstrations": demos, "dt": 0.05}
        },
    }


def _world(trial: dict[str, Any]) -> tuple[Arm6Dof, SharedControl]:
    entry = REGISTRY["robot-arm-6dof"]
    spec = entry.spec.model_validate(trial)
    world = entry.world(spec)  # type: ignore[misc]
    assert isinstance(world, Arm6Dof)
    world.reset(seed=0)
    assert spec.sharedControl is not None  # type: ignore[attr-defined]
    return world, SharedControl(spec.sharedControl, world.task_view)  # type: ignore[attr-defined]


def test_each_goals_system_pulls_towards_its_goal_and_the_participant_gets_there() -> None:
    world, assist = _world(_trial(_demonstrations(np.random.default_rng(0))))
    view = world.task_view()
    u_a = assist.autonomy(view)
    for g, goal in enumerate(GOALS):
        towards = np.asarray(goal) - view.position
        # Each goal's learned field points towards its own goal (positive projection).
        assert float(u_a[g, :3] @ towards) > 0.0
    for _ in range(60 * 20):
        # A participant who pushes each axis of the translation mode towards the mug.
        error = np.asarray(GOALS[0]) - world.task_view().position
        push = (*(float(np.clip(10 * e, -1, 1)) for e in error), 0.0, 0.0, 0.0)
        result = world.step(assist.step(Command(push), 1 / 60).command, 1 / 60)
        if result.done:
            break
    assert result.success and world.goal == 0
    assert assist.describe()["autonomy"]["type"] == "dynamical-system"


def test_demonstrations_must_match_the_goals_and_the_space() -> None:
    demos = _demonstrations(np.random.default_rng(1))
    with pytest.raises(ValidationError, match="demonstrations for 1 goals; the trial has 2"):
        REGISTRY["robot-arm-6dof"].spec.model_validate(_trial(demos[:1]))
    flat = [[[p[:2] for p in reach] for reach in goal] for goal in demos]
    with pytest.raises(ValidationError, match="3-D positions"):
        REGISTRY["robot-arm-6dof"].spec.model_validate(_trial(flat))
    with pytest.raises(ValidationError, match="needs demonstrations"):
        REGISTRY["robot-arm-6dof"].spec.model_validate(_trial([]))
