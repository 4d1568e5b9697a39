"""Hostile bodies on RemoteHRI's endpoints: a 4xx in the documented error shape, never a 500, and
nothing already stored lost, on SQLite and on PostgreSQL (JSONB refuses NUL and NaN)."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Any

import httpx

from tests.support import exported_files, remotehri_files, running_server, sqlite_url

SLUG = "experimentold"


def _raw(http: httpx.Client, text: str) -> httpx.Response:
    return http.post(
        "/getNextStimulus", content=text.encode(), headers={"content-type": "application/json"}
    )


def _refused(reply: httpx.Response, status: int, path: str) -> dict[str, Any]:
    assert reply.status_code == status, reply.text[:400]
    detail: dict[str, Any] = reply.json()["detail"]
    assert set(detail) == {"code", "message", "errors"}
    assert path in [e["path"] for e in detail["errors"]], detail
    return detail


def _export(base_url: str, slug: str = SLUG, fmt: str = "json") -> dict[str, Any]:
    """The export's files, each parsed as JSON (the json and remotehri formats)."""
    return {name: json.loads(text) for name, text in exported_files(base_url, slug, fmt).items()}


HOSTILE = [
    # (body, status, path of the problem)
    ('{"answer": {"a": 1}, "trialIndex": -1}', 400, "trialIndex"),
    ('{"dumpQuery": true, "answer": [1], "trialIndex": -1}', 400, "trialIndex"),
    ('{"dumpQuery": true, "answer": [1], "trialIndex": 99}', 409, "trial_index"),
    ('{"answer": {"a": 1}, "trialIndex": 99}', 409, "trial_index"),
    ('{"answer": {"a": 1}, "latency": 1e308}', 422, "latency"),
    ('{"answer": {"a": 1}, "latency": 1' + "0" * 400 + "}", 422, "latency"),
    ('{"answer": {"a": 1}, "latency": NaN}', 422, "latency"),
    ('{"answer": {"a": 1}, "clockTime": Infinity}', 422, "clockTime"),
    ('{"answer":' + "[" * 1000 + "]" * 1000 + "}", 422, "answer" + "[0]" * 65),
    ('{"answer":' + "[" * 66 + "]" * 66 + "}", 422, "answer" + "[0]" * 65),
    ('{"dumpQuery": true, "answer": [1, NaN]}', 422, "answer[1]"),
    ('{"dumpQuery": true, "answer": ["a\\u0000b"]}', 422, "answer[0]"),
    ('{"dumpQuery": true, "answer": [{"k\\u0000": 1}]}', 422, "answer[0].k\\0"),
    ('{"dumpQuery": true, "answer": ["\\ud800"]}', 422, "answer[0]"),
    ('{"answer": {"x": "a\\u0000"}}', 422, "answer.x"),
    ('{"answer": {"x": [NaN]}}', 422, "answer.x[0]"),
    ('{"answer": {"x": "\\udc00"}}', 422, "answer.x"),
    ('{"answer": {"\\ud800": 1}}', 422, "answer.\\ud800"),
]


def test_hostile_legacy_bodies_get_4xx_and_nothing_stored_is_lost(
    tmp_path: Path, database_url: str
) -> None:
    source = next(p for p in remotehri_files() if p.name == "ExperimentOld.json")
    with running_server([source], database_url) as server:
        # A fresh connection per request: a 500 would close a kept-alive one.
        http = httpx.Client(base_url=server.url, timeout=30, headers={"Connection": "close"})
        assert http.get("/getExperimentName").json() == {"name": "ExperimentOld"}
        unknown = http.get("/getExperimentName", params={"experiment": "nope"})
        assert _refused(unknown, 404, "experiment")["code"] == "not_found"
        assert http.get("/startExperiment", params={"experiment": "nope"}).status_code == 404

        http.get("/startExperiment")
        first = http.post("/getNextStimulus", json={"answer": {"ok": 1}, "latency": 1.5})
        assert first.status_code == 200 and first.json()["data"]["trialIndex"] == 1
        batch = http.post("/getNextStimulus", json={"dumpQuery": True, "answer": [{"key": "w"}]})
        assert batch.status_code == 200

        for text, status, path in HOSTILE:
            _refused(_raw(http, text), status, path)

        state = http.post("/getNextStimulus", json={})
        assert state.status_code == 200 and state.json()["data"]["trialIndex"] == 1
        second = http.post("/getNextStimulus", json={"answer": {"ok": 2}, "latency": 0.5})
        assert second.json()["data"]["trialIndex"] == 2

        files = _export(server.url)
        trials = files["trials.json"]
        assert [(t["trial_index"], t["response"], t["rt"]) for t in trials] == [
            (0, {"ok": 1}, 1500.0),
            (1, {"ok": 2}, 500.0),
        ]
        batches = [e["payload"] for e in files["events.json"] if e["kind"] == "keypresses"]
        assert batches == [[{"key": "w"}]]
        remotehri = _export(server.url, fmt="remotehri")
        book, participant = remotehri  # the codebook, then the one participant's file
        assert book == "codebook.json" and participant.startswith("data-")
        document = remotehri[participant]
        assert document["Stimuli"][0]["Answer"] == {"ok": 1}


def test_a_huge_answer_is_refused_as_it_arrives_and_the_server_keeps_answering(
    tmp_path: Path,
) -> None:
    source = next(p for p in remotehri_files() if p.name == "Experiment_GW.json")
    with running_server([source], sqlite_url(tmp_path)) as server:
        http = httpx.Client(base_url=server.url, timeout=60)
        http.get("/startExperiment")
        http.post("/getNextStimulus", json={"answer": {"ok": 1}})  # past the text trial
        # 30 MB of small lists: the most work per byte for a JSON parser and a scan.
        items = b"[0,0.5]," * (30_000_000 // 8)
        huge = b'{"answer": {"log": [' + items + b"0]}}"
        stop, answered, latencies = threading.Event(), threading.Event(), []

        def poll_health() -> None:
            with httpx.Client(base_url=server.url, timeout=60) as probe:
                while not stop.is_set():
                    began = time.monotonic()
                    assert probe.get("/api/health").status_code == 200
                    latencies.append(time.monotonic() - began)
                    answered.set()

        poller = threading.Thread(target=poll_health)
        poller.start()
        # The refusals take milliseconds: measure from a probe that is already answering.
        assert answered.wait(10), "the health probe got no answer"
        try:
            chunks = (huge[i : i + 65536] for i in range(0, len(huge), 65536))
            for content in (huge, chunks):  # with a Content-Length, then chunked
                reply = http.post(
                    "/getNextStimulus",
                    content=content,
                    headers={"content-type": "application/json"},
                )
                _refused(reply, 413, "body")
        finally:
            stop.set()
            poller.join()
        assert latencies and max(latencies) < 1.0, max(latencies)

        # An answer just under the limit (1 MiB by default) is taken and stored whole.
        log = "x" * 1_000_000
        taken = http.post("/getNextStimulus", json={"answer": {"log": log}, "latency": 2})
        assert taken.status_code == 200, taken.text[:300]
        assert taken.json()["data"]["trialIndex"] == 2
        trials = _export(server.url, "experiment-gw")["trials.json"]
        assert [t["response"] for t in trials][1] == {"log": log}
