"""The ``text-display`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.text_display.spec:TextDisplaySpec",
    renderer="text-display",
    bot="stimuli.types.text_display.bot:BOT",
)
