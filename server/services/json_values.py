"""What any database backend can store of a JSON value (PostgreSQL's JSONB is the strictest)."""

from __future__ import annotations

import math
import re
from typing import Any

MAX_DEPTH = 64
# After JSON decoding a surrogate pair is one code point, so any surrogate left is a lone one:
# it cannot be encoded as UTF-8, and JSONB refuses its escape.
_SURROGATE = re.compile("[\ud800-\udfff]")


#: What in JSON text may decode to something unstorable: an escaped NUL or surrogate, a
#: UTF-8 byte that starts a surrogate (0xED; some Hangul too), NaN or Infinity, and numbers
#: whose exponent or digits may overflow to an infinity.
_RISKY_TEXT = re.compile(
    rb"\\u0000|\\u[dD][89a-fA-F]|\xed|NaN|Infinity|[eE][+-]?[0-9]{3}|[0-9]{300}"
)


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


def unstorable_parsed(value: Any, path: str, text: bytes) -> list[tuple[str, str]]:
    """``unstorable(value, path)`` for a ``value`` decoded from the JSON ``text`` (or from a
    part of it): when the text holds nothing ``_RISKY_TEXT`` matches, only the nesting is
    walked, container by container (a key-press batch is thousands of values)."""
    if _RISKY_TEXT.search(text) is None and not _too_deep(value):
        return []
    return unstorable(value, path)


def _too_deep(value: Any) -> bool:
    """Whether ``value`` has a part below ``MAX_DEPTH`` levels that ``_storable`` would look
    at (any value of a dict; a list's items but ints, booleans and nulls)."""
    level = [value] if type(value) in (dict, list) else []
    for _ in range(MAX_DEPTH):
        deeper: list[Any] = []
        for container in level:
            items = container.values() if type(container) is dict else container
            deeper += [item for item in items if type(item) in (dict, list)]
        level = deeper
        if not level:
            return False
    return any(
        container
        if type(container) is dict
        else any(type(item) not in (int, bool) and item is not None for item in container)
        for container in level
    )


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
