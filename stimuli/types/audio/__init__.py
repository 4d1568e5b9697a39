"""The ``audio`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.passive:AudioSpec",
    renderer="audio",
    bot="stimuli.types.audio.bot:BOT",
)
