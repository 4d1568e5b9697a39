"""The base of every live type's wire models (``stimuli/types/<type>/wire.py``).

A type's wire module defines ``Scene`` and ``Snapshot``: pydantic models of exactly what its
world's ``scene()`` and ``snapshot()`` emit (the websocket's ``welcome.scene``,
``welcome.snapshot`` and ``snapshot.snapshot``). They describe the wire, they do not build
it: the worlds send their JSON as before. They are published in the OpenAPI document (the
client's TypeScript types are generated from them) and every snapshot of every world is
validated against them in the tests (``stimuli.checker``'s ``snapshot_validator``).
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class WireModel(BaseModel):
    """A scene or snapshot as sent: every key named, none more, finite numbers only."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)


class WorldMode(WireModel):
    """One control mode: its label and the control axes it moves."""

    name: str
    axes: list[str]
