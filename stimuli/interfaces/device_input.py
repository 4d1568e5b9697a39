"""One tick of an assistive device's raw samples -> the world's command, or the measured
interface-level action phi_m (dissertation Sec. 3.1.1-3.1.2, Sec. 4.2.1, Table 4.1, Fig. 5.5,
Table 7.2).

A live trial's ``input`` (``stimuli.specs.input_device``) builds one of two readers:

- ``JoystickInput``: a 2- or 3-axis proportional joystick (Table 4.1: "push joystick at an
  angle theta_joy, press button"). The stick's two deflection axes go through a *radial* dead
  zone: a deflection of magnitude at most the dead zone reads as the centre; beyond it the
  magnitude is rescaled to rise continuously from 0 at the dead zone's rim to 1 at full
  deflection, the direction kept (a per-axis dead zone would snap diagonal pushes onto the
  axes). A twist axis is a rotation of its own and gets the same dead zone alone. Axis i then
  drives the active mode's i-th dimension (``ProportionalMapping``, mode order), so one stick
  moves {v_x, v_y} in mode 1 of Fig. 5.5 and {omega_z, omega_y} in its mode 3. Buttons are
  edge-triggered into mode actions: a press switches once, however long it is held.
- ``SwitchInput``: a 1-D discrete interface (sip-and-puff, head array) whose actions come from
  an analog pressure on a gamepad axis (``Breath``), from gamepad buttons or from keys. It
  measures one phi_m per tick, which f (``devices.default_mapping``) and ``CommandMapper`` turn
  into a command, or which chapter 4's layer takes instead (``InterfaceAssist.attach``).

Levels and events: the actions that trigger motion (soft puff/sip, the left/right switches)
act while they last; the switch-like ones (hard puff/sip, the back switch: those the keyboard
emulation binds to key presses, ``emulation.PRESSED_KEYS``) are events, counted once per
press or breath. An event measured while another waits is queued (up to
``MAX_PENDING_EVENTS``), so quick presses are not lost; a tick that measures an event carries no
motion ("users are unable to execute both control actions and mode-switch actions
simultaneously", Sec. 3.1.1).

Stale input (no message for the live loop's 250 ms): the last message's axes, buttons and
pressure are not read, so the robot stops, and the button and breath states are frozen, so a
button still held when input resumes does not fire again.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from stimuli.interfaces.command import Command
from stimuli.interfaces.devices import HARD_PUFF, HARD_SIP, button
from stimuli.interfaces.emulation import LABELS, PRESSED_KEYS
from stimuli.interfaces.keyboard import normalise_key
from stimuli.interfaces.mapping import NONE, CommandMapper
from stimuli.interfaces.sip_and_puff import SipPuffClassifier, SipPuffThresholds

JSON = dict[str, Any]
#: The interface-level actions that are events (once per press or breath), not levels.
EVENT_ACTIONS: frozenset[str] = frozenset(
    phi for table in PRESSED_KEYS.values() for phi in table.values()
)
#: Events waiting for a tick of their own; more are dropped (a participant hammering a switch).
MAX_PENDING_EVENTS = 4
DIGITS = 4


@dataclass(frozen=True)
class Sample:
    """One tick's input as the live loop holds it: held keys, keys pressed since the last
    tick, and the latest message's gamepad axes, buttons and pressure."""

    held: Sequence[str] = ()
    pressed: Sequence[str] = ()
    axes: Sequence[float] | None = None
    buttons: Sequence[bool] | None = None
    pressure: float | None = None
    stale: bool = False


@dataclass(frozen=True)
class Reading:
    """What one tick's samples mean: the world's command, the measured interface-level action
    (``"none"`` for none; the joystick's pressed button) and what to log with the step."""

    command: Command
    measured: str
    log: JSON


class DeviceReader(Protocol):
    """A trial's input device, read once per tick."""

    def read(self, sample: Sample, mode: int) -> Reading: ...

    def keys(self) -> dict[str, str]: ...


def unit(value: float) -> float:
    """A raw axis value clipped to [-1, 1]; a non-finite one reads as the centre."""
    return max(-1.0, min(1.0, float(value))) if math.isfinite(value) else 0.0


