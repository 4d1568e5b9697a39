"""The ``point-robot-modes`` stimulus type."""

from stimuli.types.plugin import StimulusPlugin

PLUGIN = StimulusPlugin(
    spec_model="stimuli.specs.point_robot:PointRobotModesSpec",
    renderer="point-robot-modes",
    world_factory="stimuli.worlds.point_robot:PointRobotModes.from_spec",
    wire="stimuli.types.point_robot_modes.wire",
    bot="stimuli.types.point_robot_modes.bot:BOT",
)
