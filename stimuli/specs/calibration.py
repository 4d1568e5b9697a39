"""``interface-calibration``: the prompted trials of Sec. 4.4.2 that fit a participant's own
p(phi_i | a) and p(phi_m | phi_i).

- ``protocol: "internal-model"`` (Sec. 4.4.2.1): each prompt is a task-level action a ("move
  forward", "next mode"); the participant selects the interface-level action phi they believe
  produces it (one button per phi). Fits p(phi_i | a).
- ``protocol: "input-distortion"`` (Sec. 4.4.2.2): each prompt is an interface-level action
  phi_i ("Soft Puff"); the participant produces it through the interface and the measured
  phi_m is the response. Fits p(phi_m | phi_i).

``blocks`` blocks each prompt every action once in a random order, with ``timeLimit`` seconds
per prompt (5 s in the dissertation: time pressure is part of what the models capture); a
prompt that runs out is answered ``null`` (a timeout). The response is
``{"trials": [{"prompt": ..., "response": ... | null, "rt_ms": ...}, ...]}``. A later live
trial whose ``sharedControl.interface`` model names this protocol is fitted from every such
response of the session (``stimuli.interfaces.calibration``).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator

from stimuli.interfaces.devices import HEAD_ARRAY_ACTIONS, SIP_AND_PUFF_ACTIONS
from stimuli.interfaces.emulation import LABELS, emulation_keys
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS
from stimuli.interfaces.modes import MODE_NEXT, MODE_PREV
from stimuli.specs.base import TrialSpec

Device = Literal["sip-and-puff", "head-array"]
Protocol = Literal["internal-model", "input-distortion"]
MAX_BLOCKS = 20

#: Phi per device (Table 4.1) and the task-level actions its f covers (Sec. 3.1.2, Sec. 5.5).
DEVICE_ACTIONS: dict[str, tuple[str, ...]] = {
    "sip-and-puff": SIP_AND_PUFF_ACTIONS,
    "head-array": HEAD_ARRAY_ACTIONS,
}
DEVICE_TASK_ACTIONS: dict[str, tuple[str, ...]] = {
    "sip-and-puff": (MOVE_POS, MOVE_NEG, MODE_NEXT, MODE_PREV),
    "head-array": (MOVE_POS, MOVE_NEG, MODE_NEXT),
}


DEFAULT_LABELS: dict[str, str] = {
    **LABELS,
    MOVE_POS: "move in the positive direction",
    MOVE_NEG: "move in the negative direction",
    MODE_NEXT: "switch to the next mode",
    MODE_PREV: "switch to the previous mode",
}


class InterfaceCalibrationSpec(TrialSpec):
    """``interface-calibration``: prompted trials of one Sec. 4.4.2 protocol."""

    stimulusType: Literal["interface-calibration"] = "interface-calibration"
    protocol: Protocol
    device: Device = "sip-and-puff"
    blocks: int = Field(default=6, ge=1, le=MAX_BLOCKS)
    timeLimit: float = Field(default=5.0, gt=0, le=60, description="s per prompt")
    labels: dict[str, str] = Field(
        default_factory=dict, description="display text per action name (a or phi)"
    )
    keys: dict[str, str] = Field(
        default_factory=dict,
        description="key -> interface-level action for producing phi through the keyboard "
        "(input distortion); empty: the platform's emulation of the device",
    )

    prompts: list[str] = Field(
        default_factory=list,
        description="what the prompts show (a or phi); empty: every action of the protocol",
    )
    choices: list[str] = Field(
        default_factory=list, description="the device's interface-level actions, as answers"
    )

    @model_validator(mode="after")
    def _complete(self) -> InterfaceCalibrationSpec:
        allowed = self.allowed_prompts()
        unknown = [p for p in self.prompts if p not in allowed]
        if unknown:
            raise ValueError(f"prompts {unknown} are not {self.protocol} prompts {list(allowed)}")
        self.prompts = self.prompts or list(allowed)
        self.choices = list(DEVICE_ACTIONS[self.device])
        self.labels = {**DEFAULT_LABELS, **self.labels}
        if not self.keys:
            self.keys = emulation_keys(self.device)
        wrong = sorted({phi for phi in self.keys.values()} - set(DEVICE_ACTIONS[self.device]))
        if wrong:
            raise ValueError(f"keys name actions the {self.device} does not have: {wrong}")
        return self

    def allowed_prompts(self) -> tuple[str, ...]:
        """What a prompt may show: a (internal model) or phi_i (input distortion)."""
        if self.protocol == "internal-model":
            return DEVICE_TASK_ACTIONS[self.device]
        return DEVICE_ACTIONS[self.device]

    def validate_response(self, response: Any) -> list[tuple[str, str]]:
        if not isinstance(response, dict) or not isinstance(response.get("trials"), list):
            return [("response.trials", "must be a list of prompted trials")]
        trials: list[Any] = response["trials"]
        prompts, answers = self.prompts, DEVICE_ACTIONS[self.device]
        problems: list[tuple[str, str]] = []
        limit = self.blocks * len(prompts)
        if len(trials) > limit:
            problems.append(("response.trials", f"has {len(trials)} trials; at most {limit}"))
        for i, trial in enumerate(trials[:limit]):
            path = f"response.trials[{i}]"
            if not isinstance(trial, dict):
                problems.append((path, "must be an object"))
                continue
            if trial.get("prompt") not in prompts:
                problems.append((f"{path}.prompt", f"must be one of {', '.join(prompts)}"))
            answer = trial.get("response")
            if answer is not None and answer not in answers:
                problems.append(
                    (f"{path}.response", f"must be null (timeout) or one of {', '.join(answers)}")
                )
        return problems
