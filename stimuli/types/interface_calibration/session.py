"""An interface calibration's result fits later trials' user models (Sec. 4.4.2)."""

from __future__ import annotations

from stimuli.specs.base import TrialSpec
from stimuli.types.interface_calibration.spec import InterfaceCalibrationSpec
from stimuli.types.session import Calibrated, SessionHooks


def calibration(spec: TrialSpec) -> Calibrated | None:
    """The device and protocol the trial calibrates, and its prompts' right answers."""
    if not isinstance(spec, InterfaceCalibrationSpec):
        return None
    return Calibrated(spec.device, spec.protocol, spec.correct_answer)


HOOKS = SessionHooks(calibration=calibration)
