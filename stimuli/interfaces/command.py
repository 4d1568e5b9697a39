"""``Command``: what a world is asked to do during one tick, in the world's control space.

Below the worlds and the specs: an input device's reader (``stimuli.interfaces``) produces
commands and a world (``stimuli.worlds.base``, which re-exports it) steps on them, so the
interfaces need no world to name them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

JSON = dict[str, Any]


@dataclass(frozen=True)
class Command:
    """What a world is asked to do during one tick.

    ``velocity`` is in the world's own control space (``World.control_axes``), each component
    normalised to [-1, 1] of the trial's speed limit for that axis; ``actions`` are discrete
    requests of this tick from ``World.actions`` (e.g. ``"up"`` for a grid move,
    ``"mode_next"`` for a mode switch). An empty command means "do nothing": the robot stops.

    ``all_axes`` marks a command that shared control already arbitrated: the human's part was
    restricted to the active control mode before blending, and the autonomy's part may move any
    axis (Sec. 5.5: the autonomy "operated in the full 6D Cartesian space"), so a world that
    restricts motion to the active mode applies every axis of such a command.
    """

    velocity: tuple[float, ...] = ()
    actions: tuple[str, ...] = ()
    all_axes: bool = False

    def to_json(self) -> JSON:
        out: JSON = {"velocity": list(self.velocity), "actions": list(self.actions)}
        if self.all_axes:
            out["all_axes"] = True
        return out


STOP = Command()
