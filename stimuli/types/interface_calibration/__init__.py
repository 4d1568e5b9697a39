"""The ``interface-calibration`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.types.interface_calibration.spec:InterfaceCalibrationSpec",
    renderer="interface-calibration",
    session="stimuli.types.interface_calibration.session:HOOKS",
    bot="stimuli.types.interface_calibration.bot:BOT",
)
