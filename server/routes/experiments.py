"""Served experiments."""

from __future__ import annotations

from fastapi import APIRouter

from server.routes.deps import CatalogDep
from server.routes.documented import errors
from server.services.catalog import UnknownExperiment
from server.services.errors import FlowError
from server.services.views import ExperimentDetail, ExperimentSummary

router = APIRouter(prefix="/api/experiments", tags=["experiments"])


@router.get("", response_model=list[ExperimentSummary])
def list_experiments(catalog: CatalogDep) -> list[ExperimentSummary]:
    """The experiments this server serves."""
    return [
        ExperimentSummary(
            slug=e.slug, name=e.name, version=e.version, allow_anonymous=e.model.allowAnonymous
        )
        for e in catalog.current.values()
    ]


@router.get("/{slug}", response_model=ExperimentDetail, responses=errors(404, 422))
def get_experiment(slug: str, catalog: CatalogDep) -> ExperimentDetail:
    """One served experiment."""
    try:
        e = catalog.get(slug)
    except UnknownExperiment:
        raise FlowError(404, "not_found", f"no experiment is served under {slug!r}") from None
    return ExperimentDetail(
        slug=e.slug,
        name=e.name,
        version=e.version,
        allow_anonymous=e.model.allowAnonymous,
        resume_policy=e.model.resumePolicy,
        trial_count_hint=len(e.trials),
    )
