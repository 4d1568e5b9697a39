"""Two tidy tables of chapter 4's user models, for the export (``server.services.export``).

- ``prompts``: one row per prompted trial of every ``interface-calibration`` result
  (Sec. 4.4.2): its protocol, the attempt and phase it belongs to (``training`` with feedback,
  or ``test``), its position, the prompt, the answer (empty for a timeout), whether it was
  right (internal model: the true mapping f's phi for a; input distortion: the prompted phi
  itself) and whether the fit used it (the final attempt's test trials only).
- ``user_models``: one row per cell of p(phi_i | a) and p(phi_m | phi_i) of every finished live
  trial with ``sharedControl.interface``, as that trial ran: ``fitted`` says whether the matrix
  came from the session's calibration results or from the spec's delta-plus-uniform mixture.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from sqlalchemy.orm import Session

from server.services.catalog import Catalog
from server.services.stored_results import experiment_results, hooks_of, producing_types

PROMPT_COLUMNS = [
    "session_id",
    "trial_index",
    "trial_id",
    "protocol",
    "device",
    "attempt",
    "phase",
    "position",
    "prompt",
    "response",
    "correct",
    "rt_ms",
    "fitted",
]
USER_MODEL_COLUMNS = [
    "session_id",
    "trial_index",
    "trial_id",
    "model",
    "name",
    "fitted",
    "condition",
    "outcome",
    "p",
]


def _attempts(response: dict[str, Any]) -> list[list[Any]]:
    """Every attempt's test trials; a response of the older shape (``trials`` only) is one."""
    attempts = response.get("attempts")
    if isinstance(attempts, list) and attempts:
        return [a.get("trials", []) if isinstance(a, dict) else [] for a in attempts]
    trials = response.get("trials")
    return [trials if isinstance(trials, list) else []]


def prompt_rows(db: Session, catalog: Catalog, slug: str) -> Iterator[dict[str, Any]]:
    """One row per prompted trial of every calibration result (module docstring)."""
    calibrating = producing_types(lambda hooks: hooks.calibration)
    for result, session in experiment_results(db, slug):
        if result.trial_type not in calibrating or not isinstance(result.response, dict):
            continue
        experiment = catalog.readable_version(db, result.experiment_version)
        definition = None if experiment is None else experiment.trials.get(result.trial_id)
        if definition is None:
            continue
        calibrates = hooks_of(definition.spec).calibration
        spec = calibrates(definition.spec) if calibrates is not None else None
        if spec is None:
            continue
        base = {
            "session_id": session.id,
            "trial_index": result.trial_index,
            "trial_id": result.trial_id,
            "protocol": spec.protocol,
            "device": spec.device,
        }
        attempts = _attempts(result.response)
        training = result.response.get("training")
        practice = training if isinstance(training, list) else []
        for attempt in range(len(attempts)):
            before = [t for t in practice if isinstance(t, dict) and t.get("attempt") == attempt]
            phases = (("training", before, False), ("test", attempts[attempt], True))
            for phase, trials, is_test in phases:
                for position, trial in enumerate(t for t in trials if isinstance(t, dict)):
                    prompt, answer = trial.get("prompt"), trial.get("response")
                    yield {
                        **base,
                        "attempt": attempt,
                        "phase": phase,
                        "position": position,
                        "prompt": prompt,
                        "response": answer,
                        "correct": answer is not None
                        and answer == spec.correct_answer(str(prompt)),
                        "rt_ms": trial.get("rt_ms"),
                        "fitted": is_test and attempt == len(attempts) - 1,
                    }


def user_model_rows(db: Session, catalog: Catalog, slug: str) -> Iterator[dict[str, Any]]:
    """One row per cell of the user models every assisted live trial ran with."""
    for result, session in experiment_results(db, slug):
        response = result.response if isinstance(result.response, dict) else {}
        assistance = response.get("assistance")
        layer = assistance.get("interface") if isinstance(assistance, dict) else None
        if not isinstance(layer, dict):
            continue
        fitted = layer.get("fitted")
        models = layer.get("user")
        if not isinstance(fitted, dict) or not isinstance(models, dict):
            continue
        for model, table in models.items():
            for i, condition in enumerate(table["conditions"]):
                for j, outcome in enumerate(table["outcomes"]):
                    yield {
                        "session_id": session.id,
                        "trial_index": result.trial_index,
                        "trial_id": result.trial_id,
                        "model": model,
                        "name": table["name"],
                        "fitted": bool(fitted.get(model, False)),
                        "condition": condition,
                        "outcome": outcome,
                        "p": table["matrix"][i][j],
                    }
