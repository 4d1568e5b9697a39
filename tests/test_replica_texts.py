"""The replicas' and the demo's texts say what the participant has (issue 13): they mention
only keys the trial's key map binds, name a goal only in the colour the client draws it, and
point at no highlight the client does not draw.

A live trial's keys are computed as the server computes them (``server.services.live.trials``
and ``stimuli.smoke``): ``KeyMap.for_world`` over the world's control axes and its offered
actions, with the trial's ``keyMap``, plus the disambiguation request key the shared control
adds (``SharedControl.keys``). A page without a world (text, device check, calibration)
describes the trials to come: its texts are checked against every key of the experiment.
"""

from __future__ import annotations

import html
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

from server.core.experiment_file import TrialDefinition, load_experiment
from stimuli.interfaces.keyboard import KeyMap, normalise_key
from stimuli.registry import REGISTRY
from stimuli.worlds.base import offered_actions
from tests.support import REPO

EXPERIMENTS = sorted((REPO / "experiments").glob("*/Experiment.json"))

# The goal of every 2-D world (grid, differential drive, planar arm, point robot) is drawn in
# COLOURS.goal = "#2e9e4f", a green: client/src/live/renderer.ts:160 (goalFill, line 161).
GOAL_COLOUR_2D = "green"
# The 6-DoF arm draws each goal object in the colour of its scene entry (the spec's ``color``,
# "green" unless set): client/src/stimuli/robot-arm-6dof/arm6Canvas2d.ts:120 and
# arm6Scene.ts:86. A colour word is allowed there only before the name of a goal of that colour.
PER_GOAL_COLOUR = {"robot-arm-6dof"}
COLOUR_WORDS = [
    "red",
    "green",
    "blue",
    "yellow",
    "orange",
    "purple",
    "violet",
    "pink",
    "brown",
    "black",
    "white",
    "grey",
    "gray",
    "cyan",
    "magenta",
    "teal",
    "maroon",
]
# The fields a participant reads on a trial's page.
TEXT_FIELDS = ("title", "titles", "instructions", "prompt", "prompts", "text", "postText")
# Surveys' instructions ("from 0 to 100 in steps of 5") and questions are about answers, not keys.
NO_KEYS = {"survey", "post-experiment-questionnaire", "consent"}

NAMED_KEYS = {
    r"\bSpace( bar)?\b": (" ",),
    r"\bEnter\b": ("Enter",),
    r"\bTab\b": ("Tab",),
    r"\bEsc(ape)?\b": ("Escape",),
    r"\bPage ?Up\b": ("PageUp",),
    r"\bPage ?Down\b": ("PageDown",),
    r"\barrow keys\b": ("ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight"),
    r"\bup arrow\b": ("ArrowUp",),
    r"\bdown arrow\b": ("ArrowDown",),
    r"\bleft arrow\b": ("ArrowLeft",),
    r"\bright arrow\b": ("ArrowRight",),
}
DIGIT_KEYS = re.compile(r"\b(number|digit) keys?\b", re.IGNORECASE)
PRESS_DIGIT = re.compile(r"\b(?:press|key)\s+(\d)\b", re.IGNORECASE)
# A capital letter standing alone: W, "R and F", "(N)"; not part of a word such as 6-DoF.
LETTER = re.compile(r"(?<![\w-])([A-Z])(?![\w-])")


@dataclass(frozen=True)
class Page:
    """One trial's texts and what its participant has: bound keys, goal names and colours."""

    experiment: str
    trial_id: str
    stimulus_type: str
    texts: tuple[str, ...]
    keys: frozenset[str] | None  # None: not a live trial
    goals: tuple[tuple[str, str | None], ...]  # (name, colour the client draws)


def plain(text: str) -> str:
    return html.unescape(re.sub(r"<[^>]*>", " ", text))


def texts_of(raw: dict[str, Any]) -> tuple[str, ...]:
    out: list[str] = []
    for field in TEXT_FIELDS:
        value = raw.get(field)
        values = value if isinstance(value, list) else [value]
        out += [plain(v) for v in values if isinstance(v, str)]
    return tuple(out)


def live_keys(definition: TrialDefinition) -> tuple[frozenset[str], tuple[Any, ...]] | None:
    """The keys a live trial binds (as the server builds its key map) and its scene's goals."""
    spec = definition.spec
    entry = REGISTRY.get(spec.stimulusType)
    if entry is None or entry.world is None:
        return None
    world = entry.world(spec)
    world.reset(seed=0)
    overrides = getattr(spec, "keyMap", None)
    keymap = KeyMap.for_world(
        world.control_axes,
        offered_actions(world),
        overrides if isinstance(overrides, dict) else None,
    )
    keys = set(keymap.held) | set(keymap.pressed)
    shared = getattr(spec, "sharedControl", None)
    disambiguation = getattr(shared, "disambiguation", None)
    if disambiguation is not None:
        keys.add(normalise_key(disambiguation.requestKey))
    goals = world.scene().get("goals")
    return frozenset(keys), tuple(goals) if isinstance(goals, list) else ()