def radial_dead_zone(deflection: Sequence[float], dead_zone: float) -> tuple[float, ...]:
    """``deflection`` with a radial dead zone (module docstring): zero within ``dead_zone`` of
    the centre, beyond it rescaled to magnitude (|a| - dead zone) / (1 - dead zone), at most 1."""
    magnitude = math.hypot(*deflection)
    if magnitude <= dead_zone:
        return tuple(0.0 for _ in deflection)
    scale = min(1.0, (magnitude - dead_zone) / (1.0 - dead_zone)) / magnitude
    return tuple(v * scale for v in deflection)


class Edges:
    """Rising edges of gamepad buttons between ticks."""

    def __init__(self, indices: Sequence[int]) -> None:
        self.level = dict.fromkeys(indices, False)

    def update(self, buttons: Sequence[bool] | None) -> tuple[list[int], list[int]]:
        """(the buttons pressed since the last tick, the buttons down now)."""
        pressed, down = [], []
        for index in self.level:
            now = buttons is not None and index < len(buttons) and bool(buttons[index])
            if now and not self.level[index]:
                pressed.append(index)
            if now:
                down.append(index)
            self.level[index] = now
        return pressed, down


class JoystickInput:
    """A proportional joystick and its mode buttons (module docstring).

    ``axes`` are the gamepad axis indices of the joystick's axes, in the order they drive a
    mode's dimensions, ``invert`` which of them to negate; ``buttons`` maps a gamepad button to
    the mode action it triggers; ``keys`` are keyboard stand-ins: ``"+i"``/``"-i"`` deflect
    joystick axis i fully (after inversion, without the dead zone), a mode action is pressed.
    """

    def __init__(
        self,
        mapper: CommandMapper,
        axes: Sequence[int],
        invert: Sequence[bool],
        dead_zone: float,
        buttons: Mapping[int, str],
        keys: Mapping[str, str],
    ) -> None:
        if mapper.proportional is None or mapper.proportional.n_axes != len(axes):
            raise ValueError(f"the mapper needs a proportional mapping of {len(axes)} axes")
        if len(invert) != len(axes):
            raise ValueError(f"{len(invert)} inversions for {len(axes)} axes")
        self.mapper = mapper
        self.axes = tuple(axes)
        self.signs = tuple(-1.0 if flip else 1.0 for flip in invert)
        self.dead_zone = dead_zone
        self.buttons = dict(buttons)
        self.edges = Edges(list(self.buttons))
        self.key_meanings = {normalise_key(k): meaning for k, meaning in keys.items()}
        self.measured = NONE

    def deflection(self, raw: Sequence[float] | None) -> tuple[float, ...]:
        """The joystick's deflection from a message's axes: inverted, then the dead zones."""
        if raw is None:
            return tuple(0.0 for _ in self.axes)
        values = [
            sign * (unit(raw[i]) if i < len(raw) else 0.0)
            for i, sign in zip(self.axes, self.signs, strict=True)
        ]
        stick = radial_dead_zone(values[:2], self.dead_zone)
        twist = radial_dead_zone(values[2:], self.dead_zone)
        return (*stick, *twist)

    def read(self, sample: Sample, mode: int) -> Reading:
        """This tick's command: the deflection in ``mode`` plus the pressed buttons' actions."""
        deflection = list(self.deflection(None if sample.stale else sample.axes))
        actions: list[str] = []
        pressed_buttons: list[int] = []
        if not sample.stale:
            pressed_buttons, _ = self.edges.update(sample.buttons)
            actions += [self.buttons[b] for b in pressed_buttons]
        for key in {normalise_key(k) for k in sample.held}:
            meaning = self.key_meanings.get(key, "")
            if meaning[:1] in ("+", "-") and meaning[1:].isdigit():
                i = int(meaning[1:])
                deflection[i] = unit(deflection[i] + (1.0 if meaning[0] == "+" else -1.0))
        for key in sample.pressed:
            meaning = self.key_meanings.get(normalise_key(key), "")
            if meaning and meaning[0] not in "+-":
                actions.append(meaning)
        velocity = self.mapper.command(NONE, mode, deflection).velocity
        self.measured = button(pressed_buttons[0]) if pressed_buttons else NONE
        return Reading(
            Command(velocity, tuple(dict.fromkeys(actions))),
            self.measured,
            {"measured": self.measured, "deflection": [round(v, DIGITS) for v in deflection]},
        )

    def keys(self) -> dict[str, str]:
        """Key -> what it does, for the on-screen help."""
        return {
            key: f"{meaning[0]}axis {meaning[1:]}" if meaning[0] in "+-" else meaning
            for key, meaning in self.key_meanings.items()
        }


