"""The zip stream (``server.services.zip_stream``): the archive holds every entry's text in
order, whatever its size; its deflating thread ends with the stream, whether the stream is
read to its end, closed early, or fails on either side."""

from __future__ import annotations

import io
import threading
import zipfile
from collections.abc import Generator, Iterator

import pytest

from server.services import zip_stream
from server.services.zip_stream import zip_chunks


def _deflating() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "zip-deflate"]


def _texts(total_chars: int, piece: str = 'émigré,☃;\r\n"=1"') -> Iterator[str]:
    """About ``total_chars`` characters in pieces of 64 Ki characters."""
    block = piece * ((1 << 16) // len(piece))
    for _ in range(total_chars // len(block) + 1):
        yield block


def test_the_archive_holds_every_entry_in_order() -> None:
    large = "".join(_texts(3 * zip_stream.PIECE_BYTES))  # several pieces, multi-byte UTF-8
    entries = [("a.csv", ["x,y\r\n", "1,2\r\n"]), ("empty.json", []), ("large.csv", [large])]
    data = b"".join(zip_chunks((name, iter(texts)) for name, texts in entries))
    archive = zipfile.ZipFile(io.BytesIO(data))
    assert archive.testzip() is None
    assert archive.namelist() == ["a.csv", "empty.json", "large.csv"]
    assert [archive.read(name).decode() for name, _ in entries] == ["x,y\r\n1,2\r\n", "", large]
    assert all(info.compress_type == zipfile.ZIP_DEFLATED for info in archive.infolist())
    assert not _deflating()


def test_closing_the_stream_early_ends_its_thread() -> None:
    chunks = zip_chunks([("steps.csv", _texts(50 * zip_stream.PIECE_BYTES))])
    assert isinstance(chunks, Generator)  # closable, as the HTTP response needs
    assert next(chunks)
    assert _deflating()
    chunks.close()  # what the HTTP response does when its client goes away
    assert not _deflating()


def test_a_failing_table_fails_the_stream_and_ends_its_thread() -> None:
    def failing() -> Iterator[str]:
        yield from _texts(2 * zip_stream.PIECE_BYTES)
        raise OSError("the database went away")

    with pytest.raises(OSError, match="the database went away"):
        b"".join(zip_chunks([("steps.csv", failing())]))
    assert not _deflating()


def test_a_failing_deflater_fails_the_stream_and_ends_its_thread(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    written = zip_stream._Sink.write

    def full(self: zip_stream._Sink, data: bytes, /) -> int:
        if self.size > 1000:
            raise OSError("no space left")
        return written(self, data)

    monkeypatch.setattr(zip_stream._Sink, "write", full)
    with pytest.raises(OSError, match="no space left"):
        b"".join(zip_chunks([("steps.csv", _texts(4 * zip_stream.PIECE_BYTES))]))
    assert not _deflating()
