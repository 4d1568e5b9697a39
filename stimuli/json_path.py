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
