"""Warnings about an Experiment.json that loads but holds likely mistakes.

RemoteHRI keeps unknown keys, so a misspelt key (``shuffleBlock``, ``goalLocationx``) is not an
error: it is silently ignored and the experiment runs with the default. These checks name such
keys with the known key they most resemble, and booleans written as strings (RemoteHRI reads
any non-empty string as true). ``remotehri validate --strict`` turns them into errors.
"""

from __future__ import annotations

import difflib
import functools
import re
import types
import typing
from collections.abc import Iterable
from typing import Any

from pydantic import AliasChoices, AliasPath, BaseModel, ValidationInfo

from stimuli.json_path import child_path

#: A misspelling must be at least this similar to a known key (difflib's ratio): one letter
#: more, less or swapped in a key of ten letters or more. Keys far from every known key (a
#: researcher's own ``trial_type``, ``goal_img``) are kept without a word.
SIMILARITY = 0.85

#: The strings this platform reads as true or false (pydantic's); RemoteHRI reads every
#: non-empty string as true.
TRUE_STRINGS = frozenset({"true", "yes", "y", "on", "t", "1"})
FALSE_STRINGS = frozenset({"false", "no", "n", "off", "f", "0"})

Problem = tuple[str, str]


def _normalised(key: str) -> str:
    return re.sub(r"[_\-\s]", "", key).lower()


def known_keys(model: type[BaseModel]) -> frozenset[str]:
    """The top-level keys a model reads: field names, their aliases, and legacy keys."""
    return _known_keys(model)


@functools.cache
def _known_keys(model: type[BaseModel]) -> frozenset[str]:
    keys: set[str] = set()
    for name, info in model.model_fields.items():
        keys.add(name)
        if info.alias:
            keys.add(info.alias)
        alias = info.validation_alias
        choices = alias.choices if isinstance(alias, AliasChoices) else [alias]
        for choice in choices:
            if isinstance(choice, str):
                keys.add(choice)
            elif isinstance(choice, AliasPath) and isinstance(choice.path[0], str):
                keys.add(choice.path[0])
    legacy = getattr(model, "legacy_paths", None)
    if isinstance(legacy, dict):
        keys.update(str(key) for key in legacy.values())
    return frozenset(keys)


def _swapped(a: str, b: str) -> bool:
    """Whether ``a`` is ``b`` with two neighbouring letters swapped (``widht``, ``titel``)."""
    if len(a) != len(b) or len(a) < 4:
        return False
    diff = [i for i, (x, y) in enumerate(zip(a, b, strict=True)) if x != y]
    if len(diff) != 2 or diff[1] != diff[0] + 1:
        return False
    i, j = diff
    return a[i] == b[j] and a[j] == b[i]


def suggestion(key: str, known: Iterable[str]) -> str | None:
    """The known key ``key`` is most likely a misspelling of, or None: the same but for case
    and ``_``/``-`` (``goalLocationx``), two neighbouring letters swapped (``widht``), or
    difflib's closest match above SIMILARITY (``shuffleBlock``)."""
    known = sorted(known)
    if key in known:
        return None
    normal = _normalised(key)
    for candidates in (
        [k for k in known if _normalised(k) == normal],
        [k for k in known if _swapped(normal, _normalised(k))],
        difflib.get_close_matches(key, known, n=1, cutoff=SIMILARITY),
    ):
        if candidates:
            return candidates[0]
    lowered = {k.lower(): k for k in known}
    close = difflib.get_close_matches(normal, lowered, n=1, cutoff=SIMILARITY)
    return lowered[close[0]] if close else None


def key_warnings(raw: dict[str, Any], known: Iterable[str], path: str) -> list[Problem]:
    """A warning for each key of ``raw`` that looks like a misspelt known key."""
    known = frozenset(known)
    problems = []
    for key in raw:
        if key in known:
            continue
        match = suggestion(key, known)
        if match is not None:
            also = f" (the object also has {match!r})" if match in raw else ""
            problems.append(
                (
                    child_path(path, key),
                    f"unknown key, kept but not read: did you mean {match!r}?{also}",
                )
            )
    return problems


def string_boolean(value: str, info: ValidationInfo | None = None) -> bool:
    """A flag written as a string: ``"true"``/``"yes"`` read as true (with a warning, see
    ``boolean_warnings``); anything else is refused, since RemoteHRI reads every non-empty
    string as true, ``"false"`` and ``"no"`` included. A stored version (``context``
    ``{"stored": True}``) keeps the reading it was served with."""
    word = value.strip().lower()
    if word in TRUE_STRINGS:
        return True
    if word in FALSE_STRINGS:
        if info is not None and isinstance(info.context, dict) and info.context.get("stored"):
            return False
        raise ValueError(
            f"is the string {value!r}, not a boolean: RemoteHRI reads any non-empty string as "
            f"true (so {value!r} would mean true); write true or false"
        )
    raise ValueError(f"is the string {value!r}, not a boolean; write true or false")


