"""Fast JSON for the hot path: orjson where it gives what ``json`` gives, ``json`` elsewhere."""

from __future__ import annotations

import json
from typing import Any

import orjson

#: Digit runs this long may be integers beyond 64 bits, which orjson decodes as floats.
_LONG_DIGITS = 19
_DIGITS_TO_ZERO = bytes.maketrans(b"123456789", b"000000000")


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
    (an integer of more than 18 digits), is decoded by ``json`` (which takes NaN and the
    rest) and reported unchecked. Raises ``ValueError`` (``RecursionError`` when too deep)
    for text that is not JSON.
    """
    if b"0" * _LONG_DIGITS not in text.translate(_DIGITS_TO_ZERO):
        try:
            return orjson.loads(text), b"\\u0000" not in text
        except orjson.JSONDecodeError:
            pass
    return json.loads(text), False
