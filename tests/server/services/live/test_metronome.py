"""The metronome: one asyncio task per tick rate ticks every trial of that rate on its
deadlines (a few phases of the period when there are many), a trial whose tick raises stops
alone, and a rate left without trials lets its task end."""

from __future__ import annotations

import asyncio
import itertools
from collections import Counter

from server.services.live.clock import PHASES, TRIALS_PER_PHASE, Metronome


class Counting:
    """A trial that records the deadlines it was ticked on; ``ready`` once it has ``wanted``."""

    def __init__(self, wanted: int, raises: bool = False) -> None:
        self.deadlines: list[float] = []
        self.wanted = wanted
        self.raises = raises
        self.faults: list[Exception] = []
        self.ready = asyncio.Event()

    def beat(self, deadline: float, started: float) -> float:
        self.deadlines.append(deadline)
        if len(self.deadlines) >= self.wanted:
            self.ready.set()
        if self.raises:
            raise RuntimeError("a bug outside the trial's own code")
        return started

    def fault(self, error: Exception) -> None:
        self.faults.append(error)
        self.ready.set()


async def _all_ready(trials: list[Counting]) -> None:
    await asyncio.wait_for(asyncio.gather(*(t.ready.wait() for t in trials)), 20)


def test_one_task_per_rate_ticks_every_trial_of_that_rate_on_its_deadlines() -> None:
    async def run() -> None:
        metronome = Metronome()
        tasks_before = len(asyncio.all_tasks())
        fast = [Counting(6) for _ in range(60)]
        slow = [Counting(3) for _ in range(5)]
        for trial in fast:
            metronome.add(60.0, trial)
        for trial in slow:
            metronome.add(20.0, trial)
        assert len(asyncio.all_tasks()) - tasks_before == 2
        assert metronome.rates() == {60.0: 60, 20.0: 5}
        await _all_ready(fast + slow)
        for group, period in ((fast, 1 / 60), (slow, 1 / 20)):
            for trial in group:  # on the rate's deadlines, a period apart
                ticks = trial.deadlines[:3]
                assert all(abs(b - a - period) < 1e-9 for a, b in itertools.pairwise(ticks))
            # One clock: the trials of a rate tick on the same deadlines, or (beyond
            # TRIALS_PER_PHASE of them) on a few phases of its period, in groups at most that big.
            first = min(t.deadlines[0] for t in group)
            phases = Counter(round((t.deadlines[0] - first) / (period / PHASES)) for t in group)
            assert set(phases) <= set(range(PHASES)) and max(phases.values()) <= TRIALS_PER_PHASE
            assert len(phases) == -(-len(group) // TRIALS_PER_PHASE)
            for trial in group:
                offset = (trial.deadlines[0] - first) / (period / PHASES)
                assert abs(offset - round(offset)) < 1e-6
        for trial in fast + slow:
            metronome.remove(60.0 if trial in fast else 20.0, trial)

    asyncio.run(run())


def test_a_trial_whose_tick_raises_stops_alone() -> None:
    async def run() -> None:
        metronome = Metronome()
        broken = Counting(1, raises=True)
        others = [Counting(10) for _ in range(3)]
        metronome.add(60.0, broken)
        for trial in others:
            metronome.add(60.0, trial)
        await _all_ready([broken, *others])
        assert len(broken.deadlines) == 1 and len(broken.faults) == 1
        assert metronome.rates() == {60.0: 3}
        for trial in others:
            metronome.remove(60.0, trial)

    asyncio.run(run())


def test_a_rate_without_trials_lets_its_task_end() -> None:
    async def run() -> None:
        metronome = Metronome()
        trial = Counting(2)
        metronome.add(30.0, trial)
        (task,) = [t for t in asyncio.all_tasks() if t is not asyncio.current_task()]
        await _all_ready([trial])
        metronome.remove(30.0, trial)
        await asyncio.wait_for(task, 5)
        assert metronome.rates() == {}
        again = Counting(2)
        metronome.add(30.0, again)  # a new task for the rate
        await _all_ready([again])
        metronome.remove(30.0, again)

    asyncio.run(run())