def boolean_warning(value: Any) -> str | None:
    """The warning for a flag written as a string that both readers take as true."""
    if isinstance(value, str) and value.strip().lower() in TRUE_STRINGS:
        return (
            f"is the string {value!r}, not a boolean (read as true, as RemoteHRI reads any "
            "non-empty string); write true or false"
        )
    return None


def _is_bool(annotation: Any) -> bool:
    if annotation is bool:
        return True
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        return args == [bool]
    return False


@functools.cache
def boolean_fields(model: type[BaseModel]) -> frozenset[str]:
    """The keys of a model whose value is a boolean (with their aliases)."""
    keys: set[str] = set()
    for name, info in model.model_fields.items():
        if _is_bool(info.annotation):
            keys.add(name)
            if info.alias:
                keys.add(info.alias)
    return frozenset(keys)


def trial_boolean_warnings(raw: dict[str, Any], model: type[BaseModel], path: str) -> list[Problem]:
    """Trial flags written as strings: this platform reads ``"false"`` as false, RemoteHRI as
    true, so the two disagree on what the participant sees."""
    problems = []
    for key in sorted(boolean_fields(model)):
        value = raw.get(key)
        if isinstance(value, str):
            word = value.strip().lower()
            where = child_path(path, key)
            if word in FALSE_STRINGS:
                problems.append(
                    (
                        where,
                        f"is the string {value!r}, not a boolean: read here as false, but "
                        "RemoteHRI reads any non-empty string as true; write true or false",
                    )
                )
            elif (message := boolean_warning(value)) is not None:
                problems.append((where, message))
    return problems


def _submodel(annotation: Any) -> tuple[type[BaseModel], bool] | None:
    """The model a field holds (``True``: a list of them), through ``Optional`` and
    ``Annotated``; None for anything else (a union of several models is not guessed)."""
    while typing.get_origin(annotation) is typing.Annotated:
        annotation = typing.get_args(annotation)[0]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(annotation) if a is not type(None)]
        if len(args) != 1:
            return None
        return _submodel(args[0])
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation, False
    if typing.get_origin(annotation) is list:
        (item,) = typing.get_args(annotation) or (None,)
        inner = _submodel(item)
        if inner is not None and not inner[1]:
            return inner[0], True
    return None


def _forbids_extra(model: type[BaseModel]) -> bool:
    return model.model_config.get("extra") == "forbid"


def nested_key_warnings(
    raw: dict[str, Any], model: type[BaseModel], path: str, hints: dict[str, str] | None = None
) -> list[Problem]:
    """Misspelt keys inside the objects a model nests (``humanAgent``, ``questions[2]``,
    ``sharedControl.arbitration``), with their full JSON path. A nested model that refuses
    unknown keys reports them as errors; its suggestions go into ``hints`` (path -> key)."""
    problems: list[Problem] = []
    for name, info in model.model_fields.items():
        inner = _submodel(info.annotation)
        if inner is None:
            continue
        sub, many = inner
        key = info.alias if info.alias and info.alias in raw else name
        value = raw.get(key)
        where = child_path(path, key)
        items = (
            [(f"{where}[{i}]", v) for i, v in enumerate(value)]
            if many and isinstance(value, list)
            else [(where, value)]
            if not many
            else []
        )
        for item_path, item in items:
            if not isinstance(item, dict):
                continue
            known = known_keys(sub)
            if not _forbids_extra(sub):
                problems += key_warnings(item, known, item_path)
            elif hints is not None:
                for k in item:
                    if (match := suggestion(k, known)) is not None:
                        hints[child_path(item_path, k)] = match
            problems += nested_key_warnings(item, sub, item_path, hints)
    return problems


def trial_findings(spec: BaseModel, path: str) -> tuple[list[Problem], list[Problem]]:
    """``(errors, warnings)``: whether anyone can finish the trial (its type's
    ``finishability``, ``stimuli.types.finishability``)."""
    from stimuli.registry import REGISTRY
    from stimuli.specs.base import TrialSpec

    if not isinstance(spec, TrialSpec):
        return [], []
    check = REGISTRY[spec.stimulusType].finishability_check
    return check(spec, path) if check is not None else ([], [])
