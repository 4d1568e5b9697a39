"""Fast JSON for the hot path: orjson where it gives what ``json`` gives, ``json`` elsewhere."""

from __future__ import annotations

import json
from typing import Any

import orjson

#: An integer literal of 19 digits or more may lie beyond 64 bits, which orjson decodes as a
#: float. Fraction digits (after the point: a float's, which orjson rounds as ``json`` does)
#: and an integer part followed by a point or an exponent do not count: RemoteHRI's clients
#: send small floats such as 0.00012345678901234567 in every key-press batch.
_LONG_RUN = b"0" * 19
_DIGITS_TO_ZERO = bytes.maketrans(b"123456789", b"000000000")
_POINT, _FLOAT_MARKS = ord("."), (ord("."), ord("e"), ord("E"))  # a point, an exponent
_ZERO = ord("0")


def _long_integer_in(text: bytes) -> bool:
    """Whether ``text`` may hold an integer literal of 19 digits or more (a run of digits
    neither after a point nor before a point or an exponent; inside a string too, to err on
    the safe side). C-speed scans: only the long runs are looked at one by one."""
    digits = text.translate(_DIGITS_TO_ZERO)
    at = digits.find(_LONG_RUN)
    while at >= 0:
        end = at + len(_LONG_RUN)
        while end < len(digits) and digits[end] == _ZERO:
            end += 1
        before = digits[at - 1] if at else 0
        after = digits[end] if end < len(digits) else 0
        if before != _POINT and after not in _FLOAT_MARKS:
            return True
        at = digits.find(_LONG_RUN, end)
    return False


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
    if not _long_integer_in(text):
        try:
            return orjson.loads(text), b"\\u0000" not in text
        except orjson.JSONDecodeError:
            pass
    return json.loads(text), False
