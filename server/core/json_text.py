"""Strict JSON for experiment files: RFC 8259 text holding only values every part can store.

Python's ``json`` reads ``NaN`` and ``Infinity``, turns ``1e999`` into infinity, keeps the last
of two equal keys, accepts lone surrogates (``"\\ud800"``) and NUL characters, raises a bare
ValueError past 4300 digits and RecursionError past ~1000 levels. PostgreSQL's JSONB refuses
NUL and lone surrogates, browsers read numbers as doubles, and every later ``json.dumps`` of an
over-long integer raises. So a document is refused, with the JSON path (and line and column
when it came from text) of each such value, before anything else looks at it.
"""

from __future__ import annotations

import json
import math
import re
import sys
from dataclasses import dataclass, field
from itertools import accumulate
from pathlib import Path
from typing import Any

from stimuli.json_path import child_path

MAX_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 64
MAX_PROBLEMS = 100  # a file with NaN in every trial gets a readable report, not 10**5 lines
# The largest magnitude a double holds: browsers (and the float columns) read numbers as doubles.
_MAX_NUMBER = int(sys.float_info.max)
_MAX_DIGITS = len(str(_MAX_NUMBER))

Problem = tuple[str, str]


class JsonTextError(Exception):
    """JSON text that is not a storable document; ``problems`` holds (json path, message)."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("; ".join(f"{path or '$'}: {message}" for path, message in problems))


@dataclass(frozen=True)
class _Refused:
    """Stands in the decoded document for a number that cannot be kept, until it is reported."""

    message: str


class _DuplicateKeys(dict[str, Any]):
    """A decoded object whose text repeats keys (the count of each repeated key)."""

    repeated: dict[str, int]


@dataclass(frozen=True)
class _Found:
    path: str
    message: str
    key: str | None = None  # a repeated key: located at its second occurrence


def _short(text: str) -> str:
    return text if len(text) <= 24 else f"{text[:12]}...{text[-6:]}"


_TOO_LARGE = "is too large: a number must lie within +-1.8e308 (what a double holds)"


def _parse_int(text: str) -> int | _Refused:
    digits = len(text) - text.startswith("-")
    # Python refuses int() past 4300 digits; anything past a double's 309 is refused anyway.
    if digits <= _MAX_DIGITS and abs(value := int(text)) <= _MAX_NUMBER:
        return value
    return _Refused(f"the integer {_short(text)} ({digits} digits) {_TOO_LARGE}")


def _parse_float(text: str) -> float | _Refused:
    value = float(text)
    return value if math.isfinite(value) else _Refused(f"the number {_short(text)} {_TOO_LARGE}")


def _parse_constant(name: str) -> _Refused:
    return _Refused(f"{name} is not JSON: write a finite number (or null)")


def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    decoded = dict(pairs)
    if len(decoded) == len(pairs):
        return decoded
    repeated = _DuplicateKeys(decoded)
    counts: dict[str, int] = {}
    for key, _ in pairs:
        counts[key] = counts.get(key, 0) + 1
    repeated.repeated = {key: n for key, n in counts.items() if n > 1}
    return repeated


_DECODER = json.JSONDecoder(
    object_pairs_hook=_pairs,
    parse_int=_parse_int,
    parse_float=_parse_float,
    parse_constant=_parse_constant,
    strict=True,
)


def _string_problem(text: str) -> str | None:
    if "\x00" in text:
        return "contains a NUL character (\\u0000), which PostgreSQL cannot store"
    if text.isascii():
        return None
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as error:
        code = ord(text[error.start])
        return (
            f"contains \\u{code:04x} (character {error.start + 1}), half of a UTF-16 surrogate "
            "pair without its other half: not Unicode text, and it cannot be stored"
        )
    return None


def _walk(value: Any, path: str, depth: int, out: list[_Found]) -> None:
    if len(out) > MAX_PROBLEMS:
        return
    if isinstance(value, str):
        if (message := _string_problem(value)) is not None:
            out.append(_Found(path, message))
    elif isinstance(value, bool) or value is None:
        pass
    elif isinstance(value, int):
        if abs(value) > _MAX_NUMBER:
            digits = int(value.bit_length() * math.log10(2)) + 1
            out.append(_Found(path, f"the integer of about {digits} digits {_TOO_LARGE}"))
    elif isinstance(value, float):
        if not math.isfinite(value):
            out.append(_Found(path, "must be a finite number (NaN and Infinity are not JSON)"))
    elif isinstance(value, _Refused):
        out.append(_Found(path, value.message))
    elif isinstance(value, dict | list):
        if depth + 1 > MAX_DEPTH:
            out.append(_Found(path, f"is nested deeper than {MAX_DEPTH} levels"))
            return
        if isinstance(value, list):
            for i, item in enumerate(value):
                _walk(item, f"{path}[{i}]", depth + 1, out)
            return
        for key in getattr(value, "repeated", {}):
            times = value.repeated[key]  # type: ignore[attr-defined]
            count = "twice" if times == 2 else f"{times} times"
            message = f"the key {json.dumps(key)} appears {count} in this object"
            out.append(_Found(path, message, key))
        for key, item in value.items():
            if not isinstance(key, str):
                out.append(_Found(path, f"has a key that is not a string ({key!r})"))
                continue
            if (message := _string_problem(key)) is not None:
                out.append(_Found(child_path(path, key), f"the key {message}"))
            _walk(item, child_path(path, key), depth + 1, out)
    else:
        out.append(_Found(path, f"is not a JSON value (a Python {type(value).__name__})"))


def document_problems(document: Any, path: str = "") -> list[Problem]:
    """(path, message) for every value of a decoded document that cannot be stored or served.

    NUL characters and lone surrogates in strings and keys, NaN, infinities, numbers beyond a
    double, nesting deeper than ``MAX_DEPTH`` and anything that is not a JSON type.
    """
    return [(f.path, f.message) for f in _found(document, path)]


def _found(document: Any, path: str = "") -> list[_Found]:
    found: list[_Found] = []
    _walk(document, path, 0, found)
    if len(found) > MAX_PROBLEMS:
        more = f"more problems follow; only the first {MAX_PROBLEMS} are listed"
        found[MAX_PROBLEMS:] = [_Found("", more)]
    return found


# A JSON string, written unrolled so that long strings cost no backtracking.
_STRING = r'"[^"\\]*(?:\\[\s\S][^"\\]*)*"'
_TOKEN = re.compile(rf'{_STRING}|[{{}}\[\]:,]|[^\s{{}}\[\]:,"]+')
_STRINGS = re.compile(_STRING)
_NOT_BRACKETS = re.compile(r"[^\[\]{}]+")
_STEP = {ord("["): 1, ord("{"): 1, ord("]"): -1, ord("}"): -1}


def _max_depth(text: str) -> int:
    """How deeply the containers of JSON text nest (computed without recursing into it)."""
    brackets = _NOT_BRACKETS.sub("", _STRINGS.sub("", text))
    return max(accumulate(map(_STEP.__getitem__, brackets.encode())), default=0)


@dataclass
class _Frame:
    path: str
    is_object: bool
    index: int = 0
    key: str = ""
    expect_key: bool = True
    seen: dict[str, int] | None = field(default=None)

    def value_path(self) -> str:
        return child_path(self.path, self.key) if self.is_object else f"{self.path}[{self.index}]"


def _locate(
    text: str, wanted: list[_Found]
) -> tuple[dict[tuple[str, str | None], int], tuple[str, int] | None]:
    """Where the wanted values (or repeated keys) start in ``text``, and the path and offset of
    the first container deeper than ``MAX_DEPTH`` (None when there is none).

    Only run for text already refused, so its pace (a Python loop over tokens) is no concern.
    """
    targets = {(f.path, f.key) for f in wanted}
    values = {f.path for f in wanted if f.key is None}
    objects = {f.path for f in wanted if f.key is not None}
    found: dict[tuple[str, str | None], int] = {}
    stack: list[_Frame] = []
    for match in _TOKEN.finditer(text):
        if targets and len(found) == len(targets):
            break  # a depth problem is looked for only when nothing else is
        token, at = match.group(), match.start()
        top = stack[-1] if stack else None
        if token == ":":
            continue
        if token == ",":
            if top is not None and top.is_object:
                top.expect_key = True
            elif top is not None:
                top.index += 1
            continue
        if token in ("}", "]"):
            if stack:
                stack.pop()
            continue
        if top is not None and top.is_object and top.expect_key:
            try:
                top.key = json.loads(token)
            except ValueError:
                break  # not a key: the text is broken here, and nothing further is located
            top.expect_key = False
            if top.seen is not None:
                top.seen[top.key] = top.seen.get(top.key, 0) + 1
                if top.seen[top.key] == 2:
                    found[(top.path, top.key)] = at
            continue
        path = top.value_path() if top is not None else ""
        if path in values:
            found[(path, None)] = at  # the last one: a repeated key's value is the one kept
        if token in ("{", "["):
            if len(stack) + 1 > MAX_DEPTH:
                return found, (path, at)
            seen: dict[str, int] | None = {} if token == "{" and path in objects else None
            stack.append(_Frame(path, token == "{", seen=seen))
    return found, None


def _line_column(text: str, at: int) -> str:
    line = text.count("\n", 0, at) + 1
    return f"line {line}, column {at - text.rfind(chr(10), 0, at)}"


def _too_deep(text: str) -> JsonTextError:
    _, deep = _locate(text, [])
    message = f"is nested deeper than {MAX_DEPTH} levels"
    if deep is None:
        return JsonTextError([("", f"the text {message}")])
    path, at = deep
    return JsonTextError([(path, f"{message} ({_line_column(text, at)})")])


def _text(data: bytes) -> str:
    """The JSON text of a file's bytes: UTF-8, optionally after a byte order mark."""
    if len(data) > MAX_BYTES:
        raise JsonTextError(
            [("", f"the file is larger than {MAX_BYTES // 2**20} MiB ({MAX_BYTES} bytes)")]
        )
    if data.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")):
        problem = "the file is UTF-32 text (it starts with a UTF-32 byte order mark)"
        raise JsonTextError([("", f"{problem}: save it as UTF-8")])
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        problem = "the file is UTF-16 text (it starts with a UTF-16 byte order mark)"
        raise JsonTextError([("", f"{problem}: save it as UTF-8")])
    if b"\x00" in data:
        problem = f"the file holds a NUL byte at offset {data.index(0)}"
        raise JsonTextError([("", f"{problem}: it is not UTF-8 text (UTF-16?)")])
    data = data.removeprefix(b"\xef\xbb\xbf")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        column = error.start - data.rfind(b"\n", 0, error.start)
        where = f"byte 0x{data[error.start]:02X} at line {line}, column {column}"
        raise JsonTextError(
            [("", f"the file is not UTF-8 text: {where} (save it as UTF-8)")]
        ) from None
    if not text.strip():
        raise JsonTextError([("", "the file is empty")])
    return text


