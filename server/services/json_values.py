"""What any database backend can store of a JSON value (PostgreSQL's JSONB is the strictest)."""

from __future__ import annotations

import math
from typing import Any

MAX_DEPTH = 64


def unstorable(value: Any, path: str, depth: int = 0) -> list[tuple[str, str]]:
    """(path, message) for every part of ``value`` that JSON or PostgreSQL cannot hold.

    NUL characters (PostgreSQL text and JSONB refuse them), NaN and infinities (not JSON) and
    nesting deeper than ``MAX_DEPTH``.
    """
    if depth > MAX_DEPTH:
        return [(path, f"is nested deeper than {MAX_DEPTH} levels")]
    if isinstance(value, str):
        return [(path, "contains a NUL character")] if "\x00" in value else []
    if isinstance(value, float) and not math.isfinite(value):
        return [(path, "must be a finite number (NaN and Infinity are not JSON)")]
    problems: list[tuple[str, str]] = []
    if isinstance(value, dict):
        for key, item in value.items():
            if "\x00" in key:
                problems.append((path, "has a key with a NUL character"))
            problems += unstorable(item, f"{path}.{key}", depth + 1)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            problems += unstorable(item, f"{path}[{i}]", depth + 1)
    return problems
