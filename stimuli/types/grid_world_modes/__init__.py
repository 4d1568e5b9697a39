"""The ``grid-world-modes`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:GridWorldModesSpec",
    renderer="grid-world-modes",
    world_factory="stimuli.worlds.grid:GridWorldModes.from_spec",
    wire="stimuli.types.grid_world_modes.wire",
    bot="stimuli.types.grid_world_modes.bot:BOT",
    finishability="stimuli.types.finishability:grid_findings",
)
