"""The input devices a study needs (``requiredInput``), declared or inferred from its trials.

The participant's first page warns a touch-only device (a phone, a tablet without keyboard or
gamepad) before they invest time: ``requiredInput`` lists the devices the study can be done
with, any one of them enough. Undeclared, it is inferred from the trials that read a device:
a trial's ``input`` device (``stimuli.specs.input_device``) names its device, and a live trial
without one is driven with the keyboard. ``[]`` declares that nothing but a touch screen is
needed (no notice).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Literal, get_args

from stimuli.registry import REGISTRY

if TYPE_CHECKING:
    from server.core.experiment_file import Experiment, TrialDefinition
    from stimuli.specs.input_device import InputPart

#: ``gamepad``: a gamepad or joystick (Gamepad API); ``sipAndPuff`` and ``headArray``: the
#: assistive devices, which reach the browser as a gamepad or as keys.
RequiredInput = Literal["keyboard", "gamepad", "sipAndPuff", "headArray"]
ORDER: tuple[RequiredInput, ...] = get_args(RequiredInput)


def device_input(device: InputPart) -> RequiredInput:
    """The kind of device a trial's ``input`` (an ``InputDevice``) is."""
    kind = device.device
    if kind == "gamepad-joystick":
        return "gamepad"
    if kind == "gamepad-pressure":
        return "sipAndPuff"
    if kind == "buttons":
        return "headArray" if device.assistive_interface() == "head-array" else "sipAndPuff"
    return "keyboard"


def inferred_input(trials: Iterable[TrialDefinition]) -> list[RequiredInput]:
    """The devices the trials read, in ``ORDER``: their ``input`` devices, and the keyboard
    for a live trial without one."""
    found: set[RequiredInput] = set()
    for definition in trials:
        device = definition.spec.input_part()
        if device is not None:
            found.add(device_input(device))
        elif REGISTRY[definition.trial_type].active:
            found.add("keyboard")
    return [kind for kind in ORDER if kind in found]


def required_input(experiment: Experiment) -> list[RequiredInput]:
    """The experiment's ``requiredInput``, or what its trials need when it declares none."""
    declared = experiment.model.requiredInput
    if declared is not None:
        return [kind for kind in ORDER if kind in declared]
    return inferred_input(experiment.trials.values())
