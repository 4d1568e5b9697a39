"""The ``image`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.image.spec:ImageSpec",
    renderer="image",
    bot="stimuli.types.image.bot:BOT",
)
