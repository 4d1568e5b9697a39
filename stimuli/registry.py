"""Stimulus registry: one line per ``stimulusType``, naming its plugin by import string.

A type is a package ``stimuli/types/<type>/`` whose ``PLUGIN`` (``stimuli.types.plugin``)
names its spec model, its world (live types) and its client renderer; adding a type is that
package, its client folder and one line here. Plugins are imported on first lookup and name
their parts by import string in turn: importing the registry imports no spec model and no
world.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from stimuli.specs.base import TrialSpec
from stimuli.types.plugin import StimulusPlugin, load

PLUGINS: dict[str, str] = {
    "text-display": "stimuli.types.text_display:PLUGIN",
    "consent": "stimuli.types.consent:PLUGIN",
    "image": "stimuli.types.image:PLUGIN",
    "audio": "stimuli.types.audio:PLUGIN",
    "video": "stimuli.types.video:PLUGIN",
    "survey": "stimuli.types.survey:PLUGIN",
    "post-experiment-questionnaire": "stimuli.types.post_experiment_questionnaire:PLUGIN",
    "assistance-tuning": "stimuli.types.assistance_tuning:PLUGIN",
    "interface-calibration": "stimuli.types.interface_calibration:PLUGIN",
    "device-check": "stimuli.types.device_check:PLUGIN",
    "grid-world": "stimuli.types.grid_world:PLUGIN",
    "grid-world-modes": "stimuli.types.grid_world_modes:PLUGIN",
    "grid-world-se2-modes": "stimuli.types.grid_world_se2_modes:PLUGIN",
    "continuous-world": "stimuli.types.continuous_world:PLUGIN",
    "continuous-world-dynamic": "stimuli.types.continuous_world_dynamic:PLUGIN",
    "robot-arm": "stimuli.types.robot_arm:PLUGIN",
    "robot-arm-6dof": "stimuli.types.robot_arm_6dof:PLUGIN",
    "point-robot-modes": "stimuli.types.point_robot_modes:PLUGIN",
}


class Registry(Mapping[str, StimulusPlugin]):
    """``stimulusType`` -> its plugin, imported on first lookup."""

    def __init__(self, plugins: Mapping[str, str]) -> None:
        self._plugins = dict(plugins)

    def __getitem__(self, stimulus_type: str) -> StimulusPlugin:
        plugin: StimulusPlugin = load(self._plugins[stimulus_type])
        return plugin

    def __iter__(self) -> Iterator[str]:
        return iter(self._plugins)

    def __len__(self) -> int:
        return len(self._plugins)


REGISTRY = Registry(PLUGINS)

__all__ = ["PLUGINS", "REGISTRY", "Registry", "StimulusPlugin", "TrialSpec"]
