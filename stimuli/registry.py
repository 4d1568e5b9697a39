"""Stimulus registry: one entry per ``stimulusType`` with its spec model, world and renderer.

Adding a stimulus type means a spec module in ``stimuli/specs``, a world in ``stimuli/worlds``
(for active stimuli), a renderer folder in the client, and one line in ``REGISTRY``. The
registry lives outside both packages so that worlds may import their specs freely.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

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
from stimuli.worlds.arm import Arm6Dof, PlanarArm
from stimuli.worlds.base import World
from stimuli.worlds.diff_drive import ContinuousWorld, ContinuousWorldDynamic
from stimuli.worlds.grid import GridWorld, GridWorldModes, GridWorldSE2Modes
from stimuli.worlds.point_robot import PointRobotModes


@dataclass(frozen=True)
class StimulusEntry:
    """What the platform knows of one stimulus type.

    ``active`` stimuli are simulated on the server during a live trial by the world that
    ``world`` builds from the spec; ``renderer`` names the client component that draws them.
    """

    spec: type[TrialSpec]
    active: bool
    renderer: str
    world: Callable[[Any], World] | None = None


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
    "grid-world": StimulusEntry(GridWorldSpec, True, "grid-world", GridWorld.from_spec),
    "grid-world-modes": StimulusEntry(
        GridWorldModesSpec, True, "grid-world-modes", GridWorldModes.from_spec
    ),
    "grid-world-se2-modes": StimulusEntry(
        GridWorldSE2ModesSpec, True, "grid-world-se2-modes", GridWorldSE2Modes.from_spec
    ),
    "continuous-world": StimulusEntry(
        ContinuousWorldSpec, True, "continuous-world", ContinuousWorld.from_spec
    ),
    "continuous-world-dynamic": StimulusEntry(
        ContinuousWorldDynamicSpec,
        True,
        "continuous-world-dynamic",
        ContinuousWorldDynamic.from_spec,
    ),
    "robot-arm": StimulusEntry(RobotArmSpec, True, "robot-arm", PlanarArm.from_spec),
    "robot-arm-6dof": StimulusEntry(Arm6DofSpec, True, "robot-arm-6dof", Arm6Dof.from_spec),
    "point-robot-modes": StimulusEntry(
        PointRobotModesSpec, True, "point-robot-modes", PointRobotModes.from_spec
    ),
}

__all__ = ["REGISTRY", "StimulusEntry", "TrialSpec"]
