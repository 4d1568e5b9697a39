"""``sharedControl``: which shared-control back end assists a live trial, and its parameters.

A trial of a world with goals (``point-robot-modes``, ``robot-arm-6dof``) may carry

.. code-block:: json

    "sharedControl": {
      "inference": {"type": "dynamic-field", "tau": 10},
      "autonomy": {"type": "potential-field"},
      "arbitration": {"type": "probability", "preset": "chapter5"}
    }

Every part is optional; a missing part takes the default named in its model. Per tick the live
loop maps the participant's input to the human command u_h, updates the belief p(t) over the
trial's goals (``inference``), asks the autonomy for u_a,g for every goal (``autonomy``) and
blends u_f = alpha u_a,g* + (1 - alpha) u_h (``arbitration``, eq. 5.8 / 7.5). ``interface``
adds chapter 4's interface-level layer in front: the measured interface-level action phi_m is
checked against p(a | phi_m) (eq. 4.6) and filtered or corrected (Algorithm 2) before it
becomes a command. The steps table records the internals of every tick (belief, inferred goal,
alpha, u_h, u_a, u_f, and p(a | phi_m), entropy and intervention for the interface layer).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, model_validator

from stimuli.interfaces.devices import default_mapping
from stimuli.interfaces.modes import ModeSwitching, Paradigm
from stimuli.specs.base import Loc, Problem, SpecModel, refuse
from stimuli.specs.limits import MAX_TIME_LIMIT_S, Bound

Unit = Annotated[float, Field(ge=0.0, le=1.0)]

# What each part accepts, as plain data: a spec names the algorithms and their parameters but
# imports none of them (``stimuli.shared_control.factory`` builds them, and checks at load that
# they build; tests/stimuli/shared_control/test_factory.py keeps these names equal to the
# constructors' keywords).

#: The keywords of each goal-inference scheme (``stimuli.shared_control.inference``) the
#: researcher may set; ``translational_dims`` is the world's.
INFERENCE_PARAMETERS: dict[str, tuple[str, ...]] = {
    "dynamic-field": (
        "tau",
        "excitation",
        "inhibition",
        "switch_probability",
        "radius",
        "prior",
        "max_substeps",
        "simplex",
    ),
    "recursive-bayes": ("concentration", "switch_rate", "transition", "prior"),
    "memory-based": ("cost_scale", "prior", "horizon"),
    "confidence": ("window", "w1", "w2", "distance_scale"),
}
#: The keywords of ``PotentialField``.
POTENTIAL_FIELD_PARAMETERS = (
    "mu",
    "mu_angular",
    "min_distance",
    "min_angle",
    "max_speed",
    "max_angular_speed",
)
#: The keywords of ``StableDSEstimator`` (a ``dynamical-system`` autonomy also takes
#: ``demonstrations`` and ``dt``).
DS_ESTIMATOR_PARAMETERS = (
    "n_components",
    "kmeans_iterations",
    "em_iterations",
    "em_tolerance",
    "covariance_reg",
    "ridge",
    "stability_margin",
    "refine_iterations",
    "seed",
    "align_ends",
)
#: The keywords of ``TurnTakingParameters``.
TURN_TAKING_PARAMETERS = (
    "condition",
    "idle_s",
    "countdown_s",
    "require_action",
    "kappa",
    "beta",
    "domain",
    "gain",
    "arrival_tolerance",
    "max_autonomy_s",
    "centre",
    "end_in_human_turn",
    "goal_margin",
    "blend",
    "evidence",
    "goal_evidence",
    "seed",
)


def snake_case(name: str) -> str:
    """``switchProbability`` -> ``switch_probability`` (snake_case names stay as they are)."""
    return re.sub(r"(?<=[a-z0-9])([A-Z])", r"_\1", name).lower()


def refuse_unknown(what: str, names: Iterable[str], accepted: Iterable[str]) -> None:
    """``ValueError`` naming the first of ``names`` (any case) that ``accepted`` lacks."""
    known = set(accepted)
    for key in names:
        if snake_case(key) not in known:
            raise ValueError(
                f"{what} has no parameter {key!r}; it takes {', '.join(sorted(known)) or 'none'}"
            )


#: Any number among the parameters an inference, autonomy or turn-taking part passes on by
#: name (gains, radii, scales, the entries of a prior or of a demonstration): finite, and
#: far inside a double, so that no product of two of them overflows.
PARAMETER = Bound(-1e6, 1e6)
#: The parameters whose size is a cost (substeps and iterations of a tick or of the fit at
#: load, memories, windows) or a division (time constants), by their snake_case names.
PARAMETER_BOUNDS: dict[str, Bound] = {
    "tau": Bound(1e-3, 1e3),
    "max_substeps": Bound(1, 1000),
    "horizon": Bound(1, 100_000),
    "window": Bound(1e-3, MAX_TIME_LIMIT_S),
    "dt": Bound(1e-3, 10.0),
    "n_components": Bound(1, 50),
    "kmeans_iterations": Bound(0, 1000),
    "em_iterations": Bound(0, 1000),
    "refine_iterations": Bound(0, 1000),
    "seed": Bound(0, 2**32),
    "max_autonomy_s": Bound(0.0, MAX_TIME_LIMIT_S),
}
#: The most numbers a part's parameters may hold (its demonstrations: 100 000 3-D positions;
#: a dynamical-system autonomy is fitted to them when the file loads).
MAX_PARAMETER_NUMBERS = 300_000


def parameter_problems(parameters: dict[str, Any]) -> list[Problem]:
    """Problems of the numbers among a part's named parameters, at their keys' paths."""
    problems: list[Problem] = []
    count = 0

    def visit(value: Any, loc: Loc, bound: Bound) -> None:
        nonlocal count
        if count > MAX_PARAMETER_NUMBERS:
            return
        if isinstance(value, dict):
            for key, item in value.items():
                visit(item, (*loc, str(key)), bound)
        elif isinstance(value, list):
            for i, item in enumerate(value):
                visit(item, (*loc, i), bound)
        elif isinstance(value, int | float) and not isinstance(value, bool):
            count += 1
            message = bound.problem(value)
            if message is not None:
                problems.append((loc, message))

    for key, value in parameters.items():
        visit(value, (key,), PARAMETER_BOUNDS.get(snake_case(key), PARAMETER))
        if count > MAX_PARAMETER_NUMBERS:
            return [((key,), f"the parameters hold more than {MAX_PARAMETER_NUMBERS} numbers")]
    return problems


class StrictPart(SpecModel):
    """A part whose keys are all declared: a misspelt key is refused, not silently ignored
    (inference and autonomy parameters are checked against their classes instead)."""

    model_config = ConfigDict(extra="forbid")


class UserModelSpec(StrictPart):
    """A user model of chapter 4 (p(phi_i | a) or p(phi_m | phi_i)).

    ``wUniform`` makes the delta-plus-uniform mixture of Sec. 4.3.1 (0: the true mapping, 1:
    uniform). ``calibration`` names a calibration protocol whose stored answers, earlier in the
    same session, fit the model instead (Sec. 4.4.2, with ``smoothing`` pseudo-counts, default 0.5:
    Jeffreys' prior, see ``stimuli.interfaces.calibration``); while the
    participant has no such answers, the mixture with ``wUniform`` is used.
    """

    wUniform: Unit = 0.1
    calibration: Literal["internal-model", "input-distortion"] | None = None
    smoothing: float = Field(default=0.5, ge=0.0, le=1000.0)


class InterfaceSpec(StrictPart):
    """Chapter 4's interface-aware assistance over a discrete interface."""

    device: Literal["sip-and-puff", "head-array"] = "sip-and-puff"
    assistance: Literal["none", "filtered", "corrective"] = "corrective"
    entropyThreshold: float | None = Field(
        default=None,
        gt=0.0,
        le=1e3,
        description="epsilon of Algorithm 2 in bits (log base 2): assistance acts only when the "
        "entropy of p(a | phi_m) (eq. 4.6) is below it; null for the default, 1 bit",
    )
    internalModel: UserModelSpec = Field(default_factory=UserModelSpec)
    distortionModel: UserModelSpec = Field(default_factory=UserModelSpec)
    target: Literal["task", "interface"] = Field(
        default="task",
        description="Algorithm 1's argmax over task-level actions a (as written) or over the "
        "intended interface-level action phi_i",
    )
    policyRationality: float = Field(
        default=0.9,
        gt=0.0,
        le=1.0,
        description="p(a* | s) of the user policy p(a | s); the rest spread over the other actions",
    )


class InferenceSpec(SpecModel):
    """Goal inference: ``dynamic-field`` (eq. 5.7), ``recursive-bayes`` (Sec. 5.4.3),
    ``memory-based`` (minimum-cost prediction, Sec. 5.4.3) or ``confidence`` (eq. 7.6-7.7).
    Parameters beyond ``type`` are passed to the scheme by name (see its docstring)."""

    type: Literal["dynamic-field", "recursive-bayes", "memory-based", "confidence"] = (
        "dynamic-field"
    )

    @model_validator(mode="after")
    def _buildable(self) -> InferenceSpec:
        # Built once here, so a misspelt or out-of-range parameter is refused when the file
        # loads rather than when a participant reaches the trial.
        # A misspelt or out-of-range parameter is refused when the file loads rather than when
        # a participant reaches the trial; the values the scheme itself checks are checked by
        # building it (``stimuli.shared_control.factory.shared_control_problems``).
        refuse(parameter_problems(extra_parameters(self)), self.model_extra)
        refuse_unknown(
            f"inference {self.type!r}", extra_parameters(self), INFERENCE_PARAMETERS[self.type]
        )
        return self


class AutonomySpec(SpecModel):
    """Goal-directed autonomy u_a,g: the potential field of Sec. 5.5 (``potential-field``;
    ``mu``, ``muAngular``, ``maxSpeed``, ... passed to it by name, the speed caps defaulting to
    the trial's limits), or stable dynamical systems learned from demonstrations (Sec. 7.2.7,
    ``dynamical-system``: ``demonstrations`` holds per goal, in goal order, a list of
    trajectories of positions sampled every ``dt`` seconds; the positional command comes from
    goal g's system with x* at the goal, the orientation command from the potential field)."""

    type: Literal["potential-field", "dynamical-system"] = "potential-field"

    @model_validator(mode="after")
    def _buildable(self) -> AutonomySpec:
        params = extra_parameters(self)
        refuse(parameter_problems(params), self.model_extra)
        if self.type == "potential-field":
            refuse_unknown("autonomy 'potential-field'", params, POTENTIAL_FIELD_PARAMETERS)
            return self
        demonstrations = {snake_case(k): v for k, v in params.items()}.get("demonstrations")
        if not isinstance(demonstrations, list) or not demonstrations:
            raise ValueError(
                "autonomy 'dynamical-system' needs demonstrations: per goal a list of trajectories"
            )
        unknown = sorted(
            {snake_case(k) for k in params} - {"demonstrations", "dt", *DS_ESTIMATOR_PARAMETERS}
        )
        if unknown:
            raise ValueError(
                f"autonomy 'dynamical-system' has no parameter {unknown[0]!r}; it takes "
                f"demonstrations, dt, {', '.join(sorted(DS_ESTIMATOR_PARAMETERS))}"
            )
        return self

    def n_policies(self) -> int | None:
        """How many goals the demonstrations are for (None for the potential field)."""
        demos = (self.model_extra or {}).get("demonstrations")
        return len(demos) if self.type == "dynamical-system" and isinstance(demos, list) else None


class ArbitrationSpec(StrictPart):
    """alpha from p(g*) (``probability``: rho1, rho2, rho3 of eq. 5.8, chapter 5 or 6 preset) or
    from the confidence c (``confidence``: theta1..theta3 of fig. 7.1, a preset of Sec. 7.3.2 or
    ``tuned``: the preset changed by the cues the participant gave in earlier
    ``assistance-tuning`` trials of the session, table 7.1; ``tuningTable``: ``printed``,
    table 7.1 as printed (default), or ``corrected``, with theta1 of "Less" and "Little More"
    (which move alpha against the cue) and of "Little Less" (no change) read as typos, see
    ``stimuli.shared_control.arbitration.tuning``)."""

    type: Literal["probability", "confidence", "none"] = "probability"
    preset: Literal["chapter5", "chapter6", "tel", "min", "mid", "max"] | None = None
    rho: Annotated[list[Unit], Field(min_length=3, max_length=3)] | None = None
    theta: Annotated[list[Unit], Field(min_length=3, max_length=3)] | None = None
    tuned: bool = False
    tuningTable: Literal["printed", "corrected"] = Field(
        default="printed",
        description="the cue-to-theta table of a tuned arbitration: table 7.1 as printed, or "
        "corrected (theta1 of Less, Little More and Little Less moved with the cue)",
    )

    @model_validator(mode="after")
    def _consistent(self) -> ArbitrationSpec:
        probability = {"chapter5", "chapter6"}
        if self.type == "probability":
            if self.theta is not None or self.tuned:
                raise ValueError("theta and tuned belong to a confidence arbitration")
            if self.preset is not None and self.preset not in probability:
                raise ValueError(f"preset {self.preset!r} is a confidence preset")
            if self.rho is not None and not self.rho[0] < self.rho[1]:
                raise ValueError("rho needs rho1 < rho2")
        if self.tuningTable != "printed" and not self.tuned:
            raise ValueError("tuningTable belongs to a tuned confidence arbitration")
        if self.type == "confidence":
            if self.rho is not None:
                raise ValueError("rho belongs to a probability arbitration")
            if self.preset in probability:
                raise ValueError(f"preset {self.preset!r} is a probability preset")
            if self.theta is not None and not self.theta[0] <= self.theta[1]:
                raise ValueError("theta needs theta1 <= theta2")
        return self


class DisambiguationSpec(StrictPart):
    """Chapter 5's mode-switch assistance (Sec. 5.5, "Disambiguation" paradigm): when the
    participant presses ``requestKey`` the robot switches to the control mode m* whose motion
    would best disambiguate the goals (Algorithm 3, eq. 5.1-5.5), computed from the current
    belief with the field-theoretic inference. ``dt``, ``tB``, ``tC`` (s) and ``w`` are
    Algorithm 3's step, short- and long-term horizons and eq. 5.5's weight."""

    type: Literal["heuristic"] = "heuristic"
    requestKey: str = Field(default="Enter", min_length=1, max_length=32)
    dt: float = Field(default=0.05, gt=0.0, le=1.0)
    tB: float = Field(default=0.5, gt=0.0, le=10.0)
    tC: float = Field(default=1.5, gt=0.0, le=30.0)
    w: Unit = 0.5

    @model_validator(mode="after")
    def _horizons(self) -> DisambiguationSpec:
        if not self.dt <= self.tB < self.tC:
            raise ValueError(f"needs dt <= tB < tC, got {self.dt}, {self.tB}, {self.tC}")
        return self


class TurnTakingSpec(StrictPart):
    """Chapter 6's turn taking (Algorithm 4, Sec. 6.5-6.7) for a point robot with 1-D modes:
    the participant steers (blended, rho of chapter 6); after ``idleS`` without input and a
    ``countdownS`` countdown the autonomy takes a turn and nudges the robot to the state s* that
    best disambiguates the goals (``condition`` "disambiguation") or a random short distance
    toward the inferred goal (``"control"``, Sec. 6.7.3), then hands back. ``kappa``: the entropy
    threshold in bits (null: half the maximum, 0.5 log2 n_g); ``beta``: the fraction of the way
    toward g* when the belief is already confident; ``domain``: s* over the 3 x 3 neighbourhood
    (``local``) or the whole state space. Other parameters of
    ``stimuli.shared_control.protocols.turn_taking.TurnTakingParameters`` by their snake_case
    names under ``options``."""

    condition: Literal["disambiguation", "control"] = "disambiguation"
    idleS: float = Field(default=1.5, gt=0.0, le=30.0)
    countdownS: float = Field(default=3.5, ge=0.0, le=30.0)
    kappa: float | None = Field(default=None, ge=0.0, le=1e3)
    beta: float = Field(default=0.25, gt=0.0, le=1.0)
    domain: Literal["local", "global"] = "local"
    options: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _buildable(self) -> TurnTakingSpec:
        problems = parameter_problems(self.options)
        refuse([(("options", *loc), message) for loc, message in problems], self.options)
        unknown = sorted(set(self.parameters()) - set(TURN_TAKING_PARAMETERS))
        if unknown:
            raise ValueError(
                f"turn taking has no parameter {unknown[0]!r}; "
                f"it takes {', '.join(sorted(TURN_TAKING_PARAMETERS))}"
            )
        return self

    def parameters(self) -> dict[str, Any]:
        """The keywords of ``TurnTakingParameters``."""
        return {
            "condition": self.condition,
            "idle_s": self.idleS,
            "countdown_s": self.countdownS,
            "kappa": self.kappa,
            "beta": self.beta,
            "domain": self.domain,
            **{snake_case(k): v for k, v in self.options.items()},
        }


class SharedControlSpec(StrictPart):
    """The ``sharedControl`` object of a trial (see the module docstring)."""

    interface: InterfaceSpec | None = None
    inference: InferenceSpec = Field(default_factory=InferenceSpec)
    autonomy: AutonomySpec = Field(default_factory=AutonomySpec)
    arbitration: ArbitrationSpec = Field(default_factory=ArbitrationSpec)
    disambiguation: DisambiguationSpec | None = None
    turnTaking: TurnTakingSpec | None = None


def extra_parameters(part: SpecModel) -> dict[str, Any]:
    """The parameters of an inference or autonomy part: every key but ``type``."""
    return dict(part.model_extra or {})


def check_fit(
    shared: SharedControlSpec | None,
    modes: list[list[str]],
    paradigm: Paradigm,
    n_goals: int,
    dims: int,
) -> None:
    """Refuse (``ValueError``) shared control the trial cannot take: demonstrations for another
    number of goals or of another dimension than the world's ``dims`` translational axes; an
    interface layer on modes wider than the device (a 1-D device moves one dimension at a time,
    |m| <= d = 1, Sec. 3.1.2) or with mode switches it does not offer (no direct switching; no
    modePrev on a head array, Sec. 5.5)."""
    if shared is None:
        return
    policies = shared.autonomy.n_policies()
    if policies is not None:
        if policies != n_goals:
            raise ValueError(
                f"sharedControl.autonomy: demonstrations for {policies} goals; "
                f"the trial has {n_goals}"
            )
        demos = (shared.autonomy.model_extra or {})["demonstrations"]
        widths = {len(p) for goal in demos for trajectory in goal for p in trajectory}
        if widths != {dims}:
            raise ValueError(
                f"sharedControl.autonomy: demonstrations must hold {dims}-D positions, "
                f"not {sorted(widths)}-D"
            )
    wide = [axes for axes in modes if len(axes) != 1]
    if shared.disambiguation is not None and dims != 3:
        raise ValueError(
            "sharedControl.disambiguation: the heuristic of chapter 5 needs a 3-D hand "
            "(robot-arm-6dof); a point robot disambiguates by turn taking (chapter 6)"
        )
    if shared.turnTaking is not None:
        if dims != 2:
            raise ValueError(
                "sharedControl.turnTaking: turn taking (chapter 6) runs on point-robot-modes"
            )
        if wide:
            raise ValueError(
                f"sharedControl.turnTaking: the MDP of Sec. 6.4.1 needs one-dimensional "
                f"control modes, not {wide}"
            )
    if shared.interface is None:
        return
    device = shared.interface.device
    if wide:
        raise ValueError(
            f"sharedControl.interface: a {device} moves one dimension at a time, "
            f"but these control modes have several: {wide}"
        )
    try:
        # The device's true mapping f says which mode switches it can make.
        default_mapping(device, ModeSwitching(len(modes), paradigm))
    except ValueError as error:
        raise ValueError(f"sharedControl.interface: {error}") from None
