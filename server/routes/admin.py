"""Researcher API behind ``REMOTEHRI_ADMIN_TOKEN``: progress and data download."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, Response

from server.routes.deps import Admin, CatalogDep, Flow
from server.routes.documented import errors
from server.routes.thread_stream import ThreadStreamingResponse
from server.services.catalog import UnknownExperiment
from server.services.errors import FlowError
from server.services.export import ExportFormat, export_zip, session_rows

router = APIRouter(
    prefix="/api/admin",
    tags=["admin"],
    dependencies=[Admin],
    responses=errors(401, 403, 404, 422, 429),
)


def _slug(catalog: CatalogDep, slug: str) -> str:
    try:
        return catalog.get(slug).slug
    except UnknownExperiment:
        raise FlowError(404, "not_found", f"no experiment is served under {slug!r}") from None


@router.get("/experiments/{slug}/sessions")
def list_sessions(slug: str, flow: Flow, catalog: CatalogDep) -> list[dict[str, Any]]:
    """Every session of an experiment with its progress."""
    with flow.database.reader() as db:
        return list(session_rows(db, _slug(catalog, slug)))


@router.get(
    "/experiments/{slug}/export",
    response_class=Response,
    responses={
        200: {
            "description": "A zip of the tables (README, Data).",
            "content": {"application/zip": {"schema": {"type": "string", "format": "binary"}}},
        }
    },
)
async def export(
    slug: str, flow: Flow, catalog: CatalogDep, format: ExportFormat = "csv"
) -> Response:
    """A zip of the experiment's tables (csv, json) or RemoteHRI's per-participant files."""
    name = _slug(catalog, slug)
    # Streamed as it is written: a worker thread reads the database, a few chunks ahead of
    # the client (server.routes.thread_stream).
    return ThreadStreamingResponse(
        lambda: export_zip(flow.database, catalog, name, format),
        media_type="application/zip",
        headers={"Content-Disposition": f'attachment; filename="{name}-{format}.zip"'},
    )
