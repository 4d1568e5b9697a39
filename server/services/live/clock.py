"""The live loop's clocks: when the next tick runs and what time it is now.

The loop takes its clock as a dependency; the world, the shared-control pipeline and the
logged steps depend only on the ticks and the input each tick read, never on the clock, so the
same inputs give the same steps under both:

- ``WallClock`` serves participants: ticks on deadlines at the trial's rate, so a slow client
  never stalls the robot and a stalled process skips ticks instead of spiralling.
- ``LockstepClock`` serves bots and tests (``remotehri serve --clock lockstep``): a tick runs as
  soon as the client granted it (a ``step`` message), without sleeping, and time is
  ``ticks x period``. Piloting a study then costs its CPU, not its duration.
"""

from __future__ import annotations

import asyncio
import time
from typing import Protocol

from server.core.settings import ClockKind

#: A stalled process skips the ticks it missed once it is this many periods behind.
MAX_BEHIND_PERIODS = 5


class TickClock(Protocol):
    """When a live trial's ticks run (module docstring)."""

    kind: ClockKind

    def now(self) -> float:
        """The clock's time in seconds (monotonic; only differences mean something)."""
        ...

    async def next_tick(self) -> float:
        """Wait until the next tick is due; return how late it starts (seconds)."""
        ...

    def frame_due(self) -> bool:
        """Whether the client gets the frame of the tick just run (the sender still skips
        frames a slow client cannot take)."""
        ...


class WallClock:
    """Deadline-scheduled ticks on ``time.monotonic``."""

    kind: ClockKind = "wall"

    def __init__(self, period: float) -> None:
        self.period = period
        self._deadline = time.monotonic()

    def now(self) -> float:
        return time.monotonic()

    async def next_tick(self) -> float:
        self._deadline += self.period
        delay = self._deadline - time.monotonic()
        if delay > 0:
            await asyncio.sleep(delay)
        started = time.monotonic()
        lateness = started - self._deadline
        if lateness > MAX_BEHIND_PERIODS * self.period:
            self._deadline = started
        return max(0.0, lateness)

    def frame_due(self) -> bool:
        return True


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

    async def next_tick(self) -> float:
        while self._granted == 0:
            self._granted_event.clear()
            await self._granted_event.wait()
        self._granted -= 1
        self.ticks += 1
        # A bot may grant hundreds of ticks at once: yield between them, so the other
        # connections of the process (and this one's sender) keep their turns.
        await asyncio.sleep(0)
        return 0.0

    def frame_due(self) -> bool:
        """Only the last tick a ``step`` granted: the client waits for that one."""
        return self._granted == 0


def make_clock(kind: ClockKind, period: float) -> WallClock | LockstepClock:
    return WallClock(period) if kind == "wall" else LockstepClock(period)
