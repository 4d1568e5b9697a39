"""Fitting a participant's p(phi_i | a) and p(phi_m | phi_i) from prompted trials
(dissertation Sec. 4.4.2).

The two protocols of Sec. 4.4.2 give prompt -> response pairs, each trial with a 5 s limit:

- internal model (Sec. 4.4.2.1): the participant is shown a task-level action a and selects the
  interface-level action phi they believe produces it: a ``PromptedTrial(a, phi)``;
- distortion model (Sec. 4.4.2.2): the participant is shown an interface-level action phi_i
  ("Soft Puff") and produces it through the interface; the measured phi_m is the response.

Each row is the Dirichlet posterior mean of the counts: p(o | c) = (n(c, o) + alpha) /
(n(c) + alpha |O|), additive smoothing with ``smoothing`` = alpha (alpha = 1 is Laplace's rule).
The default alpha = 0.5 is Jeffreys' prior for a categorical distribution: it keeps every
entry positive, so no measured action ever has zero likelihood in eq. 4.6, while pulling a
row less towards uniform than Laplace's rule does, which matters with the six prompts per
action of Sec. 4.4.2.1 (six correct answers give 0.76 with alpha = 0.5 over five outcomes,
0.64 with alpha = 1).

Timeouts (response ``None``): by default (``timeouts="none"``) they are an outcome of their
own, ``"none"``, as the time limit was there to capture the effect of time-induced stress
(Sec. 4.4.2.1): not recalling f, or not producing phi_i, within the limit is part of the
participant's behaviour, and dropping those trials would make the models look more reliable
than the participant is. In eq. 4.6 the ``"none"`` mass lowers the likelihood of every real
phi_m for the actions the participant often times out on, which is Bayes-consistent.
``timeouts="drop"`` discards them instead (counted in ``FittedModel.n_dropped``).

``UserCalibration`` bundles both fitted models with their counts and settings; its JSON is
meant to be stored with the session, so the same session can later build its
``UserModel`` (``UserCalibration.from_json(...).user_model()``) for the assistance.

What is fitted: only the final attempt's test trials of an ``interface-calibration`` response
(``final_attempt``). The protocol repeats training and test until the participant reaches a
minimum level of proficiency (Sec. 4.4.2.1), so the models describe the trained participant
(the internal model is "quasi-stationary" once trained); the earlier attempts measured a
participant still learning f, and the practice trials of the training phase were given with
feedback, so neither is fitted.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.mapping import NONE
from stimuli.interfaces.user_models import ConditionalModel, UserModel

TimeoutPolicy = Literal["none", "drop"]
IntArray = npt.NDArray[np.int64]
DEFAULT_SMOOTHING = 0.5
DEFAULT_TIMEOUTS: TimeoutPolicy = "none"


@dataclass(frozen=True)
class PromptedTrial:
    """One prompted trial: the ``prompt`` shown (a, or phi_i) and the ``response`` given
    (the selected phi, or the measured phi_m); ``None`` when the time limit ran out."""

    prompt: str
    response: str | None

    def to_json(self) -> dict[str, Any]:
        return {"prompt": self.prompt, "response": self.response}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> PromptedTrial:
        return cls(
            str(data["prompt"]), None if data.get("response") is None else str(data["response"])
        )


def final_attempt(response: Any) -> list[PromptedTrial]:
    """The prompted trials an ``interface-calibration`` response is fitted from: its final
    attempt's test trials, ``response["trials"]`` (the attempt that reached the proficiency
    criterion, or the last one allowed; equal to ``response["attempts"][-1]["trials"]``, and
    the only attempt of a response without ``attempts``). Earlier attempts and the practice
    trials of ``response["training"]`` are never fitted. Entries without a ``prompt`` are
    skipped; anything but a response object gives no trials."""
    trials = response.get("trials") if isinstance(response, dict) else None
    if not isinstance(trials, list):
        return []
    return [PromptedTrial.from_json(t) for t in trials if isinstance(t, dict) and "prompt" in t]


@dataclass(frozen=True, eq=False)
class FittedModel:
    """A ``ConditionalModel`` fitted from prompted trials, with the raw ``counts`` (rows =
    conditions, columns = outcomes, including ``"none"`` when timeouts are an outcome), the
    ``smoothing`` alpha, the timeout policy and how many trials were used or dropped."""

    model: ConditionalModel
    counts: IntArray
    smoothing: float
    timeouts: TimeoutPolicy
    n_trials: int
    n_dropped: int

    def to_json(self) -> dict[str, Any]:
        return {
            "model": self.model.to_json(),
            "counts": self.counts.tolist(),
            "smoothing": self.smoothing,
            "timeouts": self.timeouts,
            "n_trials": self.n_trials,
            "n_dropped": self.n_dropped,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> FittedModel:
        timeouts = data["timeouts"]
        if timeouts not in ("none", "drop"):
            raise ValueError(f"unknown timeout policy {timeouts!r}")
        return cls(
            ConditionalModel.from_json(data["model"]),
            np.array(data["counts"], dtype=np.int64),
            float(data["smoothing"]),
            timeouts,
            int(data["n_trials"]),
            int(data["n_dropped"]),
        )


def fit_conditional(
    trials: Iterable[PromptedTrial],
    conditions: Sequence[str],
    outcomes: Sequence[str],
    smoothing: float = DEFAULT_SMOOTHING,
    timeouts: TimeoutPolicy = DEFAULT_TIMEOUTS,
    name: str = "",
) -> FittedModel:
    """p(outcome | condition) from prompt/response counts with additive ``smoothing``.

    With ``timeouts="none"`` the outcome ``"none"`` is appended to ``outcomes`` (unless already
    there). A prompt outside ``conditions`` or a response outside the outcomes is a
    ``ValueError``: a protocol that prompts for something else is a bug, not data. With
    ``smoothing`` 0 a never-prompted condition is a ``ValueError`` (its row is undefined).
    """
    if not (math.isfinite(smoothing) and smoothing >= 0):
        raise ValueError(f"smoothing must be a non-negative number, not {smoothing}")
    if timeouts not in ("none", "drop"):
        raise ValueError(f"timeouts must be 'none' or 'drop', not {timeouts!r}")
    outs = tuple(outcomes)
    if timeouts == "none" and NONE not in outs:
        outs = (*outs, NONE)
    conds = tuple(conditions)
    counts = np.zeros((len(conds), len(outs)), dtype=np.int64)
    n_trials = n_dropped = 0
    for trial in trials:
        if trial.prompt not in conds:
            raise ValueError(f"prompt {trial.prompt!r} is not one of {list(conds)}")
        response = NONE if trial.response is None else trial.response
        if trial.response is None and timeouts == "drop":
            n_dropped += 1
            continue
        if response not in outs:
            raise ValueError(f"response {trial.response!r} is not one of {list(outs)}")
        counts[conds.index(trial.prompt), outs.index(response)] += 1
        n_trials += 1
    totals = counts.sum(axis=1, keepdims=True) + smoothing * len(outs)
    if np.any(totals == 0):
        empty = [conds[i] for i in np.flatnonzero(totals[:, 0] == 0)]
        raise ValueError(f"no trials for {empty} and no smoothing to fill their rows")
    matrix = (counts + smoothing) / totals
    model = ConditionalModel(conds, outs, matrix, name)
    return FittedModel(model, counts, float(smoothing), timeouts, n_trials, n_dropped)


def fit_internal_model(
    trials: Iterable[PromptedTrial],
    task_actions: Sequence[str],
    interface_actions: Sequence[str],
    smoothing: float = DEFAULT_SMOOTHING,
    timeouts: TimeoutPolicy = DEFAULT_TIMEOUTS,
) -> FittedModel:
    """p(phi_i | a) from Sec. 4.4.2.1's trials (prompt a, response the selected phi)."""
    return fit_conditional(
        trials, task_actions, interface_actions, smoothing, timeouts, "p(phi_i|a)"
    )


