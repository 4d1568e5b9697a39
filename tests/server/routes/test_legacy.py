"""RemoteHRI's own endpoints, driven the way RemoteHRI's client drives them (cookie session)."""

from __future__ import annotations

import csv
import io
import json
import zipfile
from pathlib import Path

import httpx
import pytest
from alembic import command
from sqlalchemy import text

from server.core.db import Database
from server.persistence.schema import alembic_config, upgrade
from tests.server.services.live.live_fixtures import LiveClient, write_point_robot_experiment
from tests.support import (
    ADMIN_HEADERS,
    Participant,
    exported_files,
    remotehri_files,
    running_server,
    sqlite_url,
)


def test_an_unmodified_remotehri_client_runs_an_experiment(tmp_path: Path) -> None:
    source = next(p for p in remotehri_files() if p.name == "ExperimentOld.json")
    with running_server([source], f"sqlite:///{tmp_path / 'db.sqlite3'}") as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        assert http.get("/getExperimentName").json() == {"name": "ExperimentOld"}
        started = http.get("/startExperiment?&s=f&a=30&r=&h=right").json()
        assert started["Data"] == "Experiment session initialized"

        first = http.post("/getNextStimulus", json={}).json()
        assert first["progress"] is True
        assert first["data"]["stimulusType"] == "text-display" and first["data"]["trialIndex"] == 0
        # Asking again (a reload) returns the same stimulus.
        assert http.post("/getNextStimulus", json={}).json()["data"]["trialIndex"] == 0

        stimulus = first["data"]
        count = 0
        while stimulus != {"Data": "Done"}:
            index = stimulus["trialIndex"]
            if stimulus["stimulusType"] == "grid-world":
                batch = http.post(
                    "/getNextStimulus",
                    json={"dumpQuery": True, "answer": [{"key": "w", "i": index}]},
                )
                assert batch.json()["data"]["trialIndex"] == index
            answer = {"start": 0, "end": 1500, "answers": [], "i": index}
            reply = http.post(
                "/getNextStimulus",
                json={"answer": answer, "clockTime": "2021-01-01T00:00:00Z", "latency": 1.5},
            )
            stimulus = reply.json()["data"]
            count += 1
            assert stimulus == {"Data": "Done"} or stimulus["ParticipantID"] == "P1"
            if index == 3:
                # A late batch for the trial just answered (RemoteHRI's race) names its trial.
                late = http.post(
                    "/getNextStimulus",
                    json={"dumpQuery": True, "trialIndex": 3, "answer": [{"late": True}]},
                )
                assert late.status_code == 200
        assert count == 14
        ended = http.get("/endExperiment").json()
        assert ended["Data"] == "Experiment session terminated"

        export = httpx.get(
            f"{server.url}/api/admin/experiments/experimentold/export",
            params={"format": "remotehri"},
            headers=ADMIN_HEADERS,
        )
        archive = zipfile.ZipFile(io.BytesIO(export.content))
        book, name = archive.namelist()
        assert book == "codebook.json"
        assert name.startswith("data-ExperimentOld-P1-") and name.endswith(".json")
        document = json.loads(archive.read(name))
        assert document["ParticipantID"] == "P1"
        assert (document["Age"], document["Sex"], document["Hand"]) == ("30", "f", "right")
        assert "Race" not in document  # sent empty
        stimuli = document["Stimuli"]
        assert len(stimuli) == 14
        for i, s in enumerate(stimuli):
            assert s["trialIndex"] == i and s["TrialNumber"] == i + 1
            assert s["Latency"] == 1.5
            assert s["Answer"]["i"] == i
        grid = [s for s in stimuli if s["stimulusType"] == "grid-world"]
        assert all(
            s["Answer"]["keypresses"][0] == [{"key": "w", "i": s["trialIndex"]}] for s in grid
        )
        assert stimuli[3]["Answer"]["keypresses"][-1] == [{"late": True}]
        following = stimuli[4]
        assert following["stimulusType"] != "grid-world" and "keypresses" not in following["Answer"]


