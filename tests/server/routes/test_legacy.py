"""RemoteHRI's own endpoints, driven the way RemoteHRI's client drives them (cookie session)."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import httpx

from tests.support import ADMIN_HEADERS, remotehri_files, running_server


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
        (name,) = archive.namelist()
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
        assert no_session.status_code == 400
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
