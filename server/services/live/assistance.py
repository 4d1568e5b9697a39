"""The shared-control back end of a live trial, built when the trial opens.

Everything it needs comes from the database, so any server process can open (or resume) the
trial: the tuned theta of a ``tuned`` confidence arbitration is replayed from the cues of the
session's earlier ``assistance-tuning`` results (Sec. 7.2.4), and a resumed trial's belief
continues from the last logged step.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from server.persistence.models import TrialResult
from stimuli.shared_control.arbitration.tuning import Theta, Tuner, preset
from stimuli.shared_control.pipeline import SharedControl
from stimuli.specs.base import TrialSpec
from stimuli.specs.shared_control import SharedControlSpec
from stimuli.worlds.base import World

TUNING_TYPE = "assistance-tuning"


def tuned_theta(db: Session, session_pk: int, before_index: int, start: Theta) -> Tuner:
    """The tuning state after every cue the participant gave before trial ``before_index``,
    starting from theta ``start``."""
    tuner = Tuner(theta=start)
    responses = db.scalars(
        select(TrialResult.response)
        .where(
            TrialResult.session_pk == session_pk,
            TrialResult.trial_type == TUNING_TYPE,
            TrialResult.trial_index < before_index,
        )
        .order_by(TrialResult.trial_index)
    )
    for response in responses:
        for cue in response.get("cues", []) if isinstance(response, dict) else []:
            tuner = tuner.apply(cue)
    return tuner


def build(
    db: Session,
    session_pk: int,
    trial_index: int,
    spec: TrialSpec,
    world: World,
    last_assistance: dict[str, Any] | None,
) -> SharedControl | None:
    """The trial's shared control, or ``None`` for a trial without ``sharedControl``."""
    config = getattr(spec, "sharedControl", None)
    task_view = getattr(world, "task_view", None)
    if not isinstance(config, SharedControlSpec) or task_view is None:
        return None
    theta: Theta | None = None
    arbitration = config.arbitration
    if arbitration.type == "confidence" and arbitration.tuned:
        start = (
            Theta(*arbitration.theta)
            if arbitration.theta is not None
            else preset(arbitration.preset or "mid")
        )
        theta = tuned_theta(db, session_pk, trial_index, start).theta
    assist = SharedControl(config, task_view, theta)
    if last_assistance is not None:
        assist.restore(last_assistance)
    return assist
