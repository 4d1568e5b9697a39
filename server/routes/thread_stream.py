"""A response whose body a blocking generator produces in a thread of its own.

The generator (an export: database reads, compression) never runs on the event loop, so live
trials tick on while it works; it is at most ``ahead`` chunks ahead of what the client has
taken, so a slow client costs a few chunks of memory, not the whole body; a client that
takes nothing for ``stall_timeout_s`` is cut off (an export holds its database transaction
open while it waits); and when the response ends for any reason (done, the client gone or cut
off, cancelled) the generator is closed in its thread, which ends its work and gives back
what it holds (its database connection).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
from collections.abc import AsyncIterator, Callable, Generator, Mapping
from typing import Final

from starlette.responses import StreamingResponse
from starlette.types import Receive, Scope, Send

logger = logging.getLogger(__name__)

Produce = Callable[[], Generator[bytes, None, None]]


class ProducerFailed(Exception):
    """The generator raised after the response had started: its exception is the cause."""


class _End:
    """The producer's last item: the body is complete."""


_END: Final = _End()


class _Pipe:
    """Chunks from a producer thread to the event loop, at most ``ahead`` of them waiting."""

    def __init__(self, produce: Produce, ahead: int) -> None:
        self._produce = produce
        self._loop = asyncio.get_running_loop()
        self._items: asyncio.Queue[bytes | _End | Exception] = asyncio.Queue()
        self._room = threading.Semaphore(ahead)
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._run, name="stream-producer", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def _run(self) -> None:
        try:
            with contextlib.closing(self._produce()) as chunks:
                for chunk in chunks:
                    self._room.acquire()
                    if self._stopped.is_set():
                        return
                    self._hand(chunk)
            self._hand(_END)
        except Exception as error:  # handed to the response, which cuts its body off
            self._hand(error)

    def _hand(self, item: bytes | _End | Exception) -> None:
        if self._stopped.is_set():
            return
        # The loop may have closed since the check (the server shut down): nobody waits.
        with contextlib.suppress(RuntimeError):
            self._loop.call_soon_threadsafe(self._items.put_nowait, item)

    async def chunks(self) -> AsyncIterator[bytes]:
        """The producer's chunks as they come; ``ProducerFailed`` if it raised."""
        while True:
            item = await self._items.get()
            if isinstance(item, _End):
                return
            if isinstance(item, Exception):
                raise ProducerFailed(str(item)) from item
            self._room.release()
            yield item

    def stop(self) -> None:
        """Make the producer stop at its next chunk (it then closes its generator)."""
        self._stopped.set()
        self._room.release()  # wakes a producer waiting for room


class ThreadStreamingResponse(StreamingResponse):
    """A streamed response whose body ``produce()`` yields in a thread (module docstring)."""

    def __init__(
        self,
        produce: Produce,
        media_type: str,
        headers: Mapping[str, str] | None = None,
        ahead: int = 4,
        stall_timeout_s: float = 60.0,
    ) -> None:
        self._produce = produce
        self._ahead = ahead
        self._stall_timeout_s = stall_timeout_s
        self._pipe: _Pipe | None = None
        super().__init__(iter(()), media_type=media_type, headers=headers)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        self._pipe = _Pipe(self._produce, self._ahead)
        self._pipe.start()
        try:
            await super().__call__(scope, receive, send)
        finally:
            self._pipe.stop()

    async def stream_response(self, send: Send) -> None:
        assert self._pipe is not None, "stream_response runs inside __call__"
        start = {"type": "http.response.start", "status": self.status_code}
        await send({**start, "headers": self.raw_headers})
        # The status has gone out: ending without the last chunk makes the server close the
        # connection, so a client cut off sees a cut-off body, never a complete-looking one.
        try:
            async for chunk in self._pipe.chunks():
                async with asyncio.timeout(self._stall_timeout_s):
                    await send({"type": "http.response.body", "body": chunk, "more_body": True})
        except ProducerFailed as failure:
            logger.error("streamed response cut off: %s", failure, exc_info=failure.__cause__)
            return
        except TimeoutError:
            logger.warning(
                "streamed response cut off: the client took nothing for %g s",
                self._stall_timeout_s,
            )
            return
        await send({"type": "http.response.body", "body": b"", "more_body": False})
