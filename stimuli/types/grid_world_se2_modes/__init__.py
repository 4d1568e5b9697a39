"""The ``grid-world-se2-modes`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:GridWorldSE2ModesSpec",
    renderer="grid-world-se2-modes",
    world_factory="stimuli.worlds.grid:GridWorldSE2Modes.from_spec",
    wire="stimuli.types.grid_world_se2_modes.wire",
    bot="stimuli.types.grid_world_se2_modes.bot:BOT",
    finishability="stimuli.types.finishability:grid_findings",
)
