"""The contract every world keeps: Gymnasium-like ``reset``/``step`` over a ``Command``.

A world receives a command and steps; who produced the command (a keyboard, a sip-and-puff,
an autonomy policy, a blend of both) is not its business. Time is the caller's: ``step`` is
called at a fixed ``dt`` by the live loop (or as fast as possible in a simulation study).
All randomness comes from the ``numpy.random.Generator`` seeded in ``reset``.

JSON in and out: ``scene()`` (what does not change: sizes, walls, goal), ``snapshot()`` (what
changes: poses, mode, time; small, sent to the client every tick and logged), ``restore`` (the
inverse of ``snapshot``, so a reconnect resumes from the last logged tick) and ``summary()``
(the trial result: success, time, path length, mode switches, collisions).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from stimuli.interfaces.command import STOP as STOP
from stimuli.interfaces.command import Command as Command

if TYPE_CHECKING:
    from stimuli.shared_control.task import TaskView

JSON = dict[str, Any]


@dataclass
class StepResult:
    """What happened in one tick: ``events`` are JSON objects with a ``kind`` (``"collision"``,
    ``"blocked"``, ``"mode_switch"``, ``"goal"``, ...); ``done`` ends the trial."""

    events: list[JSON] = field(default_factory=list)
    done: bool = False
    success: bool = False


class World(ABC):
    """Base of every simulated world; subclasses are built from their stimulus spec."""

    #: Names of the continuous control axes, in ``Command.velocity`` order.
    control_axes: ClassVar[tuple[str, ...]] = ()
    #: Discrete actions the world understands.
    actions: ClassVar[tuple[str, ...]] = ()

    def __init__(self) -> None:
        self.rng = np.random.default_rng()
        self.time = 0.0

    @abstractmethod
    def reset(self, seed: int | None = None) -> JSON:
        """Start the trial over (seeding ``self.rng``); return the first snapshot."""

    @abstractmethod
    def step(self, command: Command, dt: float) -> StepResult:
        """Advance by ``dt`` seconds under ``command``."""

    @abstractmethod
    def scene(self) -> JSON:
        """The parts of the world that do not change during the trial."""

    @abstractmethod
    def snapshot(self) -> JSON:
        """The parts that change (JSON, small): enough to draw the world and to ``restore`` it."""

    @abstractmethod
    def restore(self, snapshot: JSON) -> None:
        """Put the world back into the state a ``snapshot`` describes."""

    @abstractmethod
    def summary(self) -> JSON:
        """The trial's result: at least ``success``, ``time_s``, ``path_length``,
        ``mode_switches`` and ``collisions``."""

    def control_mode(self) -> int:
        """The control mode the world is in (an input device reads in it); 0 without modes."""
        return 0

    def shared_control_view(self) -> Callable[[], TaskView] | None:
        """What shared control reads of the world each tick (its ``task_view``); None for a
        world shared control cannot assist."""
        return None


def offered_actions(world: World) -> tuple[str, ...]:
    """The world's actions, with mode switches limited to the ones the trial's mode-switching
    paradigm offers (``scene()["mode_actions"]``: e.g. no ``mode_prev`` in a unidirectional
    cyclic trial, ``mode:<k>`` only in a direct one)."""
    offered = world.scene().get("mode_actions")
    if not isinstance(offered, list | tuple):
        return world.actions
    modes = [a for a in offered if a.startswith("mode")]
    return (*(a for a in world.actions if not a.startswith("mode")), *modes)