def fit_distortion_model(
    trials: Iterable[PromptedTrial],
    interface_actions: Sequence[str],
    smoothing: float = DEFAULT_SMOOTHING,
    timeouts: TimeoutPolicy = DEFAULT_TIMEOUTS,
) -> FittedModel:
    """p(phi_m | phi_i) from Sec. 4.4.2.2's trials (prompt phi_i, response the measured
    phi_m)."""
    return fit_conditional(
        trials, interface_actions, interface_actions, smoothing, timeouts, "p(phi_m|phi_i)"
    )


@dataclass(frozen=True, eq=False)
class UserCalibration:
    """A participant's two fitted models (Sec. 4.4.2), stored with the session as JSON."""

    internal: FittedModel
    distortion: FittedModel

    def user_model(self) -> UserModel:
        """The ``UserModel`` for eq. 4.6.

        If p(phi_i | a) has the outcome ``"none"`` (a timeout: nothing intended in time),
        p(phi_m | phi_i) gets the condition ``"none"`` with all its mass on a measured
        ``"none"`` (nothing intended, nothing measured), adding ``"none"`` to the measured
        actions if needed. The distortion model's conditions are then reordered to follow
        the internal model's outcomes.
        """
        internal = self.internal.model
        distortion = self.distortion.model
        outcomes = distortion.outcomes
        rows = {c: distortion.row(c) for c in distortion.conditions}
        if NONE in internal.outcomes and NONE not in rows:
            if NONE not in outcomes:
                outcomes = (*outcomes, NONE)
                rows = {c: np.append(row, 0.0) for c, row in rows.items()}
            silent = np.zeros(len(outcomes))
            silent[outcomes.index(NONE)] = 1.0
            rows[NONE] = silent
        missing = [phi for phi in internal.outcomes if phi not in rows]
        if missing:
            raise ValueError(f"p(phi_m|phi_i) was not fitted for the intended actions {missing}")
        matrix = np.array([rows[phi] for phi in internal.outcomes])
        return UserModel(
            internal, ConditionalModel(internal.outcomes, outcomes, matrix, distortion.name)
        )

    def to_json(self) -> dict[str, Any]:
        return {"internal": self.internal.to_json(), "distortion": self.distortion.to_json()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> UserCalibration:
        return cls(
            FittedModel.from_json(data["internal"]), FittedModel.from_json(data["distortion"])
        )


def calibrate(
    internal_trials: Iterable[PromptedTrial],
    distortion_trials: Iterable[PromptedTrial],
    task_actions: Sequence[str],
    interface_actions: Sequence[str],
    smoothing: float = DEFAULT_SMOOTHING,
    timeouts: TimeoutPolicy = DEFAULT_TIMEOUTS,
) -> UserCalibration:
    """Both of Sec. 4.4.2's fits with the same smoothing and timeout policy."""
    return UserCalibration(
        fit_internal_model(internal_trials, task_actions, interface_actions, smoothing, timeouts),
        fit_distortion_model(distortion_trials, interface_actions, smoothing, timeouts),
    )
