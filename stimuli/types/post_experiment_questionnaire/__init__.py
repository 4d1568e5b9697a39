"""The ``post-experiment-questionnaire`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.passive:PostExperimentQuestionnaireSpec",
    renderer="post-experiment-questionnaire",
    bot="stimuli.types.post_experiment_questionnaire.bot:BOT",
)
