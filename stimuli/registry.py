"""Stimulus registry: one entry per ``stimulusType`` with its spec model, world and renderer.

Adding a stimulus type means a spec module in ``stimuli/specs``, a world in ``stimuli/worlds``
(for active stimuli), a renderer folder in the client, and one line in ``REGISTRY``. The
registry lives outside both packages so that worlds may import their specs freely.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from stimuli.specs.active import (
    ContinuousWorldDynamicSpec,
    ContinuousWorldSpec,
    GridWorldModesSpec,
    GridWorldSE2ModesSpec,
    GridWorldSpec,
    RobotArmSpec,
)
from stimuli.specs.arm6 import Arm6DofSpec
from stimuli.specs.base import TrialSpec
from stimuli.specs.calibration import InterfaceCalibrationSpec
from stimuli.specs.device_check import DeviceCheckSpec
from stimuli.specs.passive import (
    AudioSpec,
    ConsentSpec,
    ImageSpec,
    PostExperimentQuestionnaireSpec,
    SurveySpec,
    TextDisplaySpec,
    VideoSpec,
)
from stimuli.specs.point_robot import PointRobotModesSpec
from stimuli.specs.tuning import AssistanceTuningSpec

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
    The world is named by import string (``world_factory``) and imported on first use, so a
    process that serves no arm never pays for MuJoCo, nor any process for it at start-up.
    """

    spec: type[TrialSpec]
    active: bool
    renderer: str
    world_factory: str | None = None

    @property
    def world(self) -> Callable[[Any], World] | None:
        if self.world_factory is None:
            return None
        factory: Callable[[Any], World] = _import(self.world_factory)
        return factory


REGISTRY: dict[str, StimulusEntry] = {
    "text-display": StimulusEntry(TextDisplaySpec, False, "text-display"),
    "consent": StimulusEntry(ConsentSpec, False, "consent"),
    "image": StimulusEntry(ImageSpec, False, "image"),
    "audio": StimulusEntry(AudioSpec, False, "audio"),
    "video": StimulusEntry(VideoSpec, False, "video"),
    "survey": StimulusEntry(SurveySpec, False, "survey"),
    "post-experiment-questionnaire": StimulusEntry(
        PostExperimentQuestionnaireSpec, False, "post-experiment-questionnaire"
    ),
    "assistance-tuning": StimulusEntry(AssistanceTuningSpec, False, "assistance-tuning"),
    "interface-calibration": StimulusEntry(
        InterfaceCalibrationSpec, False, "interface-calibration"
    ),
    "device-check": StimulusEntry(DeviceCheckSpec, False, "device-check"),
    "grid-world": StimulusEntry(
        GridWorldSpec, True, "grid-world", "stimuli.worlds.grid:GridWorld.from_spec"
    ),
    "grid-world-modes": StimulusEntry(
        GridWorldModesSpec, True, "grid-world-modes", "stimuli.worlds.grid:GridWorldModes.from_spec"
    ),
    "grid-world-se2-modes": StimulusEntry(
        GridWorldSE2ModesSpec,
        True,
        "grid-world-se2-modes",
        "stimuli.worlds.grid:GridWorldSE2Modes.from_spec",
    ),
    "continuous-world": StimulusEntry(
        ContinuousWorldSpec,
        True,
        "continuous-world",
        "stimuli.worlds.diff_drive:ContinuousWorld.from_spec",
    ),
    "continuous-world-dynamic": StimulusEntry(
        ContinuousWorldDynamicSpec,
        True,
        "continuous-world-dynamic",
        "stimuli.worlds.diff_drive:ContinuousWorldDynamic.from_spec",
    ),
    "robot-arm": StimulusEntry(
        RobotArmSpec, True, "robot-arm", "stimuli.worlds.arm:PlanarArm.from_spec"
    ),
    "robot-arm-6dof": StimulusEntry(
        Arm6DofSpec, True, "robot-arm-6dof", "stimuli.worlds.arm:Arm6Dof.from_spec"
    ),
    "point-robot-modes": StimulusEntry(
        PointRobotModesSpec,
        True,
        "point-robot-modes",
        "stimuli.worlds.point_robot:PointRobotModes.from_spec",
    ),
}

__all__ = ["REGISTRY", "StimulusEntry", "TrialSpec"]
