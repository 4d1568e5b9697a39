"""The ``audio`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.audio.spec:AudioSpec",
    renderer="audio",
    bot="stimuli.types.audio.bot:BOT",
)
