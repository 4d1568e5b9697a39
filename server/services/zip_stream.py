"""A zip archive written as a stream of bytes, one entry at a time, in constant memory.

``zipfile`` writes to a file it cannot seek in by putting each entry's sizes and CRC in a
data descriptor after its data; every entry is ZIP64 because its size is not known when it
starts (a large study's steps table passes 4 GiB uncompressed).

The archive is deflated in a thread of its own, at most ``AHEAD`` pieces of ``PIECE_BYTES``
behind the text: zlib lets go of the GIL while it compresses, so the compression runs beside
the Python that writes the tables (on another core where there is one), not after it. The
pieces are large because the thread needs the GIL back after each call into zlib, and gets it
only when the writing thread lets go (every few milliseconds).
"""

from __future__ import annotations

import contextlib
import queue
import threading
import zipfile
from collections.abc import Iterable, Iterator
from typing import Final

#: How many bytes of the archive are gathered before they are handed on.
CHUNK_BYTES = 1 << 16
#: How many bytes of text the deflating thread is handed at a time, and how many such pieces
#: wait for it at most.
PIECE_BYTES = 1 << 20
AHEAD = 1
#: zlib's fastest level: under a third of the default level's (6) CPU, for an archive about
#: a fifth larger.
COMPRESS_LEVEL = 1


class _Sink:
    """A write-only file without ``seek`` or ``tell``, gathering what ``zipfile`` writes."""

    def __init__(self) -> None:
        self._parts: list[bytes] = []
        self.size = 0

    def write(self, data: bytes, /) -> int:
        self._parts.append(bytes(data))
        self.size += len(data)
        return len(data)

    def flush(self) -> None:
        """Nothing to flush: the bytes wait in ``take``."""

    def close(self) -> None:
        """Nothing to close: ``take`` hands out the last bytes."""

    def take(self) -> bytes:
        data = b"".join(self._parts)
        self._parts.clear()
        self.size = 0
        return data


class _Entry(str):
    """The name of the entry that the pieces after it fill."""


class _Signal:
    """An item of the deflater's queues that is no data."""


#: To the thread: the last entry is complete, write the central directory.
_FINISH: Final = _Signal()
#: To the thread: the archive is abandoned.
_STOP: Final = _Signal()
#: From the thread: the archive is complete.
_DONE: Final = _Signal()


class _Deflater:
    """A thread that writes the entries and pieces it is handed into a zip archive, and
    hands back the archive's bytes in chunks as they come."""

    def __init__(self) -> None:
        self._pieces: queue.Queue[_Entry | bytes | _Signal] = queue.Queue(AHEAD)
        self._chunks: queue.SimpleQueue[bytes | _Signal | Exception] = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="zip-deflate", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            if self._deflate():
                self._chunks.put(_DONE)
        except Exception as error:  # raised to the caller when it next hands something on
            self._chunks.put(error)
            # Taken and dropped until the caller stops: it never waits on a full queue.
            while self._pieces.get() not in (_FINISH, _STOP):
                pass

    def _deflate(self) -> bool:
        """Write the archive from the queue; False if it was abandoned."""
        sink = _Sink()
        archive = zipfile.ZipFile(sink, "w", zipfile.ZIP_DEFLATED, compresslevel=COMPRESS_LEVEL)
        entry = None
        try:
            while (item := self._pieces.get()) is not _FINISH:
                if item is _STOP:
                    return False
                if isinstance(item, _Entry):
                    if entry is not None:
                        entry.close()
                    entry = archive.open(str(item), "w", force_zip64=True)
                elif isinstance(item, bytes):
                    assert entry is not None, "a piece before its entry"
                    entry.write(item)
                if sink.size >= CHUNK_BYTES:
                    self._chunks.put(sink.take())
            if entry is not None:
                entry.close()
            archive.close()
            self._chunks.put(sink.take())
            return True
        finally:
            # Closed all the same when abandoned or failed, into the sink nobody reads: a
            # ZipFile collected with an entry open complains on stderr.
            with contextlib.suppress(Exception):
                if entry is not None:
                    entry.close()
                archive.close()

    def hand(self, item: _Entry | bytes) -> Iterator[bytes]:
        """Hand ``item`` on (waiting while ``AHEAD`` pieces wait); the chunks ready."""
        self._pieces.put(item)
        yield from self._ready(until_done=False)

    def finish(self) -> Iterator[bytes]:
        """The rest of the archive, once the thread has written it."""
        self._pieces.put(_FINISH)
        yield from self._ready(until_done=True)

    def _ready(self, until_done: bool) -> Iterator[bytes]:
        while True:
            try:
                chunk = self._chunks.get(block=until_done)
            except queue.Empty:
                return
            if isinstance(chunk, Exception):
                raise chunk
            if not isinstance(chunk, bytes):  # _DONE
                return
            yield chunk

    def stop(self) -> None:
        """End the thread, whatever it was doing, and wait for it."""
        if self._thread.is_alive():
            self._pieces.put(_STOP)
            self._thread.join()


def _pieces(texts: Iterable[str]) -> Iterator[bytes]:
    """``texts`` as UTF-8 in pieces of at least ``PIECE_BYTES`` (the last one smaller)."""
    parts: list[bytes] = []
    size = 0
    for text in texts:
        data = text.encode("utf-8")
        parts.append(data)
        size += len(data)
        if size >= PIECE_BYTES:
            yield b"".join(parts)
            parts.clear()
            size = 0
    if parts:
        yield b"".join(parts)


def zip_chunks(entries: Iterable[tuple[str, Iterable[str]]]) -> Iterator[bytes]:
    """A deflated zip of ``entries`` (file name, its text in pieces, written as UTF-8), in
    chunks of about ``CHUNK_BYTES``; the last chunk ends with the central directory. Closing
    the iterator early ends the deflating thread."""
    deflater = _Deflater()
    try:
        for name, texts in entries:
            yield from deflater.hand(_Entry(name))
            for piece in _pieces(texts):
                yield from deflater.hand(piece)
        yield from deflater.finish()
    finally:
        deflater.stop()
