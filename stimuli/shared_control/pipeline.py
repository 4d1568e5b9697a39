"""One tick of shared control: u_h -> belief p(t) -> g*, alpha -> u_f (Sec. 5.5, Sec. 7.2).

``SharedControl`` sits between the participant's command and the world, in the world's
normalised control space (``stimuli.shared_control.task``):

1. u_h: the command's velocity restricted to the active control mode (what the human moves).
2. u_a,g for every goal: the potential field of Sec. 5.5 in SI units (position, and the planar
   heading or the hand's quaternion separately), divided by the axes' speed limits.
3. p(t): the trial's inference scheme, updated with (x_r, u_h, goals, dt, u_a).
4. g* = argmax_i p^i(t) and alpha: alpha(p(g*); rho) (eq. 5.8) or alpha_theta(c) (fig. 7.1),
   where c is the chapter 7 confidence of g* when the inference is ``confidence`` and p(g*)
   otherwise.
5. u_f = alpha u_a,g* + (1 - alpha) u_h (eq. 5.8 / 7.5), saturated to [-1, 1] per axis, sent
   with ``all_axes`` so the autonomy's share may move axes outside the mode.

This platform's choices, where the dissertation is silent: without a human command the robot
does not move (u_f = 0; the autonomy assists motion, it never drives alone, and stale input
must stop the robot); with one goal, p(g*) = 1 always and the chapter 5/6 presets, defined
relative to 1/n_g, give alpha = rho3.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Protocol

import numpy as np

from stimuli.shared_control.arbitration.blending import Rho, alpha_rho, alpha_theta, blend
from stimuli.shared_control.arbitration.tuning import Theta, preset
from stimuli.shared_control.autonomy.potential_field import PotentialField
from stimuli.shared_control.disambiguation.heuristic import Disambiguator
from stimuli.shared_control.factory import (
    make_dynamical_system,
    make_inference,
    make_potential_field,
)
from stimuli.shared_control.inference.base import GoalInference
from stimuli.shared_control.inference.confidence import ConfidenceBelief, SmoothedConfidence
from stimuli.shared_control.inference.dynamic_field import DynamicField
from stimuli.shared_control.interface_layer import InterfaceAssist
from stimuli.shared_control.task import FloatArray, TaskView
from stimuli.specs.shared_control import ArbitrationSpec, SharedControlSpec, extra_parameters
from stimuli.worlds.base import Command

JSON = dict[str, Any]
DIGITS = 6


def _compact(record: JSON) -> JSON:
    """A disambiguation request as logged: m*, k*, why, and D per mode and dimension."""
    return {k: record[k] for k in ("mode", "dimension", "reason", "d_m", "d_k") if k in record}


def _rounded(values: FloatArray) -> list[float]:
    rounded: list[float] = np.round(values, DIGITS).tolist()
    return rounded


class Step(Protocol):
    """One assisted tick: the world's command and what the assistance logged."""

    @property
    def command(self) -> Command: ...

    @property
    def internals(self) -> JSON: ...


class Assistant(Protocol):
    """What the live loop drives: blending shared control (``SharedControl``) or chapter 6's
    turn taking (``protocols.turn_taking.TurnTaking``)."""

    #: Chapter 4's interface layer, when the trial has one (its device reader attaches to it).
    interface: InterfaceAssist | None

    def step(
        self,
        command: Command,
        dt: float,
        held: Sequence[str] = (),
        pressed: Sequence[str] = (),
        pressure: float | None = None,
    ) -> Step: ...

    def keys(self, world_keys: dict[str, str]) -> dict[str, str]: ...

    def describe(self) -> JSON: ...

    def restore(self, internals: JSON) -> None: ...


@dataclass(frozen=True)
class Assisted:
    """What shared control made of one tick's command, and why (logged per step)."""

    command: Command
    internals: JSON


