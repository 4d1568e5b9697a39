"""How a trial's stored result bears on later trials of the same session: its session hooks.

A type whose results later trials read names its ``SessionHooks`` in its plugin
(``StimulusPlugin.session``, ``stimuli/types/<type>/session.py``); the server finds the
producing types through the registry and calls their hooks on the session's earlier results,
never testing spec classes itself:

- ``checked_settings``: a device check's dead zone or thresholds, which a later trial's
  ``input`` of the same device runs with (``input.useDeviceCheck``);
- ``calibration``: what an interface calibration calibrated (its device and protocol, and the
  right answer to each prompt), whose final attempt fits a later trial's user models
  (Sec. 4.4.2);
- ``tuning_cues``: the verbal cues an assistance tuning gave, replayed into a later ``tuned``
  confidence arbitration's theta (Sec. 7.2.4).

What a later trial takes (its ``input``, ``sharedControl``, ``targetGoal``) it declares through
the typed accessors of ``TrialSpec``; its world through ``World.control_mode`` and
``World.shared_control_view``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from stimuli.specs.base import TrialSpec


@dataclass(frozen=True)
class CheckedSettings:
    """A device check that detected its device: the device and the settings it left."""

    device: str
    settings: dict[str, Any]


@dataclass(frozen=True)
class Calibrated:
    """What an interface calibration calibrated: the device, the protocol (``internal-model``
    or ``input-distortion``) and the right answer to a prompt."""

    device: str
    protocol: str
    correct_answer: Callable[[str], object]


@dataclass(frozen=True)
class SessionHooks:
    """A type's session hooks; each is None for a type whose results do not provide it.

    ``checked_settings(spec, response)``: the settings a detected check left, None for a
    check that detected nothing (its settings measured no device). ``calibration(spec)``:
    what the trial calibrates. ``tuning_cues(response)``: the cues given, in order.
    A hook given a spec of another type returns None (or no cues).
    """

    checked_settings: Callable[[TrialSpec, Any], CheckedSettings | None] | None = None
    calibration: Callable[[TrialSpec], Calibrated | None] | None = None
    tuning_cues: Callable[[Any], list[Any]] | None = None


#: The hooks of a type whose results bear on no later trial.
NO_HOOKS = SessionHooks()
