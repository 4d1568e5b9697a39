"""The chapter 6 replica's blending trap (issue 13): a person-like bot that steers straight at
the true goal finishes every trial, including the two where alpha = 0.8 towards a confidently
wrong neighbouring goal held the robot at that goal until the time limit."""

from __future__ import annotations

from types import ModuleType

import pytest

from tests.support import load_benchmark


@pytest.fixture(scope="module")
def bot() -> ModuleType:
    return load_benchmark("ch6_person_bot")


# (block, index in the file's order of turn-taking trials): B next to D in "disambiguation 1"
# (held at D's pose, x 7 mm short of B's cell), C above A in "control 2" (held at A's pose).
TRAPS = [("disambiguation 1", 5), ("control 2", 38)]


@pytest.mark.parametrize(("block", "index"), TRAPS)
def test_a_person_finishes_the_trap_trials(bot: ModuleType, block: str, index: int) -> None:
    trials = bot.turn_taking_trials(bot.EXPERIMENT)
    name, trial = trials[index]
    assert name == block
    run = bot.run_trial(name, trial)
    assert run.reached, run
    assert run.trial_s < 30.0, run  # it was the 120 s time limit before the fix