class Arbitration:
    """alpha from p(g*) (rho) or from the confidence c (theta), per ``ArbitrationSpec``."""

    def __init__(self, spec: ArbitrationSpec, n_goals: int, theta: Theta | None = None) -> None:
        self.kind = spec.type
        self.rho: Rho | None = None
        self.theta: Theta | None = None
        if spec.type == "probability":
            if spec.rho is not None:
                self.rho = Rho(*spec.rho)
            elif n_goals >= 2:
                self.rho = (
                    Rho.chapter6(n_goals) if spec.preset == "chapter6" else Rho.chapter5(n_goals)
                )
            else:
                self.rho = Rho(0.0, 1.0, 0.8 if spec.preset == "chapter6" else 0.7)
        elif spec.type == "confidence":
            if theta is not None:
                self.theta = theta
            elif spec.theta is not None:
                self.theta = Theta(*spec.theta)
            else:
                self.theta = preset(spec.preset or "mid")
        self.single_goal = n_goals == 1

    def alpha(self, p_star: float, c_star: float) -> float:
        if self.rho is not None:
            return self.rho.rho3 if self.single_goal else alpha_rho(p_star, self.rho)
        if self.theta is not None:
            return alpha_theta(c_star, self.theta)
        return 0.0

    def to_json(self) -> JSON:
        out: JSON = {"type": self.kind}
        if self.rho is not None:
            out["rho"] = self.rho.to_json()
        if self.theta is not None:
            out["theta"] = self.theta.to_json()
        return out


