"""``interface-calibration``: the prompted trials of Sec. 4.4.2 that fit a participant's own
p(phi_i | a) and p(phi_m | phi_i).

- ``protocol: "internal-model"`` (Sec. 4.4.2.1): each prompt is a task-level action a ("move
  forward", "next mode"); the participant selects the interface-level action phi they believe
  produces it (one button per phi, or through ``input``). Fits p(phi_i | a).
- ``protocol: "input-distortion"`` (Sec. 4.4.2.2): each prompt is an interface-level action
  phi_i ("Soft Puff"); the participant produces it through the interface and the measured
  phi_m is the response. Fits p(phi_m | phi_i).

An attempt is a training phase followed by the test:

- training (``trainingPrompts`` practice prompts, default one pass over ``prompts``, 0: none,
  drawn from ``prompts`` in shuffled passes, each within ``timeLimit`` as in the test):
  for the internal model the true mapping f (``truth``) is shown first, then practice
  prompts answered as in the test and followed by feedback (right or wrong, and f(a)); for the
  input distortion practice prompts the participant produces, each followed by what was
  measured (Sec. 4.4.2.2: "participants were asked to issue different interface-level actions
  and were provided feedback on how they performed");
- the test: ``blocks`` blocks, each prompting every action once in a random order, with
  ``timeLimit`` seconds per prompt (5 s in the dissertation: time pressure is part of what the
  models capture) and no feedback; a prompt that runs out is answered ``null`` (a timeout).
  With ``refresher`` a refresher comes between blocks (internal model: f shown again; input
  distortion: the device's actions listed); the participant continues when ready.

With ``proficiency`` ``{"accuracy": c, "maxAttempts": n}`` the participant repeats training
and test while the attempt's accuracy (the fraction of its test trials answered correctly:
response == f(a) for the internal model, response == the prompt for the input distortion; a
timeout is wrong) is below c and fewer than n attempts were made ("The subjects repeated the
training and the testing protocol until they met a minimum level of proficiency", Sec.
4.4.2.1; the dissertation gives no level, and this platform caps the attempts). Without it
there is one attempt.

The response (posted once, after the last attempt)::

    {"trials": [<test trial>, ...],                  # the final attempt's test trials
     "attempts": [{"trials": [<test trial>, ...], "accuracy": 0.75}, ...],
     "training": [{"prompt": ..., "response": ..., "rt_ms": ..., "attempt": 0}, ...]}

a test trial being ``{"prompt": ..., "response": ... | null, "rt_ms": ... | null}`` with,
when answered through ``input``, optional ``"samples"`` (raw values of the device, at most
``MAX_SAMPLES``, for the log). ``attempts`` lists every attempt in order, the last one's
``trials`` equal to ``trials``; ``training`` holds the practice trials, ``attempt`` the index
into ``attempts`` they preceded. ``{"trials": [...]}`` alone (stored results, older clients)
is one attempt. A later live trial whose ``sharedControl.interface`` model names this protocol
is fitted from the final attempt's ``trials`` of every such response of the session
(``stimuli.interfaces.calibration.final_attempt``): never from earlier attempts nor from
training.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import Any, Literal, TypeGuard

from pydantic import Field, model_validator

from stimuli.interfaces.devices import (
    HEAD_ARRAY_ACTIONS,
    INTERFACES,
    SIP_AND_PUFF_ACTIONS,
    default_mapping,
)
from stimuli.interfaces.emulation import LABELS, emulation_keys
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS, ControlMapping
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV, ModeSwitching, Paradigm
from stimuli.specs.base import TrialSpec, refuse
from stimuli.specs.input_device import InputDevice, InputPart, SwitchPart, fit_input
from stimuli.specs.shared_control import StrictPart

Device = Literal["sip-and-puff", "head-array"]
Protocol = Literal["internal-model", "input-distortion"]
MAX_BLOCKS = 20
MAX_TRAINING_PROMPTS = 100
MAX_ATTEMPTS = 10
#: Raw device values a trial may carry for the log (10 s at 60 Hz).
MAX_SAMPLES = 600
#: How far a response's stated accuracy may be from the one its trials give.
ACCURACY_TOLERANCE = 1e-6
#: Chapter 4's point robot, x, y and theta one at a time (Sec. 4.4.1): the modes f and
#: ``input`` are fitted for.
CALIBRATION_MODES: tuple[tuple[str, ...], ...] = (("x",), ("y",), ("theta",))

#: Phi per device (Table 4.1).
DEVICE_ACTIONS: dict[str, tuple[str, ...]] = {
    "sip-and-puff": SIP_AND_PUFF_ACTIONS,
    "head-array": HEAD_ARRAY_ACTIONS,
}


DEFAULT_LABELS: dict[str, str] = {
    **LABELS,
    MOVE_POS: "move in the positive direction",
    MOVE_NEG: "move in the negative direction",
    MODE_NEXT: "switch to the next mode",
    MODE_PREV: "switch to the previous mode",
}


def true_mapping(device: str, paradigm: Paradigm) -> ControlMapping:
    """f of ``device`` under ``paradigm`` over ``CALIBRATION_MODES`` (``devices.default_mapping``);
    ``ValueError`` where the device has no switch for the paradigm (direct switching, or
    modePrev on a head array)."""
    return default_mapping(device, ModeSwitching(len(CALIBRATION_MODES), paradigm))


class Proficiency(StrictPart):
    """The minimum level of proficiency of Sec. 4.4.2.1: repeat training and test while an
    attempt's accuracy is below ``accuracy``, at most ``maxAttempts`` attempts in all."""

    accuracy: float = Field(
        gt=0.0, le=1.0, allow_inf_nan=False, description="fraction of test trials right"
    )
    maxAttempts: int = Field(
        ge=1, le=MAX_ATTEMPTS, description="attempts in all, the first included"
    )


