"""The ``continuous-world`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:ContinuousWorldSpec",
    renderer="continuous-world",
    world_factory="stimuli.worlds.diff_drive:ContinuousWorld.from_spec",
    wire="stimuli.types.continuous_world.wire",
    bot="stimuli.types.continuous_world.bot:BOT",
    finishability="stimuli.types.finishability:continuous_findings",
)
