"""The live loop's clocks: when the next tick runs and what time it is now.

The world, the shared-control pipeline and the logged steps depend only on the ticks and the
input each tick read, never on the clock, so the same inputs give the same steps under both:

- ``Metronome`` serves participants: one asyncio task per tick rate wakes on the rate's
  deadlines and ticks every trial of the process registered at that rate, one after the
  other, so a hundred trials cost one wake-up per tick, not a hundred. A slow client never
  stalls it (frames it cannot take are skipped), and a stalled process skips ticks instead of
  spiralling.
- ``LockstepClock`` serves bots and tests (``remotehri serve --clock lockstep``): a tick runs as
  soon as the client granted it (a ``step`` message), without sleeping, and time is
  ``ticks x period``. Piloting a study then costs its CPU, not its duration.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Protocol

from server.core.settings import ClockKind

#: A stalled process skips the ticks it missed once it is this many periods behind.
MAX_BEHIND_PERIODS = 5

logger = logging.getLogger(__name__)


class Ticking(Protocol):
    """A trial the metronome ticks."""

    def beat(self, deadline: float, started: float) -> float:
        """Run the tick due at ``deadline`` (monotonic seconds), which starts at ``started``;
        return the time it ended. Contains the trial's own failures."""
        ...

    def fault(self, error: Exception) -> None:
        """``beat`` raised ``error`` all the same: end the trial (it no longer ticks)."""
        ...


class _Beat:
    """The trials of one rate and the task that ticks them."""

    def __init__(self, period: float) -> None:
        self.period = period
        self.trials: dict[Ticking, None] = {}
        self.task: asyncio.Task[None] | None = None
        self.first = 0  # which trial ticks first: it moves on every tick, so all share the wait

    async def run(self, beats: dict[float, _Beat], hz: float) -> None:
        deadline = time.monotonic()
        while self.trials:
            deadline += self.period
            # Also when late: sleeping zero lets the connections read input between ticks.
            await asyncio.sleep(max(0.0, deadline - time.monotonic()))
            now = time.monotonic()
            if now - deadline > MAX_BEHIND_PERIODS * self.period:
                deadline = now
            trials = tuple(self.trials)
            if not trials:
                break
            self.first = (self.first + 1) % len(trials)
            for trial in trials[self.first :] + trials[: self.first]:
                if trial not in self.trials:
                    continue  # ended during this round
                try:
                    now = trial.beat(deadline, now)
                except Exception as error:  # a bug outside the trial's own code: it alone ends
                    logger.exception("a live trial's tick failed")
                    self.trials.pop(trial, None)
                    trial.fault(error)
                    now = time.monotonic()
        if beats.get(hz) is self:
            del beats[hz]


class Metronome:
    """One clock per tick rate for every wall-clock trial of the process (module docstring)."""

    kind: ClockKind = "wall"

    def __init__(self) -> None:
        self._beats: dict[float, _Beat] = {}

    @staticmethod
    def now() -> float:
        return time.monotonic()

    def add(self, hz: float, trial: Ticking) -> None:
        """Tick ``trial`` at ``hz`` from the rate's next deadline on."""
        beat = self._beats.get(hz)
        if beat is None:
            beat = self._beats[hz] = _Beat(1.0 / hz)
        beat.trials[trial] = None
        if beat.task is None:
            beat.task = asyncio.ensure_future(beat.run(self._beats, hz))

    def remove(self, hz: float, trial: Ticking) -> None:
        """Stop ticking ``trial`` (a rate without trials lets its task end)."""
        beat = self._beats.get(hz)
        if beat is not None:
            beat.trials.pop(trial, None)

    def rates(self) -> dict[float, int]:
        """Trials per tick rate now (for diagnostics and tests)."""
        return {hz: len(beat.trials) for hz, beat in self._beats.items()}


class LockstepClock:
    """Ticks the client grants (``grant``); virtual time ``ticks x period``."""

    kind: ClockKind = "lockstep"

    def __init__(self, period: float) -> None:
        self.period = period
        self.ticks = 0
        self._granted = 0
        self._granted_event = asyncio.Event()

    def now(self) -> float:
        return self.ticks * self.period

    def grant(self, ticks: int) -> None:
        """Let ``ticks`` more ticks run."""
        self._granted += ticks
        self._granted_event.set()

    async def next_tick(self) -> None:
        while self._granted == 0:
            self._granted_event.clear()
            await self._granted_event.wait()
        self._granted -= 1
        self.ticks += 1
        # A bot may grant hundreds of ticks at once: yield between them, so the other
        # connections of the process keep their turns.
        await asyncio.sleep(0)

    def frame_due(self) -> bool:
        """Only the last tick a ``step`` granted: the client waits for that one."""
        return self._granted == 0
