"""The two queries of stored trial results that several services share.

- ``earlier_results``: a session's results of some trial types before a trial, in trial
  order; what a trial that builds on earlier ones reads (the tuned theta, the calibrated user
  models, the device check's settings), of the types whose session hooks (``hooks_of``,
  ``producing_types``: ``stimuli.types.session``) provide it.
- ``experiment_results``: every result of an experiment with its session, in session and
  trial order, streamed; what the export's tables read.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterator

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.persistence.models import ParticipantSession, TrialResult
from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec
from stimuli.types.session import NO_HOOKS, SessionHooks


def hooks_of(spec: TrialSpec) -> SessionHooks:
    """The session hooks of ``spec``'s type (none for a type without)."""
    return type_hooks(spec.stimulusType)


def type_hooks(stimulus_type: str) -> SessionHooks:
    """The session hooks of ``stimulus_type`` (none for a type without, or unknown)."""
    plugin = REGISTRY.get(stimulus_type)
    hooks = plugin.session_hooks if plugin is not None else None
    return hooks if hooks is not None else NO_HOOKS


def producing_types(provides: Callable[[SessionHooks], object | None]) -> tuple[str, ...]:
    """The stimulus types whose session hooks have ``provides`` (``lambda h: h.calibration``)."""
    found = []
    for stimulus_type, plugin in REGISTRY.items():
        hooks = plugin.session_hooks
        if hooks is not None and provides(hooks) is not None:
            found.append(stimulus_type)
    return tuple(found)


def earlier_results(
    db: Session,
    session_pk: int,
    trial_types: str | Collection[str],
    before_index: int,
    newest_first: bool = False,
) -> list[TrialResult]:
    """The session's results of ``trial_types`` whose trial index is below ``before_index``."""
    types = [trial_types] if isinstance(trial_types, str) else list(trial_types)
    order = TrialResult.trial_index.desc() if newest_first else TrialResult.trial_index
    return list(
        db.scalars(
            select(TrialResult)
            .where(
                TrialResult.session_pk == session_pk,
                TrialResult.trial_type.in_(types),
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
