"""Media next to an Experiment.json, served under ``/files/<slug>/``."""

from __future__ import annotations

from fastapi import APIRouter
from fastapi.responses import FileResponse

from server.routes.deps import CatalogDep
from server.services.catalog import UnknownExperiment
from server.services.errors import FlowError

router = APIRouter(tags=["files"])


@router.get("/files/{slug}/{path:path}")
def experiment_file(slug: str, path: str, catalog: CatalogDep) -> FileResponse:
    """A media file from the experiment's folder (never the experiment's JSON files)."""
    try:
        folder = catalog.get(slug).directory
    except UnknownExperiment:
        folder = None
    if folder is None:
        raise FlowError(404, "not_found", f"no files for {slug!r}")
    root = folder.resolve()
    target = (root / path).resolve()
    if not target.is_relative_to(root) or not target.is_file() or target.suffix == ".json":
        raise FlowError(404, "not_found", f"no file {path!r}")
    return FileResponse(target)