class Breath:
    """A sip-and-puff's pressure on a gamepad axis, classified into soft/hard sip/puff
    (``sip_and_puff.classify``: bands and hysteresis), with one hard action per breath.

    A hard action is measured on its first hard sample; then nothing is measured, not even the
    soft band the breath passes through on its way down, until |p| falls below ``release`` (the
    breath has ended). The rise of a hard breath passes the soft band too and reads soft for
    the samples it spends there: the classifier cannot know yet that it will become hard.
    ``invert`` negates the axis (a sensor that reads a puff as negative).
    """

    def __init__(
        self, axis: int, invert: bool, thresholds: SipPuffThresholds, release: float
    ) -> None:
        if not 0.0 < release <= min(thresholds.puff.soft, thresholds.sip.soft):
            raise ValueError(f"release {release} must be in (0, the soft thresholds]")
        self.axis = axis
        self.sign = -1.0 if invert else 1.0
        self.classifier = SipPuffClassifier(thresholds)
        self.release = release
        self.armed = True

    def pressure(self, sample: Sample) -> float | None:
        """The signed pressure of a sample: its ``axes[axis]``, else its ``pressure``."""
        if sample.axes is not None and self.axis < len(sample.axes):
            return self.sign * unit(sample.axes[self.axis])
        if sample.pressure is not None and math.isfinite(sample.pressure):
            return float(sample.pressure)
        return None

    def update(self, pressure: float) -> tuple[str, str]:
        """(the sample's band, the action it measures) for the next sample."""
        classified = self.classifier.update(pressure)
        if abs(pressure) < self.release:
            self.armed = True
        if classified in (HARD_PUFF, HARD_SIP):
            fired, self.armed = self.armed, False
            return classified, classified if fired else NONE
        return classified, classified if self.armed else NONE


class SwitchInput:
    """A 1-D discrete interface read from pressure, buttons and keys (module docstring).

    ``buttons`` and ``keys`` map a gamepad button or a key to an interface-level action of the
    device; ``breath`` reads a pressure axis (or None). ``mapper`` holds f and the modes.
    """

    def __init__(
        self,
        mapper: CommandMapper,
        buttons: Mapping[int, str],
        keys: Mapping[str, str],
        breath: Breath | None = None,
    ) -> None:
        self.mapper = mapper
        self.buttons = dict(buttons)
        self.edges = Edges(list(self.buttons))
        self.key_actions = {normalise_key(k): phi for k, phi in keys.items()}
        self.breath = breath
        self.pending: deque[str] = deque()
        self.measured = NONE
        # f's image: Phi may hold actions f never uses (hard sip under unidirectional switching).
        self.used = frozenset(phi for _, phi in mapper.mapping.pairs)

    def _event(self, phi: str) -> None:
        if len(self.pending) < MAX_PENDING_EVENTS:
            self.pending.append(phi)

    def read(self, sample: Sample, mode: int) -> Reading:
        """phi_m of this tick (an event first, else the first level: pressure, buttons, keys)
        and its command in ``mode``."""
        levels: list[str] = []
        log: JSON = {}
        pressure = None if sample.stale or self.breath is None else self.breath.pressure(sample)
        if self.breath is not None and pressure is not None:
            classified, phi = self.breath.update(pressure)
            log["classified"] = classified
            if phi in EVENT_ACTIONS:
                self._event(phi)
            elif phi != NONE:
                levels.append(phi)
        if not sample.stale:
            pressed, down = self.edges.update(sample.buttons)
            for b in pressed:
                if self.buttons[b] in EVENT_ACTIONS:
                    self._event(self.buttons[b])
            levels += [self.buttons[b] for b in down if self.buttons[b] not in EVENT_ACTIONS]
        for key in sample.pressed:
            phi = self.key_actions.get(normalise_key(key), NONE)
            if phi in EVENT_ACTIONS:
                self._event(phi)
        for key in sample.held:
            phi = self.key_actions.get(normalise_key(key), NONE)
            if phi != NONE and phi not in EVENT_ACTIONS:
                levels.append(phi)
        if self.pending:
            self.measured = self.pending.popleft()
        else:
            self.measured = levels[0] if levels else NONE
        log["measured"] = self.measured
        return Reading(self.mapper.command(self.measured, mode), self.measured, log)

    def keys(self) -> dict[str, str]:
        """Key -> the action it stands in for, for the on-screen help (only those f uses)."""
        return {key: LABELS[phi] for key, phi in self.key_actions.items() if phi in self.used}
