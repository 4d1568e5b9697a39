"""The experiments this server serves, and every earlier version its sessions refer to."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.core.db import Database
from server.core.experiment_file import (
    Experiment,
    ExperimentFileError,
    experiment_files,
    load_experiment,
    parse_experiment,
)
from server.persistence.models import ExperimentVersion
from server.services.errors import FlowError


class UnknownExperiment(LookupError):
    """No experiment is served under that slug."""


def load_all(targets: list[Path]) -> list[Experiment]:
    """Load every experiment named by ``targets``; raise on the first broken file or slug clash.

    A broken file raises ``ExperimentFileError`` with all of its problems, so an invalid
    experiment is never served.
    """
    experiments: dict[str, Experiment] = {}
    errors: list[ExperimentFileError] = []
    for target in targets:
        if not target.exists():
            errors.append(ExperimentFileError(str(target), [("", "no such file or folder")]))
            continue
        files = experiment_files(target)
        if not files:
            errors.append(
                ExperimentFileError(str(target), [("", "no Experiment.json files found")])
            )
        for path in files:
            try:
                experiment = load_experiment(path)
            except ExperimentFileError as error:
                errors.append(error)
                continue
            clash = experiments.get(experiment.slug)
            if clash is not None:
                errors.append(
                    ExperimentFileError(
                        str(path),
                        [
                            (
                                "slug",
                                f"the URL name {experiment.slug!r} is taken by {clash.path}; "
                                "set a distinct top-level 'slug'",
                            )
                        ],
                    )
                )
                continue
            experiments[experiment.slug] = experiment
    if errors:
        problems = [
            (f"{e.source}: {path}" if path else e.source, msg)
            for e in errors
            for path, msg in e.problems
        ]
        raise ExperimentFileError("experiments", problems)
    return list(experiments.values())


class Catalog:
    """Served experiments by slug; versions of earlier runs are read back from the database."""

    def __init__(self, database: Database, experiments: list[Experiment]) -> None:
        self.database = database
        self.current: dict[str, Experiment] = {e.slug: e for e in experiments}
        self._versions: dict[str, Experiment] = {e.version: e for e in experiments}

    def register(self) -> None:
        """Record every served version (its full document) so results can cite it."""
        with self.database.transaction() as db:
            for experiment in self.current.values():
                if db.get(ExperimentVersion, experiment.version) is None:
                    db.add(
                        ExperimentVersion(
                            version=experiment.version,
                            slug=experiment.slug,
                            name=experiment.name,
                            document=experiment.document,
                            source_path=str(experiment.path) if experiment.path else None,
                        )
                    )

    def get(self, slug: str) -> Experiment:
        try:
            return self.current[slug]
        except KeyError:
            raise UnknownExperiment(slug) from None

    def version(self, db: Session, version: str) -> Experiment:
        """The experiment as it was at ``version`` (a session keeps the version it started on)."""
        found = self._versions.get(version)
        if found is not None:
            return found
        row = db.scalars(
            select(ExperimentVersion).where(ExperimentVersion.version == version)
        ).one()
        return self.stored(version, row.document, row.source_path, row.slug)

    def cached(self, version: str) -> Experiment | None:
        """``version`` if it was served or read back before (no database needed)."""
        return self._versions.get(version)

    def stored(self, version: str, document: Any, source_path: str | None, slug: str) -> Experiment:
        """``version`` from its stored ``document`` (kept for the next call); a
        ``version_unavailable`` FlowError when today's checks refuse it."""
        path = Path(source_path) if source_path else None
        try:
            found = parse_experiment(document, source_path or slug, path, stored=True)
        except ExperimentFileError as error:
            # Accepted by an earlier server whose rules were looser (e.g. before the bounds on
            # live trials' parameters): its sessions cannot go on safely, and say why.
            raise FlowError(
                409,
                "version_unavailable",
                f"this session's experiment version ({version[:12]}) no longer passes this "
                "server's checks; its stored data can still be exported",
                error.problems[:20],
            ) from None
        self._versions[version] = found
        return found

    def readable_version(self, db: Session, version: str) -> Experiment | None:
        """``version`` as ``version`` gives it, or None when today's checks refuse it (the
        exports then keep its sessions' stored answers without the trials' specs)."""
        try:
            return self.version(db, version)
        except FlowError:
            return None