class InterfaceCalibrationSpec(TrialSpec):
    """``interface-calibration``: training and prompted test trials of one Sec. 4.4.2
    protocol, repeated up to a proficiency criterion."""

    stimulusType: Literal["interface-calibration"] = "interface-calibration"
    protocol: Protocol
    device: Device = "sip-and-puff"
    modeSwitching: Paradigm | None = Field(
        default=None,
        description="the mode-switching paradigm whose f is trained and tested (Sec. 3.1.1); "
        "null: the device's default (sip-and-puff bidirectional-cyclic, head array "
        "unidirectional-cyclic)",
    )
    blocks: int = Field(default=6, ge=1, le=MAX_BLOCKS)
    timeLimit: float = Field(default=5.0, gt=0, le=60, description="s per prompt")
    trainingPrompts: int | None = Field(
        default=None,
        ge=0,
        le=MAX_TRAINING_PROMPTS,
        description="practice prompts with feedback before each attempt's test; null: one "
        "pass over the prompts; 0: no training",
    )
    refresher: bool = Field(
        default=True,
        description="a refresher between test blocks (internal model: f again; input "
        "distortion: the device's actions), continued when the participant is ready",
    )
    proficiency: Proficiency | None = Field(
        default=None,
        description="repeat training and test below this accuracy; null: one attempt",
    )
    input: InputDevice | None = Field(
        default=None,
        description="the assistive device the participant answers with (gamepad-pressure, "
        "buttons or keys, for this device); null: the keyboard's emulation (keys), and "
        "buttons for the internal model",
    )
    labels: dict[str, str] = Field(
        default_factory=dict, description="display text per action name (a or phi)"
    )

    def input_part(self) -> InputPart | None:
        return self.input

    keys: dict[str, str] = Field(
        default_factory=dict,
        description="key -> interface-level action for producing phi through the keyboard; "
        "empty: the platform's emulation of the device (with input: input.keys)",
    )

    prompts: list[str] = Field(
        default_factory=list,
        description="what the prompts show (a or phi); empty: every action of the protocol",
    )
    choices: list[str] = Field(
        default_factory=list, description="the device's interface-level actions, as answers"
    )
    truth: dict[str, str] = Field(
        default_factory=dict,
        description="computed, not authored: the true mapping f, a -> phi, of the device "
        "under modeSwitching",
    )

    @model_validator(mode="before")
    @classmethod
    def _input_interface(cls, data: Any) -> Any:
        # buttons and keys name their interface; left out, it is the calibration's device.
        if not isinstance(data, dict):
            return data
        device_input, device = data.get("input"), data.get("device", "sip-and-puff")
        if (
            isinstance(device_input, dict)
            and device_input.get("device") in ("buttons", "keys")
            and "interface" not in device_input
            and device in DEVICE_ACTIONS
        ):
            return {**data, "input": {**device_input, "interface": device}}
        return data

    @model_validator(mode="after")
    def _complete(self) -> InterfaceCalibrationSpec:
        paradigm = self.modeSwitching or INTERFACES[self.device].default_paradigm
        try:
            f = true_mapping(self.device, paradigm)
        except ValueError as error:
            refuse([(("modeSwitching",), str(error))], self)
            raise  # not reached: refuse raised
        self.modeSwitching = paradigm
        self.truth = dict(f.pairs)
        allowed = self.allowed_prompts()
        unknown = [p for p in self.prompts if p not in allowed]
        if unknown:
            raise ValueError(f"prompts {unknown} are not {self.protocol} prompts {list(allowed)}")
        self.prompts = self.prompts or list(allowed)
        if self.trainingPrompts is None:
            self.trainingPrompts = len(self.prompts)
        self.choices = list(DEVICE_ACTIONS[self.device])
        self.labels = {**DEFAULT_LABELS, **self.labels}
        self._fit_input(paradigm)
        if not self.keys:
            self.keys = emulation_keys(self.device)
        wrong = sorted({phi for phi in self.keys.values()} - set(DEVICE_ACTIONS[self.device]))
        if wrong:
            raise ValueError(f"keys name actions the {self.device} does not have: {wrong}")
        return self

    def _fit_input(self, paradigm: Paradigm) -> None:
        """``input`` completed for ``CALIBRATION_MODES`` under ``paradigm``, and ``keys`` set to
        its keyboard stand-ins."""
        device = self.input
        if device is None:
            return
        if not isinstance(device, SwitchPart):
            refuse(
                [
                    (
                        ("input", "device"),
                        f"a calibration is answered with the {self.device}'s interface-level "
                        "actions: gamepad-pressure, buttons or keys, not a joystick",
                    )
                ],
                self,
            )
            return
        if device.interface_name != self.device:
            refuse(
                [
                    (
                        ("input", *device.INTERFACE_LOC),
                        f"a {device.device} here is a {device.interface_name}; this "
                        f"calibration's device is a {self.device}",
                    )
                ],
                self,
            )
        fitted = fit_input(device, [list(m) for m in CALIBRATION_MODES], paradigm, None)
        assert isinstance(fitted, SwitchPart)
        stand_ins = dict(fitted.keys or {})
        if self.keys and self.keys != stand_ins:
            refuse([(("keys",), "with input, the keyboard stand-ins are input.keys")], self)
        self.input = fitted
        self.keys = stand_ins

    def allowed_prompts(self) -> tuple[str, ...]:
        """What a prompt may show: a task-level action f maps (internal model) or phi_i
        (input distortion)."""
        if self.protocol == "internal-model":
            return tuple(self.truth)
        return DEVICE_ACTIONS[self.device]

    # -- proficiency ---------------------------------------------------------------------------

    def max_attempts(self) -> int:
        """How many attempts a response may hold: ``proficiency.maxAttempts``, else 1."""
        return self.proficiency.maxAttempts if self.proficiency is not None else 1

    def test_limit(self) -> int:
        """The test trials of one attempt at most: ``blocks`` x the prompts."""
        return self.blocks * len(self.prompts)

    def correct_answer(self, prompt: str) -> str | None:
        """The right response to ``prompt``: f(a) (internal model), phi_i itself (input
        distortion)."""
        if self.protocol == "internal-model":
            return self.truth.get(prompt)
        return prompt

    def accuracy(self, trials: Sequence[Any]) -> float:
        """The fraction of ``trials`` answered correctly (a timeout, or an entry that is not a
        trial, is wrong); 0 for no trials."""
        if not trials:
            return 0.0
        right = sum(
            1
            for trial in trials
            if isinstance(trial, dict)
            and isinstance(trial.get("prompt"), str)
            and trial.get("response") is not None
            and trial.get("response") == self.correct_answer(trial["prompt"])
        )
        return right / len(trials)

    def proficiency_summary(self, response: Any) -> dict[str, Any]:
        """What a response says about proficiency, recomputed from its trials: ``attempts``
        (how many), ``accuracy`` (per attempt, in order), ``final_accuracy``, ``passed``
        (whether the final attempt reached ``proficiency.accuracy``; ``None`` without a
        criterion) and ``training_trials`` (practice trials in all). The old shape is one
        attempt."""
        data = response if isinstance(response, dict) else {}
        attempts = data.get("attempts")
        if isinstance(attempts, list) and attempts:
            lists = [a.get("trials") if isinstance(a, dict) else None for a in attempts]
        else:
            lists = [data.get("trials")]
        accuracies = [self.accuracy(t) if isinstance(t, list) else 0.0 for t in lists]
        final = accuracies[-1]
        training = data.get("training")
        return {
            "attempts": len(accuracies),
            "accuracy": accuracies,
            "final_accuracy": final,
            "passed": None if self.proficiency is None else final >= self.proficiency.accuracy,
            "training_trials": len(training) if isinstance(training, list) else 0,
        }

    # -- the response --------------------------------------------------------------------------

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        if not isinstance(response, dict) or not isinstance(response.get("trials"), list):
            return [("response.trials", "must be a list of prompted trials")]
        trials: list[Any] = response["trials"]
        problems = self._check_test("response.trials", trials)
        attempts = response.get("attempts")
        n_attempts = 1
        if attempts is not None:
            problems += self._check_attempts(attempts, trials)
            if isinstance(attempts, list) and attempts:
                n_attempts = min(len(attempts), self.max_attempts())
        training = response.get("training")
        if training is not None:
            problems += self._check_training(training, n_attempts)
        return problems

    def _check_attempts(self, attempts: Any, trials: list[Any]) -> list[tuple[str, str]]:
        if not isinstance(attempts, list) or not attempts:
            return [("response.attempts", "must be a non-empty list of attempts")]
        problems: list[tuple[str, str]] = []
        allowed = self.max_attempts()
        if len(attempts) > allowed:
            why = "" if self.proficiency is not None else " without a proficiency criterion"
            problems.append(
                ("response.attempts", f"has {len(attempts)} attempts; at most {allowed}{why}")
            )
            attempts = attempts[:allowed]
            last = None  # the final attempt is not among those checked
        else:
            last = len(attempts) - 1
        criterion = self.proficiency.accuracy if self.proficiency is not None else None
        for i, attempt in enumerate(attempts):
            path = f"response.attempts[{i}]"
            if not isinstance(attempt, dict):
                problems.append((path, "must be an object"))
                continue
            own = attempt.get("trials")
            if not isinstance(own, list):
                problems.append((f"{path}.trials", "must be a list of prompted trials"))
                continue
            if i == last and own == trials:
                bad: list[tuple[str, str]] = []  # checked as response.trials
            else:
                bad = self._check_test(f"{path}.trials", own)
                if i == last:
                    problems.append(
                        ("response.trials", f"must equal {path}.trials, the final attempt's")
                    )
            problems += bad
            stated = attempt.get("accuracy")
            if not _is_number(stated) or not 0.0 <= stated <= 1.0:
                problems.append((f"{path}.accuracy", "must be a number in [0, 1]"))
                continue
            if bad:
                continue  # the accuracy of trials that are not valid says nothing
            accuracy = self.accuracy(own)
            if abs(stated - accuracy) > ACCURACY_TOLERANCE:
                problems.append(
                    (f"{path}.accuracy", f"is {stated:g}; the attempt's trials give {accuracy:g}")
                )
            elif criterion is not None and i != last and accuracy >= criterion:
                problems.append(
                    (
                        f"{path}.accuracy",
                        f"{accuracy:g} reaches the proficiency criterion {criterion:g}, yet "
                        "the attempt was repeated",
                    )
                )
            elif criterion is not None and i == last and accuracy < criterion and i + 1 < allowed:
                problems.append(
                    (
                        f"{path}.accuracy",
                        f"{accuracy:g} is below the proficiency criterion {criterion:g} with "
                        f"{allowed - i - 1} of {allowed} attempts left: the participant repeats",
                    )
                )
        return problems

    def _check_training(self, training: Any, n_attempts: int) -> list[tuple[str, str]]:
        if not isinstance(training, list):
            return [("response.training", "must be a list of practice trials")]
        per_attempt = self.trainingPrompts or 0
        limit = per_attempt * n_attempts
        problems: list[tuple[str, str]] = []
        if len(training) > limit:
            problems.append(
                (
                    "response.training",
                    f"has {len(training)} practice trials; at most {limit} "
                    f"({per_attempt} per attempt)",
                )
            )
        problems += self._check_trials("response.training", training[:limit])
        counts: Counter[int] = Counter()
        for i, trial in enumerate(training[:limit]):
            if not isinstance(trial, dict):
                continue
            attempt = trial.get("attempt")
            if not (isinstance(attempt, int) and not isinstance(attempt, bool)) or not (
                0 <= attempt < n_attempts
            ):
                problems.append(
                    (
                        f"response.training[{i}].attempt",
                        f"must be the index of an attempt, 0..{n_attempts - 1}",
                    )
                )
            else:
                counts[attempt] += 1
        problems += [
            (
                "response.training",
                f"attempt {k} has {n} practice trials; at most {per_attempt}",
            )
            for k, n in sorted(counts.items())
            if n > per_attempt
        ]
        return problems

    def _check_test(self, path: str, trials: list[Any]) -> list[tuple[str, str]]:
        """An attempt's test trials: at most ``test_limit()``, only those checked further."""
        limit = self.test_limit()
        problems: list[tuple[str, str]] = []
        if len(trials) > limit:
            problems.append((path, f"has {len(trials)} trials; at most {limit}"))
        return problems + self._check_trials(path, trials[:limit])

    def _check_trials(self, path: str, trials: list[Any]) -> list[tuple[str, str]]:
        prompts, answers = self.prompts, DEVICE_ACTIONS[self.device]
        problems: list[tuple[str, str]] = []
        for i, trial in enumerate(trials):
            at = f"{path}[{i}]"
            if not isinstance(trial, dict):
                problems.append((at, "must be an object"))
                continue
            if trial.get("prompt") not in prompts:
                problems.append((f"{at}.prompt", f"must be one of {', '.join(prompts)}"))
            answer = trial.get("response")
            if answer is not None and answer not in answers:
                problems.append(
                    (f"{at}.response", f"must be null (timeout) or one of {', '.join(answers)}")
                )
            rt = trial.get("rt_ms")
            if rt is not None and not (_is_number(rt) and rt >= 0):
                problems.append((f"{at}.rt_ms", "must be null or a number of ms >= 0"))
            problems += [(f"{at}.samples", m) for m in self._sample_problems(trial)]
        return problems

    def _sample_problems(self, trial: dict[str, Any]) -> list[str]:
        samples = trial.get("samples")
        if samples is None:
            return []
        if self.input is None:
            return ["only a trial answered through input carries samples"]
        if (
            not isinstance(samples, list)
            or len(samples) > MAX_SAMPLES
            or not all(_is_number(s) for s in samples)
        ):
            return [f"must be a list of at most {MAX_SAMPLES} finite numbers"]
        return []


def _is_number(value: Any) -> TypeGuard[float]:
    """A finite JSON number (not a boolean)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
