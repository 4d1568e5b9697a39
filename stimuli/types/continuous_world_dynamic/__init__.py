"""The ``continuous-world-dynamic`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:ContinuousWorldDynamicSpec",
    renderer="continuous-world-dynamic",
    world_factory="stimuli.worlds.diff_drive:ContinuousWorldDynamic.from_spec",
    wire="stimuli.types.continuous_world_dynamic.wire",
    bot="stimuli.types.continuous_world_dynamic.bot:BOT",
    finishability="stimuli.types.finishability:continuous_findings",
)
