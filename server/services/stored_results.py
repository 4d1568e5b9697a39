"""The two queries of stored trial results that several services share.

- ``earlier_results``: a session's results of one trial type before a trial, in trial order;
  what a trial that builds on earlier ones reads (the tuned theta, the calibrated user
  models, the device check's settings).
- ``experiment_results``: every result of an experiment with its session, in session and
  trial order, streamed; what the export's tables read.
"""

from __future__ import annotations

from collections.abc import Iterator

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.persistence.models import ParticipantSession, TrialResult


def earlier_results(
    db: Session, session_pk: int, trial_type: str, before_index: int, newest_first: bool = False
) -> list[TrialResult]:
    """The session's results of ``trial_type`` whose trial index is below ``before_index``."""
    order = TrialResult.trial_index.desc() if newest_first else TrialResult.trial_index
    return list(
        db.scalars(
            select(TrialResult)
            .where(
                TrialResult.session_pk == session_pk,
                TrialResult.trial_type == trial_type,
                TrialResult.trial_index < before_index,
            )
            .order_by(order)
        )
    )


def experiment_results(db: Session, slug: str) -> Iterator[tuple[TrialResult, ParticipantSession]]:
    """Every stored result of experiment ``slug`` and its session, by session then trial."""
    query = (
        select(TrialResult, ParticipantSession)
        .join(ParticipantSession, TrialResult.session_pk == ParticipantSession.pk)
        .where(ParticipantSession.experiment_slug == slug)
        .order_by(ParticipantSession.pk, TrialResult.trial_index)
        .execution_options(yield_per=500)
    )
    yield from db.execute(query)
