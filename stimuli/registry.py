"""Stimulus registry: one entry per ``stimulusType`` with its spec model, world and renderer.

Adding a stimulus type means a spec module in ``stimuli/specs``, a world in ``stimuli/worlds``
(for active stimuli), a renderer folder in the client, and one line in ``REGISTRY``. The
registry lives outside both packages so that worlds may import their specs freely, and names
both by import string: importing it imports no spec module but ``stimuli.specs.base``, and no
world.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from stimuli.specs.base import TrialSpec

if TYPE_CHECKING:
    from stimuli.worlds.base import World


@functools.cache
def _import(target: str) -> Any:
    """``"package.module:Name.attribute"`` -> that object (imported on first use)."""
    module, _, attributes = target.partition(":")
    found: Any = importlib.import_module(module)
    for name in attributes.split("."):
        found = getattr(found, name)
    return found


@dataclass(frozen=True)
class StimulusEntry:
    """What the platform knows of one stimulus type.

    ``active`` stimuli are simulated on the server during a live trial by the world that
    ``world`` builds from the spec; ``renderer`` names the client component that draws them.
    The spec model and the world are named by import string (``spec_model``,
    ``world_factory``) and imported on first use: a process pays for the spec models of the
    types its experiments use (pydantic builds each model's validator when its module loads)
    and for MuJoCo or pymunk only when a trial needs that world.
    """

    spec_model: str
    active: bool
    renderer: str
    world_factory: str | None = None

    @property
    def spec(self) -> type[TrialSpec]:
        model: type[TrialSpec] = _import(self.spec_model)
        return model

    @property
    def world(self) -> Callable[[Any], World] | None:
        if self.world_factory is None:
            return None
        factory: Callable[[Any], World] = _import(self.world_factory)
        return factory


_ACTIVE = "stimuli.specs.active"
_PASSIVE = "stimuli.specs.passive"

REGISTRY: dict[str, StimulusEntry] = {
    "text-display": StimulusEntry(f"{_PASSIVE}:TextDisplaySpec", False, "text-display"),
    "consent": StimulusEntry(f"{_PASSIVE}:ConsentSpec", False, "consent"),
    "image": StimulusEntry(f"{_PASSIVE}:ImageSpec", False, "image"),
    "audio": StimulusEntry(f"{_PASSIVE}:AudioSpec", False, "audio"),
    "video": StimulusEntry(f"{_PASSIVE}:VideoSpec", False, "video"),
    "survey": StimulusEntry(f"{_PASSIVE}:SurveySpec", False, "survey"),
    "post-experiment-questionnaire": StimulusEntry(
        f"{_PASSIVE}:PostExperimentQuestionnaireSpec", False, "post-experiment-questionnaire"
    ),
    "assistance-tuning": StimulusEntry(
        "stimuli.specs.tuning:AssistanceTuningSpec", False, "assistance-tuning"
    ),
    "interface-calibration": StimulusEntry(
        "stimuli.specs.calibration:InterfaceCalibrationSpec", False, "interface-calibration"
    ),
    "device-check": StimulusEntry(
        "stimuli.specs.device_check:DeviceCheckSpec", False, "device-check"
    ),
    "grid-world": StimulusEntry(
        f"{_ACTIVE}:GridWorldSpec", True, "grid-world", "stimuli.worlds.grid:GridWorld.from_spec"
    ),
    "grid-world-modes": StimulusEntry(
        f"{_ACTIVE}:GridWorldModesSpec",
        True,
        "grid-world-modes",
        "stimuli.worlds.grid:GridWorldModes.from_spec",
    ),
    "grid-world-se2-modes": StimulusEntry(
        f"{_ACTIVE}:GridWorldSE2ModesSpec",
        True,
        "grid-world-se2-modes",
        "stimuli.worlds.grid:GridWorldSE2Modes.from_spec",
    ),
    "continuous-world": StimulusEntry(
        f"{_ACTIVE}:ContinuousWorldSpec",
        True,
        "continuous-world",
        "stimuli.worlds.diff_drive:ContinuousWorld.from_spec",
    ),
    "continuous-world-dynamic": StimulusEntry(
        f"{_ACTIVE}:ContinuousWorldDynamicSpec",
        True,
        "continuous-world-dynamic",
        "stimuli.worlds.diff_drive:ContinuousWorldDynamic.from_spec",
    ),
    "robot-arm": StimulusEntry(
        f"{_ACTIVE}:RobotArmSpec",
        True,
        "robot-arm",
        "stimuli.worlds.arm_planar:PlanarArm.from_spec",
    ),
    "robot-arm-6dof": StimulusEntry(
        "stimuli.specs.arm6:Arm6DofSpec",
        True,
        "robot-arm-6dof",
        "stimuli.worlds.arm_6dof:Arm6Dof.from_spec",
    ),
    "point-robot-modes": StimulusEntry(
        "stimuli.specs.point_robot:PointRobotModesSpec",
        True,
        "point-robot-modes",
        "stimuli.worlds.point_robot:PointRobotModes.from_spec",
    ),
}

__all__ = ["REGISTRY", "StimulusEntry", "TrialSpec"]
