"""What the grid worlds (``stimuli.worlds.grid``) send: ``scene()`` and ``snapshot()``.

Shared by ``grid-world``, ``grid-world-modes`` (``num_modes``, ``modes``, ``mode``,
``mode_switches``) and ``grid-world-se2-modes`` (also ``heading_step_deg``, headings and
``rotations``); each type's models require exactly the keys its world sends. Cells are
``[x, y]``, ``(0, 0)`` the top-left cell; headings are degrees.
"""

from __future__ import annotations

from pydantic import Field

from stimuli.types.wire import WireModel

Cell = tuple[int, int]


class GridWorldPose(WireModel):
    x: int
    y: int
    angle: float | None = Field(
        default=None, description="Heading in degrees (grid-world-se2-modes only)."
    )


class GridWorldMover(WireModel):
    """A moving obstacle's displacement per world tick (cells)."""

    dx: int
    dy: int


class GridWorldScene(WireModel):
    stimulus_type: str
    width: int
    height: int
    goal: GridWorldPose
    obstacles: list[Cell] = Field(description="The static obstacles' cells.")
    moving_obstacles: list[GridWorldMover]
    gridlines: bool
    tick_s: float = Field(description="Seconds per world tick (moving obstacles, the agent).")
    cell_size_m: float
    has_human: bool
    has_agent: bool


class GridWorldSnapshot(WireModel):
    time: float
    clock: float
    ticks: int
    human: GridWorldPose | None
    agent: GridWorldPose | None
    moving_obstacles: list[Cell]
    moves: int
    path_length_cells: int
    agent_moves: int
    blocked: dict[str, int] = Field(description="Refused moves, counted by reason.")
    agent_waits: int
    started: bool
    paused: bool
    done: bool
    success: bool
    done_time: float | None


class GridWorldModesScene(GridWorldScene):
    num_modes: int
    modes: list[list[str]] = Field(description="The dimensions each mode moves, in order.")


class GridWorldModesSnapshot(GridWorldSnapshot):
    mode: int = Field(description="1-based.")
    mode_switches: int


class GridWorldSE2ModesScene(GridWorldModesScene):
    heading_step_deg: float


class GridWorldSE2ModesSnapshot(GridWorldModesSnapshot):
    rotations: int


Scene = GridWorldScene
Snapshot = GridWorldSnapshot
