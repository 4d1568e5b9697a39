"""What a stimulus type tells the platform about itself: its plugin.

Each ``stimuli/types/<type>/`` package defines one ``PLUGIN`` (its ``__init__``), naming every
part of the type by import string, so that importing a plugin imports nothing but this module:
the spec model, the world (MuJoCo, pymunk) and the rest are imported on first use, and a
process pays only for the types its experiments use. The registry (``stimuli.registry``) lists
the plugins, one line per ``stimulusType``; the server knows types only through them.
"""

from __future__ import annotations

import functools
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from stimuli.specs.base import TrialSpec
    from stimuli.types.bots import Bot
    from stimuli.types.finishability import Findings
    from stimuli.types.session import SessionHooks
    from stimuli.types.wire import WireModel
    from stimuli.worlds.base import World


@functools.cache
def load(target: str) -> Any:
    """``"package.module:Name.attribute"`` -> that object (imported on first use)."""
    module, _, attributes = target.partition(":")
    found: Any = importlib.import_module(module)
    for name in attributes.split("."):
        found = getattr(found, name)
    return found


@dataclass(frozen=True)
class StimulusPlugin:
    """One stimulus type, its parts named by import string.

    ``spec_model``: the trial's pydantic model (data only). ``renderer``: the client component
    or world renderer that shows it (``client/src/stimuli/<type>/``). ``world_factory``: for
    live (active) types, what builds the world from the spec; the server then runs the trial
    over the websocket. ``wire``: the module of its wire models (``Scene``, ``Snapshot``),
    published in OpenAPI. ``bot``: how a bot takes the trial (a live policy or a plausible
    answer). ``session``: how earlier results of the session adjust the trial (device
    settings, fitted user models, tuned theta).
    """

    spec_model: str
    renderer: str
    world_factory: str | None = None
    wire: str | None = None
    bot: str | None = None
    session: str | None = None
    finishability: str | None = None

    @property
    def finishability_check(self) -> Callable[[TrialSpec, str], Findings] | None:
        """What says whether anyone can finish a trial of this type (``finishability``):
        ``(errors, warnings)`` of a validated spec at a JSON path."""
        if self.finishability is None:
            return None
        check: Callable[[TrialSpec, str], Findings] = load(self.finishability)
        return check

    @property
    def active(self) -> bool:
        """Whether the trial runs live on the server (it has a world)."""
        return self.world_factory is not None

    @property
    def spec(self) -> type[TrialSpec]:
        model: type[TrialSpec] = load(self.spec_model)
        return model

    @property
    def world(self) -> Callable[[Any], World] | None:
        if self.world_factory is None:
            return None
        factory: Callable[[Any], World] = load(self.world_factory)
        return factory

    @property
    def session_hooks(self) -> SessionHooks | None:
        """How the type's results bear on later trials of the session (``session``'s
        ``SessionHooks``); None for a type whose results do not."""
        if self.session is None:
            return None
        hooks: SessionHooks = load(self.session)
        return hooks

    @property
    def player(self) -> Bot | None:
        """How a bot takes the trial (``bot``'s ``Bot``: the answer it posts, and for a live
        type the policy that drives it); None for a type without a bot."""
        if self.bot is None:
            return None
        found: Bot = load(self.bot)
        return found

    @property
    def scene_model(self) -> type[WireModel] | None:
        """The model of what the world's ``scene()`` sends (``wire``'s ``Scene``)."""
        if self.wire is None:
            return None
        model: type[WireModel] = load(f"{self.wire}:Scene")
        return model

    @property
    def snapshot_model(self) -> type[WireModel] | None:
        """The model of what the world's ``snapshot()`` sends (``wire``'s ``Snapshot``)."""
        if self.wire is None:
            return None
        model: type[WireModel] = load(f"{self.wire}:Snapshot")
        return model
