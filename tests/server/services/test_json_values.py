"""What a database can store of a JSON value: the fast decoding (orjson, then only the NULs
and the nesting checked) decodes what ``json`` decodes and finds what the full walk finds."""

from __future__ import annotations

import json
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from server.core.json_codec import decode_checked
from server.services.json_values import MAX_DEPTH, deeper_than, unstorable

_TEXT = st.text(alphabet=st.characters(codec="utf-8") | st.sampled_from(["\x00", "\ud800", "한"]))
_LEAVES = (
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | _TEXT
)
_VALUES = st.recursive(
    _LEAVES | st.integers(-(10**40), 10**40),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(_TEXT, inner, max_size=4),
    max_leaves=30,
)


def _nested(depth: int, leaf: Any) -> Any:
    value = leaf
    for level in range(depth):
        value = [value] if level % 2 else {"k": value}
    return value


def _text(value: Any) -> bytes:
    # As a client would send it: escapes for what ASCII cannot hold, NaN as Python writes it.
    return json.dumps(value).encode()


def _checked(text: bytes) -> tuple[Any, list[tuple[str, str]]]:
    """What the legacy route does with a body: decode, then walk only when it must."""
    value, clean = decode_checked(text)
    return value, [] if clean and not deeper_than(value) else unstorable(value, "answer")


@settings(max_examples=400, deadline=None)
@given(_VALUES)
def test_the_fast_decoding_decodes_and_finds_what_json_and_the_walk_do(value: Any) -> None:
    text = _text(value)
    decoded, problems = _checked(text)
    assert repr(decoded) == repr(json.loads(text))  # repr: NaN is not equal to itself
    assert problems == unstorable(json.loads(text), "answer")


def test_long_numbers_decode_as_json_decodes_them() -> None:
    """Integers beyond 64 bits stay exact (``json`` decodes them); long fraction digits, which
    orjson decodes, give the floats ``json`` gives."""
    for text, fast in (
        (b"[12345678901234567890, -9223372036854775809, 18446744073709551616]", False),
        (b"[0.00012345678901234567, -0.012345678901234568, 73.12345678901234]", True),
        (b"[1234567890123456789012.5, 12345678901234567890e-3, 1.23456789012345678901E+5]", True),
        (b'{"t": 0.000000000000000000001, "s": "a.1234567890123456789"}', True),
    ):
        value, clean = decode_checked(text)
        assert repr(value) == repr(json.loads(text)), text
        assert clean is fast, text  # "clean": orjson decoded it


def test_every_kind_of_unstorable_value_is_found_from_its_text() -> None:
    for value in (
        {"a": "x\x00y"},
        ["\udc80"],
        {"\ud800": 1},
        [1.5, float("nan")],
        {"t": float("inf")},
        json.loads("[1e999]"),
        _nested(MAX_DEPTH + 1, "deep"),
        _nested(MAX_DEPTH + 1, [2.5]),
    ):
        assert _checked(_text(value))[1], value
    for text in (
        b'["\\u0000"]',
        b'{"k": "\\uD834"}',
        b"[" + b"9" * 400 + b".0]",
        b'["\xed\xa0\x80"]',
    ):
        assert _checked(text)[1], text


def test_nesting_is_counted_as_the_walk_counts_it() -> None:
    for depth in (MAX_DEPTH - 1, MAX_DEPTH, MAX_DEPTH + 1, MAX_DEPTH + 2):
        leaves: tuple[Any, ...] = ("s", 1, None, True, 2.5, [], {})
        for leaf in leaves:
            value = _nested(depth, leaf)
            assert _checked(_text(value))[1] == unstorable(value, "answer"), (depth, leaf)
