"""Plausible responses per trial type: what a bot answers to consent, questions, media,
calibration prompts and device checks (active trials it does not drive are skipped)."""

from __future__ import annotations

import math
import random
from typing import Any

from server.device_bots import distorted
from stimuli.interfaces.devices import INTERFACES, default_mapping
from stimuli.interfaces.modes import ModeSwitching

ACTIVE_TRIAL_TYPES = frozenset(
    {
        "grid-world",
        "grid-world-modes",
        "grid-world-se2-modes",
        "continuous-world",
        "continuous-world-dynamic",
        "robot-arm",
    }
)
# How often an optional question is left unanswered.
OMIT_OPTIONAL_PROBABILITY = 0.3

_WORDS = ("robot", "smooth", "slow", "fast", "helpful", "clear", "moved", "goal", "easy", "hard")


def _text(rng: random.Random, words: int) -> str:
    return " ".join(rng.choice(_WORDS) for _ in range(words)).capitalize() + "."


def _number(question: dict[str, Any], rng: random.Random) -> int | float:
    """A number within ``min``..``max`` on the ``step`` grid (based at ``min``, else 0)."""
    given_min: float | None = question.get("min")
    given_max: float | None = question.get("max")
    step = question.get("step")
    initial = question.get("initial")
    if given_min is not None and given_max is not None:
        low, high = float(given_min), float(given_max)
    elif given_min is not None:
        low = float(given_min)
        high = low + 100.0
    elif given_max is not None:
        high = float(given_max)
        low = high - 100.0
    else:
        low = float(initial) if initial is not None else 0.0
        high = low + 100.0
    if not math.isfinite(high - low):
        # A range wider than the largest double: mix its ends (each term finite); every
        # double this large is a whole number, so any step divides it.
        t = rng.random()
        return low * (1 - t) + high * t
    if step is None or step <= 0:
        # Sliders and number fields move in whole units unless the range is narrower than one.
        step = 1.0 if high - low >= 1 else None
    if step is None:
        value = round(rng.uniform(low, high), 6)
    else:
        base = float(given_min) if given_min is not None else 0.0
        first = math.ceil((low - base) / step - 1e-9)
        last = math.floor((high - base) / step + 1e-9)
        value = low if first > last else base + rng.randint(first, last) * step
        # Rounding off the float noise of the step; past 1e15 a double has no decimals to
        # round (and round() overflows near the largest double).
        value = round(value, 10) if abs(value) < 1e15 else value
    value = min(max(value, low), high)
    return int(value) if value.is_integer() else value


def plausible_answer(question: dict[str, Any], rng: random.Random) -> Any:
    """An answer to one normalised question that its ``check_answer`` accepts."""
    kind = question.get("type", "text")
    options: list[Any] = list(question.get("options") or [])
    points = int(question.get("points") or 5)
    if kind == "text":
        return _text(rng, rng.randint(1, 3))
    if kind == "textarea":
        return _text(rng, rng.randint(4, 12))
    if kind in ("number", "slider"):
        return _number(question, rng)
    if kind in ("dropdown", "single"):
        return rng.choice(options)
    if kind == "multiple":
        chosen = set(rng.sample(range(len(options)), rng.randint(1, len(options))))
        return [option for i, option in enumerate(options) if i in chosen]
    if kind == "likert":
        return rng.randint(1, points)
    if kind == "likert-matrix":
        return {str(item["id"]): rng.randint(1, points) for item in question.get("items") or []}
    return _text(rng, 2)


def plausible_answers(questions: list[dict[str, Any]], rng: random.Random) -> dict[str, Any]:
    """``answers`` for a question list: every required question, optional ones only sometimes."""
    answers: dict[str, Any] = {}
    for question in questions:
        if not question.get("required", True) and rng.random() < OMIT_OPTIONAL_PROBABILITY:
            continue
        answers[str(question["id"])] = plausible_answer(question, rng)
    return answers


