"""A table's rows as text, in chunks: CSV row by row, JSON as a stream of its elements.

Each writer yields pieces of about ``CHUNK_CHARS`` characters whose concatenation is exactly
the text the whole table would give at once (``json.dumps`` of the list, a ``csv.writer``
over every row), so an export of any size is written in constant memory.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Iterator
from typing import Any

#: About how many characters a piece holds: big enough that the per-piece overhead (a zip
#: entry write, a queue hand-off) is noise, small enough to be nothing in memory.
CHUNK_CHARS = 1 << 16

#: What a spreadsheet program reads as the start of a formula (OWASP's "CSV injection" list).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")

# json.dumps with options builds an encoder per call, a cost as large as the encoding of a
# small value; these are the encoders it would build.
_CELL = json.JSONEncoder(ensure_ascii=False, separators=(",", ":"))
_ELEMENT = json.JSONEncoder(ensure_ascii=False, indent=1)


def csv_cell(value: Any) -> Any:
    """A CSV cell: JSON for nested values and booleans, "" for None, numbers as they are, and
    a text that a spreadsheet would run as a formula (``=HYPERLINK(...)``) behind a ``'``."""
    if isinstance(value, dict | list | bool):
        return _CELL.encode(value)
    if isinstance(value, str) and value.startswith(FORMULA_STARTS):
        return "'" + value
    return "" if value is None else value


class _Pieces:
    """A text sink that hands out what was written once it has grown to a chunk."""

    def __init__(self) -> None:
        self._parts: list[str] = []
        self._size = 0

    def write(self, text: str) -> int:
        self._parts.append(text)
        self._size += len(text)
        return len(text)

    @property
    def full(self) -> bool:
        return self._size >= CHUNK_CHARS

    def take(self) -> str:
        text = "".join(self._parts)
        self._parts.clear()
        self._size = 0
        return text


def csv_chunks(columns: list[str], rows: Iterable[dict[str, Any]]) -> Iterator[str]:
    """The table as CSV with a BOM (so spreadsheet programs read UTF-8): a header, then one
    line per row (cells by ``csv_cell``)."""
    out = _Pieces()
    out.write("\ufeff")
    # RFC 4180 line ends: the writer then quotes every field holding a CR or an LF.
    writer = csv.writer(out, lineterminator="\r\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([csv_cell(row.get(c)) for c in columns])
        if out.full:
            yield out.take()
    yield out.take()


def json_chunks(rows: Iterable[dict[str, Any]]) -> Iterator[str]:
    """The rows as ``json.dumps(list(rows), indent=1, ensure_ascii=False)`` would write them."""
    out = _Pieces()
    opening = "[\n "
    for row in rows:
        # An element of the list is indented one level deeper than the row alone; JSON text
        # has no line break but the indentation's (a string's are escaped as \n).
        out.write(opening + _ELEMENT.encode(row).replace("\n", "\n "))
        opening = ",\n "
        if out.full:
            yield out.take()
    out.write("[]" if opening == "[\n " else "\n]")
    yield out.take()
