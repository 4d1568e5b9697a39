"""The ``video`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.passive:VideoSpec",
    renderer="video",
    bot="stimuli.types.video.bot:BOT",
)
