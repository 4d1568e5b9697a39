"""The ``device-check`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.device_check:DeviceCheckSpec",
    renderer="device-check",
    bot="stimuli.types.device_check.bot:BOT",
)