def pages(path: Path) -> list[Page]:
    experiment = load_experiment(path)
    out: list[Page] = []
    for trial_id, definition in experiment.trials.items():
        live = live_keys(definition)
        goals: tuple[tuple[str, str | None], ...] = ()
        if live is not None:
            per_goal = definition.spec.stimulusType in PER_GOAL_COLOUR
            goals = tuple(
                (
                    str(g.get("name") or ""),
                    str(g.get("color")) if per_goal else GOAL_COLOUR_2D,
                )
                for g in live[1]
                if isinstance(g, dict)
            )
        out.append(
            Page(
                path.parent.name,
                trial_id,
                definition.spec.stimulusType,
                texts_of(definition.raw),
                None if live is None else live[0],
                goals,
            )
        )
    return out


def mentioned_keys(text: str, goal_names: set[str]) -> Iterator[tuple[str, tuple[str, ...]]]:
    """(what the text says, the keys it means: any of them for "number keys")."""
    for pattern, keys in NAMED_KEYS.items():
        for match in re.finditer(pattern, text):
            for key in keys:
                yield match.group(0), (key,)
    for match in DIGIT_KEYS.finditer(text):
        yield match.group(0), tuple("0123456789")
    for match in PRESS_DIGIT.finditer(text):
        yield match.group(0), (match.group(1),)
    for match in LETTER.finditer(text):
        letter = match.group(1)
        if letter in goal_names:
            continue  # "goal C" names a goal, not a key
        if letter in "AI" and re.match(r" [a-z]", text[match.end() :]):
            continue  # the article or the pronoun
        yield letter, (normalise_key(letter),)


def key_problems(page: Page, bound: frozenset[str], goal_names: set[str]) -> list[str]:
    problems = []
    for text in page.texts:
        for said, keys in mentioned_keys(text, goal_names):
            if not any(key in bound for key in keys):
                problems.append(f"{page.trial_id}: says {said!r}, which no key of it binds: {text}")
    return problems


def colour_problems(page: Page, colours: set[str]) -> list[str]:
    """Colour words: in a 2-D world the drawn goal colour; in the 6-DoF arm only right
    before a goal of that colour; on a page without a world any colour the trials draw."""
    problems = []
    per_goal = page.stimulus_type in PER_GOAL_COLOUR
    colour_of = {name.lower(): colour for name, colour in page.goals}
    for text in page.texts:
        for match in re.finditer(r"\b(" + "|".join(COLOUR_WORDS) + r")\b", text, re.I):
            word = match.group(1).lower()
            if per_goal:
                after = re.match(r"\s+([\w-]+)", text[match.end() :])
                named = after.group(1).lower() if after else ""
                ok = colour_of.get(named) == word
            else:
                ok = word in colours
            if not ok:
                problems.append(
                    f"{page.trial_id}: says {match.group(0)!r}, a colour the client does not "
                    f"draw that goal in: {text}"
                )
    return problems


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.parent.name)
def test_texts_mention_only_keys_the_trial_binds(path: Path) -> None:
    all_pages = pages(path)
    every_key = frozenset().union(*(p.keys for p in all_pages if p.keys is not None))
    problems = []
    for page in all_pages:
        if page.stimulus_type in NO_KEYS:
            continue
        bound = every_key if page.keys is None else page.keys
        problems += key_problems(page, bound, {name for name, _ in page.goals})
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.parent.name)
def test_texts_name_goals_in_the_colour_the_client_draws(path: Path) -> None:
    all_pages = pages(path)
    drawn = {colour for p in all_pages for _, colour in p.goals if colour}
    problems = []
    for page in all_pages:
        if page.stimulus_type in NO_KEYS:
            continue
        problems += colour_problems(page, {GOAL_COLOUR_2D} if page.keys is not None else drawn)
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.parent.name)
def test_texts_point_at_no_highlight(path: Path) -> None:
    # The client highlights no target: the only mark on an object is the assistance's ring or
    # halo round the *inferred* goal (client/src/stimuli/robot-arm-6dof/arm6Canvas2d.ts,
    # haloItems; pointRobotRenderer.ts, drawInferredGoal), which may be the wrong one.
    problems = [
        f"{page.trial_id}: {text}"
        for page in pages(path)
        if page.keys is not None
        for text in page.texts
        if re.search(r"\bhighlight", text, re.I)
    ]
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("path", EXPERIMENTS, ids=lambda p: p.parent.name)
def test_a_named_target_is_named_by_its_drawn_label(path: Path) -> None:
    # The 6-DoF arm and the point robot write each goal's name beside it
    # (arm6Canvas2d.ts drawGoalLabels, pointRobotRenderer.ts label): a trial with a target
    # among several named goals names it, so the participant knows which one to reach.
    experiment = load_experiment(path)
    problems = []
    for trial_id, definition in experiment.trials.items():
        goals = getattr(definition.spec, "goals", None)
        target = getattr(definition.spec, "targetGoal", None)
        if not isinstance(goals, list) or len(goals) < 2 or not isinstance(target, int):
            continue
        name = getattr(goals[target], "name", None)
        texts = " ".join(texts_of(definition.raw))
        if name and not re.search(rf"\b{re.escape(name)}\b", texts):
            problems.append(f"{trial_id}: the target {name!r} is not named: {texts}")
    assert not problems, "\n".join(problems)
