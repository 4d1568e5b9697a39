"""The ``post-experiment-questionnaire`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.post_experiment_questionnaire.spec:PostExperimentQuestionnaireSpec",
    renderer="post-experiment-questionnaire",
    bot="stimuli.types.post_experiment_questionnaire.bot:BOT",
)
