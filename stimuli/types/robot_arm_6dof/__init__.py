"""The ``robot-arm-6dof`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.arm6:Arm6DofSpec",
    renderer="robot-arm-6dof",
    world_factory="stimuli.worlds.arm_6dof:Arm6Dof.from_spec",
    wire="stimuli.types.robot_arm_6dof.wire",
    bot="stimuli.types.robot_arm_6dof.bot:BOT",
)
