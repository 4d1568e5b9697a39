"""The ``assistance-tuning`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.assistance_tuning.spec:AssistanceTuningSpec",
    renderer="assistance-tuning",
    session="stimuli.types.assistance_tuning.session:HOOKS",
    bot="stimuli.types.assistance_tuning.bot:BOT",
)
