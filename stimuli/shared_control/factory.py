"""Build inference schemes and autonomy policies from their JSON parameters.

The layer above both the specs and the algorithms: ``stimuli.specs.shared_control`` is data
(the names of the parts and of their parameters) and imports no algorithm; this module turns a
validated part into the objects, and ``shared_control_problems`` builds a trial's parts once
when its file loads (``stimuli.smoke``), so a value a scheme refuses is refused then.

Experiment.json names parameters in camelCase (``switchProbability``) or snake_case
(``switch_probability``); both reach the constructor's keyword of the same name. An unknown
or invalid parameter raises ``ValueError`` naming it, so a bad file is refused when it loads.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from stimuli.shared_control.arbitration.blending import Rho
from stimuli.shared_control.autonomy.dynamical_system import GoalPolicies, StableDSEstimator
from stimuli.shared_control.autonomy.potential_field import PotentialField
from stimuli.shared_control.inference.base import GoalInference
from stimuli.shared_control.inference.confidence import ConfidenceBelief, SmoothedConfidence
from stimuli.shared_control.inference.dynamic_field import DynamicField
from stimuli.shared_control.inference.memory_based import MemoryBased
from stimuli.shared_control.inference.recursive_bayes import RecursiveBayes
from stimuli.shared_control.protocols.turn_taking import TurnTaking, TurnTakingParameters
from stimuli.specs.base import Problem
from stimuli.specs.shared_control import SharedControlSpec, extra_parameters, snake_case

if TYPE_CHECKING:
    from stimuli.shared_control.interface_layer import InterfaceAssist
    from stimuli.worlds.base import World


def _confidence(**kwargs: Any) -> ConfidenceBelief:
    return ConfidenceBelief(SmoothedConfidence(**kwargs))


INFERENCE: dict[str, Callable[..., GoalInference]] = {
    "dynamic-field": DynamicField,
    "recursive-bayes": RecursiveBayes,
    "memory-based": MemoryBased,
    "confidence": _confidence,
}
# Parameters the platform sets from the world, not the researcher.
_RESERVED = {"translational_dims"}


def _keywords(what: str, params: Mapping[str, Any], signature_of: Any) -> dict[str, Any]:
    accepted = set(inspect.signature(signature_of).parameters) - _RESERVED
    out: dict[str, Any] = {}
    for key, value in params.items():
        name = snake_case(key)
        if name not in accepted:
            raise ValueError(
                f"{what} has no parameter {key!r}; it takes {', '.join(sorted(accepted)) or 'none'}"
            )
        out[name] = value
    return out


def make_inference(kind: str, params: Mapping[str, Any], translational_dims: int) -> GoalInference:
    """The goal-inference scheme ``kind`` with the researcher's ``params``."""
    if kind not in INFERENCE:
        raise ValueError(f"unknown inference {kind!r}; expected one of {', '.join(INFERENCE)}")
    signature_of: Any = SmoothedConfidence if kind == "confidence" else INFERENCE[kind]
    kwargs = _keywords(f"inference {kind!r}", params, signature_of)
    if kind == "dynamic-field":
        kwargs["translational_dims"] = translational_dims
    try:
        return INFERENCE[kind](**kwargs)
    except (TypeError, ValueError) as error:
        raise ValueError(f"inference {kind!r}: {error}") from None


