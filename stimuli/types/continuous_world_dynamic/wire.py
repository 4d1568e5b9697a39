"""The wire models of ``continuous-world-dynamic`` (``stimuli.types.continuous_world.wire``)."""

from stimuli.types.continuous_world.wire import ContinuousWorldDynamicScene as Scene
from stimuli.types.continuous_world.wire import ContinuousWorldSnapshot as Snapshot

__all__ = ["Scene", "Snapshot"]
