"""The ``interface-calibration`` bot: Sec. 4.4.2's prompted trials, every prompt once per
block, answered as a noisy user of the device would."""

from __future__ import annotations

import random
from typing import Any

from stimuli.interfaces.devices import INTERFACES, default_mapping
from stimuli.interfaces.modes import ModeSwitching
from stimuli.types.bots import Bot, distorted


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


def calibrate(trial: dict[str, Any], rng: random.Random, distortion: float | None) -> Any:
    return {"trials": plausible_prompted_trials(trial.get("spec") or {}, rng, distortion)}


BOT = Bot(answer=calibrate)
