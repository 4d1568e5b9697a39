"""Chapter 4 in a live trial: the measured interface-level action phi_m of a 1-D discrete
interface (sip-and-puff, head array) is checked by Algorithm 2 before it becomes a command.

Per tick:

1. phi_m: from the keyboard emulating the device (held keys give the soft actions / the left
   and right switches, pressed keys the hard actions / the back switch), or from the analog
   pressure of a sip-and-puff (``stimuli.interfaces.sip_and_puff``; a hard action counts once,
   on the first hard sample, as a mode switch is one event). A trial with an ``input`` device
   measures phi_m there instead (``stimuli.interfaces.device_input``, ``attach``).
2. The action prior p(a) = sum_g p(g) p(a | s, g) (eq. 4.5 with the goal as the unknown part
   of s): p(a | s, g) is the user policy below, p(g) the shared-control belief when the trial
   runs goal inference, else the trial's target goal, else uniform.
3. Algorithm 2 (``InterfaceAwareAssistance.handle``): pass, filter or correct phi_m.
4. The output's task-level action a = f^-1(phi) becomes the world's command: movePos/moveNeg
   drive the active 1-D mode's axis at full speed, modeNext/modePrev are mode actions.

The user policy p(a | s, g) (Sec. 4.2.3: the policy of a trained user): the optimal action a*
is to move along the active mode's axis towards the target pose (the next turn location if
the trial has one, else goal g) while that axis is off by more than its tolerance, and
otherwise to switch towards the nearest mode with an axis still off (the first action of the
shortest switch path). p(a* | s, g) = ``policyRationality`` and the rest is spread evenly over
the other actions; at the target every action is equally likely. The dissertation's
simulation assumed a known deterministic optimal policy (Sec. 4.3); a rationality below 1
keeps p(a | phi_m) informative in a live trial, where the state is known but the user is not
a perfect planner.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from stimuli.interfaces.calibration import (
    FittedModel,
    PromptedTrial,
    UserCalibration,
    fit_distortion_model,
    fit_internal_model,
)
from stimuli.interfaces.devices import HARD_PUFF, HARD_SIP, SOFT_PUFF, SOFT_SIP, default_mapping
from stimuli.interfaces.emulation import HELD_KEYS, LABELS, PRESSED_KEYS, emulation_keys
from stimuli.interfaces.mapping import MOVE_NEG, MOVE_POS, NONE, ControlMapping
from stimuli.interfaces.modes import ModeSwitching, Paradigm
from stimuli.interfaces.sip_and_puff import SipPuffClassifier
from stimuli.interfaces.user_models import (
    ConditionalModel,
    UserModel,
    distortion_model,
    internal_model,
)
from stimuli.shared_control.autonomy.potential_field import quat_difference
from stimuli.shared_control.inference.interface_aware import (
    DEFAULT_EPSILON_BITS,
    InterfaceAwareAssistance,
)
from stimuli.shared_control.task import FloatArray, TaskView
from stimuli.specs.shared_control import InterfaceSpec, UserModelSpec
from stimuli.worlds.base import Command

JSON = dict[str, Any]


def axis_errors(view: TaskView, goal: int) -> FloatArray:
    """Target pose minus the robot's, per control axis (the next waypoint, else goal ``goal``);
    headings wrapped to (-pi, pi], quaternions as the world-frame rotation vector."""
    errors = np.zeros(len(view.control_axes))
    if view.waypoint is not None:
        position, orientation = view.waypoint
    else:
        position, orientation = view.goal_positions[goal], view.goal_orientations[goal]
    errors[list(view.translational)] = position - view.position
    if view.rotational:
        if view.orientation.shape == (1,):
            errors[list(view.rotational)] = math.remainder(
                float(orientation[0] - view.orientation[0]), 2 * math.pi
            )
        else:
            errors[list(view.rotational)] = quat_difference(orientation[None, :], view.orientation)[
                0
            ]
    return errors


def optimal_action(view: TaskView, switching: ModeSwitching, goal: int) -> str | None:
    """a* of the user policy (module docstring); ``None`` at the target."""
    tolerances = (
        view.tolerances if view.tolerances is not None else np.zeros(len(view.control_axes))
    )
    errors = axis_errors(view, goal)
    off = np.abs(errors) > tolerances
    axis = view.modes[view.mode][0]
    if off[axis]:
        return MOVE_POS if errors[axis] > 0 else MOVE_NEG
    candidates = [m for m, axes in enumerate(view.modes) if any(off[k] for k in axes)]
    if not candidates:
        return None
    nearest = min(candidates, key=lambda m: (switching.distance(view.mode, m), m))
    return switching.path(view.mode, nearest)[0]


def policy(
    view: TaskView, switching: ModeSwitching, actions: Sequence[str], goal: int, rationality: float
) -> FloatArray:
    """p(a | s, g) over ``actions`` (module docstring)."""
    best = optimal_action(view, switching, goal)
    n = len(actions)
    if best is None or best not in actions or n == 1:
        return np.full(n, 1.0 / n)
    p = np.full(n, (1.0 - rationality) / (n - 1))
    p[list(actions).index(best)] = rationality
    return p


def user_model(
    spec: InterfaceSpec,
    mapping: ControlMapping,
    internal_trials: Sequence[PromptedTrial] = (),
    distortion_trials: Sequence[PromptedTrial] = (),
) -> tuple[UserModel, dict[str, bool]]:
    """The participant's user model and which of its two parts were fitted.

    A part whose spec names a calibration protocol is fitted from that protocol's prompted
    trials (Sec. 4.4.2, additive ``smoothing``) when the session has any; otherwise it is the
    delta-plus-uniform mixture with the spec's ``wUniform`` (Sec. 4.3.1)."""
    phis = mapping.interface_actions
    # A calibration prompts every task-level action of the device; answers for one this
    # trial's paradigm lacks (modePrev under unidirectional switching) say nothing here.
    internal_trials = [t for t in internal_trials if t.prompt in mapping.task_actions]
    internal = _fitted_or_mixture(
        spec.internalModel,
        internal_trials,
        lambda: fit_internal_model(
            internal_trials, mapping.task_actions, phis, spec.internalModel.smoothing
        ),
        lambda: internal_model(mapping, spec.internalModel.wUniform),
    )
    distortion = _fitted_or_mixture(
        spec.distortionModel,
        distortion_trials,
        lambda: fit_distortion_model(distortion_trials, phis, spec.distortionModel.smoothing),
        lambda: distortion_model(phis, spec.distortionModel.wUniform),
    )
    fitted = {"internal": internal.n_trials > 0, "distortion": distortion.n_trials > 0}
    return UserCalibration(internal, distortion).user_model(), fitted


