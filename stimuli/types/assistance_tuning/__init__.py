"""The ``assistance-tuning`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.tuning:AssistanceTuningSpec",
    renderer="assistance-tuning",
    bot="stimuli.types.assistance_tuning.bot:BOT",
)
