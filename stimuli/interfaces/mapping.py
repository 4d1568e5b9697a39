"""The true control mapping f between task-level and interface-level actions, and the map from a
measured interface-level action to a world ``Command`` (dissertation Sec. 3.1.2, Sec. 4.2.1).

Task-level actions A = A_q x A_m (Sec. 3.1.2) are named

- ``"move_pos"`` / ``"move_neg"``: movePos / moveNeg, motion in the positive / negative
  direction of the active mode's (single) dimension;
- ``"mode_next"`` / ``"mode_prev"``: modeNext / modePrev (cyclic paradigms);
- ``"mode:<k>"``: ms_m, a direct switch to mode k;

so the mode-switch names are the worlds' action names and pass through unchanged. For
joysticks, continuous motion (a normalised velocity along the active mode's dimensions) is a
task-level action too; ``ProportionalMapping`` is its f. ``NONE`` (``"none"``) is "no
interface-level action": nothing measured, or a command blocked by filtered assistance
(phi_modified = 0, Sec. 4.2.4.1).

f is "predefined and deterministic" (Sec. 3.1.1): ``ControlMapping`` is an injective table
A -> Phi; its inverse maps an interface-level action back to the task-level action it
triggers (``None`` for one that triggers nothing). ``CommandMapper`` turns a measured phi_m in
the active mode into the low-level command u of the world (Fig. 4.1's phi_m -> u).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from stimuli.interfaces.command import Command
from stimuli.interfaces.modes import ModeSet, ModeSwitching, is_mode_action

MOVE_POS = "move_pos"
MOVE_NEG = "move_neg"
NONE = "none"
#: The task-level control actions A_q of a 1-D interface (Sec. 3.1.2).
CONTROL_ACTIONS: tuple[str, str] = (MOVE_POS, MOVE_NEG)


def task_actions(switching: ModeSwitching) -> tuple[str, ...]:
    """A for a 1-D discrete interface under ``switching``: movePos, moveNeg and the
    paradigm's mode-switch actions (Sec. 3.1.2)."""
    return (*CONTROL_ACTIONS, *switching.actions)


@dataclass(frozen=True)
class ControlMapping:
    """The true control mapping f: A -> Phi as ``(a, phi)`` pairs, in A's order.

    ``interface_actions`` is Phi (default: the image of f, in pair order); it may hold actions
    f never produces (they trigger nothing). f must be injective, or its inverse would be
    ambiguous; ``NONE`` is neither a task-level nor an interface-level action. f may be empty
    (a single-mode proportional interface has no discrete action).
    """

    pairs: tuple[tuple[str, str], ...]
    interface_actions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        tasks = [a for a, _ in self.pairs]
        phis = [phi for _, phi in self.pairs]
        if len(set(tasks)) != len(tasks):
            raise ValueError(f"a task-level action is mapped twice: {tasks}")
        if len(set(phis)) != len(phis):
            raise ValueError(f"f is not injective: {dict(self.pairs)}")
        if not self.interface_actions:
            object.__setattr__(self, "interface_actions", tuple(phis))
        if len(set(self.interface_actions)) != len(self.interface_actions):
            raise ValueError(f"Phi has duplicates: {list(self.interface_actions)}")
        outside = [phi for phi in phis if phi not in self.interface_actions]
        if outside:
            raise ValueError(f"f maps onto {outside}, which are not in Phi")
        if NONE in tasks or NONE in self.interface_actions:
            raise ValueError(f"{NONE!r} is reserved for 'no action'")

    @classmethod
    def from_dict(
        cls, table: Mapping[str, str], interface_actions: Iterable[str] = ()
    ) -> ControlMapping:
        """From ``{task action: interface action}`` (insertion order is A's order)."""
        return cls(tuple(table.items()), tuple(interface_actions))

    @property
    def task_actions(self) -> tuple[str, ...]:
        """A, in pair order."""
        return tuple(a for a, _ in self.pairs)

    def f(self, task_action: str) -> str:
        """phi = f(a); ``KeyError`` for an action outside A."""
        for a, phi in self.pairs:
            if a == task_action:
                return phi
        raise KeyError(f"{task_action!r} is not a task-level action of f ({self.task_actions})")

    def inverse(self, interface_action: str | None) -> str | None:
        """f^-1(phi): the task-level action phi triggers, or None (``NONE``, ``None`` or an
        action of Phi outside f's image). ``KeyError`` for an action outside Phi."""
        if interface_action is None or interface_action == NONE:
            return None
        for a, phi in self.pairs:
            if phi == interface_action:
                return a
        if interface_action in self.interface_actions:
            return None
        raise KeyError(
            f"{interface_action!r} is not an interface-level action of {self.interface_actions}"
        )

    def to_json(self) -> dict[str, Any]:
        return {"f": dict(self.pairs), "interface_actions": list(self.interface_actions)}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ControlMapping:
        return cls.from_dict(data["f"], data.get("interface_actions", ()))


