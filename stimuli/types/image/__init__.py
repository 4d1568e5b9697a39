"""The ``image`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.passive:ImageSpec",
    renderer="image",
    bot="stimuli.types.image.bot:BOT",
)
