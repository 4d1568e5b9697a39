"""What ``/files/<slug>/`` hands out: stimulus media only, never the database, secrets or the
experiment files beside them; and where the database goes by default."""

from __future__ import annotations

import json
import re
import shutil
import sqlite3
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest

from server.core.settings import (
    Settings,
    UnsafeDatabaseLocation,
    check_database_location,
    sqlite_file,
)
from tests.support import DEMO, REPO, SHARED_EXPERIMENTS, ServerProcess

DEMO_MEDIA = DEMO.parent / "media"

#: What an attacker asked for and got (200) before: the database and everything else beside
#: the experiment that is not a stimulus.
REFUSED = [
    "data/remotehri.sqlite3",
    "data/remotehri.sqlite3-wal",
    "data/remotehri.sqlite3-shm",
    "remotehri.sqlite3",
    ".env",
    ".git/config",
    ".hidden/picture.png",
    "media/.picture.png",
    "Experiment.JSON",
    "Experiment.Json",
    "notes.txt",
    "analysis.py",
    "media/page.html",
    "media/escape.png",  # a symlink to the database
    "media/outside.png",  # a symlink out of the folder
    "media/../data/remotehri.sqlite3",
    "media/%2e%2e/data/remotehri.sqlite3",
    "media/robot.png%00.txt",
    "unlisted.png",  # a picture no trial names, outside media/
]


def _study(folder: Path, secret: Path) -> Path:
    """A study folder as a researcher keeps it: the demo and its media, plus a database with
    a participant's Prolific id, its WAL files, secrets and notes beside them."""
    folder.mkdir()
    experiment = folder / "Experiment.json"
    shutil.copy(DEMO, experiment)
    shutil.copytree(DEMO_MEDIA, folder / "media")
    (folder / "data").mkdir()
    with sqlite3.connect(folder / "data" / "remotehri.sqlite3") as db:
        db.execute("CREATE TABLE sessions (prolific_pid TEXT)")
        db.execute("INSERT INTO sessions VALUES ('5f1e0123456789abcdef0123')")
    for name in ("data/remotehri.sqlite3-wal", "data/remotehri.sqlite3-shm", "remotehri.sqlite3"):
        (folder / name).write_bytes(b"SQLite format 3\x00")
    (folder / ".env").write_text("REMOTEHRI_ADMIN_TOKEN=secret-secret-secret-secret\n")
    (folder / ".git").mkdir()
    (folder / ".git" / "config").write_text("[core]\n")
    (folder / ".hidden").mkdir()
    shutil.copy(DEMO_MEDIA / "robot.png", folder / ".hidden" / "picture.png")
    shutil.copy(DEMO_MEDIA / "robot.png", folder / "media" / ".picture.png")
    shutil.copy(DEMO_MEDIA / "robot.png", folder / "unlisted.png")
    (folder / "Experiment.JSON").write_text(experiment.read_text())
    (folder / "Experiment.Json").write_text(experiment.read_text())
    (folder / "notes.txt").write_text("participant 12 cried\n")
    (folder / "analysis.py").write_text("print('hi')\n")
    (folder / "media" / "page.html").write_text("<script>alert(1)</script>")
    (folder / "media" / "escape.png").symlink_to(folder / "data" / "remotehri.sqlite3")
    secret.write_bytes(b"\x89PNG secret outside the folder")
    (folder / "media" / "outside.png").symlink_to(secret)
    return experiment


@pytest.fixture(scope="module")
def study_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    root = tmp_path_factory.mktemp("files")
    experiment = _study(root / "study", root / "secret.png")
    server = ServerProcess([experiment], f"sqlite:///{root / 'server.sqlite3'}").start()
    yield server
    server.stop()


@pytest.mark.parametrize("path", REFUSED)
def test_nothing_but_named_media_is_served(study_server: ServerProcess, path: str) -> None:
    reply = httpx.get(f"{study_server.url}/files/demo/{path}")
    # 400 for the NUL byte, refused by the limits middleware before any route.
    expected = (400, "invalid_request") if "%00" in path else (404, "not_found")
    assert (reply.status_code, reply.json()["detail"]["code"]) == expected, reply.content[:200]
    assert b"5f1e0123456789abcdef0123" not in reply.content
    assert reply.headers["x-content-type-options"] == "nosniff"


@pytest.mark.parametrize(
    ("path", "media_type"),
    [
        ("media/robot.png", "image/png"),
        ("media/tone.wav", "audio/wav"),
        ("media/robot.webm", "video/webm"),
        ("./media/robot.png", "image/png"),
    ],
)
def test_the_demo_gets_its_media_with_their_types(
    study_server: ServerProcess, path: str, media_type: str
) -> None:
    reply = httpx.get(f"{study_server.url}/files/demo/{path}")
    assert reply.status_code == 200
    assert reply.headers["content-type"] == media_type
    assert reply.headers["x-content-type-options"] == "nosniff"
    # Opened on its own, a media file runs and loads nothing (an SVG may hold script).
    assert "sandbox" in reply.headers["content-security-policy"]
    assert reply.content == (DEMO_MEDIA / Path(path).name).read_bytes()


