"""Media next to an Experiment.json, served under ``/files/<slug>/`` and, as RemoteHRI's server
serves its static folder at ``/``, at their folder-relative paths (``/media/robot.png``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fastapi import APIRouter
from fastapi.responses import FileResponse
from fastapi.routing import APIRoute
from starlette.routing import Match
from starlette.types import Scope

from server.core.experiment_file import Experiment
from server.core.settings import Settings
from server.routes.deps import CatalogDep
from server.routes.documented import errors
from server.services.catalog import UnknownExperiment
from server.services.errors import FlowError
from server.services.media import MEDIA_FOLDERS, media_type, referenced_paths, servable

router = APIRouter(tags=["files"])

# A media file opened on its own (an SVG can hold script) runs nothing and loads nothing; the
# security-headers middleware keeps a policy a response already has.
FILE_POLICY = "default-src 'none'; style-src 'unsafe-inline'; sandbox"

# The media of each experiment version: a pure function of its document, computed once.
_referenced: dict[str, frozenset[str]] = {}


def _referenced_by(experiment: Experiment) -> frozenset[str]:
    found = _referenced.get(experiment.version)
    if found is None:
        found = _referenced[experiment.version] = referenced_paths(experiment)
    return found


def _media_file(experiment: Experiment | None, path: str) -> Path | None:
    """The file ``path`` names in the experiment's folder if ``servable`` lets it out."""
    folder = experiment.directory if experiment else None
    if experiment is None or folder is None:
        return None
    return servable(folder, path, _referenced_by(experiment))


def _not_found(path: str, where: str) -> FlowError:
    # One answer for missing and refused files: no probing for what the folder holds.
    folders = ", ".join(f"{name}/" for name in MEDIA_FOLDERS)
    return FlowError(
        404,
        "not_found",
        f"no media file {path!r} {where}",
        [
            (
                "path",
                "served are image, video, audio and caption files that a trial names "
                f"or that lie under {folders}",
            )
        ],
    )


def _send(target: Path) -> FileResponse:
    return FileResponse(
        target,
        media_type=media_type(target.name),
        headers={"Content-Security-Policy": FILE_POLICY, "X-Content-Type-Options": "nosniff"},
    )


@router.get("/files/{slug}/{path:path}", responses=errors(404, 422))
def experiment_file(slug: str, path: str, catalog: CatalogDep) -> FileResponse:
    """A media file from the experiment's folder (never the experiment's JSON files)."""
    try:
        experiment = catalog.get(slug)
    except UnknownExperiment:
        experiment = None
    if experiment is None or experiment.directory is None:
        raise FlowError(404, "not_found", f"no files for {slug!r}")
    target = _media_file(experiment, path)
    if target is None:
        raise _not_found(path, f"for {slug!r}")
    return _send(target)


class _FilePath(APIRoute):
    """Matches only a path that names a file (``_names_a_file``) and that the built client
    does not hold itself. Every other path goes on to the client: the single-page app's
    routes (``/``, ``/e/<slug>``; a slug has no dot) and its own files."""

    def matches(self, scope: Scope) -> tuple[Match, Scope]:
        match, child = super().matches(scope)
        if match is Match.NONE:
            return match, child
        path = child["path_params"]["path"]
        if not _names_a_file(path) or _client_file(scope, path):
            return Match.NONE, {}
        return match, child


def _names_a_file(path: str) -> bool:
    """Whether ``path`` names a file rather than a page: its last part has a dot
    (``img/goal.png``, ``Experiment.json``, ``.env``) or a part is a dot folder
    (``.git/config``)."""
    return "." in path.rsplit("/", 1)[-1] or path.startswith(".") or "/." in path


def _client_file(scope: Scope, path: str) -> bool:
    """Whether the client's catch-all serves ``path`` from the built client (``server.app``)."""
    app: Any = scope.get("app")
    settings = getattr(getattr(app, "state", None), "settings", None)
    if not isinstance(settings, Settings):
        return False
    dist = settings.client_dist.resolve()
    candidate = (dist / path).resolve()
    return candidate.is_file() and candidate.is_relative_to(dist)


def media_at_root(path: str, catalog: CatalogDep) -> FileResponse:
    """RemoteHRI's client names media relative to its page at ``/`` (``img/goal.png``), as
    RemoteHRI's server served them from its static folder: the same file as
    ``/files/<slug>/<path>``, of the first served experiment that has it. 404 if none does,
    and for any other file (an experiment's JSON, a database, a dot file): never the client's
    page in its place. Under ``/x/<slug>/`` (a RemoteHRI page of that experiment, see
    ``legacy``), only that experiment's folder is looked in."""
    experiments = list(catalog.current.values())
    prefix, slug, rest = path.split("/", 2) if path.count("/") >= 2 else ("", "", "")
    if prefix == "x" and slug:
        try:
            experiments, path = [catalog.get(slug)], rest
        except UnknownExperiment:
            raise FlowError(404, "not_found", f"no experiment is served under {slug!r}") from None
    for experiment in experiments if media_type(path) else ():
        target = _media_file(experiment, path)
        if target is not None:
            return _send(target)
    raise _not_found(path, "in the served experiments")


# Not in the OpenAPI document: like the client's catch-all, it is no API route.
router.add_api_route(
    "/{path:path}",
    media_at_root,
    methods=["GET"],
    include_in_schema=False,
    route_class_override=_FilePath,
)
