"""What a database can store of a JSON value: the text-guided check finds exactly what the
full walk finds."""

from __future__ import annotations

import json
from typing import Any

from hypothesis import given, settings
from hypothesis import strategies as st

from server.services.json_values import MAX_DEPTH, unstorable, unstorable_parsed

_TEXT = st.text(alphabet=st.characters(codec="utf-8") | st.sampled_from(["\x00", "\ud800", "한"]))
_LEAVES = (
    st.none()
    | st.booleans()
    | st.integers(-(10**30), 10**30)
    | st.floats(allow_nan=True, allow_infinity=True)
    | _TEXT
)
_VALUES = st.recursive(
    _LEAVES,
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


@settings(max_examples=400, deadline=None)
@given(_VALUES)
def test_the_text_guided_check_finds_what_the_walk_finds(value: Any) -> None:
    text = _text(value)
    assert unstorable_parsed(json.loads(text), "answer", text) == unstorable(
        json.loads(text), "answer"
    )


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
        text = _text(value)
        assert unstorable_parsed(json.loads(text), "answer", text), value
    for text in (b'["\\u0000"]', b'{"k": "\\uD834"}', b"[" + b"9" * 400 + b".0]"):
        assert unstorable_parsed(json.loads(text), "answer", text), text


def test_nesting_is_counted_as_the_walk_counts_it() -> None:
    for depth in (MAX_DEPTH - 1, MAX_DEPTH, MAX_DEPTH + 1, MAX_DEPTH + 2):
        leaves: tuple[Any, ...] = ("s", 1, None, True, 2.5, [], {})
        for leaf in leaves:
            value = _nested(depth, leaf)
            text = _text(value)
            assert unstorable_parsed(value, "a", text) == unstorable(value, "a"), (depth, leaf)
