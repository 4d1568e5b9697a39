"""The ``robot-arm`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.active:RobotArmSpec",
    renderer="robot-arm",
    world_factory="stimuli.worlds.arm_planar:PlanarArm.from_spec",
    wire="stimuli.types.robot_arm.wire",
    bot="stimuli.types.robot_arm.bot:BOT",
)
