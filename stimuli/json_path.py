"""JSON paths as validation messages write them: ``blocks[0].trials[1].humanAgent.angle``."""

from __future__ import annotations

import json
import re

_NAME = re.compile(r"[A-Za-z_$][A-Za-z0-9_$-]*\Z")


def child_path(path: str, key: str) -> str:
    """The path of ``key`` below ``path``: ``a.b``, or ``a["odd key"]`` (always ASCII)."""
    if _NAME.match(key):
        return f"{path}.{key}" if path else key
    return f"{path}[{json.dumps(key)}]"


def json_path(loc: tuple[int | str, ...], prefix: str = "") -> str:
    """``('blocks', 1, 'trials', 2)`` -> ``blocks[1].trials[2]`` (odd keys as ``["a b"]``)."""
    out = prefix
    for part in loc:
        out = f"{out}[{part}]" if isinstance(part, int) else child_path(out, str(part))
    return out