def make_dynamical_system(
    params: Mapping[str, Any], attractors: npt.ArrayLike | None = None
) -> GoalPolicies:
    """Stable DS policies f_g (Sec. 7.2.7), one per goal, fitted to ``demonstrations``: per
    goal a list of trajectories (each a list of positions, one per ``dt`` seconds, default
    0.05) in the world's translational space; each goal's ``attractors`` row is its x* (the
    goal position; default: where its demonstrations end). Other parameters go to
    ``StableDSEstimator``."""
    rest = {snake_case(k): v for k, v in params.items()}
    demonstrations = rest.pop("demonstrations", None)
    dt = rest.pop("dt", 0.05)
    if not isinstance(demonstrations, list) or not demonstrations:
        raise ValueError(
            "autonomy 'dynamical-system' needs demonstrations: per goal a list of trajectories"
        )
    estimator_keys = set(inspect.signature(StableDSEstimator).parameters)
    unknown = sorted(set(rest) - estimator_keys)
    if unknown:
        raise ValueError(
            f"autonomy 'dynamical-system' has no parameter {unknown[0]!r}; it takes "
            f"demonstrations, dt, {', '.join(sorted(estimator_keys))}"
        )
    points = None if attractors is None else np.asarray(attractors, dtype=float)
    try:
        estimator = StableDSEstimator(**rest)
        models = [
            estimator.fit(demos, float(dt), attractor=None if points is None else points[g])
            for g, demos in enumerate(demonstrations)
        ]
        return GoalPolicies(models)
    except (TypeError, ValueError, IndexError) as error:
        raise ValueError(f"autonomy 'dynamical-system': {error}") from None


def make_potential_field(params: Mapping[str, Any], defaults: Mapping[str, Any]) -> PotentialField:
    """The potential field of Sec. 5.5 with the researcher's ``params`` over ``defaults`` (the
    world's speed limits)."""
    kwargs = {
        **defaults,
        **_keywords("autonomy 'potential-field'", params, PotentialField),
    }
    try:
        return PotentialField(**kwargs)
    except (TypeError, ValueError) as error:
        raise ValueError(f"autonomy 'potential-field': {error}") from None


def make_turn_parameters(params: Mapping[str, Any]) -> TurnTakingParameters:
    """``TurnTakingParameters`` from snake_case keywords, ``ValueError`` naming a bad one."""
    accepted = set(inspect.signature(TurnTakingParameters).parameters)
    unknown = sorted(set(params) - accepted)
    if unknown:
        raise ValueError(
            f"turn taking has no parameter {unknown[0]!r}; it takes {', '.join(sorted(accepted))}"
        )
    try:
        return TurnTakingParameters(**params)
    except (TypeError, ValueError) as error:
        raise ValueError(f"turn taking: {error}") from None


def make_turn_taking(
    world: World, shared: SharedControlSpec, interface: InterfaceAssist | None = None
) -> TurnTaking:
    """Chapter 6's turn taking (Algorithm 4) over ``world``, from a ``sharedControl`` with
    ``turnTaking``: its parameters, the arbitration's rho, and the interface layer if any.
    ``ValueError`` for a world turn taking cannot run on (the point robot's discretised MDP is
    what it plans over)."""
    from stimuli.worlds.point_robot import PointRobotModes

    if shared.turnTaking is None:
        raise ValueError("this sharedControl has no turnTaking")
    if not isinstance(world, PointRobotModes):
        raise ValueError(f"turn taking runs on point-robot-modes, not {type(world).__name__}")
    rho = shared.arbitration.rho
    return TurnTaking.from_world(
        world,
        make_turn_parameters(shared.turnTaking.parameters()),
        interface=interface,
        rho=Rho(*rho) if rho is not None else None,
    )


def shared_control_problems(shared: SharedControlSpec) -> list[Problem]:
    """Build ``shared``'s inference, autonomy and turn-taking parameters once (as the live loop
    will, with the world's dimensions left at their defaults) and return what they refuse, at
    the part's path within ``sharedControl``: an out-of-range value, or demonstrations a
    dynamical system cannot be fitted to."""
    problems: list[Problem] = []
    try:
        make_inference(shared.inference.type, extra_parameters(shared.inference), 2)
    except ValueError as error:
        problems.append((("inference",), str(error)))
    try:
        if shared.autonomy.type == "dynamical-system":
            make_dynamical_system(extra_parameters(shared.autonomy))
        else:
            make_potential_field(extra_parameters(shared.autonomy), {})
    except ValueError as error:
        problems.append((("autonomy",), str(error)))
    if shared.turnTaking is not None:
        try:
            make_turn_parameters(shared.turnTaking.parameters())
        except ValueError as error:
            problems.append((("turnTaking",), str(error)))
    return problems
