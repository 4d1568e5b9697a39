"""A table's rows as text, in chunks: CSV row by row, JSON as a stream of its elements.

Each writer yields pieces of about ``CHUNK_CHARS`` characters whose concatenation is exactly
the text the whole table would give at once (``json.dumps`` of the list, a ``csv.writer``
over every row), so an export of any size is written in constant memory.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Iterable, Iterator, Sequence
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


# The first characters of a JSON text that is an object, an array, a number, true or false:
# none of them is a formula's but the minus of a negative number, which stays a number.
_AS_STORED = ("{", "[", "-", "0", "1", "2", "3", "4", "5", "6", "7", "8", "9", "t", "f")


def json_text_cell(text: str | None) -> Any:
    """The CSV cell of a JSON text (None for SQL NULL): what ``csv_cell`` writes for its
    value, with an object, array, number or boolean written as the text itself (the same
    value, spelt as stored), a string behind the formula guard and null as ""."""
    if text is None or text == "null":
        return ""
    if text.startswith(_AS_STORED):
        return text
    return csv_cell(json.loads(text))


def csv_cell_chunks(columns: Sequence[str], rows: Iterable[Sequence[Any]]) -> Iterator[str]:
    """The table as CSV with a BOM (so spreadsheet programs read UTF-8): a header, then one
    line per row of cells (``csv_cell``'s values)."""
    out = io.StringIO()
    out.write("\ufeff")
    # RFC 4180 line ends: the writer then quotes every field holding a CR or an LF.
    writer = csv.writer(out, lineterminator="\r\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow(row)
        if out.tell() >= CHUNK_CHARS:
            yield out.getvalue()
            out = io.StringIO()
            writer = csv.writer(out, lineterminator="\r\n")
    yield out.getvalue()


def csv_chunks(columns: Sequence[str], rows: Iterable[dict[str, Any]]) -> Iterator[str]:
    """The table of ``rows`` as CSV (``csv_cell_chunks``), each row's cells by ``csv_cell``."""
    return csv_cell_chunks(columns, ([csv_cell(row.get(c)) for c in columns] for row in rows))


def json_element_chunks(elements: Iterable[str]) -> Iterator[str]:
    """A JSON list of ``elements``, each the text of a value as ``json.dumps(values, indent=1)``
    lays out an element of the list (its lines after the first indented by two spaces)."""
    out = io.StringIO()
    opening = "[\n "
    for element in elements:
        out.write(opening)
        out.write(element)
        opening = ",\n "
        if out.tell() >= CHUNK_CHARS:
            yield out.getvalue()
            out = io.StringIO()
    out.write("[]" if opening == "[\n " else "\n]")
    yield out.getvalue()


def json_chunks(rows: Iterable[dict[str, Any]]) -> Iterator[str]:
    """The rows as ``json.dumps(list(rows), indent=1, ensure_ascii=False)`` would write them."""
    # An element of the list is indented one level deeper than the row alone; JSON text has
    # no line break but the indentation's (a string's are escaped as \n).
    return json_element_chunks(_ELEMENT.encode(row).replace("\n", "\n ") for row in rows)
