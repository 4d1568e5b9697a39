"""``GET /api/experiments``: what the start page ``/`` may offer a visitor without a participant
id (the file's ``allowAnonymous``)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from server.app import create_app
from server.core.experiment_file import ExperimentFileError, load_experiment
from server.core.settings import Settings
from tests.support import DEMO, sqlite_url


def _experiment(folder: Path, slug: str, **keys: object) -> Path:
    folder.mkdir()
    document = {
        "experimentName": slug.upper(),
        "slug": slug,
        "blocks": [{"trials": [{"stimulusType": "text-display", "text": "<p>hi</p>"}]}],
        **keys,
    }
    path = folder / "Experiment.json"
    path.write_text(json.dumps(document))
    return path


def test_the_listing_says_which_experiments_take_visitors_without_an_id(tmp_path: Path) -> None:
    closed = load_experiment(_experiment(tmp_path / "closed", "closed"))
    open_ = load_experiment(_experiment(tmp_path / "open", "open", allowAnonymous=True))
    # A known key: `remotehri validate` does not take it for a typo.
    assert open_.warnings == [] and closed.warnings == []
    settings = Settings(database_url=sqlite_url(tmp_path))
    with TestClient(create_app(settings, [closed, open_])) as client:
        listed = {e["slug"]: e["allow_anonymous"] for e in client.get("/api/experiments").json()}
        assert listed == {"closed": False, "open": True}
        assert client.get("/api/experiments/open").json()["allow_anonymous"] is True
        assert client.get("/api/experiments/closed").json()["allow_anonymous"] is False


def test_the_demo_takes_visitors_without_an_id() -> None:
    """`make serve` opens the demo at http://127.0.0.1:8000, with no participant id."""
    assert load_experiment(DEMO).model.allowAnonymous is True


def test_a_wrong_value_is_refused(tmp_path: Path) -> None:
    path = _experiment(tmp_path / "x", "x", allowAnonymous="perhaps")
    with pytest.raises(ExperimentFileError) as refused:
        load_experiment(path)
    assert any(where == "allowAnonymous" for where, _ in refused.value.problems)
