"""What any database backend can store of a JSON value (PostgreSQL's JSONB is the strictest)."""

from __future__ import annotations

import math
import re
from typing import Any

MAX_DEPTH = 64
# After JSON decoding a surrogate pair is one code point, so any surrogate left is a lone one:
# it cannot be encoded as UTF-8, and JSONB refuses its escape.
_SURROGATE = re.compile("[\ud800-\udfff]")


def _bad_text(text: str) -> str | None:
    if "\x00" in text:
        return "contains a NUL character"
    if _SURROGATE.search(text):
        return "contains a lone surrogate (not Unicode text)"
    return None


def _storable(value: Any, depth: int) -> bool:
    """Whether ``value`` is storable: the fast pass, which builds no paths."""
    if depth > MAX_DEPTH:
        return False
    kind = type(value)
    if kind is str:
        return _bad_text(value) is None
    if kind is float:
        return math.isfinite(value)
    if kind is list:
        for item in value:
            item_kind = type(item)
            if item_kind is int or item_kind is bool or item is None:
                continue
            if not _storable(item, depth + 1):
                return False
        return True
    if kind is dict:
        for key, item in value.items():
            if _bad_text(key) is not None or not _storable(item, depth + 1):
                return False
        return True
    return True


def unstorable(value: Any, path: str, depth: int = 0) -> list[tuple[str, str]]:
    """(path, message) for every part of ``value`` that JSON or PostgreSQL cannot hold.

    NUL characters (PostgreSQL text and JSONB refuse them), lone surrogates (not UTF-8), NaN
    and infinities (not JSON) and nesting deeper than ``MAX_DEPTH``, in strings and in keys.
    A value with no problem costs one pass that builds no paths (answers may be megabytes).
    """
    if _storable(value, depth):
        return []
    return _problems(value, path, depth)


def deeper_than(value: Any, left: int = MAX_DEPTH) -> bool:
    """Whether ``value`` has a part more than ``left`` levels below it that ``_storable``
    looks at (any value of a dict; a list's items but ints, booleans and nulls)."""
    kind = type(value)
    if kind is dict:
        if left == 0:
            return bool(value)
        for item in value.values():
            inner = type(item)
            if (inner is dict or inner is list) and deeper_than(item, left - 1):
                return True
    elif kind is list:
        if left == 0:
            return any(type(item) not in (int, bool) and item is not None for item in value)
        for item in value:
            inner = type(item)
            if (inner is dict or inner is list) and deeper_than(item, left - 1):
                return True
    return False


def _problems(value: Any, path: str, depth: int) -> list[tuple[str, str]]:
    if depth > MAX_DEPTH:
        return [(path, f"is nested deeper than {MAX_DEPTH} levels")]
    if isinstance(value, str):
        message = _bad_text(value)
        return [] if message is None else [(path, message)]
    if isinstance(value, float) and not math.isfinite(value):
        return [(path, "must be a finite number (NaN and Infinity are not JSON)")]
    problems: list[tuple[str, str]] = []
    if isinstance(value, dict):
        for key, item in value.items():
            message = _bad_text(key)
            if message is not None:
                # The path is echoed in the error, which must itself be UTF-8 JSON.
                key = key.encode("utf-8", "backslashreplace").decode().replace("\x00", "\\0")
                problems.append((f"{path}.{key}", f"is a key that {message}"))
            if not _storable(item, depth + 1):
                problems += _problems(item, f"{path}.{key}", depth + 1)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            if not _storable(item, depth + 1):
                problems += _problems(item, f"{path}[{i}]", depth + 1)
    return problems
