"""Plain functions that wait for the event loop (server.persistence.bridged): results and
errors come back where the function waited, other tasks run meanwhile, cancellation reaches
the function, and waiting outside ``run_bridged`` is refused."""

from __future__ import annotations

import asyncio

import pytest

from server.persistence.bridged import run_bridged, wait_for


async def _doubled(value: int, gate: asyncio.Event) -> int:
    await gate.wait()
    return 2 * value


async def _fails() -> None:
    await asyncio.sleep(0)
    raise ValueError("from the loop")


def test_results_and_errors_come_back_where_the_function_waited() -> None:
    order: list[str] = []

    def job(value: int, gate: asyncio.Event) -> int:
        order.append(f"start {value}")
        doubled = wait_for(_doubled(value, gate))
        order.append(f"resumed {value}")
        with pytest.raises(ValueError, match="from the loop"):
            wait_for(_fails())
        return doubled + 1

    async def main() -> list[int]:
        gate = asyncio.Event()
        both = asyncio.gather(run_bridged(job, 1, gate), run_bridged(job, 5, gate))
        await asyncio.sleep(0)
        order.append("loop ran meanwhile")  # both jobs wait: the loop is free
        gate.set()
        return list(await both)

    assert asyncio.run(main()) == [3, 11]
    assert order[:3] == ["start 1", "start 5", "loop ran meanwhile"]


def test_an_exception_of_the_function_is_raised_by_run_bridged() -> None:
    def job() -> None:
        wait_for(asyncio.sleep(0))
        raise KeyError("the job's")

    with pytest.raises(KeyError, match="the job's"):
        asyncio.run(run_bridged(job))


def test_cancelling_the_task_reaches_the_function_where_it_waits() -> None:
    cleaned: list[str] = []

    def job() -> None:
        try:
            wait_for(asyncio.sleep(30))
        finally:
            cleaned.append("finally ran")

    async def main() -> None:
        task = asyncio.ensure_future(run_bridged(job))
        await asyncio.sleep(0)
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task

    asyncio.run(main())
    assert cleaned == ["finally ran"]


def test_waiting_outside_run_bridged_is_refused() -> None:
    with pytest.raises(RuntimeError, match="outside"):
        wait_for(asyncio.sleep(0))
