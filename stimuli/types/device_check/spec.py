"""``device-check``: before the live trials, the participant's assistive device is detected, its
live signal shown, and its dead zone or thresholds adjusted (the training on the interface of
dissertation Sec. 4.4.2; the settings are this platform's addition).

.. code-block:: json

    {"stimulusType": "device-check",
     "input": {"device": "gamepad-pressure", "axis": 1},
     "adjustable": true, "requireDevice": true}

- ``input``: the device, exactly as a live trial's ``input`` (``stimuli.specs.input_device``;
  errors at ``input.<path>``). The served spec has the defaults filled in that need no world:
  a joystick's dead zone, axes, inversion and the held keys of its axes (arrows and WASD, Q/E
  for a twist; its mode buttons and mode-switch keys depend on a trial's modes and paradigm, so
  they are served only when the file gives them), a pressure device's axis, inversion,
  thresholds and stand-in keys, a button device's map and keys, a keys device's keys.
  ``input.useDeviceCheck`` means nothing here.
- ``adjustable`` (default true): the participant may adjust the dead zone (joystick) or the
  thresholds and the axis the device reports on, and its inversion (pressure); false: they
  only see the signal, and the check changes no later trial.
- ``requireDevice`` (default true): the participant can continue only after a gamepad was
  detected; false offers a "continue with the keyboard" way on. A ``keys`` device never
  needs a gamepad.

The response (the client sends exactly this):

.. code-block:: json

    {"detected": true,
     "gamepad": {"id": "Xbox 360 Controller (XInput STANDARD GAMEPAD)", "mapping": "standard",
                 "axes": 4, "buttons": 17},
     "settings": {"thresholds": {"puff": {"soft": 0.1, "softLimit": 0.3, "hard": 0.4},
                                 "sip": {"soft": 0.1, "softLimit": 0.4, "hard": 0.6},
                                 "release": 0.05},
                  "axis": 1},
     "restOffset": [0.0, 0.02, 0.0, -0.01],
     "samples": 412}

- ``detected``: a gamepad was seen; ``gamepad`` its Gamepad API ``id`` (at most 200
  characters), ``mapping`` and numbers of axes and buttons, or null when none was
  (``detected`` false; with ``requireDevice`` and a gamepad device that is a problem at
  ``response.detected``).
- ``settings``: only the adjustable fields of the device, as the participant left them:
  ``{"deadZone": x}`` for a joystick; ``{"thresholds": {...}}`` (the full thresholds object)
  and optionally ``"axis"`` (below the gamepad's number of axes) and ``"invert"`` for a
  pressure device; ``{}`` for buttons and keys, and for any device when ``adjustable`` is
  false; when no gamepad was detected they may be ``{}`` too. They are checked by the device's own models, with their rules (``softLimit`` at
  least ``soft``, ``hard`` at least ``softLimit``, ``release`` at most both ``soft``), at
  paths like ``response.settings.thresholds.sip.hard``.
- ``restOffset``: the resting value of each gamepad axis the check measured (at most 16
  finite numbers in [-1, 1], no more than the gamepad has axes), kept for the analysis;
  ``samples``: how many gamepad samples the check read.

A later live trial of the same ``input.device`` whose ``input.useDeviceCheck`` is true (the
default) runs with the ``settings`` of the session's latest earlier device check that
detected a gamepad (``server.services.device_settings``): both the spec served to the
participant and the server's reader of the device.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from stimuli.json_path import json_path
from stimuli.specs.base import TrialSpec
from stimuli.specs.input_device import (
    MAX_AXES,
    GamepadPressure,
    InputDevice,
    InputPart,
    PressureThresholds,
)

MAX_ID_LENGTH = 200
MAX_MAPPING_LENGTH = 32
#: Bounds of the gamepad's reported counts and of the samples read (a sanity bound: an hour
#: at 1 kHz).
MAX_GAMEPAD_COUNT = 255
MAX_SAMPLES = 3_600_000
#: The devices read through the Gamepad API; ``keys`` is the keyboard.
GAMEPAD_DEVICES = frozenset({"gamepad-joystick", "gamepad-pressure", "buttons"})
#: The settings objects the response must give in full.
_FULL_OBJECTS: dict[str, type[BaseModel]] = {"thresholds": PressureThresholds}

Offset = Annotated[float, Field(ge=-1.0, le=1.0, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=0, le=MAX_GAMEPAD_COUNT)]
Problems = list[tuple[str, str]]


class GamepadInfo(BaseModel):
    """The detected gamepad, as the Gamepad API names it."""

    model_config = ConfigDict(extra="forbid", strict=True)

    id: str = Field(max_length=MAX_ID_LENGTH)
    mapping: str = Field(max_length=MAX_MAPPING_LENGTH)
    axes: Count
    buttons: Count


class DeviceCheckResponse(BaseModel):
    """A device check's response (module docstring); ``settings`` are checked by the device."""

    model_config = ConfigDict(extra="forbid", strict=True)

    detected: bool
    gamepad: GamepadInfo | None
    settings: dict[str, Any]
    restOffset: list[Offset] = Field(max_length=MAX_AXES)
    samples: int = Field(ge=0, le=MAX_SAMPLES)


