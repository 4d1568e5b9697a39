"""Plain functions that wait for the event loop's I/O: a job written as ordinary code (the
participant hot path's transactions) runs in a greenlet on the event loop, and each of its
driver calls hands an awaitable to the loop and resumes with its result, as SQLAlchemy's
asyncio layer does. No thread, no hop through a pool: the job's Python runs where the request
is, and the loop serves other requests while the database answers."""

from __future__ import annotations

from collections.abc import Awaitable, Callable
from typing import Any, TypeVar, cast

from greenlet import getcurrent, greenlet

T = TypeVar("T")


class _Bridged(greenlet):
    """A greenlet whose parent (a coroutine) awaits what the greenlet hands it."""


def wait_for(awaitable: Awaitable[T]) -> T:
    """The result of ``awaitable``, awaited by the event loop, from a function that
    ``run_bridged`` runs; its exception is raised here."""
    current = getcurrent()
    parent = current.parent if isinstance(current, _Bridged) else None
    if parent is None:
        if hasattr(awaitable, "close"):  # a coroutine nobody will await
            awaitable.close()
        raise RuntimeError("wait_for() outside a function that run_bridged() runs")
    return cast(T, parent.switch(awaitable))


async def run_bridged(function: Callable[..., T], *args: Any) -> T:
    """Run ``function(*args)`` in a greenlet on this event loop until it returns, awaiting
    every awaitable it passes to ``wait_for``; its result, or its exception raised."""
    child = _Bridged(function, getcurrent())
    handed = child.switch(*args)
    while not child.dead:
        try:
            value = await handed
        except BaseException as error:  # the function sees it where it waited (or cancelled)
            handed = child.throw(error)
        else:
            handed = child.switch(value)
    return cast(T, handed)