def test_bad_bodies_get_clear_errors(tmp_path: Path) -> None:
    source = next(p for p in remotehri_files() if p.name == "Experiment_GW.json")
    with running_server([source], f"sqlite:///{tmp_path / 'db.sqlite3'}") as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        no_session = http.post("/getNextStimulus", json={})
        assert no_session.status_code == 401
        assert "startExperiment" in no_session.json()["detail"]["message"]
        http.get("/startExperiment")
        not_json = http.post(
            "/getNextStimulus", content=b"{", headers={"content-type": "application/json"}
        )
        assert not_json.status_code == 400
        bad_index = http.post(
            "/getNextStimulus", json={"dumpQuery": True, "answer": [1], "trialIndex": "x"}
        )
        assert bad_index.status_code == 400
        assert bad_index.json()["detail"]["errors"][0]["path"] == "trialIndex"


def test_a_remotehri_clients_live_answer_is_stored_as_client_reported(
    tmp_path: Path, database_url: str
) -> None:
    source = next(p for p in remotehri_files() if p.name == "Experiment_GW.json")
    with running_server([source], database_url) as server:
        http = httpx.Client(base_url=server.url, timeout=30)
        http.get("/startExperiment", params={"PROLIFIC_PID": "legacy"})
        http.post("/getNextStimulus", json={"answer": {"read": True}, "latency": 3})
        grid = http.post("/getNextStimulus", json={}).json()["data"]
        assert grid["stimulusType"] == "grid-world" and grid["trialIndex"] == 1
        claim = {"success": True, "time_s": 0.1, "path_length": 2, "collisions": 0}
        reply = http.post("/getNextStimulus", json={"answer": claim, "latency": 0.1})
        assert reply.status_code == 200 and reply.json()["data"]["trialIndex"] == 2

        # This project's client runs live trials on the server: its session may not report
        # one, neither through the REST API nor with its credentials in RemoteHRI's cookie.
        started = httpx.post(
            f"{server.url}/api/experiments/experiment-gw/sessions", json={"url_params": {}}
        ).json()
        api = httpx.Client(base_url=server.url, timeout=30)
        api.cookies.set("remotehri_session", f"{started['session_id']}.{started['token']}")
        api.post("/getNextStimulus", json={"answer": {"read": True}})
        refused = api.post("/getNextStimulus", json={"answer": claim})
        assert refused.status_code == 409 and refused.json()["detail"]["code"] == "live_trial"
        rest = httpx.post(
            f"{server.url}/api/sessions/{started['session_id']}/results",
            headers={"Authorization": f"Bearer {started['token']}"},
            json={"trial_index": 1, "trial_id": grid["trialId"], "response": claim},
        )
        assert rest.status_code == 409 and rest.json()["detail"]["code"] == "live_trial"

        csv_files = exported_files(server.url, "experiment-gw", "csv")
        rows = list(csv.DictReader(io.StringIO(csv_files["trials.csv"].removeprefix("\ufeff"))))
        text, live = [r for r in rows if r["external_id"] == "legacy"]
        assert text["result_source"] == "client" and text["client_success"] == ""
        assert live["trial_type"] == "grid-world" and live["result_source"] == "client"
        assert [live[c] for c in ("success", "time_s", "path_length", "collisions")] == [""] * 4
        assert live["client_success"] == "true" and float(live["client_time_s"]) == 0.1
        assert live["client_path_length"] == "2" and json.loads(live["response"]) == claim
        # The refused answers stored nothing.
        assert [r["trial_index"] for r in rows if r["external_id"] == ""] == ["0"]

        trials = json.loads(exported_files(server.url, "experiment-gw", "json")["trials.json"])
        (stored,) = [t for t in trials if t["trial_type"] == "grid-world"]
        assert stored["result_source"] == "client" and stored["success"] is None
        assert (stored["client_success"], stored["client_time_s"]) == (True, 0.1)

        documents = [
            json.loads(d)
            for n, d in exported_files(server.url, "experiment-gw", "remotehri").items()
            if n != "codebook.json"
        ]
        (document,) = [d for d in documents if d["Stimuli"][1].get("Answer")]
        assert document["Stimuli"][1]["Answer"] == claim
        assert document["Stimuli"][1]["ResultSource"] == "client"


