"""The ``video`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.video.spec:VideoSpec",
    renderer="video",
    bot="stimuli.types.video.bot:BOT",
)
