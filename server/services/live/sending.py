"""A websocket send that never waits: a frame goes out now, or not at all."""

from __future__ import annotations

from collections.abc import Coroutine
from typing import Any


def send_now(send: Coroutine[Any, Any, None]) -> bool:
    """Run the send coroutine ``send`` to its end if it finishes without waiting; True then.

    An ASGI server's send waits only while the transport's buffer is full (uvicorn waits for
    ``resume_writing`` before it writes anything): then the coroutine is closed at that wait,
    nothing of the frame written, and False says the client is still busy with earlier
    frames. So the metronome sends every trial's newest frame inline, with no task, lock or
    event per connection, and a slow client skips frames instead of holding up the others.
    Errors of the send (the client went away) propagate.
    """
    try:
        send.send(None)
    except StopIteration:
        return True
    send.close()
    return False
