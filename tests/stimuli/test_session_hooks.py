"""Each type's session hooks (``stimuli/types/<type>/session.py``), through the registry."""

from __future__ import annotations

from stimuli.registry import REGISTRY
from stimuli.specs.base import TrialSpec
from stimuli.types.session import Calibrated, CheckedSettings, SessionHooks


def _hooks(stimulus_type: str) -> SessionHooks:
    hooks = REGISTRY[stimulus_type].session_hooks
    assert hooks is not None
    return hooks


def _spec(data: dict[str, object]) -> TrialSpec:
    return REGISTRY[str(data["stimulusType"])].spec.model_validate(data)


def test_only_the_producing_types_have_hooks() -> None:
    with_hooks = {t for t, plugin in REGISTRY.items() if plugin.session_hooks is not None}
    assert with_hooks == {"device-check", "interface-calibration", "assistance-tuning"}


def test_a_detected_device_check_gives_its_device_and_settings() -> None:
    read = _hooks("device-check").checked_settings
    assert read is not None
    check = _spec({"stimulusType": "device-check", "input": {"device": "gamepad-joystick"}})
    settings = {"deadZone": 0.2}
    assert read(check, {"detected": True, "settings": settings}) == CheckedSettings(
        "gamepad-joystick", settings
    )
    assert read(check, {"detected": True, "settings": None}) == CheckedSettings(
        "gamepad-joystick", {}
    )
    # Nothing detected (the keyboard way on), no object, or another type's spec: no settings.
    assert read(check, {"detected": False, "settings": settings}) is None
    assert read(check, "no object") is None
    assert read(_spec({"stimulusType": "text-display"}), {"detected": True}) is None


def test_an_interface_calibration_says_what_it_calibrates() -> None:
    calibrates = _hooks("interface-calibration").calibration
    assert calibrates is not None
    spec = _spec(
        {
            "stimulusType": "interface-calibration",
            "protocol": "input-distortion",
            "device": "sip-and-puff",
        }
    )
    found = calibrates(spec)
    assert isinstance(found, Calibrated)
    assert (found.device, found.protocol) == ("sip-and-puff", "input-distortion")
    assert found.correct_answer("soft-sip") == "soft-sip"  # input distortion: phi itself
    assert calibrates(_spec({"stimulusType": "text-display"})) is None


def test_an_assistance_tuning_gives_its_cues_in_order() -> None:
    cues = _hooks("assistance-tuning").tuning_cues
    assert cues is not None
    assert cues({"cues": ["more", "less"]}) == ["more", "less"]
    assert cues({}) == []
    assert cues(None) == []


def test_the_other_hooks_of_a_type_are_absent() -> None:
    assert _hooks("device-check").calibration is None
    assert _hooks("device-check").tuning_cues is None
    assert _hooks("interface-calibration").checked_settings is None
    assert _hooks("assistance-tuning").checked_settings is None
