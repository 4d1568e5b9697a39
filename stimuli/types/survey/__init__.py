"""The ``survey`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.survey.spec:SurveySpec",
    renderer="survey",
    bot="stimuli.types.survey.bot:BOT",
)
