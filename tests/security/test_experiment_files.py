"""Hostile Experiment.json files: a seeded mutation fuzz over every real file, and every
hostile-but-valid file served on PostgreSQL.

The loader either accepts a file or raises ExperimentFileError whose problems each name a JSON
path into the file; no other exception, ever. Values nothing can store (NaN, 1e999, integers
past a double, lone surrogates, NUL, duplicated keys, nesting past 64) are refused at the path
where they were put.
"""

from __future__ import annotations

import copy
import json
import math
import os
import random
import re
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import pytest

from server.core.experiment_file import (
    ExperimentFileError,
    load_experiment,
    parse_experiment,
    parse_experiment_bytes,
)
from stimuli.json_path import child_path
from tests.support import REPO, Participant, new_postgres_database, remotehri_files, running_server

SOURCES = remotehri_files() + sorted((REPO / "experiments").glob("**/Experiment.json"))
# Of each kind per file: 13 files x 2 kinds x 15 = 390 in all, a few seconds; set
# REMOTEHRI_FUZZ_MUTATIONS=300 for a deeper run (about two minutes).
MUTATIONS = int(os.environ.get("REMOTEHRI_FUZZ_MUTATIONS", "15"))


def _nested(levels: int, leaf: Any, wrap: Callable[[Any], Any]) -> Any:
    for _ in range(levels):
        leaf = wrap(leaf)
    return leaf


# Values put in place of a random value of the decoded document.
ODD_VALUES: list[Any] = [
    None,
    True,
    0,
    -1,
    2**53 + 1,
    2**63,
    10**400,
    -(10**5000),
    1.7976931348623157e308,
    -1e308,
    5e-324,
    -0.0,
    math.nan,
    math.inf,
    -math.inf,
    "",
    "x" * 100_000,
    "NaN",
    "-Infinity",
    "1e999",
    "1" * 400,
    "1" * 5000,
    "-0x1p1024",
    "a\x00b",
    "\ud800",
    "\udfff\ud800",
    "\U0001f4a5\u202e\u2028",
    "<script>alert(1)</script>",
    [],
    {},
    [1] * 10_000,
    _nested(100, 0, lambda x: [x]),
    _nested(70, 0, lambda x: {"a": x}),
    {"stimulusType": "grid-world"},
    {"\x00": 1},
    {"\ud800": 1},
    {"$ref": "#", "__proto__": {"polluted": True}, "": None},
    (1, 2),
]

# Text put in place of a random value of the file, and a fragment of the error it must get.
REFUSED_TEXT = {
    "NaN": "NaN is not JSON",
    "Infinity": "Infinity is not JSON",
    "-Infinity": "-Infinity is not JSON",
    "1e999": "is too large",
    "-1E+400": "is too large",
    "1" * 5000: "(5000 digits) is too large",
    "-" + "9" * 310: "(310 digits) is too large",
    '"\\ud800"': "half of a UTF-16 surrogate pair",
    '"ok \\udc00 no"': "half of a UTF-16 surrogate pair",
    '"a\\u0000"': "contains a NUL character",
    '{"k\\u0000": 1}': "the key contains a NUL character",
    "[" * 2000 + "]" * 2000: "is nested deeper than 64 levels",
    '{"a":' * 80 + "1" + "}" * 80: "is nested deeper than 64 levels",
}
ACCEPTED_TEXT = [
    "1.7976931348623157e308",
    "-5e-324",
    "1e-99999",
    "-0",
    "9" * 308,
    '"\\ud83d\\ude00"',
    '"\\u2028\\u2029\\u0001\\u001f"',
    "[" * 40 + "]" * 40,
]
PLACEHOLDER = "\x01placeholder\x01"
DUPLICATE = "\x01duplicate\x01"


def _places(value: Any, path: str = "") -> list[tuple[str, Any, Any]]:
    """Every (path, container, key or index) of a decoded document, in document order."""
    places: list[tuple[str, Any, Any]] = []
    if isinstance(value, dict):
        for key, item in value.items():
            at = child_path(path, key)
            places.append((at, value, key))
            places += _places(item, at)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            at = f"{path}[{i}]"
            places.append((at, value, i))
            places += _places(item, at)
    return places


