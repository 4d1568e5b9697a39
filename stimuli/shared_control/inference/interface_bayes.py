"""Recursive Bayesian goal inference from interface-level actions (Sec. 6.4.2, eqs. 6.4-6.7).

The autonomy observes the measured interface-level action phi_m^t in the discrete state s^t
(Fig. 6.1) and updates its belief b_g^t over the goals:

    b_g^t = eta [sum_{g^{t-1}} b_g^{t-1} p(g^t | g^{t-1})]
                sum_{a^t} sum_{phi_i^t} p(phi_m^t | phi_i^t) p(phi_i^t | a^t) p(a^t | s^t, g^t)

(eq. 6.6; eq. 6.7 without the bracket's goal transitions, p(g^t | g^{t-1}) a delta). The
likelihood p(phi_m | g, s) marginalises the human's task-level action a from the policy
p(a | s, g) of eq. 6.1 (``stimuli.shared_control.autonomy.mdp``) through the user's internal
model p(phi_i | a) and the input distortion model p(phi_m | phi_i)
(``stimuli.interfaces.user_models.UserModel``, the same models as eq. 4.6 of chapter 4).
It is a different likelihood from chapter 5's ``RecursiveBayes``, which scores the direction
of a continuous command.

``interface_likelihoods`` computes p(phi_m | g, s) for every goal, state and phi_m at once,
(n_g, |S|, |Phi_m|) = p(a | s, g) @ p(phi_m | a) with p(phi_m | a) = p(phi_i | a) @
p(phi_m | phi_i) (eq. 4.3); ``InterfaceBayes`` holds it (once per trial, after value
iteration) and updates the belief with one row per measured action. The disambiguation
metric of Sec. 6.4.3 (``stimuli.shared_control.disambiguation.information``) uses the same
array.

Edge cases: ``None`` or ``"none"`` (no interface-level action measured; unless the user
model has ``"none"`` as an outcome) applies only the goal transitions; a phi_m to which every
goal with belief mass gives probability 0 (impossible under the model) leaves the predicted
belief unchanged and is counted in ``unexplained``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.mapping import NONE
from stimuli.interfaces.user_models import UserModel

FloatArray = npt.NDArray[np.float64]
JSON = dict[str, Any]


def task_aligned(user: UserModel, actions: Sequence[str]) -> FloatArray:
    """p(phi_i | a) with its rows in the order of ``actions`` (the MDP's A), (|A|, |Phi_i|)."""
    try:
        rows = [user.internal.condition_index(a) for a in actions]
    except KeyError as error:
        raise ValueError(
            f"the user model's task-level actions {list(user.task_actions)} do not cover the "
            f"MDP's {list(actions)}"
        ) from error
    aligned: FloatArray = user.internal.matrix[rows]
    return aligned


def measured_given_action(user: UserModel, actions: Sequence[str]) -> FloatArray:
    """p(phi_m | a) = sum_phi_i p(phi_m | phi_i) p(phi_i | a) (eq. 4.3), rows in the order of
    ``actions``, columns ``user.measured_actions``: (|A|, |Phi_m|)."""
    product: FloatArray = task_aligned(user, actions) @ user.distortion.matrix
    return product


def interface_likelihoods(
    policy: npt.ArrayLike, user: UserModel, actions: Sequence[str]
) -> FloatArray:
    """p(phi_m | g, s) = sum_a sum_phi_i p(phi_m | phi_i) p(phi_i | a) p(a | s, g) (eq. 6.4's
    sum) for every goal and state: ``policy`` p(a | s, g) of shape (n_g, |S|, |A|) with A in
    the order of ``actions``; the result has shape (n_g, |S|, |Phi_m|), columns
    ``user.measured_actions``."""
    pi = np.asarray(policy, dtype=np.float64)
    if pi.ndim != 3 or pi.shape[2] != len(actions):
        raise ValueError(f"policy {pi.shape} is not (n_g, |S|, {len(actions)})")
    likelihoods: FloatArray = pi @ measured_given_action(user, actions)
    return likelihoods


def check_transition(transition: npt.ArrayLike | None, n_goals: int) -> FloatArray | None:
    """A goal-transition matrix P[i, j] = p(g^t = j | g^{t-1} = i) as a validated array."""
    if transition is None:
        return None
    matrix = np.array(transition, dtype=np.float64)
    if (
        matrix.shape != (n_goals, n_goals)
        or not np.all(np.isfinite(matrix))
        or np.any(matrix < 0.0)
        or not np.allclose(matrix.sum(axis=1), 1.0)
    ):
        raise ValueError(
            f"p(g^t | g^(t-1)) must be a {n_goals} x {n_goals} non-negative matrix whose rows "
            "sum to 1"
        )
    result: FloatArray = matrix / matrix.sum(axis=1, keepdims=True)
    return result


def check_belief(belief: npt.ArrayLike, n_goals: int, name: str = "belief") -> FloatArray:
    """A distribution over n_goals goals (non-negative, positive sum), normalised."""
    b = np.array(belief, dtype=np.float64)
    if b.shape != (n_goals,) or not np.all(np.isfinite(b)) or np.any(b < 0.0) or b.sum() <= 0:
        raise ValueError(f"{name} must be {n_goals} non-negative numbers with a positive sum")
    result: FloatArray = b / b.sum()
    return result


class InterfaceBayes:
    """The recursive Bayesian goal inference of eqs. 6.6/6.7 over interface-level actions.

    - ``policy``: p(a | s, g), (n_g, |S|, |A|), e.g. ``GoalPolicies.policy`` (eq. 6.1).
    - ``user``: p(phi_i | a) and p(phi_m | phi_i); its task-level actions must include
      ``actions``.
    - ``actions``: A in the order of ``policy``'s last axis (``GridMDP.actions``).
    - ``transition``: p(g^t | g^{t-1}) as an n_g x n_g row-stochastic matrix (eq. 6.6);
      default ``None``, the delta of eq. 6.7 (the goal never changes).
    - ``prior``: b_g^0 (default uniform).

    States are flat indices of the MDP (``GridMDP.index``). ``update`` returns the new belief,
    which is non-negative and sums to 1.
    """

    def __init__(
        self,
        policy: npt.ArrayLike,
        user: UserModel,
        actions: Sequence[str],
        transition: npt.ArrayLike | None = None,
        prior: npt.ArrayLike | None = None,
    ) -> None:
        self.user = user
        self.actions = tuple(actions)
        #: p(phi_m | g, s), (n_g, |S|, |Phi_m|).
        self.likelihoods = interface_likelihoods(policy, user, self.actions)
        n_goals = self.likelihoods.shape[0]
        self.transition = check_transition(transition, n_goals)
        self.prior = (
            np.full(n_goals, 1.0 / n_goals) if prior is None else check_belief(prior, n_goals)
        )
        self._belief = self.prior.copy()
        self.updates = 0
        self.unexplained = 0

    @property
    def n_goals(self) -> int:
        return int(self.likelihoods.shape[0])

    @property
    def n_states(self) -> int:
        return int(self.likelihoods.shape[1])

    @property
    def belief(self) -> FloatArray:
        """b_g^t (a copy)."""
        return self._belief.copy()

    def reset(self, prior: npt.ArrayLike | None = None) -> FloatArray:
        """Start over from ``prior`` (default: the constructor's); return b_g^0."""
        if prior is not None:
            self.prior = check_belief(prior, self.n_goals, "prior")
        self._belief = self.prior.copy()
        self.updates = 0
        self.unexplained = 0
        return self.belief

    def predict(self) -> FloatArray:
        """sum_{g^{t-1}} b_g^{t-1} p(g^t | g^{t-1}) (eq. 6.5); b_g^{t-1} itself under eq. 6.7."""
        if self.transition is None:
            return self._belief.copy()
        predicted: FloatArray = self._belief @ self.transition
        return predicted

    def likelihood(self, state: int, phi_m: str) -> FloatArray:
        """p(phi_m | g, s) for every goal (eq. 6.4's double sum), (n_g,)."""
        self._check_state(state)
        column = self.user.distortion.outcome_index(phi_m)
        row: FloatArray = self.likelihoods[:, int(state), column]
        return row

    def update(self, state: int, phi_m: str | None) -> FloatArray:
        """b_g^t after phi_m was measured in ``state`` (eq. 6.6, or 6.7 without transitions)."""
        predicted = self.predict()
        self.updates += 1
        if phi_m is None or (phi_m == NONE and NONE not in self.user.measured_actions):
            self._check_state(state)
            self._belief = predicted
            return self.belief
        posterior = predicted * self.likelihood(state, phi_m)
        total = float(posterior.sum())
        if total > 0.0:
            self._belief = posterior / total
        else:
            self.unexplained += 1
            self._belief = predicted
        return self.belief

    def _check_state(self, state: int) -> None:
        if not 0 <= int(state) < self.n_states:
            raise ValueError(f"state {state} is not one of the {self.n_states} states")

    def to_json(self) -> JSON:
        return {
            "kind": "interface-bayes",
            "actions": list(self.actions),
            "user": self.user.to_json(),
            "transition": None if self.transition is None else self.transition.tolist(),
            "prior": self.prior.tolist(),
            "belief": self._belief.tolist(),
            "updates": self.updates,
            "unexplained": self.unexplained,
        }
