"""The ``grid-world`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:GridWorldSpec",
    renderer="grid-world",
    world_factory="stimuli.worlds.grid:GridWorld.from_spec",
    wire="stimuli.types.grid_world.wire",
    bot="stimuli.types.grid_world.bot:BOT",
    finishability="stimuli.types.finishability:grid_findings",
)