def _objects(value: Any, path: str = "") -> list[tuple[str, dict[str, Any]]]:
    """Every non-empty object of a decoded document with its path."""
    found = [(path, value)] if isinstance(value, dict) and value else []
    return found + [
        (at, container[key])
        for at, container, key in _places(value, path)
        if isinstance(container[key], dict) and container[key]
    ]


_STEP = re.compile(r'\.?([A-Za-z_$][A-Za-z0-9_$-]*)|\[(\d+)\]|\[("(?:[^"\\]|\\.)*")\]')


def _resolves(document: Any, path: str) -> bool:
    """Whether ``path`` names a place in ``document``: every step but the last must exist (the
    last may be a key the file is missing, and any step may go into injected text)."""
    steps: list[str | int] = []
    at = 0
    while at < len(path):
        match = _STEP.match(path, at)
        if match is None:
            return False
        name, index, quoted = match.groups()
        steps.append(int(index) if index else json.loads(quoted) if quoted else name)
        at = match.end()
    node = document
    for i, step in enumerate(steps):
        if node == PLACEHOLDER:
            return True  # the rest of the path is inside the injected text
        in_object = isinstance(node, dict) and isinstance(step, str) and step in node
        if in_object or (isinstance(node, list) and isinstance(step, int) and step < len(node)):
            node = node[step]
        else:
            return i == len(steps) - 1
    return True


def _check(load: Callable[[], Any], document: Any, what: str) -> ExperimentFileError | None:
    """Load; the error if refused (each problem naming a place in ``document``)."""
    try:
        load()
    except ExperimentFileError as error:
        assert error.problems, what
        for path, message in error.problems:
            assert isinstance(path, str) and isinstance(message, str) and message, (what, path)
            assert _resolves(document, path), f"{what}: {path!r} is not a path of the file"
            message.encode("utf-8")  # printable: no lone surrogates in what the CLI prints
        return error
    return None


def _mutate_document(document: Any, rng: random.Random) -> str:
    """Drop a random key (or item) or put an odd value there; a description of what it did."""
    places = _places(document)
    if not places:
        return "nothing left to change"
    path, container, key = rng.choice(places)
    if rng.random() < 0.3:
        del container[key]
        return f"dropped {path}"
    value = copy.deepcopy(rng.choice(ODD_VALUES))
    container[key] = value
    if isinstance(value, int) and value.bit_length() > 64:
        return f"{path} = an integer of {value.bit_length()} bits"
    return f"{path} = {type(value).__name__} {str(value)[:40]!r}"


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_mutated_documents_are_accepted_or_refused_with_paths(source: Path) -> None:
    original = json.loads(source.read_text())
    for i in range(MUTATIONS):
        rng = random.Random(f"{source.parent.name}/{source.name}:document:{i}")
        document = json.loads(json.dumps(original))
        changes = [_mutate_document(document, rng) for _ in range(rng.randint(1, 3))]
        what = f"{source.name} #{i}: {'; '.join(changes)}"
        _check(partial(parse_experiment, document, "fuzz"), document, what)


def _inject(original: Any, rng: random.Random) -> tuple[bytes, Any, str, str | None]:
    """A file with hostile text at a random place: (bytes, the document it encodes as far as
    paths go, the path injected at, the error fragment it must get or None if it may pass)."""
    document = json.loads(json.dumps(original))
    kind = rng.random()
    if kind < 0.15:
        path, target = rng.choice(_objects(document))
        key = rng.choice(list(target))
        items = list(target.items())
        target.clear()
        target.update({DUPLICATE: None, **dict(items)})
        text = json.dumps(document).replace(
            json.dumps(DUPLICATE) + ": null", f"{json.dumps(key)}: {rng.choice(['1', 'null'])}"
        )
        target.pop(DUPLICATE)
        return text.encode(), document, path, f"the key {json.dumps(key)} appears twice"
    if kind < 0.25:  # cut short or one byte changed: broken JSON, or by luck still valid
        data = json.dumps(document).encode()
        at = rng.randrange(len(data))
        if rng.random() < 0.5:
            return data[:at], document, "", None
        return data[:at] + bytes([rng.randrange(256)]) + data[at + 1 :], document, "", None
    path, container, key = rng.choice(_places(document))
    container[key] = PLACEHOLDER
    if rng.random() < 0.8:
        fragment: str | None = rng.choice(list(REFUSED_TEXT))
        assert fragment is not None
        inserted, expected = fragment, REFUSED_TEXT[fragment]
    else:
        inserted, expected = rng.choice(ACCEPTED_TEXT), None
    text = json.dumps(document).replace(json.dumps(PLACEHOLDER), inserted)
    return text.encode(), document, path, expected


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_hostile_text_is_refused_where_it_was_put(source: Path) -> None:
    original = json.loads(source.read_text())
    for i in range(MUTATIONS):
        rng = random.Random(f"{source.parent.name}/{source.name}:text:{i}")
        data, document, path, expected = _inject(original, rng)
        what = f"{source.name} #{i}: {expected or 'text'} at {path!r}"
        error = _check(partial(parse_experiment_bytes, data, "fuzz"), document, what)
        if expected is None:
            continue
        assert error is not None, f"{what}: accepted"
        assert any(
            p.startswith(path) and expected in m and "(line 1, column " in m
            for p, m in error.problems
        ), f"{what}: {error.problems}"


