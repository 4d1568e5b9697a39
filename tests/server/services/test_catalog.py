"""Versions of earlier runs are read back from the database, even under stricter rules."""

from __future__ import annotations

import asyncio
import copy
import json
from pathlib import Path

import pytest
from sqlalchemy import update

from server.core.db import Database
from server.core.experiment_file import load_experiment
from server.persistence.models import ExperimentVersion
from server.persistence.schema import upgrade
from server.services.catalog import Catalog
from server.services.direct_flow import DirectFlow
from server.services.errors import FlowError
from server.services.export import export_files
from server.services.participants import ParticipantFlow
from tests.server.services.live.live_fixtures import write_point_robot_experiment


def test_a_stored_version_the_current_rules_refuse_is_a_clear_409_not_a_crash(
    tmp_path: Path, database_url: str
) -> None:
    experiment = load_experiment(write_point_robot_experiment(tmp_path / "study"))
    database = Database(database_url)
    upgrade(database)
    first = Catalog(database, [experiment])
    first.register()
    started = ParticipantFlow(database, first).start(experiment.slug, {"PROLIFIC_PID": "p1"})
    # As an earlier server with looser rules stored it: a live trial ticking at 5 Hz.
    looser = copy.deepcopy(experiment.document)
    looser["blocks"][0]["trials"][1]["fps"] = 5
    with database.transaction() as db:
        db.execute(
            update(ExperimentVersion)
            .where(ExperimentVersion.version == experiment.version)
            .values(document=looser)
        )
    later = ParticipantFlow(database, Catalog(database, []))
    with pytest.raises(FlowError) as refused:
        asyncio.run(DirectFlow(later).state(started.session.id, started.token))
    assert refused.value.status == 409 and refused.value.code == "version_unavailable"
    assert any("fps" in path for path, _ in refused.value.errors), refused.value.errors
    # Its stored answers are exported all the same, in every format.
    for fmt in ("csv", "json", "remotehri"):
        files = {
            name: "".join(text)
            for name, text in export_files(database, later.catalog, experiment.slug, fmt)
        }
        assert files, fmt
    (document,) = (json.loads(text) for name, text in files.items() if name != "codebook.json")
    assert document["SessionID"] == started.session.id and document["VersionUnavailable"]
    assert document["ExperimentName"] == experiment.name
    assert [s["trialIndex"] for s in document["Stimuli"]] == [0, 1]
    database.dispose()