def _problems(error: ValidationError, prefix: str) -> Problems:
    out: Problems = []
    for item in error.errors(include_url=False):
        message = item["msg"].removeprefix("Value error, ")
        if item["type"] == "extra_forbidden":
            message = "unknown key"
        elif item["type"] == "missing":
            message = "is missing"
        out.append((json_path(tuple(item["loc"]), prefix), message))
    return out


def _missing(model: type[BaseModel], value: Any, path: str) -> Problems:
    """The fields of ``model`` (and of its nested models) that ``value`` leaves out."""
    if not isinstance(value, dict):
        return []  # the model's validation names the wrong type
    out: Problems = []
    for name, field in model.model_fields.items():
        if name not in value:
            out.append((f"{path}.{name}", "is missing"))
        elif isinstance(field.annotation, type) and issubclass(field.annotation, BaseModel):
            out += _missing(field.annotation, value[name], f"{path}.{name}")
    return out


class DeviceCheckSpec(TrialSpec):
    """``device-check``: detect the device, show its live signal, adjust its settings."""

    stimulusType: Literal["device-check"] = "device-check"
    input: InputDevice = Field(
        description="the device to check, as a live trial's input (stimuli.specs.input_device)"
    )
    adjustable: bool = Field(
        default=True,
        description="the participant may adjust the dead zone / thresholds; false: they only "
        "see the signal",
    )
    requireDevice: bool = Field(
        default=True,
        description="continue only after a gamepad was detected; false: a 'continue with the "
        "keyboard' way on (a keys device never needs one)",
    )

    def input_part(self) -> InputPart:
        return self.input

    @model_validator(mode="after")
    def _defaults(self) -> DeviceCheckSpec:
        self.input = self.input.standalone()
        return self

    @property
    def needs_gamepad(self) -> bool:
        """Whether the participant may continue only with a detected gamepad."""
        return self.requireDevice and self.input.device in GAMEPAD_DEVICES

    def validate_response(self, response: Any) -> Problems:
        if not isinstance(response, dict):
            return [("response", "must be a JSON object")]
        parsed: DeviceCheckResponse | None = None
        try:
            parsed = DeviceCheckResponse.model_validate(response)
        except ValidationError as error:
            problems = _problems(error, "response")
        else:
            problems = self._consistency(parsed)
        settings = response.get("settings")
        if isinstance(settings, dict):
            measured = response.get("detected") is not False
            problems += self._settings(settings, parsed.gamepad if parsed else None, measured)
        return problems

    def _consistency(self, parsed: DeviceCheckResponse) -> Problems:
        problems: Problems = []
        if parsed.detected and parsed.gamepad is None:
            problems.append(("response.gamepad", "must describe the detected gamepad"))
        elif not parsed.detected and parsed.gamepad is not None:
            problems.append(("response.gamepad", "must be null: no gamepad was detected"))
        if self.needs_gamepad and not parsed.detected:
            problems.append(
                (
                    "response.detected",
                    f"this check of a {self.input.device} needs a gamepad (requireDevice)",
                )
            )
        axes = parsed.gamepad.axes if parsed.gamepad is not None else 0
        if len(parsed.restOffset) > axes:
            problems.append(
                (
                    "response.restOffset",
                    f"has {len(parsed.restOffset)} entries; the gamepad has {axes} axes",
                )
            )
        return problems

    def _settings(
        self, settings: dict[str, Any], gamepad: GamepadInfo | None, measured: bool
    ) -> Problems:
        """Problems of ``settings``; the required ones may be left out when no gamepad was
        detected (nothing was measured, and nothing applies to later trials)."""
        device = self.input.device
        own = type(self.input).CHECK_SETTINGS
        allowed = own if self.adjustable else ()
        problems: Problems = []
        for key in settings:
            if key in allowed:
                continue
            if key in own:
                message = "cannot be adjusted in this check (adjustable is false)"
            elif own:
                message = f"is not an adjustable setting of a {device} ({', '.join(own)})"
            else:
                message = f"a {device} has no adjustable settings"
            problems.append((f"response.settings.{key}", message))
        if self.adjustable and measured:
            problems += [
                (f"response.settings.{key}", "is missing")
                for key in type(self.input).CHECK_REQUIRED
                if key not in settings
            ]
        missing = [
            problem
            for key, model in _FULL_OBJECTS.items()
            if key in allowed and key in settings
            for problem in _missing(model, settings[key], f"response.settings.{key}")
        ]
        problems += missing
        given = {key: settings[key] for key in allowed if key in settings}
        if not given or missing:
            return problems
        try:
            checked = type(self.input).model_validate({"device": device, **given}, strict=True)
        except ValidationError as error:
            return problems + _problems(error, "response.settings")
        if (
            isinstance(checked, GamepadPressure)
            and "axis" in given
            and gamepad is not None
            and checked.axis >= gamepad.axes
        ):
            problems.append(("response.settings.axis", f"the gamepad has {gamepad.axes} axes"))
        return problems