@pytest.mark.filterwarnings("ignore:connect\\(\\) must be used as a context manager")
def test_server_measured_and_client_reported_live_results_stay_apart(tmp_path: Path) -> None:
    path = write_point_robot_experiment(tmp_path / "e")
    with running_server([path], sqlite_url(tmp_path), clock="lockstep") as server:
        runner = Participant(server.url, "live", {"PROLIFIC_PID": "runner"})
        runner.start()
        assert runner.post(runner.state()["trial"], {}).json()["trial"]["active"]
        client = LiveClient(server.url, runner, 1)
        assert client.hello()["type"] == "welcome"
        assert client.drive(["d"], 3.0)["type"] == "done"
        client.close()

        legacy = httpx.Client(base_url=server.url, timeout=30)
        legacy.get("/startExperiment", params={"experiment": "live"})
        legacy.post("/getNextStimulus", json={"answer": {"read": True}})
        claim = {"success": False, "time_s": 99.0, "mode_switches": 7}
        assert legacy.post("/getNextStimulus", json={"answer": claim}).status_code == 200

        rows = list(
            csv.DictReader(
                io.StringIO(
                    exported_files(server.url, "live", "csv")["trials.csv"].removeprefix("\ufeff")
                )
            )
        )
        measured, reported = [r for r in rows if r["trial_type"] == "point-robot-modes"]
        assert measured["result_source"] == "server" and measured["success"] == "true"
        assert 0.5 < float(measured["time_s"]) < 3.5 and measured["client_time_s"] == ""
        assert reported["result_source"] == "client" and reported["success"] == ""
        assert (reported["client_success"], reported["client_mode_switches"]) == ("false", "7")
        assert reported["time_s"] == "" and float(reported["client_time_s"]) == 99.0


def test_the_migration_marks_earlier_results_by_who_produced_them(database_url: str) -> None:
    database = Database(database_url)
    config = alembic_config(database)
    with database.engine.begin() as connection:
        config.attributes["connection"] = connection
        command.upgrade(config, "0004")
        connection.execute(
            text(
                "INSERT INTO experiment_versions (version, slug, name, document, first_loaded_at)"
                " VALUES ('v', 'gw', 'GW', '{}', CURRENT_TIMESTAMP)"
            )
        )
        connection.execute(
            text(
                "INSERT INTO participant_sessions (pk, id, token_hash, experiment_slug,"
                " experiment_version, seed, trial_order, current_index, current_started_at,"
                " status, url_params, via, started_at, updated_at) VALUES (1, 's', 'h', 'gw',"
                " 'v', 1, '[]', 0, CURRENT_TIMESTAMP, 'active', '{}', 'remotehri',"
                " CURRENT_TIMESTAMP, CURRENT_TIMESTAMP)"
            )
        )
        for index, trial_type, client in [
            (0, "text-display", '{"clockTime": "x"}'),
            (1, "grid-world", '{"live": true, "ticks": 40}'),  # the live loop's
            (2, "grid-world", '{"clockTime": "x", "latency": 1}'),  # a RemoteHRI client's
            (3, "survey", '{"live": true}'),  # a browser's, whatever it says
        ]:
            connection.execute(
                text(
                    "INSERT INTO trial_results (session_pk, trial_index, trial_id, trial_type,"
                    " response, started_at, ended_at, time_elapsed_ms, client,"
                    " experiment_version) VALUES (1, :i, 't', :type, '{}', CURRENT_TIMESTAMP,"
                    " CURRENT_TIMESTAMP, 0, :client, 'v')"
                ),
                {"i": index, "type": trial_type, "client": client},
            )
    upgrade(database)
    with database.engine.connect() as connection:
        sources = connection.execute(
            text("SELECT result_source FROM trial_results ORDER BY trial_index")
        ).scalars()
        assert list(sources) == ["client", "server", "client", "client"]
    database.dispose()