def test_a_video_seeks_by_range(study_server: ServerProcess) -> None:
    reply = httpx.get(
        f"{study_server.url}/files/demo/media/robot.webm", headers={"Range": "bytes=0-9"}
    )
    assert reply.status_code == 206
    assert reply.content == (DEMO_MEDIA / "robot.webm").read_bytes()[:10]


REMOTEHRI_FILES = sorted(SHARED_EXPERIMENTS.glob("*.json"))


def _pictures(source: Path) -> list[str]:
    """The pictures a RemoteHRI file names (the originals are not in the shared copy)."""
    return sorted(set(re.findall(r"[\w./-]+\.png", source.read_text())))


@pytest.fixture(scope="module")
def remotehri_server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[ServerProcess]:
    """Every RemoteHRI file in a study folder of its own (slug ``study-<i>``), with the
    pictures it names and one it does not, on one server."""
    root = tmp_path_factory.mktemp("remotehri")
    paths = []
    for i, source in enumerate(REMOTEHRI_FILES):
        study = root / f"study-{i}"
        study.mkdir()
        document = json.loads(source.read_text())
        document["slug"] = f"study-{i}"
        (study / source.name).write_text(json.dumps(document))
        for name in _pictures(source):
            (study / name).parent.mkdir(parents=True, exist_ok=True)
            (study / name).write_bytes(b"\x89PNG" + name.encode())
        (study / "unnamed.png").write_bytes(b"\x89PNG")
        paths.append(study / source.name)
    server = ServerProcess(paths, f"sqlite:///{root / 'db.sqlite3'}").start()
    yield server
    server.stop()


@pytest.mark.parametrize("i", range(len(REMOTEHRI_FILES)), ids=[p.name for p in REMOTEHRI_FILES])
def test_every_remotehri_experiment_gets_the_media_its_trials_name(
    remotehri_server: ServerProcess, i: int
) -> None:
    """RemoteHRI's files name pictures in unknown keys (``boundary``, ``goal_img``) and in
    ``<img src>`` of their HTML; each is served, an unnamed one beside them is not."""
    files = f"{remotehri_server.url}/files/study-{i}"
    for name in _pictures(REMOTEHRI_FILES[i]):
        reply = httpx.get(f"{files}/{name}")
        assert reply.status_code == 200, name
        assert reply.headers["content-type"] == "image/png"
        assert reply.content == b"\x89PNG" + name.encode()
    assert httpx.get(f"{files}/unnamed.png").status_code == 404
    assert httpx.get(f"{files}/{REMOTEHRI_FILES[i].name}").status_code == 404


def test_a_server_started_in_the_study_folder_keeps_its_database_elsewhere(
    tmp_path: Path,
) -> None:
    """The attack: ``remotehri serve Experiment.json`` run from the study folder with the
    default database put it at ``data/remotehri.sqlite3`` there, and ``/files/`` served it."""
    study = tmp_path / "study"
    study.mkdir()
    shutil.copy(DEMO, study / "Experiment.json")
    shutil.copytree(DEMO_MEDIA, study / "media")
    home = tmp_path / "xdg"
    env = {"XDG_DATA_HOME": str(home)}
    server = ServerProcess([Path("Experiment.json")], None, env=env, cwd=study).start()
    try:
        started = httpx.post(
            f"{server.url}/api/experiments/demo/sessions",
            json={"url_params": {"PROLIFIC_PID": "5f1e0123456789abcdef0123"}},
        )
        assert started.status_code == 200, started.text
        assert not (study / "data").exists()
        assert (home / "remotehri" / "remotehri.sqlite3").is_file()
        for name in ("remotehri.sqlite3", "remotehri.sqlite3-wal", "remotehri.sqlite3-shm"):
            assert httpx.get(f"{server.url}/files/demo/data/{name}").status_code == 404
        assert httpx.get(f"{server.url}/files/demo/media/robot.png").status_code == 200
    finally:
        server.stop()


def test_a_database_inside_the_experiment_folder_is_refused_at_start_up(tmp_path: Path) -> None:
    study = tmp_path / "study"
    study.mkdir()
    shutil.copy(DEMO, study / "Experiment.json")
    database = study / "data" / "study.sqlite3"
    with pytest.raises(RuntimeError, match="server exited") as refused:
        ServerProcess([study / "Experiment.json"], f"sqlite:///{database}").start()
    message = str(refused.value)
    assert "Not serving: the SQLite database" in message
    assert "lies inside the experiment folder" in message
    assert "Traceback" not in message
    assert not database.exists()


