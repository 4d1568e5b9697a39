"""A live trial's ``input`` with the settings of the session's device check.

A ``device-check`` trial (``stimuli.types.device_check.spec``) stores the dead zone or thresholds
the participant set as its result; its session hook (``checked_settings``,
``stimuli.types.device_check.session``) reads them, and any type whose hooks have one counts
as a check. A later trial whose ``input.useDeviceCheck`` is true (the
default) runs with the settings of the session's latest earlier check of the same
``input.device`` that detected a gamepad: the spec served to the participant
(``ParticipantFlow.describe``) and the reader the live trial builds
(``server.services.live.trials``) both come from ``session_input_spec``, so the browser and
the server use the same numbers. Nothing is kept in server memory: the settings are the
stored results.
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from typing import Any

from pydantic import ValidationError
from sqlalchemy.orm import Session

from server.core.experiment_file import Experiment
from server.persistence.models import ParticipantSession
from server.services.stored_results import earlier_results, hooks_of, producing_types
from stimuli.specs.base import TrialSpec

logger = logging.getLogger(__name__)


def checked_settings(
    db: Session,
    session: ParticipantSession,
    experiment: Experiment,
    before_index: int,
    device: str,
) -> dict[str, Any] | None:
    """The ``settings`` of the session's latest ``device-check`` result before trial
    ``before_index`` that checked ``device`` and detected a gamepad; None if there is none."""
    earlier = earlier_results(db, session.pk, check_types(), before_index, newest_first=True)
    return settings_of_checks(experiment, ((r.trial_id, r.response) for r in earlier), device)


def check_types() -> tuple[str, ...]:
    """The stimulus types whose results carry device settings (``device-check``)."""
    return producing_types(lambda hooks: hooks.checked_settings)


def settings_of_checks(
    experiment: Experiment, earlier: Iterable[tuple[str, Any]], device: str
) -> dict[str, Any] | None:
    """The ``settings`` of the first of ``earlier`` (device-check trial ids and responses,
    newest first) that checked ``device`` and detected a gamepad; None if there is none.

    A check that detected nothing (the participant went on with the keyboard) measured no
    device: its settings are whatever the check started from, so it is passed over.
    """
    for trial_id, stored in earlier:
        definition = experiment.trials.get(trial_id)
        if definition is None:
            continue
        read = hooks_of(definition.spec).checked_settings
        checked = read(definition.spec, stored) if read is not None else None
        if checked is None or checked.device != device:
            continue
        return checked.settings
    return None


def checked_device(spec: TrialSpec) -> str | None:
    """The device whose latest check adjusts ``spec``'s ``input`` (None: nothing to adjust)."""
    device = spec.input_part()
    if device is None or not device.useDeviceCheck:
        return None
    return device.device if device.CHECK_SETTINGS else None


def session_input_spec(
    db: Session,
    session: ParticipantSession,
    experiment: Experiment,
    trial_index: int,
    spec: TrialSpec,
) -> TrialSpec:
    """``spec`` (trial ``trial_index`` of ``session``) with its ``input`` carrying the settings
    of the session's latest earlier device check of the same device, re-validated; ``spec``
    itself when it has no ``input``, ``input.useDeviceCheck`` is false, the device has nothing
    to adjust or the session has no such check."""
    device = checked_device(spec)
    if device is None:
        return spec
    settings = checked_settings(db, session, experiment, trial_index, device)
    return with_settings(spec, settings, f"session {session.id} trial {trial_index}")


def with_settings(spec: TrialSpec, settings: dict[str, Any] | None, where: str) -> TrialSpec:
    """``spec`` with its ``input`` re-validated with a device check's ``settings`` (``spec``
    itself without settings or when they change nothing); ``where`` names it in the log."""
    device = spec.input_part()
    if not settings or device is None:
        return spec
    try:
        adjusted = device.with_settings(settings)
    except ValidationError as error:
        # The check's response was validated by the same models; only a result stored under
        # other rules lands here. The trial keeps its own settings rather than failing.
        logger.warning("%s: device-check settings %r do not fit: %s", where, settings, error)
        return spec
    if adjusted is device:
        return spec
    return spec.model_copy(update={"input": adjusted})
