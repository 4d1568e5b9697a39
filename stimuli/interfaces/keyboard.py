"""The keyboard as a control interface: held keys drive axes, key presses trigger actions.

The default key map is derived from the world's axis and action names (so a new world gets
sensible keys without touching this module); a trial may override any key with ``keyMap``:
``{"w": "+linear", "x": "-angular", " ": "mode_next"}`` (``+axis``/``-axis`` for held keys,
an action name for presses). Keys are ``KeyboardEvent.key`` values; letters are matched
case-insensitively so Caps Lock or Shift do not change what a key does.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from stimuli.interfaces.command import Command

# Held keys per axis name: (positive keys, negative keys).
AXIS_KEYS: dict[str, tuple[tuple[str, ...], tuple[str, ...]]] = {
    "linear": (("w", "ArrowUp"), ("s", "ArrowDown")),
    "angular": (("a", "ArrowLeft"), ("d", "ArrowRight")),
    "x": (("d", "ArrowRight"), ("a", "ArrowLeft")),
    "y": (("w", "ArrowUp"), ("s", "ArrowDown")),
    "z": (("r", "PageUp"), ("f", "PageDown")),
    "theta": (("q",), ("e",)),
    "yaw": (("q",), ("e",)),
    "roll": (("u",), ("o",)),
    "pitch": (("i",), ("k",)),
    "joint": (("q",), ("e",)),
}
# Pressed keys per action name.
ACTION_KEYS: dict[str, tuple[str, ...]] = {
    "up": ("w", "ArrowUp"),
    "down": ("s", "ArrowDown"),
    "left": ("a", "ArrowLeft"),
    "right": ("d", "ArrowRight"),
    "rotate_ccw": ("q",),
    "rotate_cw": ("e",),
    "mode_next": (" ", "m"),
    "mode_prev": ("n",),
    "joint_next": ("Tab", "]"),
    "joint_prev": ("[",),
    "gripper": ("g",),
}


def normalise_key(key: str) -> str:
    return key.lower() if len(key) == 1 else key


@dataclass(frozen=True)
class KeyMap:
    """Which held key moves which axis (index, sign) and which pressed key fires which action."""

    axes: tuple[str, ...]
    held: Mapping[str, tuple[int, float]]
    pressed: Mapping[str, str]

    @classmethod
    def for_world(
        cls, axes: Iterable[str], actions: Iterable[str], overrides: Mapping[str, str] | None = None
    ) -> KeyMap:
        """The default map for a world's axes and actions, then the trial's ``keyMap``.

        Axes take their keys first; an action only gets keys no axis uses. ``mode:<k>``
        actions get the digit key ``k`` (0 to 9).
        """
        axes = tuple(axes)
        actions = tuple(actions)
        held: dict[str, tuple[int, float]] = {}
        pressed: dict[str, str] = {}
        for index, axis in enumerate(axes):
            plus, minus = AXIS_KEYS.get(axis, ((), ()))
            for key in plus:
                held.setdefault(normalise_key(key), (index, 1.0))
            for key in minus:
                held.setdefault(normalise_key(key), (index, -1.0))
        for action in actions:
            keys = ACTION_KEYS.get(action, ())
            if action.startswith("mode:") and action[5:].isdigit() and int(action[5:]) <= 9:
                keys = (action[5:],)
            for key in keys:
                key = normalise_key(key)
                if key not in held:
                    pressed.setdefault(key, action)
        for key, meaning in (overrides or {}).items():
            key = normalise_key(key)
            held.pop(key, None)
            pressed.pop(key, None)
            if meaning[:1] in "+-" and meaning[1:] in axes:
                held[key] = (axes.index(meaning[1:]), 1.0 if meaning[0] == "+" else -1.0)
            elif meaning in actions:
                pressed[key] = meaning
            else:
                raise ValueError(
                    f"keyMap[{key!r}]: {meaning!r} is neither +/-axis of {list(axes)} "
                    f"nor an action of {list(actions)}"
                )
        return cls(axes, held, pressed)

    def command(self, held_keys: Iterable[str], pressed_keys: Iterable[str]) -> Command:
        """The command of one tick: held keys summed per axis (clipped to [-1, 1]); presses
        in order, each action at most once per tick."""
        velocity = [0.0] * len(self.axes)
        for key in {normalise_key(k) for k in held_keys}:
            binding = self.held.get(key)
            if binding is not None:
                velocity[binding[0]] += binding[1]
        actions: list[str] = []
        for key in pressed_keys:
            action = self.pressed.get(normalise_key(key))
            if action is not None and action not in actions:
                actions.append(action)
        return Command(tuple(max(-1.0, min(1.0, v)) for v in velocity), tuple(actions))

    def describe(self) -> dict[str, str]:
        """Key -> meaning, for the participant's on-screen help."""
        out = {
            key: f"{'+' if sign > 0 else '-'}{self.axes[i]}" for key, (i, sign) in self.held.items()
        }
        out.update(self.pressed)
        return out
