"""How a bot takes a trial of a stimulus type: the interface of ``stimuli/types/<type>/bot.py``.

Each type's ``bot`` module defines one ``BOT`` (a ``Bot``), named by its plugin
(``StimulusPlugin.bot``, loaded by ``StimulusPlugin.player``). The bot knows the type, not the
transport: ``server.live_bots`` drives a live trial over the websocket with the policy,
``server.simulate`` posts the answer of any other trial, and ``stimuli.checker`` runs the
policy in process.

- ``LivePolicy``: a live type's policy, (local world, scene, snapshot) -> (held key meanings
  ``"+x"``, pressed meanings ``"mode_next"``); a local copy of the world (restored from the
  snapshot) lets it plan, e.g. A* in a grid. ``Bot.policy`` makes a fresh one for each trial
  (a policy may keep what it worked out once for the trial).
- ``Answerer``: (the ``trial`` object of SessionState, a seeded rng, the distortion W or None)
  -> the response a bot posts, one the type's ``validate_response`` accepts.

The helpers below are what several types' bots share: holding keys along the axes still off
the goal, switching to a mode that moves one, noticing that held keys move nothing (``Stuck``),
plausible answers to questions and Sec. 4.3.1's delta-plus-uniform distortion.
"""

from __future__ import annotations

import json
import math
import random
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from stimuli.worlds.base import World

JSON = dict[str, Any]
#: Held keys that move nothing for this long (s) make a bot switch mode, as a person would.
STUCK_S = 1.0
#: How often an optional question is left unanswered.
OMIT_OPTIONAL_PROBABILITY = 0.3


class LivePolicy(Protocol):
    """(local world, scene, snapshot) -> (held meanings, pressed meanings)."""

    def __call__(
        self, world: World, scene: dict[str, Any], snapshot: dict[str, Any], /
    ) -> tuple[list[str], list[str]]: ...


class Answerer(Protocol):
    """(trial, rng, distortion) -> the response to post."""

    def __call__(
        self, trial: dict[str, Any], rng: random.Random, distortion: float | None, /
    ) -> Any: ...


@dataclass(frozen=True)
class Bot:
    """One type's bot: ``answer`` the response it posts when it does not drive the trial (every
    type has one; a live type's says it skipped), ``policy`` (live types) a fresh policy for
    each trial it drives."""

    answer: Answerer
    policy: Callable[[], LivePolicy] | None = None

    @classmethod
    def live(cls, policy: LivePolicy, answer: Answerer | None = None) -> Bot:
        """A live type whose policy keeps nothing between calls (one for every trial)."""
        return cls(answer=answer or skipped, policy=lambda: policy)


# --- live policies ----------------------------------------------------------------------------


def hold_along(errors: dict[str, float], tolerance: dict[str, float], axes: list[str]) -> list[str]:
    """``+a``/``-a`` for each of ``axes`` whose error is beyond its tolerance (steer at a goal)."""
    return [("+" if errors[a] > 0 else "-") + a for a in axes if abs(errors[a]) > tolerance[a]]


def switch_mode(
    scene: dict[str, Any], errors: dict[str, float], tolerance: dict[str, float]
) -> list[str]:
    """The press that moves on to an axis still off: ``mode_next`` where the paradigm offers
    it, else (direct switching: Fig. 5.5's buttons) ``mode:<k>`` of the mode holding the axis
    with the largest error relative to its tolerance."""
    offered = scene.get("mode_actions") or ["mode_next"]
    if "mode_next" in offered:
        return ["mode_next"]
    off = [a for a in errors if abs(errors[a]) > tolerance[a]]
    if not off:
        return []
    worst = max(off, key=lambda a: abs(errors[a]) / tolerance[a])
    for k, mode in enumerate(scene["modes"]):
        if worst in mode["axes"] and f"mode:{k}" in offered:
            return [f"mode:{k}"]
    return []


def where(snapshot: dict[str, Any]) -> str:
    """Where the robot is (its pose, hand or grid cell), for noticing that it does not move."""
    return json.dumps([snapshot.get(k) for k in ("pose", "hand", "human", "mode")])


@dataclass
class Stuck:
    """Notices held keys that move nothing (an assistance pulling the other way, a wall) for
    longer than ``STUCK_S``: then a bot does what a person would, try another mode."""

    last_where: str | None = None
    moved_at: float = 0.0

    def since(self, snapshot: dict[str, Any], held: Sequence[str], now: float) -> bool:
        """Whether the robot has not moved for ``STUCK_S`` under the held ``held``."""
        here = where(snapshot)
        if here != self.last_where or not held:
            self.last_where, self.moved_at = here, now
            return False
        return now - self.moved_at > STUCK_S

    def switched(self, now: float) -> None:
        """The bot switched mode at ``now``: the wait starts again."""
        self.moved_at = now


# --- answers ----------------------------------------------------------------------------------

