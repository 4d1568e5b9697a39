"""Bot fingers on an assistive device: a live-trial policy's key meanings (``"+x"`` held,
``"mode_next"`` pressed) become the raw samples of the trial's ``input`` device, as a browser
would send them (``stimuli.specs.input_device``).

- gamepad joystick: the held ``+axis``/``-axis`` of the active mode deflect the joystick axis
  that drives that dimension (mode order) by ``DEFLECTION``, written to its gamepad axis with
  the spec's inversion; a mode action presses its mode button (direct: the button of the mode
  modeNext/modePrev leads to) for one message and releases it in the next;
- sip-and-puff on a pressure axis: movePos/moveNeg are a soft puff/sip held in the middle of
  the soft band, mode actions one breath (``breath``: rise through the soft band, hold above the
  hard threshold, release through the soft band to rest);
- buttons and keys: the button or key the spec binds to f(a), held for motion, pressed once
  for a mode switch.

``distortion`` W is the delta-plus-uniform model of Sec. 4.3.1 (p(phi_m | phi_i) = (1 - W)
delta + W uniform): with probability W a produced action is replaced by one drawn uniformly
from the interface's actions (Phi: the four sip-and-puff actions, the head array's three
switches, a joystick's mode buttons; for a deflection, a direction drawn uniformly with the
same magnitude), so the chapter 4 pipeline meets a noisy user without a browser.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from stimuli.interfaces.device_input import EVENT_ACTIONS
from stimuli.interfaces.devices import BUTTON_PREFIX, INTERFACES, default_mapping
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS, NONE
from stimuli.interfaces.modes import ModeSwitching, is_mode_action, mode_target
from stimuli.types.bots import distorted

#: How far the bot pushes the stick for a held direction (a person rarely hits the rim).
DEFLECTION = 0.9
#: The phases of a hard breath on the pressure axis: (fraction of the way, seconds).
RISE_S, HOLD_S, FALL_S, REST_S = 0.02, 0.12, 0.02, 0.06

JSON = dict[str, Any]


@dataclass(frozen=True)
class Frame:
    """One input message's device samples and how long to hold them (None: the bot's pace)."""

    keys: tuple[str, ...] = ()
    pressed: tuple[str, ...] = ()
    axes: tuple[float, ...] | None = None
    buttons: tuple[bool, ...] | None = None
    hold_s: float | None = None

    def fields(self) -> JSON:
        """The message's device fields (``events`` get their times from the sender)."""
        out: JSON = {"keys": list(self.keys)}
        if self.axes is not None:
            out["axes"] = list(self.axes)
        if self.buttons is not None:
            out["buttons"] = list(self.buttons)
        return out


def random_direction(n: int, magnitude: float, rng: random.Random) -> list[float]:
    """A deflection of ``magnitude`` in a direction uniform on the sphere of n axes."""
    values = [rng.gauss(0.0, 1.0) for _ in range(n)]
    norm = math.hypot(*values) or 1.0
    return [magnitude * v / norm for v in values]


