"""A synthetic study for the export's tests and ``benchmarks/export.py``: real sessions
(started through the participant flow), then results, events and live-trial steps inserted
with Core ``executemany``, fast enough to make 10^5 steps in about a second."""

from __future__ import annotations

import json
import random
import string
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any

from sqlalchemy import insert

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import SessionEvent, TrialResult
from server.persistence.schema import upgrade
from server.services.catalog import Catalog
from server.services.participants import ParticipantFlow

SLUG = "export-study"
LIVE_TYPE = "grid-world"
#: Texts a CSV writer must quote or defuse, and a JSON writer keep exact.
AWKWARD_TEXTS = ["=1+2", "two\nlines", 'a "quote", a comma', "émigré ☃ \u2028", "-3", ""]


def write_study_experiment(folder: Path) -> Path:
    """An experiment with a survey, a text and a grid-world trial in one block."""
    document = {
        "experimentName": "Export study",
        "slug": SLUG,
        "blocks": [
            {
                "blockName": "main",
                "trials": [
                    {
                        "stimulusType": "survey",
                        "questions": [{"id": "note", "type": "text", "text": "Anything?"}],
                    },
                    {"stimulusType": "text-display", "text": '=HYPERLINK("x")'},
                    {
                        "stimulusType": LIVE_TYPE,
                        "width": 5,
                        "height": 4,
                        "goalLocationX": 3,
                        "goalLocationY": 0,
                        "humanAgent": {"x": 0, "y": 0},
                    },
                ],
            }
        ],
    }
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "export-study.json"
    path.write_text(json.dumps(document))
    return path


@dataclass(frozen=True)
class Study:
    experiment: Path
    database_url: str
    sessions: int
    steps: int


STEP_COLUMNS = ["session_pk", "trial_index", "tick", "t", "snapshot", "input", "command"]
STEP_COLUMNS += ["mode", "events", "assistance"]
STEP_JSON = {"snapshot", "input", "command", "events", "assistance"}


def build_study(
    folder: Path, database_url: str, sessions: int, ticks: int, padding: int = 0, seed: int = 0
) -> Study:
    """``sessions`` sessions, each with a result per trial (the last session's half done),
    a few events, and ``ticks`` steps of its grid-world trial whose snapshots carry
    ``padding`` characters of random text (a large study in few rows)."""
    path = write_study_experiment(folder)
    experiment = load_experiment(path)
    database = Database(database_url)
    rng = random.Random(seed)
    noise = "".join(rng.choices(string.ascii_letters + string.digits + "+/", k=1 << 16))
    try:
        upgrade(database)
        catalog = Catalog(database, [experiment])
        catalog.register()
        flow = ParticipantFlow(database, catalog)
        started = [
            flow.start(SLUG, {"PROLIFIC_PID": f"p{n}", "STUDY_ID": AWKWARD_TEXTS[n % 6]}).session
            for n in range(sessions)
        ]
        with database.engine.begin() as connection:
            insert_steps = _insert_steps_sql(connection.dialect.name)
            for n, session in enumerate(started):
                results = _results(session.pk, session.trial_order, rng, half=n == sessions - 1)
                if results:
                    connection.execute(insert(TrialResult), results)
                connection.execute(insert(SessionEvent), _events(session.pk, rng))
                live = next(
                    i
                    for i, entry in enumerate(session.trial_order)
                    if experiment.trials[entry["trial_id"]].spec.stimulusType == LIVE_TYPE
                )
                for first in range(1, ticks + 1, 5000):
                    batch = range(first, min(first + 5000, ticks + 1))
                    connection.exec_driver_sql(
                        insert_steps,
                        [_step(session.pk, live, t, rng, noise, padding) for t in batch],
                    )
    finally:
        database.dispose()
    return Study(path, database_url, sessions, sessions * ticks)


def _insert_steps_sql(dialect: str) -> str:
    # Straight to the driver with the JSON already text: the ORM's per-value processing
    # would make building a large study slower than exporting it.
    if dialect == "sqlite":
        marks = ["?"] * len(STEP_COLUMNS)
    else:
        marks = [f"%s{'::jsonb' if c in STEP_JSON else ''}" for c in STEP_COLUMNS]
    return f"INSERT INTO trial_steps ({', '.join(STEP_COLUMNS)}) VALUES ({', '.join(marks)})"


def _results(
    session_pk: int, order: list[dict[str, Any]], rng: random.Random, half: bool
) -> list[dict[str, Any]]:
    start = datetime(2024, 5, 1, 12, 0, tzinfo=UTC)
    done = order[: len(order) // 2] if half else order
    return [
        {
            "session_pk": session_pk,
            "trial_index": index,
            "trial_id": entry["trial_id"],
            "trial_type": "survey",
            "block_name": entry["block_name"],
            "response": {"note": rng.choice(AWKWARD_TEXTS), "n": rng.random()},
            "rt_ms": rng.uniform(100, 5000),
            "started_at": start + timedelta(seconds=index),
            "ended_at": start + timedelta(seconds=index + 1),
            "time_elapsed_ms": 1000.0 * (index + 1),
            "client": {"userAgent": "test"},
            "experiment_version": "v",
            "result_source": "client",
        }
        for index, entry in enumerate(done)
    ]


def _events(session_pk: int, rng: random.Random) -> list[dict[str, Any]]:
    return [
        {
            "session_pk": session_pk,
            "trial_index": index,
            "kind": kind,
            "payload": {"keys": [rng.choice("ab"), AWKWARD_TEXTS[index]], "at": rng.random()},
        }
        for index, kind in enumerate(["resume", "keypresses", "keypresses"])
    ]


_LABELS = [json.dumps(text) for text in AWKWARD_TEXTS]
_PRESSED = ['"pressed": ["ArrowRight"]', '"pressed": []']
_EVENTS = [json.dumps([{"kind": "move", "to": [1, 0]}]), "[]"]


def _step(
    session_pk: int, trial_index: int, tick: int, rng: random.Random, noise: str, padding: int
) -> tuple[Any, ...]:
    # The JSON texts json.dumps would write (floats as their repr), formatted directly: a
    # million of them are made in seconds.
    x, y, theta, v = rng.random() * 5, rng.random() * 4, rng.random() * 6.28 - 3.14, rng.random()
    at = rng.randrange(len(noise) - padding) if padding else 0
    padded = f', "padding": "{noise[at : at + padding]}"' if padding else ""
    snapshot = (
        f'{{"time": {tick / 60!r}, "human": {{"x": {x!r}, "y": {y!r}, "theta": {theta!r}}}, '
        f'"goals": [[3, 0], [{v!r}, {x / 5!r}]], "done": false, '
        f'"label": {_LABELS[tick % 6]}{padded}}}'
    )
    assisted = f'{{"inferred_goal": 1, "alpha": {v!r}, "belief": [0.2, 0.8]}}'
    return (
        session_pk,
        trial_index,
        tick,
        tick / 60,
        snapshot,
        f'{{"keys": [], {_PRESSED[tick % 3 == 0]}, "seq": {tick}}}',
        f'{{"velocity": [{y!r}, {theta!r}], "actions": ["right"]}}',
        "translate" if tick % 4 else None,
        _EVENTS[tick % 10 != 0],
        assisted if tick % 2 == 0 else "null",
    )
