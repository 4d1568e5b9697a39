"""The ``consent`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.consent.spec:ConsentSpec",
    renderer="consent",
    bot="stimuli.types.consent.bot:BOT",
)
