"""The live loop's clocks: when the next tick runs and what time it is now.

The world, the shared-control pipeline and the logged steps depend only on the ticks and the
input each tick read, never on the clock, so the same inputs give the same steps under both:

- ``Metronome`` serves participants: one asyncio task per tick rate wakes on the rate's
  deadlines and ticks every trial of the process registered at that rate, one after the
  other, so a hundred trials cost a few wake-ups per tick, not a hundred (beyond 25 trials
  they are spread over four phases of the period, so none waits for a hundred others). A
  slow client never stalls it (frames it cannot take are skipped), and a stalled process
  skips ticks instead of spiralling.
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
#: Trials of one rate that tick together, one after the other, before a rate spreads its
#: trials over ``PHASES`` offsets into its period.
TRIALS_PER_PHASE = 25
PHASES = 4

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


class _Phase:
    """The trials of a rate that tick at one offset into its period."""

    def __init__(self, offset: float) -> None:
        self.offset = offset
        self.trials: dict[Ticking, None] = {}
        self.first = 0  # which trial ticks first: it moves on every tick, so all share the wait

    def tick(self, deadline: float, now: float) -> None:
        """Tick every trial of the phase, one after the other, from ``now`` on."""
        trials = tuple(self.trials)
        if not trials:
            return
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


class _Beat:
    """The trials of one rate and the task that ticks them.

    Up to ``TRIALS_PER_PHASE`` trials tick together on the rate's deadline; more are spread
    over ``PHASES`` offsets into the period, so a hundred trials never tick in one burst and
    the last of a burst does not wait for all the others (one wake-up per phase in use).
    """

    def __init__(self, period: float) -> None:
        self.period = period
        self.phases = [_Phase(i * period / PHASES) for i in range(PHASES)]
        self.task: asyncio.Task[None] | None = None

    def __len__(self) -> int:
        return sum(len(phase.trials) for phase in self.phases)

    def add(self, trial: Ticking) -> None:
        """Into the first phase with room, or the least full one."""
        roomy = [p for p in self.phases if len(p.trials) < TRIALS_PER_PHASE]
        phase = roomy[0] if roomy else min(self.phases, key=lambda p: len(p.trials))
        phase.trials[trial] = None

    def remove(self, trial: Ticking) -> None:
        for phase in self.phases:
            phase.trials.pop(trial, None)

    async def run(self, beats: dict[float, _Beat], hz: float) -> None:
        deadline = time.monotonic()
        while len(self):
            deadline += self.period
            for phase in self.phases:
                if not phase.trials:
                    continue
                due = deadline + phase.offset
                # Also when late: sleeping zero lets the connections read input between ticks.
                await asyncio.sleep(max(0.0, due - time.monotonic()))
                now = time.monotonic()
                if now - due > MAX_BEHIND_PERIODS * self.period:
                    deadline, due = now - phase.offset, now
                phase.tick(due, now)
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
        beat.add(trial)
        if beat.task is None:
            beat.task = asyncio.ensure_future(beat.run(self._beats, hz))

    def remove(self, hz: float, trial: Ticking) -> None:
        """Stop ticking ``trial`` (a rate without trials lets its task end)."""
        beat = self._beats.get(hz)
        if beat is not None:
            beat.remove(trial)

    def rates(self) -> dict[float, int]:
        """Trials per tick rate now (for diagnostics and tests)."""
        return {hz: len(beat) for hz, beat in self._beats.items()}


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