_WORDS = ("robot", "smooth", "slow", "fast", "helpful", "clear", "moved", "goal", "easy", "hard")


def skipped(trial: dict[str, Any], rng: random.Random, distortion: float | None = None) -> Any:
    """The response to an active trial a bot does not drive (RemoteHRI's own client simulates
    it in the browser): the bot reports it skipped."""
    return {"skipped": True}


def answer_questions(
    trial: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> Any:
    """``{"answers": ...}`` for the trial's questions (``plausible_answers``)."""
    spec: dict[str, Any] = trial.get("spec") or {}
    return {"answers": plausible_answers(spec.get("questions") or [], rng)}


def watch_to_the_end(
    trial: dict[str, Any], rng: random.Random, distortion: float | None = None
) -> Any:
    """``answer_questions``, and the media (audio, video) played to the end."""
    response: dict[str, Any] = answer_questions(trial, rng)
    response["media"] = {"ended": True, "played_s": round(rng.uniform(1.0, 30.0), 2)}
    return response


def _text(rng: random.Random, words: int) -> str:
    return " ".join(rng.choice(_WORDS) for _ in range(words)).capitalize() + "."


def _number(question: dict[str, Any], rng: random.Random) -> int | float:
    """A number within ``min``..``max`` on the ``step`` grid (based at ``min``, else 0)."""
    given_min: float | None = question.get("min")
    given_max: float | None = question.get("max")
    step = question.get("step")
    initial = question.get("initial")
    if given_min is not None and given_max is not None:
        low, high = float(given_min), float(given_max)
    elif given_min is not None:
        low = float(given_min)
        high = low + 100.0
    elif given_max is not None:
        high = float(given_max)
        low = high - 100.0
    else:
        low = float(initial) if initial is not None else 0.0
        high = low + 100.0
    if not math.isfinite(high - low):
        # A range wider than the largest double: mix its ends (each term finite); every
        # double this large is a whole number, so any step divides it.
        t = rng.random()
        return low * (1 - t) + high * t
    if step is None or step <= 0:
        # Sliders and number fields move in whole units unless the range is narrower than one.
        step = 1.0 if high - low >= 1 else None
    if step is None:
        value = round(rng.uniform(low, high), 6)
    else:
        base = float(given_min) if given_min is not None else 0.0
        first = math.ceil((low - base) / step - 1e-9)
        last = math.floor((high - base) / step + 1e-9)
        value = low if first > last else base + rng.randint(first, last) * step
        # Rounding off the float noise of the step; past 1e15 a double has no decimals to
        # round (and round() overflows near the largest double).
        value = round(value, 10) if abs(value) < 1e15 else value
    value = min(max(value, low), high)
    return int(value) if value.is_integer() else value


def plausible_answer(question: dict[str, Any], rng: random.Random) -> Any:
    """An answer to one normalised question that its ``check_answer`` accepts."""
    kind = question.get("type", "text")
    options: list[Any] = list(question.get("options") or [])
    points = int(question.get("points") or 5)
    if kind == "text":
        return _text(rng, rng.randint(1, 3))
    if kind == "textarea":
        return _text(rng, rng.randint(4, 12))
    if kind in ("number", "slider"):
        return _number(question, rng)
    if kind in ("dropdown", "single"):
        return rng.choice(options)
    if kind == "multiple":
        chosen = set(rng.sample(range(len(options)), rng.randint(1, len(options))))
        return [option for i, option in enumerate(options) if i in chosen]
    if kind == "likert":
        return rng.randint(1, points)
    if kind == "likert-matrix":
        return {str(item["id"]): rng.randint(1, points) for item in question.get("items") or []}
    return _text(rng, 2)


def plausible_answers(questions: list[dict[str, Any]], rng: random.Random) -> dict[str, Any]:
    """``answers`` for a question list: every required question, optional ones only sometimes."""
    answers: dict[str, Any] = {}
    for question in questions:
        if not question.get("required", True) and rng.random() < OMIT_OPTIONAL_PROBABILITY:
            continue
        answers[str(question["id"])] = plausible_answer(question, rng)
    return answers


def distorted(phi: str, phis: Sequence[str], w: float, rng: random.Random) -> str:
    """phi_m for an intended ``phi``: ``phi`` with probability 1 - ``w``, else a uniform draw
    from ``phis`` (Sec. 4.3.1's delta-plus-uniform mixture)."""
    return rng.choice(list(phis)) if phis and w > 0 and rng.random() < w else phi


__all__ = [
    "JSON",
    "OMIT_OPTIONAL_PROBABILITY",
    "STUCK_S",
    "Answerer",
    "Bot",
    "LivePolicy",
    "Stuck",
    "answer_questions",
    "distorted",
    "hold_along",
    "plausible_answer",
    "plausible_answers",
    "skipped",
    "switch_mode",
    "watch_to_the_end",
    "where",
]