@dataclass
class DeviceBot:
    """Turns a policy's meanings into one device's frames (module docstring)."""

    spec: JSON
    scene: JSON
    rng: random.Random
    distortion: float = 0.0
    modes: list[list[str]] = field(init=False)
    switching: ModeSwitching = field(init=False)

    def __post_init__(self) -> None:
        self.modes = [list(m["axes"]) for m in self.scene["modes"]]
        self.switching = ModeSwitching(len(self.modes), self.scene["mode_switching"])

    def frames(self, held: Sequence[str], pressed: Sequence[str], snapshot: JSON) -> list[Frame]:
        """The frames that carry out one decision of the policy in the current mode."""
        mode = int(snapshot["mode"])
        if self.spec["device"] == "gamepad-joystick":
            return self._joystick(held, pressed, mode)
        return self._switches(held, pressed, mode)

    # -- the joystick ----------------------------------------------------------------------------

    def _joystick(self, held: Sequence[str], pressed: Sequence[str], mode: int) -> list[Frame]:
        axes: list[int] = self.spec["axes"]
        invert: list[bool] = self.spec["invert"]
        buttons: dict[str, int] = self.spec["modeButtons"]
        deflection = [0.0] * len(axes)
        for i, axis in enumerate(self.modes[mode][: len(axes)]):
            if f"+{axis}" in held:
                deflection[i] = DEFLECTION
            elif f"-{axis}" in held:
                deflection[i] = -DEFLECTION
        if any(deflection) and self.distortion > 0 and self.rng.random() < self.distortion:
            deflection = random_direction(len(axes), math.hypot(*deflection), self.rng)
        raw = [0.0] * (max(axes) + 1)
        for index, value, flip in zip(axes, deflection, invert, strict=True):
            raw[index] = -value if flip else value
        width = max(buttons.values(), default=-1) + 1
        up = (False,) * width if width else None
        for action in pressed:
            if not is_mode_action(action):
                continue
            if self.switching.paradigm == "direct" and not action.startswith("mode:"):
                action = f"mode:{mode_target(mode, action, len(self.modes))}"
            if action not in buttons:
                continue
            chosen = buttons[action]
            if self.distortion > 0 and self.rng.random() < self.distortion:
                chosen = self.rng.choice(list(buttons.values()))
            down = tuple(b == chosen for b in range(width))
            return [Frame(axes=tuple(raw), buttons=down), Frame(axes=tuple(raw), buttons=up)]
        return [Frame(axes=tuple(raw), buttons=up)]

    # -- sip-and-puff, head array ----------------------------------------------------------------

    def _interface(self) -> str:
        return (
            "sip-and-puff" if self.spec["device"] == "gamepad-pressure" else self.spec["interface"]
        )

    def intended(self, held: Sequence[str], pressed: Sequence[str], mode: int) -> str:
        """phi_i = f(a) of the policy's decision: a mode action first, else the motion along the
        active (1-D) mode's axis, else none."""
        f = default_mapping(self._interface(), self.switching)
        for action in pressed:
            if action in f.task_actions:
                return f.f(action)
        axis = self.modes[mode][0]
        if f"+{axis}" in held:
            return f.f(MOVE_POS)
        if f"-{axis}" in held:
            return f.f(MOVE_NEG)
        return NONE

    def _switches(self, held: Sequence[str], pressed: Sequence[str], mode: int) -> list[Frame]:
        phi = self.intended(held, pressed, mode)
        if phi != NONE:
            phi = distorted(
                phi, INTERFACES[self._interface()].discrete_actions, self.distortion, self.rng
            )
        device = self.spec["device"]
        if device == "gamepad-pressure":
            frames = self._pressure(phi)
        elif device == "buttons":
            frames = self._buttons(phi)
        else:
            frames = self._keys(phi)
        if phi in EVENT_ACTIONS and device != "gamepad-pressure":
            # Let go before the next decision, so one press is one switch.
            frames.append(Frame() if device == "keys" else self._buttons(NONE)[0])
        return frames

    def _axis(self, pressure: float) -> tuple[float, ...]:
        raw = [0.0] * (int(self.spec["axis"]) + 1)
        raw[-1] = -pressure if self.spec["invert"] else pressure
        return tuple(raw)

    def _pressure(self, phi: str) -> list[Frame]:
        thresholds = self.spec["thresholds"]
        sign = 1.0 if phi in ("soft_puff", "hard_puff") else -1.0
        band = thresholds["puff" if sign > 0 else "sip"]
        soft = sign * (band["soft"] + band["softLimit"]) / 2
        if phi in ("soft_puff", "soft_sip"):
            return [Frame(axes=self._axis(soft))]
        if phi in ("hard_puff", "hard_sip"):
            return breath(sign * (band["hard"] + 1.0) / 2, soft, self._axis)
        return [Frame(axes=self._axis(0.0))]

    def _buttons(self, phi: str) -> list[Frame]:
        mapping: dict[str, str] = self.spec["map"]
        indices = {name: int(name[len(BUTTON_PREFIX) :]) for name in mapping}
        width = max(indices.values(), default=-1) + 1
        chosen = next((indices[name] for name, p in mapping.items() if p == phi), None)
        return [Frame(buttons=tuple(b == chosen for b in range(width)))]

    def _keys(self, phi: str) -> list[Frame]:
        key = next((k for k, p in self.spec["keys"].items() if p == phi), None)
        if key is None:
            return [Frame()]
        return [Frame(pressed=(key,))] if phi in EVENT_ACTIONS else [Frame(keys=(key,))]


def breath(peak: float, soft: float, axis: Callable[[float], tuple[float, ...]]) -> list[Frame]:
    """One hard breath to ``peak``: a quick rise through the soft band (``soft``), a hold at the
    peak, the fall through the soft band, then rest below the release level."""
    return [
        Frame(axes=axis(soft), hold_s=RISE_S),
        Frame(axes=axis(peak), hold_s=HOLD_S),
        Frame(axes=axis(soft), hold_s=FALL_S),
        Frame(axes=axis(0.0), hold_s=REST_S),
    ]
