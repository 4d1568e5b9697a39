"""A zip archive written as a stream of bytes, one entry at a time, in constant memory.

``zipfile`` writes to a file it cannot seek in by putting each entry's sizes and CRC in a
data descriptor after its data; every entry is ZIP64 because its size is not known when it
starts (a large study's steps table passes 4 GiB uncompressed).
"""

from __future__ import annotations

import zipfile
from collections.abc import Iterable, Iterator

#: How many bytes of the archive are gathered before they are handed on.
CHUNK_BYTES = 1 << 16
#: zlib's fastest level: under a third of the default level's (6) CPU, which would add half
#: the time it takes to write the tables, for an archive about a fifth larger.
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


def zip_chunks(entries: Iterable[tuple[str, Iterable[str]]]) -> Iterator[bytes]:
    """A deflated zip of ``entries`` (file name, its text in pieces, written as UTF-8), in
    chunks of about ``CHUNK_BYTES``; the last chunk ends with the central directory."""
    sink = _Sink()
    archive = zipfile.ZipFile(sink, "w", zipfile.ZIP_DEFLATED, compresslevel=COMPRESS_LEVEL)
    with archive:
        for name, pieces in entries:
            with archive.open(name, "w", force_zip64=True) as entry:
                for piece in pieces:
                    entry.write(piece.encode("utf-8"))
                    if sink.size >= CHUNK_BYTES:
                        yield sink.take()
    yield sink.take()