class SharedControl:
    """Blending shared control for one live trial (see the module docstring)."""

    def __init__(
        self,
        spec: SharedControlSpec,
        view: Callable[[], TaskView],
        theta: Theta | None = None,
        interface: InterfaceAssist | None = None,
    ) -> None:
        """``view`` reads the world's current ``TaskView`` (e.g. ``world.task_view``);
        ``theta`` replaces the arbitration's (a tuned theta); ``interface`` is chapter 4's
        layer in front of the blending, built by the caller (it needs the world's mode
        paradigm and, for a calibrated user, the session's calibration results)."""
        self.view = view
        self.spec = spec
        self.interface = interface
        first = view()
        self.n_goals = first.n_goals
        self.trans = list(first.translational)
        self.rot = list(first.rotational)
        self.planar = first.orientation.shape == (1,)
        self.limits = first.speed_limits
        self.inference: GoalInference = make_inference(
            spec.inference.type, extra_parameters(spec.inference), len(self.trans)
        )
        # The confidence schemes compare whole commands; the others read u_h's direction in
        # position space only.
        self.full_commands = spec.inference.type in ("dynamic-field", "confidence")
        linear = float(self.limits[self.trans].max())
        angular = float(self.limits[self.rot].max()) if self.rot else None
        policies = spec.autonomy.type == "dynamical-system"
        self.field = make_potential_field(
            {} if policies else extra_parameters(spec.autonomy),
            {"max_speed": linear, "max_angular_speed": angular},
        )
        # Sec. 7.2.7: the positional command from goal g's stable DS, x* at the goal.
        self.policies = (
            make_dynamical_system(extra_parameters(spec.autonomy), first.goal_positions)
            if policies
            else None
        )
        # A planar heading is a 1-D position with the field's angular parameters.
        self.heading_field = PotentialField(
            mu=self.field.mu_angular,
            min_distance=self.field.min_angle,
            max_speed=self.field.max_angular_speed,
        )
        self.arbitration = Arbitration(spec.arbitration, self.n_goals, theta)
        self.disambiguator = self._disambiguator(first)
        self.inference.reset(self.n_goals)

    def _disambiguator(self, view: TaskView) -> Disambiguator | None:
        config = self.spec.disambiguation
        if config is None:
            return None
        field = self.inference if isinstance(self.inference, DynamicField) else DynamicField()
        return Disambiguator.for_task(
            view, field, dt=config.dt, t_b=config.tB, t_c=config.tC, w=config.w
        )

    def keys(self, world_keys: dict[str, str]) -> dict[str, str]:
        """The keys of this trial's help: the world's, or the emulated device's, plus the
        disambiguation request."""
        keys = world_keys if self.interface is None else self.interface.keys()
        if self.spec.disambiguation is not None:
            keys = {**keys, self.spec.disambiguation.requestKey: "disambiguate"}
        return keys

    def describe(self) -> JSON:
        """The back end's configuration, as sent to the client and stored with the trial."""
        to_json = getattr(self.inference, "to_json", None)
        out: JSON = {
            "inference": to_json() if callable(to_json) else {"type": self.spec.inference.type},
            "autonomy": self.field.to_json()
            if self.policies is None
            else {"type": "dynamical-system", **self.policies.to_json()},
            "arbitration": self.arbitration.to_json(),
        }
        if self.interface is not None:
            out["interface"] = self.interface.describe()
        return out

    def restore(self, internals: JSON) -> None:
        """Continue from a logged step's belief (a resumed trial). Moving averages and the
        memory-based scheme's start point begin afresh at the resume point."""
        belief = internals.get("belief")
        if not isinstance(belief, list) or len(belief) != self.n_goals:
            return
        p = np.clip(np.asarray(belief, dtype=float), 0.0, None)
        if p.sum() > 0 and hasattr(self.inference, "_belief"):
            # Every scheme here keeps its belief in ``_belief``; the protocol has no setter
            # because nothing but a resume should move a belief without evidence.
            self.inference._belief = p / p.sum()

    def autonomy(self, view: TaskView) -> FloatArray:
        """u_a,g for every goal, normalised per control axis: shape (n_g, len(control_axes))."""
        u = np.zeros((self.n_goals, len(view.control_axes)))
        if self.policies is None:
            u[:, self.trans] = self.field.position(view.position, view.goal_positions)
        else:
            u[:, self.trans] = self.policies(view.position)
        if self.rot:
            if self.planar:
                # The heading as a 1-D position, each goal's heading unwrapped to the nearest
                # turn so the field takes the short way round.
                theta = float(view.orientation[0])
                offsets = np.angle(np.exp(1j * (view.goal_orientations[:, 0] - theta)))
                u[:, self.rot] = self.heading_field.position(
                    np.array([theta]), (theta + offsets)[:, None]
                )
            else:
                u[:, self.rot] = self.field.orientation(view.orientation, view.goal_orientations)
        scaled: FloatArray = np.clip(u / self.limits, -1.0, 1.0)
        return scaled

    def step(
        self,
        command: Command,
        dt: float,
        held: Sequence[str] = (),
        pressed: Sequence[str] = (),
        pressure: float | None = None,
    ) -> Assisted:
        """Arbitrate one tick: the keyboard's ``command``, or with an interface layer the
        device action measured from ``held``/``pressed`` keys or ``pressure``."""
        view = self.view()
        layer: JSON | None = None
        if self.interface is not None:
            phi_m = self.interface.measure(held, pressed, pressure)
            checked = self.interface.step(view, phi_m, self.inference.belief)
            command, layer = checked.command, checked.internals
        request = self.spec.disambiguation is not None and (
            self.spec.disambiguation.requestKey in pressed
        )
        if request and self.disambiguator is not None:
            choice = self.disambiguator.evaluate_view(view, self.inference.belief)
            if choice.mode is not None and choice.mode != view.mode:
                command = replace(command, actions=(*command.actions, f"mode:{choice.mode}"))
            disambiguation: JSON | None = _compact(choice.to_json())
        else:
            disambiguation = None
        assisted = self.blend(view, command, dt)
        if layer is not None:
            assisted.internals["interface"] = layer
        if disambiguation is not None:
            assisted.internals["disambiguation"] = disambiguation
        return assisted

    def blend(self, view: TaskView, command: Command, dt: float) -> Assisted:
        """Steps 1-5 of the module docstring for one tick's command."""
        d = len(view.control_axes)
        raw = np.asarray(command.velocity, dtype=float) if command.velocity else np.zeros(d)
        u_h = raw * view.mode_mask()
        u_a = self.autonomy(view)
        observed = u_h if self.full_commands else u_h[self.trans]
        belief = self.inference.update(view.position, observed, view.goal_positions, dt, u_a)
        g_star = int(np.argmax(belief))
        p_star = float(belief[g_star])
        c_star = self._confidence(g_star, p_star)
        moving = bool(np.any(u_h))
        alpha = self.arbitration.alpha(p_star, c_star) if moving else 0.0
        u_f = np.clip(blend(u_h, u_a[g_star], alpha), -1.0, 1.0) if moving else np.zeros(d)
        internals: JSON = {
            "belief": _rounded(belief),
            "inferred_goal": g_star,
            "p_star": round(p_star, DIGITS),
            "alpha": round(alpha, DIGITS),
            "u_h": _rounded(u_h),
            "u_a": _rounded(u_a[g_star]),
            "u_f": _rounded(u_f),
        }
        if self.arbitration.theta is not None:
            internals["c_star"] = round(c_star, DIGITS)
        assisted = Command(
            velocity=tuple(float(v) for v in u_f), actions=command.actions, all_axes=True
        )
        return Assisted(assisted, internals)

    def _confidence(self, g_star: int, p_star: float) -> float:
        if isinstance(self.inference, ConfidenceBelief) and isinstance(
            self.inference.confidence, SmoothedConfidence
        ):
            c = self.inference.confidence.confidence
            return float(c[g_star]) if len(c) else 0.0
        return p_star
