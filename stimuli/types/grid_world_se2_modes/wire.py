"""The wire models of ``grid-world-se2-modes`` (``stimuli.types.grid_world.wire``)."""

from stimuli.types.grid_world.wire import GridWorldSE2ModesScene as Scene
from stimuli.types.grid_world.wire import GridWorldSE2ModesSnapshot as Snapshot

__all__ = ["Scene", "Snapshot"]
