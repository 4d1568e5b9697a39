"""The live loop's two clocks give the same trial: the inputs a wall-clock run read on each tick,
replayed tick by tick on a lock-step server with the same seed, give the same steps.csv (the
world, the shared-control pipeline and everything logged)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from sqlalchemy import create_engine, text

from tests.server.services.live.live_fixtures import LiveClient, stored_steps, write_experiment
from tests.server.services.live.test_shared_control_trials import _point_robot
from tests.support import Participant, running_server

pytestmark = pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")

#: The steps table's column that names the session rather than describes the trial.
SESSION_COLUMNS = {"session_id"}

ASSISTED = _point_robot(
    {"inference": {"type": "dynamic-field", "tau": 2}, "arbitration": {"preset": "chapter5"}}
)


def _script(frame: int) -> tuple[list[str], list[str]]:
    """What the wall-clock participant holds and presses on its ``frame``-th snapshot: the
    y mode and back (three mode switches of a cyclic x, y, theta), +y a little, then +x to
    the mug."""
    if frame in (5, 25, 35):
        return [], [" "]
    if 8 <= frame < 20:
        return ["w"], []
    return (["d"], []) if frame >= 40 else ([], [])


def _run_on_the_wall_clock(server_url: str, pid: str) -> tuple[Participant, list[dict[str, Any]]]:
    p = Participant(server_url, "clocks", {"PROLIFIC_PID": pid})
    p.start()
    client = LiveClient(server_url, p, 0)
    assert client.hello()["clock"] == "wall"
    frame = 0
    client.hold(*_script(frame))
    while not client.done():
        if client.recv()["type"] == "snapshot":
            frame += 1
            client.hold(*_script(frame))  # an input on every frame, so none goes stale
        assert frame < 1000, "the scripted participant did not reach the mug"
    client.close()
    # ``done`` comes after the last steps and the result were committed together.
    return p, stored_steps(server_url, "clocks", p.session_id)


def _seed(database_url: str, session_id: str, seed: int | None = None) -> int:
    """The session's recorded seed (set first when ``seed`` is given)."""
    engine = create_engine(database_url)
    try:
        with engine.begin() as db:
            if seed is not None:
                db.execute(
                    text("UPDATE participant_sessions SET seed = :seed WHERE id = :id"),
                    {"seed": seed, "id": session_id},
                )
            return int(
                db.execute(
                    text("SELECT seed FROM participant_sessions WHERE id = :id"), {"id": session_id}
                ).scalar_one()
            )
    finally:
        engine.dispose()


def test_the_same_inputs_give_the_same_steps_on_the_wall_and_the_lockstep_clock(
    tmp_path: Path, database_url: str
) -> None:
    path = write_experiment(tmp_path, "clocks", [ASSISTED])
    with (
        running_server([path], database_url) as wall,
        running_server([path], database_url, clock="lockstep") as lockstep,
    ):
        # A loaded machine may hold the test's client back for 250 ms: that tick then reads
        # stale input, which a replay cannot reproduce. Such a run is repeated, a few times.
        for attempt in range(3):
            person, recorded = _run_on_the_wall_clock(wall.url, f"wall-{attempt}")
            if not any(row["input"]["stale"] for row in recorded):
                break
        else:
            pytest.fail("every wall-clock run had stale ticks")
        inputs = [row["input"] for row in recorded]
        assert [int(r["tick"]) for r in recorded] == list(range(1, len(recorded) + 1))
        assert {i["seq"] for i in inputs if i["pressed"]} and len(inputs) > 40

        bot = Participant(lockstep.url, "clocks", {"PROLIFIC_PID": "lockstep"})
        bot.start()
        _seed(database_url, bot.session_id, _seed(database_url, person.session_id))
        replay = LiveClient(lockstep.url, bot, 0)
        assert replay.hello()["clock"] == "lockstep"
        seq = -1
        for logged in inputs:
            if logged["seq"] != seq:
                seq = logged["seq"]
                replay.seq = seq - 1
                replay.hold(logged["keys"], logged["pressed"])
            else:  # a press always came with a new message
                assert not logged["pressed"]
            replay.step(1)
        assert replay.recv()["type"] == "done"  # the goal, on the replay's last tick too
        replayed = stored_steps(lockstep.url, "clocks", bot.session_id)

    def trial_columns(row: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in row.items() if k not in SESSION_COLUMNS}

    assert [trial_columns(r) for r in replayed] == [trial_columns(r) for r in recorded]
    assert recorded[-1]["events"][-1]["kind"] == "goal"
    assert any(float(r["alpha"]) > 0 for r in recorded)  # the pipeline assisted
