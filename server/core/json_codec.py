"""Fast JSON for the hot path: orjson where it gives what ``json`` gives, ``json`` elsewhere."""

from __future__ import annotations

import json
import re
from typing import Any

import orjson

#: An integer literal of 19 digits or more may lie beyond 64 bits, which orjson decodes as a
#: float. Fraction digits (after the point: a float's, which orjson rounds as ``json`` does)
#: and an integer part followed by a point or an exponent do not count: RemoteHRI's clients
#: send small floats such as 0.00012345678901234567 in every key-press batch.
_LONG_INTEGER = re.compile(rb"(?<![.\d])\d{19,}(?![.\deE])")


def encode(value: Any) -> bytes:
    """``value`` as compact UTF-8 JSON text: by orjson, or by ``json`` for what orjson cannot
    write (integers beyond 64 bits, nesting beyond 255 levels). For storable values only
    (orjson would write NaN as null)."""
    try:
        return orjson.dumps(value)
    except orjson.JSONEncodeError:
        return json.dumps(value, ensure_ascii=False, separators=(",", ":")).encode()


def decode_checked(text: bytes) -> tuple[Any, bool]:
    """The JSON value of ``text``, and whether it holds no NaN, infinity, lone surrogate or
    NUL character (its nesting is left to ``deeper_than``).

    orjson refuses NaN, infinities and lone surrogates itself; text it refuses, or may round
    (an integer literal of more than 18 digits), is decoded by ``json`` (which takes NaN and
    the rest) and reported unchecked. Raises ``ValueError`` (``RecursionError`` when too deep)
    for text that is not JSON.
    """
    if _LONG_INTEGER.search(text) is None:
        try:
            return orjson.loads(text), b"\\u0000" not in text
        except orjson.JSONDecodeError:
            pass
    return json.loads(text), False