def _fitted_or_mixture(
    model: UserModelSpec,
    trials: Sequence[PromptedTrial],
    fit: Callable[[], FittedModel],
    mixture: Callable[[], ConditionalModel],
) -> FittedModel:
    if model.calibration is not None and trials:
        return fit()
    conditional = mixture()
    counts = np.zeros(conditional.shape, dtype=np.int64)
    return FittedModel(conditional, counts, 0.0, "none", 0, 0)


class MeasuredInput(Protocol):
    """A trial's input device that measures phi_m itself, read earlier in the same tick
    (``stimuli.interfaces.device_input.SwitchInput``)."""

    @property
    def measured(self) -> str: ...

    def keys(self) -> dict[str, str]: ...


@dataclass(frozen=True)
class InterfaceStep:
    """One tick of the interface layer: the command and what Algorithm 2 made of phi_m."""

    command: Command
    internals: JSON


class InterfaceAssist:
    """Algorithm 2 between a 1-D discrete interface and a world with 1-D control modes."""

    def __init__(
        self,
        spec: InterfaceSpec,
        n_modes: int,
        paradigm: Paradigm,
        target_goal: int | None,
        internal_trials: Sequence[PromptedTrial] = (),
        distortion_trials: Sequence[PromptedTrial] = (),
    ) -> None:
        self.spec = spec
        self.device = spec.device
        self.switching = ModeSwitching(n_modes, paradigm)
        self.mapping = default_mapping(self.device, self.switching)
        self.user, self.fitted = user_model(spec, self.mapping, internal_trials, distortion_trials)
        self.assistance = InterfaceAwareAssistance(
            self.user,
            self.mapping,
            spec.assistance,
            # entropyThreshold is in bits (its description; interface_aware's docstring).
            DEFAULT_EPSILON_BITS if spec.entropyThreshold is None else spec.entropyThreshold,
            unit="bits",
            target=spec.target,
        )
        self.actions = self.user.task_actions
        self.target_goal = target_goal
        self.classifier = SipPuffClassifier()
        self.previous_pressure_action = NONE
        # f's image: Phi may hold actions f never produces (hard sip under unidirectional
        # switching), which trigger nothing and are not offered or measured.
        self.used = frozenset(phi for _, phi in self.mapping.pairs)
        self.source: MeasuredInput | None = None

    def attach(self, source: MeasuredInput) -> None:
        """Take phi_m from the trial's input device ``source`` (its gamepad pressure, buttons
        or remapped keys) instead of the emulation keys and the message's pressure."""
        self.source = source

    def keys(self) -> dict[str, str]:
        """Key -> what it emulates, for the on-screen help (only the device's actions f uses)."""
        if self.source is not None:
            return self.source.keys()
        used = self.used
        table = emulation_keys(self.device)
        return {key: LABELS[phi] for key, phi in table.items() if phi in used}

    def measure(self, held: Sequence[str], pressed: Sequence[str], pressure: float | None) -> str:
        """phi_m of this tick (module docstring, step 1): a discrete action first."""
        used = self.used
        if self.source is not None:
            return self.source.measured if self.source.measured in used else NONE
        if pressure is not None and self.device == "sip-and-puff":
            now = self.classifier.update(pressure)
            edge = now in (HARD_PUFF, HARD_SIP) and now != self.previous_pressure_action
            self.previous_pressure_action = now
            if now in (SOFT_PUFF, SOFT_SIP) or edge:
                return now if now in used else NONE
        for key in pressed:
            phi = PRESSED_KEYS[self.device].get(key)
            if phi in used:
                return phi
        for key in held:
            phi = HELD_KEYS[self.device].get(key)
            if phi in used:
                return phi
        return NONE

    def prior(self, view: TaskView, belief: FloatArray | None) -> FloatArray:
        """p(a) = sum_g p(g) p(a | s, g) (eq. 4.5)."""
        rationality = self.spec.policyRationality
        if self.target_goal is not None:
            weights = np.zeros(view.n_goals)
            weights[self.target_goal] = 1.0
        elif belief is not None and len(belief) == view.n_goals:
            weights = belief
        else:
            weights = np.full(view.n_goals, 1.0 / view.n_goals)
        prior = np.zeros(len(self.actions))
        for g in np.flatnonzero(weights):
            prior += weights[g] * policy(view, self.switching, self.actions, int(g), rationality)
        normalised: FloatArray = prior / prior.sum()
        return normalised

    def step(self, view: TaskView, phi_m: str, belief: FloatArray | None) -> InterfaceStep:
        """Algorithm 2 on ``phi_m`` and the command of its output."""
        result = self.assistance.handle(phi_m, self.prior(view, belief))
        action = self.mapping.inverse(result.output) if result.output != NONE else None
        velocity = [0.0] * len(view.control_axes)
        actions: tuple[str, ...] = ()
        if action in (MOVE_POS, MOVE_NEG):
            velocity[view.modes[view.mode][0]] = 1.0 if action == MOVE_POS else -1.0
        elif action is not None:
            actions = (action,)
        internals: JSON = {
            "phi_m": phi_m,
            "phi_out": result.output,
            "phi_inferred": result.phi_inferred,
            "entropy": round(result.entropy, 6),
            "intervened": result.intervened,
            "reason": result.reason,
        }
        if phi_m != NONE:
            internals["posterior"] = dict(
                zip(result.support, (round(p, 6) for p in result.posterior), strict=True)
            )
        return InterfaceStep(Command(tuple(velocity), actions), internals)

    def describe(self) -> JSON:
        return {
            "device": self.device,
            "assistance": self.spec.assistance,
            "epsilon_bits": self.assistance.epsilon,
            "target": self.spec.target,
            "policy_rationality": self.spec.policyRationality,
            "fitted": self.fitted,
            "mapping": self.mapping.to_json(),
            "user": self.user.to_json(),
        }
