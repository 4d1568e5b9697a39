"""The ``device-check`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.device_check.spec:DeviceCheckSpec",
    renderer="device-check",
    session="stimuli.types.device_check.session:HOOKS",
    bot="stimuli.types.device_check.bot:BOT",
)