@dataclass(frozen=True)
class ProportionalMapping:
    """f for continuous motion through a proportional interface (joystick, Table 4.1's "push
    joystick at an angle"): interface axis i drives the active mode's i-th dimension.

    ``deadzone`` is the fraction of full deflection read as zero (default 0.05, a common
    joystick centre tolerance; this platform's choice); beyond it the deflection is rescaled
    so that the command rises continuously from 0 to ``gain`` at full deflection. Velocities
    and deflections are normalised to [-1, 1].
    """

    n_axes: int
    deadzone: float = 0.05
    gain: float = 1.0

    def __post_init__(self) -> None:
        if self.n_axes < 1:
            raise ValueError(f"n_axes must be at least 1, not {self.n_axes}")
        if not 0.0 <= self.deadzone < 1.0:
            raise ValueError(f"deadzone must be in [0, 1), not {self.deadzone}")
        if not (math.isfinite(self.gain) and self.gain > 0):
            raise ValueError(f"gain must be positive, not {self.gain}")

    def to_interface(self, velocity: Sequence[float]) -> tuple[float, ...]:
        """f: the deflection that commands ``velocity`` (clipped to what full deflection gives)."""
        return tuple(self._deflect(v) for v in self._fit(velocity))

    def to_task(self, deflection: Sequence[float]) -> tuple[float, ...]:
        """f^-1: the velocity a deflection commands, after the dead zone; in [-gain, gain]."""
        return tuple(self._read(x) for x in self._fit(deflection))

    def _fit(self, values: Sequence[float]) -> tuple[float, ...]:
        if len(values) > self.n_axes:
            raise ValueError(f"{len(values)} values for an interface of {self.n_axes} axes")
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{tuple(values)!r} is not finite")
        return (*(float(v) for v in values), *(0.0,) * (self.n_axes - len(values)))

    def _deflect(self, v: float) -> float:
        magnitude = min(abs(v) / self.gain, 1.0)
        if magnitude == 0.0:
            return 0.0
        return math.copysign(self.deadzone + magnitude * (1.0 - self.deadzone), v)

    def _read(self, x: float) -> float:
        magnitude = min(abs(x), 1.0)
        if magnitude <= self.deadzone:
            return 0.0
        return math.copysign((magnitude - self.deadzone) / (1.0 - self.deadzone) * self.gain, x)

    def to_json(self) -> dict[str, Any]:
        return {"n_axes": self.n_axes, "deadzone": self.deadzone, "gain": self.gain}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> ProportionalMapping:
        return cls(int(data["n_axes"]), float(data["deadzone"]), float(data["gain"]))


@dataclass(frozen=True)
class CommandMapper:
    """phi_m (and the active mode) -> the world's ``Command`` (Fig. 4.1, phi_m -> u).

    movePos/moveNeg give ``+speed``/``-speed`` on the active mode's dimension (normalised, so
    1.0 is the trial's speed limit); they need 1-D modes (|m| <= d = 1), checked when f has
    them. Mode-switch actions become the same-named ``Command.actions``; f may only use the
    ones ``switching`` offers. A proportional interface's deflection drives the active mode's
    dimensions in mode order. ``velocity`` always has one entry per dimension of K.
    """

    modes: ModeSet
    switching: ModeSwitching
    mapping: ControlMapping
    proportional: ProportionalMapping | None = None
    speed: float = 1.0

    def __post_init__(self) -> None:
        if self.switching.n_modes != self.modes.n_modes:
            raise ValueError(
                f"{self.switching.n_modes} modes switched but {self.modes.n_modes} modes defined"
            )
        if not (math.isfinite(self.speed) and 0.0 < self.speed <= 1.0):
            raise ValueError(f"speed must be in (0, 1], not {self.speed}")
        for a in self.mapping.task_actions:
            if a in CONTROL_ACTIONS:
                wide = [m.axes for m in self.modes.modes if len(m.axes) != 1]
                if wide:
                    raise ValueError(f"{a} needs 1-D modes; these are not: {wide}")
            elif is_mode_action(a):
                if a not in self.switching.actions:
                    raise ValueError(
                        f"f uses {a!r}, which {self.switching.paradigm} switching does not offer"
                    )
            else:
                raise ValueError(f"{a!r} is not a task-level action the mapper knows")

    def task_command(
        self, task_action: str | None, mode: int, velocity: Sequence[float] = ()
    ) -> Command:
        """The command of task-level action ``task_action`` (None: none) in ``mode``, plus
        continuous ``velocity`` along the mode's dimensions (normalised, mode order)."""
        out = [0.0] * len(self.modes.dimensions)
        indices = self.modes.axis_indices(mode - self.switching.first)
        if len(velocity) > len(indices):
            raise ValueError(f"{len(velocity)} velocities for a mode of {len(indices)} dimensions")
        for index, v in zip(indices, velocity, strict=False):
            out[index] = max(-1.0, min(1.0, float(v)))
        actions: tuple[str, ...] = ()
        if task_action in CONTROL_ACTIONS:
            out[indices[0]] = self.speed if task_action == MOVE_POS else -self.speed
        elif task_action is not None:
            if task_action not in self.switching.actions:
                raise ValueError(f"{task_action!r} is not an action of {self.switching.actions}")
            actions = (task_action,)
        return Command(tuple(out), actions)

    def command(
        self, interface_action: str | None, mode: int, deflection: Sequence[float] = ()
    ) -> Command:
        """The command of a measured interface-level action (``NONE``/None: no discrete
        action) and, for a proportional interface, its axes' ``deflection``."""
        velocity: tuple[float, ...] = ()
        if deflection:
            if self.proportional is None:
                raise ValueError("a deflection for an interface without proportional axes")
            width = len(self.modes.modes[mode - self.switching.first].axes)
            velocity = self.proportional.to_task(deflection)[:width]
        return self.task_command(self.mapping.inverse(interface_action), mode, velocity)
