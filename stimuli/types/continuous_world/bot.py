"""The ``continuous-world`` bot (differential drive): a breadth-first path over 25 px cells,
then the key combination that, tried on a local copy of the world, ends nearest its waypoint."""

from __future__ import annotations

import math
from typing import Any

from stimuli.types.bots import Bot, LivePolicy, skipped
from stimuli.worlds.base import Command, World

_DRIVE_CHOICES: tuple[tuple[str, ...], ...] = (
    ("+linear",),
    ("+linear", "+angular"),
    ("+linear", "-angular"),
    ("+angular",),
    ("-angular",),
    ("-linear",),
    (),
)
_CELL_PX = 25.0


def _free_cells(scene: dict[str, Any], margin: float) -> set[tuple[int, int]]:
    nx, ny = int(scene["width"] // _CELL_PX) + 1, int(scene["height"] // _CELL_PX) + 1
    free = set()
    for i in range(nx):
        for j in range(ny):
            cx, cy = (i + 0.5) * _CELL_PX, (j + 0.5) * _CELL_PX
            inside = (
                margin <= cx <= scene["width"] - margin and margin <= cy <= scene["height"] - margin
            )
            if inside and not any(
                o["x"] - margin <= cx <= o["x"] + o["width"] + margin
                and o["y"] - margin <= cy <= o["y"] + o["height"] + margin
                for o in scene["obstacles"]
                if not o.get("moving")
            ):
                free.add((i, j))
    return free


def _bfs(
    free: set[tuple[int, int]], start: tuple[int, int], goal: tuple[int, int]
) -> list[tuple[int, int]]:
    previous: dict[tuple[int, int], tuple[int, int] | None] = {start: None}
    frontier = [start]
    while frontier and goal not in previous:
        following = []
        for cx, cy in frontier:
            for step in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)):
                cell = (cx + step[0], cy + step[1])
                if cell in free and cell not in previous:
                    previous[cell] = (cx, cy)
                    following.append(cell)
        frontier = following
    if goal not in previous:
        return [goal]
    path = [goal]
    while (before := previous[path[-1]]) is not None:
        path.append(before)
    return path[::-1]


def drive_policy() -> LivePolicy:
    """Differential drive: breadth-first search over 25 px cells for a waypoint, then try each
    key combination on a local copy of the world for 0.25 s and keep the one that ends nearest
    the waypoint (and, near the goal, closest to its heading). Works for the kinematic and the
    dynamic robot alike, whatever their conventions. One policy per trial: it keeps the free
    cells of the trial's static obstacles."""
    cache: dict[str, Any] = {}

    def policy(
        world: World, scene: dict[str, Any], snapshot: dict[str, Any]
    ) -> tuple[list[str], list[str]]:
        human = snapshot["human"]
        goal = scene["goal"]
        target = (goal["x"] + goal["width"] / 2, goal["y"] + goal["height"] / 2)
        size = scene["agents"]["human"]
        if "free" not in cache:
            cache["free"] = _free_cells(scene, 0.5 * math.hypot(size["width"], size["height"]) + 4)
        start = (int(human["x"] // _CELL_PX), int(human["y"] // _CELL_PX))
        end = (int(target[0] // _CELL_PX), int(target[1] // _CELL_PX))
        path = _bfs(cache["free"] | {start, end}, start, end)
        way = path[min(len(path) - 1, 4)]
        waypoint = target if way == end else ((way[0] + 0.5) * _CELL_PX, (way[1] + 0.5) * _CELL_PX)
        best: tuple[float, tuple[str, ...]] = (math.inf, ())
        for choice in _DRIVE_CHOICES:
            world.restore(snapshot)
            velocity = tuple(
                1.0 if f"+{axis}" in choice else -1.0 if f"-{axis}" in choice else 0.0
                for axis in world.control_axes
            )
            world.step(Command(velocity), 0.25)
            after = world.snapshot()["human"]
            score = math.hypot(after["x"] - waypoint[0], after["y"] - waypoint[1])
            if (
                goal.get("angle") is not None
                and math.hypot(after["x"] - target[0], after["y"] - target[1]) < 60
            ):
                score += 2.0 * abs(math.remainder(goal["angle"] - after["angle"], 360.0))
            score += 50.0 * (after["collisions"] - human["collisions"])
            if score < best[0]:
                best = (score, choice)
        return list(best[1]), []

    return policy


BOT = Bot(answer=skipped, policy=drive_policy)
