"""A person-like bot on every trial of the chapter 6 replica, in process: steps to goal.

    .venv/bin/python benchmarks/ch6_person_bot.py [--experiment experiments/ch6-turn-taking/...]

Each live trial of ``experiments/ch6-turn-taking`` is built as the live loop builds it (the
world from its spec, reset with seed 0; ``KeyMap.for_world``; turn taking with the trial's
parameters and the sip-and-puff interface layer, no calibration results) and driven at the
trial's tick rate by the type's own bot policy
(``stimuli.types.point_robot_modes.bot.point_robot_policy``: hold the active mode's axis
straight at the true goal, switch mode when that axis is done, the emulated sip-and-puff's
keys, no distortion), which is what a person who knows the goal does. A person
also does what the bots do when held keys move nothing for a second: switch mode. No think
time, no idling beyond what the autonomy's turns need. Per trial: whether the goal was
reached, the trial time (s), the ticks, the human and autonomy turns.

This is the measurement of the "blending trap" (issue 13): with alpha = rho3 = 0.8 towards a
confidently wrong goal g' next to the true one, u_f = 0.8 u_a + 0.2 u_h can stop the robot
where the autonomy's pull equals a fifth of the user's full command, so the person cannot
finish. Exit 1 when any trial does not reach its goal.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from server.live_bots import through_device  # noqa: E402
from stimuli.interfaces.keyboard import KeyMap  # noqa: E402
from stimuli.registry import REGISTRY  # noqa: E402
from stimuli.shared_control.arbitration.blending import Rho  # noqa: E402
from stimuli.shared_control.factory import make_turn_parameters  # noqa: E402
from stimuli.shared_control.interface_layer import InterfaceAssist  # noqa: E402
from stimuli.shared_control.protocols.turn_taking import TurnTaking  # noqa: E402
from stimuli.specs.limits import tick_rate  # noqa: E402
from stimuli.specs.shared_control import SharedControlSpec  # noqa: E402
from stimuli.types.bots import STUCK_S  # noqa: E402
from stimuli.types.point_robot_modes.bot import point_robot_policy  # noqa: E402
from stimuli.worlds.base import offered_actions  # noqa: E402
from stimuli.worlds.point_robot import PointRobotModes  # noqa: E402

EXPERIMENT = REPO / "experiments" / "ch6-turn-taking" / "Experiment.json"
#: Ticks a key meaning is held before the policy looks again (the bots' 0.05 s at 60 Hz).
POLICY_TICKS = 3


@dataclass(frozen=True)
class TrialRun:
    block: str
    title: str
    condition: str
    reached: bool
    trial_s: float
    ticks: int
    human_turns: int
    autonomy_turns: int


def turn_taking_trials(experiment: Path) -> list[tuple[str, dict[str, Any]]]:
    """(block name, trial) of every point-robot trial with turn taking, in file order."""
    data = json.loads(experiment.read_text())
    return [
        (block.get("blockName", ""), trial)
        for block in data.get("blocks", [])
        for trial in block.get("trials", [])
        if trial.get("stimulusType") == "point-robot-modes"
        and (trial.get("sharedControl") or {}).get("turnTaking") is not None
    ]


def run_trial(block: str, trial: dict[str, Any], seed: int = 0) -> TrialRun:
    """Drive one trial to its end (goal or time limit) with the person-like policy."""
    entry = REGISTRY[trial["stimulusType"]]
    spec = entry.spec.model_validate(trial)
    factory = entry.world
    assert factory is not None
    world = factory(spec)
    assert isinstance(world, PointRobotModes)
    world.reset(seed=seed)
    keymap = KeyMap.for_world(world.control_axes, offered_actions(world), None)
    config = spec.sharedControl  # type: ignore[attr-defined]
    assert isinstance(config, SharedControlSpec) and config.turnTaking is not None
    interface = None
    if config.interface is not None:
        interface = InterfaceAssist(
            config.interface,
            len(world.task_view().modes),
            world.scene()["mode_switching"],
            getattr(spec, "targetGoal", None),
        )
    assist = TurnTaking.from_world(
        world,
        make_turn_parameters(config.turnTaking.parameters()),
        interface=interface,
        rho=Rho(*config.arbitration.rho) if config.arbitration.rho is not None else None,
    )
    period = 1.0 / tick_rate(spec)
    scene = world.scene()
    help_keys = assist.keys(keymap.describe())
    keys = {meaning: key for key, meaning in help_keys.items()}
    f = dict(interface.mapping.pairs) if interface is not None else {}
    ticks, held_keys, pressed_keys = 0, [], []
    last_where, moved_at = None, 0.0
    done = success = False
    while not done:
        if ticks % POLICY_TICKS == 0:
            snapshot = world.snapshot()
            held, pressed = point_robot_policy(world, scene, snapshot)
            where = json.dumps([snapshot.get("pose"), snapshot.get("mode")])
            if where != last_where or not held:
                last_where, moved_at = where, world.time
            elif world.time - moved_at > STUCK_S:
                held, pressed, moved_at = [], ["mode_next"], world.time
            if interface is not None:
                held, pressed = through_device(held, pressed, f, scene, snapshot)
            held_keys = [keys[m] for m in held if m in keys]
            pressed_keys = [keys[m] for m in pressed if m in keys]
        command = keymap.command(held_keys, pressed_keys)
        assisted = assist.step(command, period, held=held_keys, pressed=pressed_keys)
        pressed_keys = []
        result = world.step(assisted.command, period)
        ticks += 1
        done, success = result.done, result.success
    return TrialRun(
        block,
        str(trial.get("title", "")),
        config.turnTaking.condition,
        success,
        world.time,
        ticks,
        assist.human_turns,
        assist.autonomy_turns,
    )


def run_all(experiment: Path = EXPERIMENT) -> list[TrialRun]:
    return [run_trial(block, trial) for block, trial in turn_taking_trials(experiment)]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", type=Path, default=EXPERIMENT)
    args = parser.parse_args()
    runs = run_all(args.experiment)
    print(f"{'block':<18}{'trial':<18}{'reached':>8}{'trial s':>9}{'ticks':>7}{'turns h/a':>11}")
    for r in runs:
        print(
            f"{r.block:<18}{r.title:<18}{'yes' if r.reached else 'NO':>8}{r.trial_s:>9.1f}"
            f"{r.ticks:>7}{f'{r.human_turns}/{r.autonomy_turns}':>11}"
        )
    reached = [r for r in runs if r.reached]
    mean = sum(r.trial_s for r in reached) / len(reached) if reached else float("nan")
    print(f"reached {len(reached)} of {len(runs)}; mean trial time of those reached {mean:.1f} s")
    return 0 if len(reached) == len(runs) else 1


if __name__ == "__main__":
    raise SystemExit(main())