def active_trial_response(trial: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """The response to an active trial the server does not simulate (RemoteHRI's own client
    simulates it in the browser): the bot reports it skipped. Live trials are driven by
    ``server.live_bots`` instead."""
    return {"skipped": True}


def plausible_prompted_trials(
    spec: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> list[dict[str, Any]]:
    """Sec. 4.4.2's prompted trials: every prompt once per block.

    Without a ``distortion`` each prompt is answered with any choice or timed out (one in ten).
    With ``distortion`` W the participant follows the delta-plus-uniform model of Sec. 4.3.1:
    the right answer (f(a) of the device's default mapping for the internal model, the
    prompted phi_i itself for the input distortion) with probability 1 - W, else a uniform
    draw from the choices; the calibration then fits what the live trials' bots do.
    """
    prompts: list[str] = list(spec.get("prompts") or [])
    choices: list[str] = list(spec.get("choices") or [])
    limit_ms = float(spec.get("timeLimit", 5.0)) * 1000
    right = _right_answers(spec) if distortion is not None else {}
    trials = []
    for _ in range(int(spec.get("blocks", 1))):
        for prompt in rng.sample(prompts, len(prompts)):
            if distortion is not None and choices:
                answer: str | None = distorted(right.get(prompt, prompt), choices, distortion, rng)
            else:
                answer = None if rng.random() < 0.1 or not choices else rng.choice(choices)
            trials.append(
                {
                    "prompt": prompt,
                    "response": answer,
                    "rt_ms": limit_ms if answer is None else round(rng.uniform(300, limit_ms), 1),
                }
            )
    return trials


def _right_answers(spec: dict[str, Any]) -> dict[str, str]:
    """The true f of a calibration's device, a -> phi (the internal-model prompts' answers):
    the served ``truth``, or f under the device's default paradigm for a spec without it."""
    device = str(spec.get("device", "sip-and-puff"))
    if spec.get("protocol") != "internal-model" or device not in INTERFACES:
        return {}
    truth = spec.get("truth")
    if isinstance(truth, dict) and truth:
        return {str(a): str(phi) for a, phi in truth.items()}
    switching = ModeSwitching(3, INTERFACES[device].default_paradigm)
    return dict(default_mapping(device, switching).pairs)


def plausible_device_check(spec: dict[str, Any], rng: random.Random) -> dict[str, Any]:
    """A device check (``stimuli.specs.device_check``) by a participant with a standard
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


def plausible_response(
    trial: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> Any:
    """A response to ``trial`` (the ``trial`` object of SessionState) the server accepts.

    Consent is agreed to, text is read (``{}``), questions get ``plausible_answers``, media
    responses say the media played to the end, active trials are skipped, calibration prompts
    are answered by ``plausible_prompted_trials`` (with ``distortion``), device checks by
    ``plausible_device_check``.
    """
    spec: dict[str, Any] = trial.get("spec") or {}
    kind = str(trial.get("trial_type") or spec.get("stimulusType") or "")
    if kind in ACTIVE_TRIAL_TYPES:
        return active_trial_response(trial, rng)
    if kind == "consent":
        return {"agreed": True}
    if kind == "text-display":
        return {}
    if kind == "assistance-tuning":
        cues = spec.get("cues") or ["more"]
        count = rng.randint(int(spec.get("minCues", 0)), int(spec.get("maxCues", 1)))
        return {"cues": [rng.choice(cues) for _ in range(count)]}
    if kind == "interface-calibration":
        return {"trials": plausible_prompted_trials(spec, rng, distortion)}
    if kind == "device-check":
        return plausible_device_check(spec, rng)
    response: dict[str, Any] = {"answers": plausible_answers(spec.get("questions") or [], rng)}
    if kind in ("audio", "video"):
        response["media"] = {"ended": True, "played_s": round(rng.uniform(1.0, 30.0), 2)}
    return response
