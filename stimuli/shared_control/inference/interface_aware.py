"""Interface-aware inference of the intended command and the handling of unintended ones
(dissertation Sec. 4.2.2-4.2.4, eq. 4.1-4.6, Algorithms 1 and 2).

The joint model of one time step (Fig. 4.1) is p(a, phi_i, phi_m) = p(a) p(phi_i | a)
p(phi_m | phi_i), with the action prior p(a) = sum_s p(a | s) p(s) (eq. 4.5) from the user's
policy p(a | s) and a state distribution p(s); a known state s is the case p(s) = delta_s, so
p(a) = p(a | s). Eq. 4.6 is the marginal over phi_i:

    p(a | phi_m) = eta sum_s p(a | s) p(s) [sum_phi_i p(phi_m | phi_i) p(phi_i | a)].

``intended_posterior`` is the other marginal of the same joint, over a,
p(phi_i | phi_m) = eta p(phi_m | phi_i) sum_a p(phi_i | a) p(a), the posterior of the intended
interface-level action itself.

Algorithm 1 (``InterfaceAwareAssistance.infer``) takes a_inferred = argmax_a p(a | phi_m) and
phi_inferred = f(a_inferred). With ``target="interface"`` it takes phi_inferred = argmax
p(phi_i | phi_m) instead. The two differ when p(a | s) is deterministic and s is known: then
p(a | phi_m) is a delta at the policy's action whatever phi_m is (entropy 0), so the task
target always "corrects" to f(a*) and the user models play no part, while the interface
target weighs whether a deviation came from the distortion model (phi_i = f(a*) was intended
and corrupted) or from the internal model (phi_i = phi_m was intended). The dissertation's
simulation results (Tables 4.3 and 4.4) have the second behaviour; see
``benchmarks/reproduce_ch4_assistance.py``. Ties in the argmax go to the reading of phi_m
(f^-1(phi_m), or phi_m itself): when the evidence cannot tell, the user stays in control.
``ties="first"`` instead breaks them as a plain argmax (``numpy.argmax``) does, by the order of
the support (``user.task_actions`` or ``user.intended_actions``): a tie between phi_m and
another reading then intervenes whenever the other comes first. The dissertation does not say
how ties are broken; with delta-plus-uniform user models of equal weight (the diagonal of
Tables 4.3 and 4.4) they happen on every deviation.

Algorithm 2 (``InterfaceAwareAssistance.handle``): if phi_inferred != phi_m and the entropy
H of the posterior is below epsilon, filtered assistance outputs phi_modified = ``"none"``
(phi_modified = 0: no motion, no mode switch, Sec. 4.2.4.1) and corrective assistance outputs
phi_modified = phi_inferred (Sec. 4.2.4.2); otherwise phi_m passes through. ``"none"``
assistance computes the same inference and always passes phi_m through (the no-assistance
condition of Sec. 4.3, for logging what the assistance would have done).

Entropy is in bits by default (``unit="nats"`` for natural logarithms), so H lies in
[0, log2 |support|], and epsilon is in the same unit. The dissertation states no unit for its
thresholds: Algorithm 2 (line 4, H(p(a^t | phi_m^t)) < epsilon, Sec. 4.2.4) and Algorithm 4
(line 12, H(b_g^t) > kappa) name neither a unit nor a value, and chapter 6 writes the log of
eq. 6.8-6.13 without a base. Bits are chosen everywhere here: the experiment file's
``entropyThreshold`` (``stimuli.specs.shared_control.InterfaceSpec``, hence the JSON Schema),
this module's ``DEFAULT_EPSILON_BITS``, chapter 6's kappa and D(s)
(``stimuli.shared_control.disambiguation.information``) and docs/shared-control.md; the
interface layer passes ``entropyThreshold`` on unconverted with ``unit="bits"``. The default
epsilon is 1 bit: the posterior is no more uncertain than a
fair coin between two candidates, i.e. the inference has narrowed the intent to about one
alternative to phi_m. It is half of the maximum entropy of the sip-and-puff's four actions
(Sec. 4.4.1), and it leaves phi_m alone whenever the evidence is split between more than two
readings. The dissertation does not state its epsilon.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import numpy.typing as npt

from stimuli.interfaces.mapping import NONE, ControlMapping
from stimuli.interfaces.user_models import UserModel

FloatArray = npt.NDArray[np.float64]
Assistance = Literal["filtered", "corrective", "none"]
Target = Literal["task", "interface"]
Ties = Literal["measured", "first"]
EntropyUnit = Literal["bits", "nats"]
Reason = Literal[
    "no_input", "unexplained", "agrees", "uncertain", "unassisted", "filtered", "corrected"
]
ASSISTANCE: tuple[Assistance, ...] = ("filtered", "corrective", "none")
#: Default epsilon of Algorithm 2, in bits (see the module docstring).
DEFAULT_EPSILON_BITS = 1.0
#: Relative tolerance under which two posterior values count as tied in the argmax.
TIE_TOLERANCE = 1e-9


class ZeroEvidenceError(ValueError):
    """p(phi_m) = 0 under the model: no action with prior mass can produce phi_m."""


def entropy(p: npt.ArrayLike, unit: EntropyUnit = "bits") -> float:
    """H(p) = -sum p log p with 0 log 0 = 0, in bits (log base 2) or nats."""
    q = np.asarray(p, dtype=np.float64)
    nonzero = q[q > 0]
    h = float(-np.sum(nonzero * np.log(nonzero)))
    if h <= 0.0:
        return 0.0  # a delta; also avoids reporting -0.0
    return h / math.log(2.0) if unit == "bits" else h


def action_prior(policy: npt.ArrayLike, state_distribution: npt.ArrayLike) -> FloatArray:
    """p(a) = sum_s p(a | s) p(s) (eq. 4.5); ``policy`` has shape (|S|, |A|), rows p(. | s),
    ``state_distribution`` shape (|S|,)."""
    pi = np.asarray(policy, dtype=np.float64)
    p_s = np.asarray(state_distribution, dtype=np.float64)
    if pi.ndim != 2 or p_s.shape != (pi.shape[0],):
        raise ValueError(f"policy {pi.shape} and p(s) {p_s.shape} do not fit (|S|, |A|), (|S|,)")
    _check_distribution(p_s, "p(s)")
    for row in pi:
        _check_distribution(row, "p(a|s)")
    prior: FloatArray = p_s @ pi
    return prior


def action_posterior(phi_m: str, user: UserModel, prior: npt.ArrayLike) -> FloatArray:
    """p(a | phi_m) = eta p(a) sum_phi_i p(phi_m | phi_i) p(phi_i | a) (eq. 4.4; with
    ``prior`` from ``action_prior`` it is eq. 4.6), over ``user.task_actions``."""
    p_a = _prior(prior, user)
    return _normalise(p_a * user.likelihood(phi_m), phi_m)


def action_posterior_eq46(
    phi_m: str, user: UserModel, policy: npt.ArrayLike, state_distribution: npt.ArrayLike
) -> FloatArray:
    """Eq. 4.6 with the policy p(a | s) and the state distribution p(s)."""
    return action_posterior(phi_m, user, action_prior(policy, state_distribution))


def intended_posterior(phi_m: str, user: UserModel, prior: npt.ArrayLike) -> FloatArray:
    """p(phi_i | phi_m) = eta p(phi_m | phi_i) sum_a p(phi_i | a) p(a), over
    ``user.intended_actions``."""
    p_a = _prior(prior, user)
    p_phi_i = p_a @ user.internal.matrix
    return _normalise(p_phi_i * user.distortion.column(phi_m), phi_m)


@dataclass(frozen=True)
class Inference:
    """Algorithm 1's result: the posterior over ``support`` (A for the task target, the
    intended actions for the interface target), its entropy, a_inferred and phi_inferred."""

    support: tuple[str, ...]
    posterior: tuple[float, ...]
    entropy: float
    a_inferred: str | None
    phi_inferred: str


@dataclass(frozen=True)
class InferenceResult:
    """Algorithm 2's result for one measured phi_m.

    ``output`` is what goes down the control pipeline (phi_m, phi_inferred, or ``"none"``);
    ``intervened`` is whether it differs from phi_m; ``reason`` says which branch was taken:
    ``no_input`` (phi_m is ``"none"``), ``unexplained`` (the model gives phi_m probability 0;
    passed through), ``agrees`` (phi_inferred = phi_m), ``uncertain`` (H >= epsilon),
    ``unassisted`` (would have intervened, but the assistance is ``"none"``), ``filtered``,
    ``corrected``. For ``no_input`` and ``unexplained`` there is no posterior; it is reported
    as uniform over the support, with the maximum entropy, so logs hold no NaN.
    """

    phi_m: str
    support: tuple[str, ...]
    posterior: tuple[float, ...]
    entropy: float
    a_inferred: str | None
    phi_inferred: str
    intervened: bool
    output: str
    reason: Reason

    def to_json(self) -> dict[str, Any]:
        return {
            "phi_m": self.phi_m,
            "posterior": dict(zip(self.support, self.posterior, strict=True)),
            "entropy": self.entropy,
            "a_inferred": self.a_inferred,
            "phi_inferred": self.phi_inferred,
            "intervened": self.intervened,
            "output": self.output,
            "reason": self.reason,
        }


class InterfaceAwareAssistance:
    """Algorithms 1 and 2 for one user model and true mapping f.

    ``assistance``: ``"corrective"`` (default), ``"filtered"`` or ``"none"``. ``epsilon``:
    the entropy threshold, in ``unit`` (default 1 bit). ``target``: ``"task"`` (default,
    Algorithm 1 as written: argmax over a, then f) or ``"interface"`` (argmax over phi_i).
    ``ties``: ``"measured"`` (default: a tie in the argmax goes to the reading of phi_m) or
    ``"first"`` (to the first tied value in the support's order, as ``numpy.argmax``).
    f's task-level actions must be the user model's A (any order); priors are vectors over
    ``user.task_actions``.
    """

    def __init__(
        self,
        user: UserModel,
        mapping: ControlMapping,
        assistance: Assistance = "corrective",
        epsilon: float = DEFAULT_EPSILON_BITS,
        unit: EntropyUnit = "bits",
        target: Target = "task",
        ties: Ties = "measured",
    ) -> None:
        if assistance not in ASSISTANCE:
            raise ValueError(f"assistance must be one of {ASSISTANCE}, not {assistance!r}")
        if target not in ("task", "interface"):
            raise ValueError(f"target must be 'task' or 'interface', not {target!r}")
        if ties not in ("measured", "first"):
            raise ValueError(f"ties must be 'measured' or 'first', not {ties!r}")
        if unit not in ("bits", "nats"):
            raise ValueError(f"unit must be 'bits' or 'nats', not {unit!r}")
        if not (math.isfinite(epsilon) and epsilon >= 0):
            raise ValueError(f"epsilon must be a non-negative number, not {epsilon}")
        if set(mapping.task_actions) != set(user.task_actions):
            raise ValueError(
                f"f's task-level actions {list(mapping.task_actions)} are not the user model's "
                f"{list(user.task_actions)}"
            )
        self.user = user
        self.mapping = mapping
        self.assistance: Assistance = assistance
        self.epsilon = float(epsilon)
        self.unit: EntropyUnit = unit
        self.target: Target = target
        self.ties: Ties = ties

    @property
    def support(self) -> tuple[str, ...]:
        """What the posterior ranges over: A (task target) or phi_i's values (interface)."""
        return self.user.task_actions if self.target == "task" else self.user.intended_actions

    def posterior(self, phi_m: str, prior: npt.ArrayLike) -> FloatArray:
        """p(a | phi_m) (eq. 4.6) or p(phi_i | phi_m), by ``target``."""
        if self.target == "task":
            return action_posterior(phi_m, self.user, prior)
        return intended_posterior(phi_m, self.user, prior)

    def infer(self, phi_m: str, prior: npt.ArrayLike) -> Inference:
        """Algorithm 1: the posterior, its entropy, a_inferred and phi_inferred."""
        posterior = self.posterior(phi_m, prior)
        support = self.support
        measured = self.mapping.inverse(phi_m) if self.target == "task" else phi_m
        preferred = support.index(measured) if measured in support else None
        best = _argmax(posterior, preferred if self.ties == "measured" else None)
        if self.target == "task":
            a_inferred: str | None = support[best]
            phi_inferred = self.mapping.f(support[best])
        else:
            phi_inferred = support[best]
            a_inferred = self.mapping.inverse(phi_inferred) if phi_inferred != NONE else None
        return Inference(
            support,
            tuple(float(v) for v in posterior),
            entropy(posterior, self.unit),
            a_inferred,
            phi_inferred,
        )

    def handle(self, phi_m: str, prior: npt.ArrayLike) -> InferenceResult:
        """Algorithm 2 for the measured ``phi_m`` under the action prior ``prior``."""
        if phi_m == NONE:
            return self._pass(phi_m, "no_input")
        try:
            inference = self.infer(phi_m, prior)
        except ZeroEvidenceError:
            return self._pass(phi_m, "unexplained")
        reason: Reason
        output = phi_m
        if inference.phi_inferred == phi_m:
            reason = "agrees"
        elif not inference.entropy < self.epsilon:
            reason = "uncertain"
        elif self.assistance == "filtered":
            reason, output = "filtered", NONE
        elif self.assistance == "corrective":
            reason, output = "corrected", inference.phi_inferred
        else:
            reason = "unassisted"
        return InferenceResult(
            phi_m,
            inference.support,
            inference.posterior,
            inference.entropy,
            inference.a_inferred,
            inference.phi_inferred,
            output != phi_m,
            output,
            reason,
        )

    def handle_known_state(self, phi_m: str, policy: npt.ArrayLike, state: int) -> InferenceResult:
        """Algorithm 2 with a known state: p(a) = p(a | s) (eq. 4.5 with p(s) = delta_s)."""
        pi = np.asarray(policy, dtype=np.float64)
        return self.handle(phi_m, pi[state])

    def handle_state_distribution(
        self, phi_m: str, policy: npt.ArrayLike, state_distribution: npt.ArrayLike
    ) -> InferenceResult:
        """Algorithm 2 with eq. 4.6's p(a) = sum_s p(a | s) p(s)."""
        return self.handle(phi_m, action_prior(policy, state_distribution))

    def _pass(self, phi_m: str, reason: Reason) -> InferenceResult:
        support = self.support
        uniform = 1.0 / len(support)
        h = math.log(len(support))
        return InferenceResult(
            phi_m,
            support,
            (uniform,) * len(support),
            h / math.log(2.0) if self.unit == "bits" else h,
            None,
            phi_m,
            False,
            phi_m,
            reason,
        )

    def to_json(self) -> dict[str, Any]:
        return {
            "assistance": self.assistance,
            "epsilon": self.epsilon,
            "unit": self.unit,
            "target": self.target,
            "ties": self.ties,
            "user": self.user.to_json(),
            "mapping": self.mapping.to_json(),
        }

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> InterfaceAwareAssistance:
        return cls(
            UserModel.from_json(data["user"]),
            ControlMapping.from_json(data["mapping"]),
            data.get("assistance", "corrective"),
            float(data.get("epsilon", DEFAULT_EPSILON_BITS)),
            data.get("unit", "bits"),
            data.get("target", "task"),
            data.get("ties", "measured"),
        )


def _prior(prior: npt.ArrayLike, user: UserModel) -> FloatArray:
    p_a = np.asarray(prior, dtype=np.float64)
    if p_a.shape != (len(user.task_actions),):
        raise ValueError(f"prior has shape {p_a.shape}; expected ({len(user.task_actions)},)")
    _check_distribution(p_a, "p(a)")
    return p_a


def _check_distribution(p: FloatArray, name: str) -> None:
    if not np.all(np.isfinite(p)) or np.any(p < 0) or abs(float(p.sum()) - 1.0) > 1e-9:
        raise ValueError(f"{name} must be a probability vector, not {p.tolist()}")


def _normalise(unnormalised: FloatArray, phi_m: str) -> FloatArray:
    total = float(unnormalised.sum())
    if not total > 0:
        raise ZeroEvidenceError(f"no action with prior mass can produce {phi_m!r}")
    out: FloatArray = unnormalised / total
    return out


def _argmax(posterior: FloatArray, preferred: int | None) -> int:
    """The index of the largest value; among ties (within ``TIE_TOLERANCE``) ``preferred`` if
    it is one of them, else the first."""
    top = float(posterior.max())
    tied = np.flatnonzero(posterior >= top * (1.0 - TIE_TOLERANCE))
    if preferred is not None and preferred in tied:
        return preferred
    return int(tied[0])