def test_make_serves_database_is_not_inside_the_demo_folder(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The Makefile serves the demo on ``sqlite:///data/demo.sqlite3`` from the repository."""
    monkeypatch.chdir(REPO)
    check_database_location("sqlite:///data/demo.sqlite3", [DEMO.parent])
    with pytest.raises(UnsafeDatabaseLocation, match="lies inside the experiment folder"):
        check_database_location("sqlite:///experiments/demo/x.sqlite3", [DEMO.parent])
    for url in ("sqlite://", "sqlite:///:memory:", "postgresql://u@h/remotehri"):
        check_database_location(url, [DEMO.parent])


def test_the_default_database_is_absolute_and_ignores_the_working_directory(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("REMOTEHRI_DATABASE_URL", raising=False)
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "xdg"))
    monkeypatch.chdir(tmp_path)
    expected = tmp_path / "xdg" / "remotehri" / "remotehri.sqlite3"
    assert sqlite_file(Settings().database_url) == expected
    monkeypatch.chdir(REPO)
    assert sqlite_file(Settings().database_url) == expected
    # A relative XDG_DATA_HOME is invalid (XDG spec): the home folder's default is used.
    monkeypatch.setenv("XDG_DATA_HOME", "relative")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert sqlite_file(Settings().database_url) == (
        tmp_path / "home" / ".local" / "share" / "remotehri" / "remotehri.sqlite3"
    )


# RemoteHRI's client names media relative to its page at ``/``, as RemoteHRI's server served
# its static folder there: the same files at their folder-relative paths, by the same rules.

CLIENT_INDEX = REPO / "client" / "dist" / "index.html"


@pytest.mark.parametrize(
    ("path", "media_type"),
    [
        ("media/robot.png", "image/png"),
        ("media/tone.wav", "audio/wav"),
        ("./media/robot.webm", "video/webm"),
    ],
)
def test_media_named_relative_to_the_page_are_served_with_their_types(
    study_server: ServerProcess, path: str, media_type: str
) -> None:
    reply = httpx.get(f"{study_server.url}/{path}")
    assert reply.status_code == 200
    assert reply.headers["content-type"] == media_type
    assert reply.headers["x-content-type-options"] == "nosniff"
    assert "sandbox" in reply.headers["content-security-policy"]
    assert reply.content == (DEMO_MEDIA / Path(path).name).read_bytes()


@pytest.mark.parametrize("path", ["media/missing.png", "img/goal.PNG", "e/img/robot.png"])
def test_a_missing_media_file_relative_to_the_page_is_404_not_the_page(
    study_server: ServerProcess, path: str
) -> None:
    reply = httpx.get(f"{study_server.url}/{path}")
    assert reply.status_code == 404
    assert reply.json()["detail"]["code"] == "not_found"
    assert reply.headers["content-type"] == "application/json"


@pytest.mark.parametrize("path", REFUSED)
def test_nothing_but_named_media_is_served_relative_to_the_page(
    study_server: ServerProcess, path: str
) -> None:
    """The database, ``.env``, the experiment's JSON and the rest are refused as under
    ``/files/``: a 404, never the file, nor the client's page in its place."""
    reply = httpx.get(f"{study_server.url}/{path}")
    expected = (400, "invalid_request") if "%00" in path else (404, "not_found")
    assert (reply.status_code, reply.json()["detail"]["code"]) == expected, reply.content[:200]
    assert b"5f1e0123456789abcdef0123" not in reply.content
    assert b"secret outside the folder" not in reply.content


@pytest.mark.parametrize("path", ["Experiment.json", "data/remotehri.sqlite3", ".env"])
def test_the_experiment_file_database_and_env_are_refused_at_the_root(
    study_server: ServerProcess, path: str
) -> None:
    reply = httpx.get(f"{study_server.url}/{path}")
    assert reply.status_code == 404
    assert reply.content != CLIENT_INDEX.read_bytes()


@pytest.mark.parametrize("path", ["", "e/demo", "e/demo/", "no/such/page", "index.html"])
def test_the_single_page_apps_routes_still_get_its_page(
    study_server: ServerProcess, path: str
) -> None:
    reply = httpx.get(f"{study_server.url}/{path}")
    assert reply.status_code == 200
    assert reply.headers["content-type"].startswith("text/html")
    assert reply.content == CLIENT_INDEX.read_bytes()


def test_the_clients_own_files_are_still_its_own(study_server: ServerProcess) -> None:
    asset = next((REPO / "client" / "dist" / "assets").iterdir())
    reply = httpx.get(f"{study_server.url}/assets/{asset.name}")
    assert reply.status_code == 200
    assert reply.content == asset.read_bytes()


def test_remotehri_pictures_are_served_where_remotehris_client_asks_for_them(
    remotehri_server: ServerProcess,
) -> None:
    """``<img src="img/...">`` of RemoteHRI's HTML, and its ``goal_img`` keys, resolve against
    the page at ``/``: each experiment's pictures are there (the first served experiment that
    has the path answers; every copy here holds the same bytes)."""
    names = sorted({name for source in REMOTEHRI_FILES for name in _pictures(source)})
    assert names
    for name in names:
        reply = httpx.get(f"{remotehri_server.url}/{name}")
        assert reply.status_code == 200, name
        assert reply.headers["content-type"] == "image/png"
        assert reply.content == b"\x89PNG" + name.encode()
    assert httpx.get(f"{remotehri_server.url}/unnamed.png").status_code == 404
    for source in REMOTEHRI_FILES:
        assert httpx.get(f"{remotehri_server.url}/{source.name}").status_code == 404
