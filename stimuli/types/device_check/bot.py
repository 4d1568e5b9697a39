"""The ``device-check`` bot: a participant with a standard gamepad who leaves the settings as
the check shows them."""

from __future__ import annotations

import random
from typing import Any

from stimuli.types.bots import Bot


def plausible_device_check(spec: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """A device check (``stimuli.types.device_check.spec``) by a participant with a standard
    gamepad (none for a ``keys`` device) who leaves the settings as the check shows them, so
    later trials run with the check's own dead zone or thresholds."""
    device: dict[str, Any] = spec.get("input") or {}
    kind = device.get("device")
    if kind == "keys":
        return {"detected": False, "gamepad": None, "settings": {}, "restOffset": [], "samples": 0}
    settings: dict[str, Any] = {}
    if spec.get("adjustable", True) and kind == "gamepad-joystick":
        settings = {"deadZone": device["deadZone"]}
    elif spec.get("adjustable", True) and kind == "gamepad-pressure":
        settings = {"thresholds": device["thresholds"], "axis": device["axis"]}
    axes = max(4, int(device.get("axis", 0)) + 1, *(int(a) + 1 for a in device.get("axes", [])))
    return {
        "detected": True,
        "gamepad": {
            "id": "Simulated gamepad (STANDARD GAMEPAD)",
            "mapping": "standard",
            "axes": axes,
            "buttons": 17,
        },
        "settings": settings,
        "restOffset": [round(rng.uniform(-0.02, 0.02), 4) for _ in range(axes)],
        "samples": rng.randint(100, 600),
    }


def check(trial: dict[str, Any], rng: random.Random, distortion: float | None) -> Any:
    return plausible_device_check(trial.get("spec") or {}, rng)


BOT = Bot(answer=check)
