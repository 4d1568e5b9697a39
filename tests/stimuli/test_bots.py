"""Every stimulus type brings its own bot (``stimuli/types/<type>/bot.py``, named by its
plugin): the server's bots are transport and dispatch, with no per-type knowledge."""

from __future__ import annotations

import random
import re

import pytest

from stimuli.registry import REGISTRY
from stimuli.types.bots import Bot, Stuck
from tests.support import REPO

#: The server's bot modules: the websocket driver, the device fingers, the answers' dispatch
#: and the bot loop.
TRANSPORT = [
    "server/live_bots.py",
    "server/device_bots.py",
    "server/simulate/answers.py",
    "server/simulate/bots.py",
]


@pytest.mark.parametrize("stimulus_type", list(REGISTRY))
def test_every_registered_type_has_a_bot_in_its_own_folder(stimulus_type: str) -> None:
    plugin = REGISTRY[stimulus_type]
    folder = stimulus_type.replace("-", "_")
    assert plugin.bot == f"stimuli.types.{folder}.bot:BOT"
    player = plugin.player
    assert isinstance(player, Bot)
    # Live types drive their trials; passive ones only answer.
    assert (player.policy is not None) == plugin.active


def test_a_drive_policy_is_fresh_for_each_trial() -> None:
    # The differential drive keeps the free cells of one trial's obstacles.
    player = REGISTRY["continuous-world"].player
    assert player is not None and player.policy is not None
    assert player.policy() is not player.policy()


@pytest.mark.parametrize("path", TRANSPORT)
def test_the_server_bots_hold_no_per_type_table(path: str) -> None:
    text = (REPO / path).read_text()
    for name in ("POLICIES", "POLICY_FACTORIES", "ACTIVE_TRIAL_TYPES"):
        assert name not in text, f"{path} defines {name}: per-type bots live in stimuli/types"
    policies = re.findall(r"def (\w+_policy)\(\s*world", text)
    assert not policies, f"{path} defines policies {policies}: they live in stimuli/types"
    named = {kind for kind in REGISTRY if re.search(rf"[\"']{re.escape(kind)}[\"']", text)}
    assert not named, f"{path} names stimulus types {sorted(named)}: ask their plugins"


def test_stuck_waits_a_second_of_unmoving_held_keys() -> None:
    stuck, still = Stuck(), {"pose": {"x": 0.0}}
    assert not stuck.since(still, ["+x"], 0.0)
    assert not stuck.since(still, ["+x"], 1.0)
    assert stuck.since(still, ["+x"], 1.01)
    stuck.switched(1.01)
    assert not stuck.since(still, ["+x"], 1.5)
    # Nothing held, or the robot moved: the wait starts again.
    assert not stuck.since(still, [], 3.0)
    assert not stuck.since({"pose": {"x": 1.0}}, ["+x"], 3.5)
    assert not stuck.since({"pose": {"x": 1.0}}, ["+x"], 4.0)


def test_the_answers_are_the_types_own() -> None:
    rng = random.Random(0)
    consent = REGISTRY["consent"].player
    assert consent is not None
    assert consent.answer({"spec": {}}, rng, None) == {"agreed": True}
    grid = REGISTRY["grid-world"].player
    assert grid is not None
    assert grid.answer({"spec": {}}, rng, None) == {"skipped": True}
