"""The shared-control back end of a live trial, built when the trial opens.

Everything it needs comes from the database, so any server process can open (or resume) the
trial: the tuned theta of a ``tuned`` confidence arbitration is replayed from the cues of the
session's earlier ``assistance-tuning`` results (Sec. 7.2.4), a calibrated user model is
fitted from the final attempts of the session's earlier ``interface-calibration`` results
(Sec. 4.4.2), and a resumed trial's belief continues from the last logged step. The earlier
results are read through their types' session hooks (``stimuli.types.session``: any type
whose hooks give ``tuning_cues`` or ``calibration``), the trial's ``sharedControl`` and
``targetGoal`` through its spec's accessors and the world's view through
``World.shared_control_view``.
"""

from __future__ import annotations

from typing import Any

from sqlalchemy.orm import Session

from server.core.experiment_file import Experiment
from server.persistence.models import ParticipantSession
from server.services.stored_results import (
    earlier_results,
    hooks_of,
    producing_types,
    type_hooks,
)
from stimuli.interfaces.calibration import PromptedTrial, final_attempt
from stimuli.shared_control.arbitration.tuning import TableName, Theta, Tuner, preset
from stimuli.shared_control.factory import make_turn_taking
from stimuli.shared_control.interface_layer import InterfaceAssist
from stimuli.shared_control.pipeline import Assistant, SharedControl
from stimuli.specs.base import TrialSpec
from stimuli.worlds.base import World


def tuned_theta(
    db: Session, session_pk: int, before_index: int, start: Theta, table: TableName = "printed"
) -> Tuner:
    """The tuning state after every cue the participant gave before trial ``before_index``,
    starting from theta ``start``, with table 7.1 ``table`` (printed or corrected)."""
    tuner = Tuner(theta=start, table=table)
    types = producing_types(lambda hooks: hooks.tuning_cues)
    for result in earlier_results(db, session_pk, types, before_index):
        given = type_hooks(result.trial_type).tuning_cues
        for cue in given(result.response) if given is not None else []:
            tuner = tuner.apply(cue)
    return tuner


def calibration_trials(
    db: Session,
    session: ParticipantSession,
    experiment: Experiment,
    before_index: int,
    device: str,
) -> dict[str, list[PromptedTrial]]:
    """The prompted trials of the session's earlier ``interface-calibration`` results for
    ``device``, per protocol, in the order given: of each result only its final attempt's test
    trials (``final_attempt``: the attempt that reached the proficiency criterion, or the last
    one), never earlier attempts or the training's practice trials."""
    out: dict[str, list[PromptedTrial]] = {"internal-model": [], "input-distortion": []}
    types = producing_types(lambda hooks: hooks.calibration)
    for result in earlier_results(db, session.pk, types, before_index):
        spec = experiment.trials[result.trial_id].spec
        calibrates = hooks_of(spec).calibration
        calibrated = calibrates(spec) if calibrates is not None else None
        if calibrated is None or calibrated.device != device:
            continue
        out[calibrated.protocol].extend(final_attempt(result.response))
    return out


def build(
    db: Session,
    session: ParticipantSession,
    experiment: Experiment,
    trial_index: int,
    spec: TrialSpec,
    world: World,
    last_assistance: dict[str, Any] | None,
) -> Assistant | None:
    """The trial's shared control, or ``None`` for a trial without ``sharedControl``."""
    config = spec.shared_control()
    task_view = world.shared_control_view()
    if config is None or task_view is None:
        return None
    session_pk = session.pk
    theta: Theta | None = None
    arbitration = config.arbitration
    if arbitration.type == "confidence" and arbitration.tuned:
        start = (
            Theta(*arbitration.theta)
            if arbitration.theta is not None
            else preset(arbitration.preset or "mid")
        )
        theta = tuned_theta(db, session_pk, trial_index, start, arbitration.tuningTable).theta
    interface = None
    if config.interface is not None:
        view = task_view()
        calibration = calibration_trials(
            db, session, experiment, trial_index, config.interface.device
        )
        interface = InterfaceAssist(
            config.interface,
            len(view.modes),
            world.scene()["mode_switching"],
            spec.target_goal(),
            calibration["internal-model"],
            calibration["input-distortion"],
        )
    assist: Assistant
    if config.turnTaking is not None:
        assist = make_turn_taking(world, config, interface)
    else:
        assist = SharedControl(config, task_view, theta, interface)
    if last_assistance is not None:
        assist.restore(last_assistance)
    return assist