def decode_json(data: bytes) -> Any:
    """The document of UTF-8 JSON text (a UTF-8 byte order mark is allowed); raise
    JsonTextError naming each problem's JSON path, with its line and column where known."""
    text = _text(data)
    if _max_depth(text) > MAX_DEPTH:
        raise _too_deep(text)
    try:
        document = _DECODER.decode(text)
    except json.JSONDecodeError as error:
        message = f"invalid JSON at line {error.lineno} column {error.colno}: {error.msg}"
        raise JsonTextError([("", message)]) from None
    except RecursionError:  # _max_depth should have caught it; never a traceback regardless
        raise _too_deep(text) from None
    found = _found(document)
    if not found:
        return document
    located, _ = _locate(text, [f for f in found if f.path or f.key])
    problems = []
    for f in found:
        at = located.get((f.path, f.key))
        problems.append(
            (f.path, f.message if at is None else f"{f.message} ({_line_column(text, at)})")
        )
    raise JsonTextError(problems)


def read_bounded(path: Path) -> bytes:
    """The bytes of a file, reading at most one byte past ``MAX_BYTES`` (so ``/dev/zero`` or a
    huge file is refused by ``decode_json`` without being read whole). Raises OSError."""
    with path.open("rb") as stream:
        return stream.read(MAX_BYTES + 1)