# Files validate accepts though they are odd: each must be served on PostgreSQL too.
def _trial(**extra: Any) -> dict[str, Any]:
    return {"stimulusType": "text-display", "text": "hello", **extra}


HOSTILE_BUT_VALID: dict[str, Any] = {
    "numbers": _trial(
        big=1.7976931348623157e308,
        tiny=5e-324,
        negative_zero=-0.0,
        integer=10**300,
        exact=2**53 + 1,
    ),
    "text": _trial(
        text="\U0001f600 caf\u00e9 \u202eevil\u202c \u2028\u2029 \x01\x1f\x7f <script>x</script>",
        instructions="<img src=x onerror=alert(1)>" * 1000,
        long="x" * 2_000_000,
    ),
    "keys": _trial(
        **{"": 1, "a.b": 2, "$ref": "#", "__proto__": {"x": 1}, "k\u00e9y \U0001f511": 3}
    ),
    # The top object, blocks, the block, trials and the trial are five levels: 64 in all.
    "deep": _trial(extra=_nested(29, ["leaf"], lambda x: {"a": [x]})),
    "slider": {
        "stimulusType": "survey",
        "questions": [
            {"id": "far", "type": "slider", "text": "?", "min": -1.7e308, "max": 1.7e308},
            {"id": "edge", "type": "slider", "text": "?", "min": -1.7e308, "max": -1.7e308},
        ],
    },
    "many": _trial(items=list(range(50_000))),
}
ANSWERS = {"slider": {"answers": {"far": 1.7e308, "edge": -1.7e308}}}
# Each was accepted and crashed `serve` on PostgreSQL (JSONB refuses NaN, NUL, lone surrogates).
REFUSED_FOR_POSTGRES: dict[str, Any] = {
    "nan": _trial(value=math.nan),
    "nul": _trial(text="a\x00b"),
    "surrogate": _trial(text="\ud800"),
}


def _file(folder: Path, name: str, trial: dict[str, Any], bom: bool) -> Path:
    path = folder / f"{name}.json"
    text = json.dumps({"slug": name, "blocks": [{"trials": [trial, _trial()]}]})
    path.write_bytes((b"\xef\xbb\xbf" if bom else b"") + text.encode("utf-8", "surrogatepass"))
    return path


@pytest.mark.postgres
def test_every_file_validate_accepts_is_served_on_postgresql(tmp_path: Path) -> None:
    files = {
        name: _file(tmp_path, name, trial, bom=i % 2 == 0)
        for i, (name, trial) in enumerate({**HOSTILE_BUT_VALID, **REFUSED_FOR_POSTGRES}.items())
    }
    accepted = []
    for name, path in files.items():
        try:
            load_experiment(path)
        except ExperimentFileError:
            continue
        accepted.append(name)
    assert accepted == list(HOSTILE_BUT_VALID)
    with running_server([files[n] for n in accepted], new_postgres_database()) as server:
        for name in accepted:
            participant = Participant(server.url, name)
            assert participant.start().status_code == 200
            first = participant.state()["trial"]
            assert first["trial_id"] == "blocks[0].trials[0]"
            answer = ANSWERS.get(name, {})
            stored = participant.post(first, answer)
            assert stored.status_code == 200, stored.text
            assert participant.state()["trial"]["trial_id"] == "blocks[0].trials[1]"
        served = Participant(server.url, "text")
        served.start()
        assert served.state()["trial"]["spec"]["text"] == HOSTILE_BUT_VALID["text"]["text"]
