"""A device check's result adjusts later trials' ``input`` of the same device."""

from __future__ import annotations

from typing import Any

from stimuli.specs.base import TrialSpec
from stimuli.types.device_check.spec import DeviceCheckSpec
from stimuli.types.session import CheckedSettings, SessionHooks


def checked_settings(spec: TrialSpec, response: Any) -> CheckedSettings | None:
    """The device checked and the ``settings`` the participant left (``{}`` for settings
    that are not an object); None unless the check detected a gamepad: a check that detected
    nothing (the participant went on with the keyboard) measured no device."""
    if not isinstance(spec, DeviceCheckSpec):
        return None
    stored = response if isinstance(response, dict) else {}
    if stored.get("detected") is not True:
        return None
    settings = stored.get("settings")
    return CheckedSettings(spec.input.device, settings if isinstance(settings, dict) else {})


HOOKS = SessionHooks(checked_settings=checked_settings)
