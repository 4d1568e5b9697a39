"""The wire models of ``grid-world-modes`` (``stimuli.types.grid_world.wire``)."""

from stimuli.types.grid_world.wire import GridWorldModesScene as Scene
from stimuli.types.grid_world.wire import GridWorldModesSnapshot as Snapshot

__all__ = ["Scene", "Snapshot"]
