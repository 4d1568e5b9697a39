"""A* search over discrete states, and its 4-connected grid special case.

RemoteHRI's autonomous grid agent planned with A* (``client/src/services/AStarPlanning.js``):
4-connected moves of unit cost, Manhattan heuristic, neighbours expanded in the order left,
right, up, down. This module keeps those choices and makes the search deterministic: ties
in ``f = g + h`` go to the smaller ``h`` (the state nearer the goal), then to the state
pushed first, so the same world always yields the same plan.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable, Collection, Hashable, Iterable
from dataclasses import dataclass
from typing import TypeVar

S = TypeVar("S", bound=Hashable)

Cell = tuple[int, int]

#: Unit moves in RemoteHRI's expansion order (x to the right, y down: (0, 0) is top left).
GRID_MOVES: tuple[tuple[str, int, int], ...] = (
    ("left", -1, 0),
    ("right", 1, 0),
    ("up", 0, -1),
    ("down", 0, 1),
)


@dataclass
class Budget:
    """Expansions left to the searches that share it (e.g. those of one world step)."""

    left: int


def astar(
    start: S,
    is_goal: Callable[[S], bool],
    neighbors: Callable[[S], Iterable[tuple[S, float]]],
    heuristic: Callable[[S], float],
    max_expansions: int = 1_000_000,
    budget: Budget | None = None,
) -> list[S] | None:
    """The cheapest path from ``start`` to a state where ``is_goal`` holds, or ``None``.

    ``neighbors(s)`` yields ``(successor, step_cost)`` with ``step_cost >= 0``; ``heuristic``
    must be admissible (never above the true cost to go) for the path to be optimal. The
    path includes ``start`` (so ``path[1]`` is the first move); a start that is already a
    goal gives ``[start]``. ``max_expansions`` bounds the work, and so does a shared
    ``budget`` (each expansion takes one); exceeding either returns ``None``.
    """
    counter = itertools.count()
    h0 = heuristic(start)
    frontier: list[tuple[float, float, int, S]] = [(h0, h0, next(counter), start)]
    cost: dict[S, float] = {start: 0.0}
    parent: dict[S, S] = {}
    closed: set[S] = set()
    while frontier:
        _, _, _, state = heapq.heappop(frontier)
        if state in closed:
            continue  # a stale entry: the state was reached again more cheaply
        if is_goal(state):
            path = [state]
            while path[-1] in parent:
                path.append(parent[path[-1]])
            path.reverse()
            return path
        closed.add(state)
        if len(closed) > max_expansions:
            return None
        if budget is not None:
            if budget.left <= 0:
                return None
            budget.left -= 1
        g = cost[state]
        for successor, step_cost in neighbors(state):
            if successor in closed:
                continue
            new_cost = g + step_cost
            if new_cost < cost.get(successor, float("inf")):
                cost[successor] = new_cost
                parent[successor] = state
                h = heuristic(successor)
                heapq.heappush(frontier, (new_cost + h, h, next(counter), successor))
    return None


def manhattan(a: Cell, b: Cell) -> int:
    """``|ax - bx| + |ay - by|``: the admissible A* heuristic on a 4-connected unit grid."""
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def grid_astar(
    width: int,
    height: int,
    start: Cell,
    goal: Cell,
    blocked: Collection[Cell] = (),
) -> list[Cell] | None:
    """The shortest 4-connected path of cells from ``start`` to ``goal`` (both included).

    ``blocked`` cells cannot be entered (the start may be blocked: the agent is leaving it);
    ``None`` when the goal cannot be reached. Cells are ``(x, y)`` with ``0 <= x < width``,
    ``0 <= y < height``.
    """
    blocked_set = frozenset(blocked)

    def neighbors(cell: Cell) -> Iterable[tuple[Cell, float]]:
        x, y = cell
        for _, dx, dy in GRID_MOVES:
            nx, ny = x + dx, y + dy
            if 0 <= nx < width and 0 <= ny < height and (nx, ny) not in blocked_set:
                yield (nx, ny), 1.0

    return astar(start, lambda c: c == goal, neighbors, lambda c: manhattan(c, goal))
