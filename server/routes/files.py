"""Media next to an Experiment.json, served under ``/files/<slug>/``."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import FileResponse

from server.core.experiment_file import Experiment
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


@router.get("/files/{slug}/{path:path}", responses=errors(404, 422))
def experiment_file(slug: str, path: str, catalog: CatalogDep) -> FileResponse:
    """A media file from the experiment's folder (never the experiment's JSON files)."""
    try:
        experiment = catalog.get(slug)
    except UnknownExperiment:
        experiment = None
    folder = experiment.directory if experiment else None
    if experiment is None or folder is None:
        raise FlowError(404, "not_found", f"no files for {slug!r}")
    target = servable(folder, path, _referenced_by(experiment))
    if target is None:
        # One answer for missing and refused files: no probing for what the folder holds.
        folders = ", ".join(f"{name}/" for name in MEDIA_FOLDERS)
        raise FlowError(
            404,
            "not_found",
            f"no media file {path!r} for {slug!r}",
            [
                (
                    "path",
                    "served are image, video, audio and caption files that a trial names "
                    f"or that lie under {folders}",
                )
            ],
        )
    return FileResponse(
        target,
        media_type=media_type(target.name),
        headers={"Content-Security-Policy": FILE_POLICY, "X-Content-Type-Options": "nosniff"},
    )
