"""The autonomous differential-drive agent: A* over an inflated occupancy grid, then a
segment-wise pure-pursuit controller that turns in place at sharp corners.

RemoteHRI's ``ContinuousWorld`` (``client/src/components/ActiveStimulus/ContinuousWorld``)
planned the robot centre with A* over cells of ``gridApproximation`` pixels, marking every
obstacle (and the human robot) occupied after inflating it by ``max(w/2, h/2, w/2 * sqrt 2)``,
then steered through waypoints with a rate-limited proportional heading controller that
drove forwards only once the heading error was small. This module keeps the grid, the
inflation by the robot's circumscribed radius and the "turn, then drive" behaviour, and
changes what made that agent fragile:

- the inflation adds one cell (``GridMap`` docstring) so that a straight segment between free
  cell centres keeps the whole robot clear of every obstacle despite the discretisation;
- the 8-connected search (no corner cutting, octile heuristic, deterministic ties) runs on
  blocks of k x k cells first when the grid is large (k = 3 for RemoteHRI's 3 px cells and
  50 px robots: 84 x 84 blocks instead of 250 x 250 cells, a few ms instead of 30-70 ms),
  falling back to the cells only when a passage is narrower than a block, and answering
  "no path" at block cost (``coarsen``);
- the path is shortened to its visible corners (string pulling), so the robot drives
  straight lines;
- the controller is pure pursuit along the current segment (the look-ahead point never passes
  the segment's end, so corners are not cut), with braking before a corner it must turn at.

Everything is plain functions over floats and numpy arrays in one length unit (the worlds
use metres); angles are radians, counter-clockwise.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from stimuli.geometry import wrap_pi_floor
from stimuli.worlds.diff_drive_geometry import Point, Rect

Cell = tuple[int, int]  # (column i along x, row j along y)
Blocked = NDArray[np.bool_]  # shape (ny, nx): True where the robot centre may not be

_SQRT2 = math.sqrt(2.0)
_MOVES: tuple[tuple[int, int, float], ...] = (
    (1, 0, 1.0),
    (-1, 0, 1.0),
    (0, 1, 1.0),
    (0, -1, 1.0),
    (1, 1, _SQRT2),
    (1, -1, _SQRT2),
    (-1, 1, _SQRT2),
    (-1, -1, _SQRT2),
)


class GridMap:
    """Occupancy of a ``width x height`` world on square cells of side ``cell``.

    A cell is blocked when its centre lies closer than ``radius + cell`` to an obstacle or
    to the world's edge, ``radius`` being the robot's circumscribed radius. The extra cell
    bounds the discretisation error: a straight segment whose sample points all fall in free
    cells stays at least ``radius + cell - cell / sqrt 2 > radius`` from every obstacle, so
    the robot (any heading) fits along it.
    """

    def __init__(
        self, width: float, height: float, cell: float, obstacles: Sequence[Rect], radius: float
    ) -> None:
        if cell <= 0:
            raise ValueError(f"cell must be positive, not {cell!r}")
        self.width, self.height, self.cell = width, height, cell
        self.radius = radius
        self.clearance = radius + cell
        self.nx = max(1, math.ceil(width / cell))
        self.ny = max(1, math.ceil(height / cell))
        self._xs = (np.arange(self.nx) + 0.5) * cell
        self._ys = (np.arange(self.ny) + 0.5) * cell
        c = self.clearance
        blocked = np.zeros((self.ny, self.nx), dtype=np.bool_)
        blocked |= ((self._xs < c) | (self._xs > width - c))[None, :]
        blocked |= ((self._ys < c) | (self._ys > height - c))[:, None]
        for rect in obstacles:
            blocked |= self._near_rect(rect, c)
        self.static: Blocked = blocked

    def _near_rect(self, rect: Rect, distance: float) -> Blocked:
        dx = np.maximum(np.abs(self._xs - rect.centre[0]) - 0.5 * rect.width, 0.0)
        dy = np.maximum(np.abs(self._ys - rect.centre[1]) - 0.5 * rect.height, 0.0)
        near: Blocked = (dy[:, None] ** 2 + dx[None, :] ** 2) < distance * distance
        return near

    def blocked_with(
        self, discs: Sequence[tuple[Point, float]] = (), rects: Sequence[Rect] = ()
    ) -> Blocked:
        """The static occupancy plus discs (centre, radius: inflated by ``cell`` as well) and
        rectangles (inflated like the static obstacles)."""
        if not discs and not rects:
            return self.static
        blocked = self.static.copy()
        for (x, y), r in discs:
            d = r + self.cell
            blocked |= ((self._ys - y) ** 2)[:, None] + ((self._xs - x) ** 2)[None, :] < d * d
        for rect in rects:
            blocked |= self._near_rect(rect, self.clearance)
        return blocked

    def cell_of(self, p: Point) -> Cell:
        i = min(self.nx - 1, max(0, math.floor(p[0] / self.cell)))
        j = min(self.ny - 1, max(0, math.floor(p[1] / self.cell)))
        return (i, j)

    def centre_of(self, cell: Cell) -> Point:
        return ((cell[0] + 0.5) * self.cell, (cell[1] + 0.5) * self.cell)

    def line_is_free(self, blocked: Blocked, a: Point, b: Point) -> bool:
        """Whether every point of segment ``ab`` sampled at a third of a cell is in a free cell."""
        length = math.hypot(b[0] - a[0], b[1] - a[1])
        n = max(2, math.ceil(length / (self.cell / 3.0)) + 1)
        t = np.linspace(0.0, 1.0, n)
        i = np.clip(np.floor((a[0] + t * (b[0] - a[0])) / self.cell), 0, self.nx - 1)
        j = np.clip(np.floor((a[1] + t * (b[1] - a[1])) / self.cell), 0, self.ny - 1)
        return not bool(blocked[j.astype(np.intp), i.astype(np.intp)].any())


def astar_grid(blocked: Blocked, start: Cell, goal: Cell) -> list[Cell] | None:
    """The shortest 8-connected path of free cells from ``start`` to ``goal`` (both free), or
    ``None``. Diagonal moves cost sqrt 2 and may not cut a blocked corner; the octile
    heuristic is consistent, so the path is optimal; equal ``f`` pops first-in first-out,
    so the same grid always gives the same path."""
    ny, nx = blocked.shape
    if blocked[start[1], start[0]] or blocked[goal[1], goal[0]]:
        return None
    # A blocked border spares the bounds checks; cells are flat indices into the padded grid.
    w = nx + 2
    padded = np.ones((ny + 2, w), dtype=np.bool_)
    padded[1:-1, 1:-1] = blocked
    flat: list[bool] = padded.ravel().tolist()
    s = (start[1] + 1) * w + start[0] + 1
    g = (goal[1] + 1) * w + goal[0] + 1
    gx, gy = goal[0] + 1, goal[1] + 1
    size = len(flat)
    cost = [math.inf] * size
    parent = [-1] * size
    closed = bytearray(size)
    straight = ((1, 1.0), (-1, 1.0), (w, 1.0), (-w, 1.0))
    diagonal = ((1 + w, 1, w), (1 - w, 1, -w), (-1 + w, -1, w), (-1 - w, -1, -w))
    k2 = _SQRT2 - 2.0
    cost[s] = 0.0
    dx0, dy0 = abs(start[0] - goal[0]), abs(start[1] - goal[1])
    heap: list[tuple[float, int, int]] = [(dx0 + dy0 + k2 * min(dx0, dy0), 0, s)]
    counter = 0
    push, pop = heapq.heappush, heapq.heappop
    while heap:
        k = pop(heap)[2]
        if closed[k]:
            continue
        if k == g:
            path = [k]
            while path[-1] != s:
                path.append(parent[path[-1]])
            path.reverse()
            return [(c % w - 1, c // w - 1) for c in path]
        closed[k] = 1
        base = cost[k]
        for offset, step in straight:
            n = k + offset
            if flat[n] or closed[n]:
                continue
            new = base + step
            if new < cost[n]:
                cost[n], parent[n] = new, k
                counter += 1
                hx, hy = abs(n % w - gx), abs(n // w - gy)
                push(heap, (new + hx + hy + k2 * (hx if hx < hy else hy), counter, n))
        for offset, ox, oy in diagonal:
            n = k + offset
            if flat[n] or closed[n] or flat[k + ox] or flat[k + oy]:
                continue
            new = base + _SQRT2
            if new < cost[n]:
                cost[n], parent[n] = new, k
                counter += 1
                hx, hy = abs(n % w - gx), abs(n // w - gy)
                push(heap, (new + hx + hy + k2 * (hx if hx < hy else hy), counter, n))
    return None


def coarsen(blocked: Blocked, k: int, *, optimistic: bool = False) -> Blocked:
    """Blocks of ``k x k`` cells (cells off the grid count as blocked).

    A block is blocked where any of its cells is; then a path of free blocks is a path of
    free cells (neighbouring blocks' centre cells are joined by free cells, and a diagonal
    move needs both side blocks free). ``optimistic`` blocks only blocks whose cells all are;
    then a path of free cells maps onto a path of free blocks (a diagonal step's side cells
    lie in the side blocks), so no optimistic path means no path at all.
    """
    ny, nx = blocked.shape
    cy, cx = -(-ny // k), -(-nx // k)
    padded = np.ones((cy * k, cx * k), dtype=np.bool_)
    padded[:ny, :nx] = blocked
    blocks = padded.reshape(cy, k, cx, k)
    coarse: Blocked = np.asarray(blocks.all(axis=(1, 3)) if optimistic else blocks.any(axis=(1, 3)))
    return coarse


def nearest_free(blocked: Blocked, cell: Cell, max_cells: int) -> Cell | None:
    """The free cell nearest ``cell`` (Euclidean, ties in row-major order) within a square
    window of ``max_cells`` each side, or ``None``."""
    i, j = cell
    if not blocked[j, i]:
        return cell
    ny, nx = blocked.shape
    i0, i1 = max(0, i - max_cells), min(nx, i + max_cells + 1)
    j0, j1 = max(0, j - max_cells), min(ny, j + max_cells + 1)
    window = blocked[j0:j1, i0:i1]
    if window.all():
        return None
    jj, ii = np.mgrid[j0:j1, i0:i1]
    d2 = np.where(window, np.inf, (ii - i) ** 2 + (jj - j) ** 2)
    k = int(np.argmin(d2))
    return (i0 + k % (i1 - i0), j0 + k // (i1 - i0))


def _corners(cells: Sequence[Cell]) -> list[Cell]:
    """The cells of a grid path where its direction changes, with both ends."""
    if len(cells) <= 2:
        return list(cells)
    out = [cells[0]]
    for a, b, c in zip(cells, cells[1:], cells[2:], strict=False):
        if (b[0] - a[0], b[1] - a[1]) != (c[0] - b[0], c[1] - b[1]):
            out.append(b)
    out.append(cells[-1])
    return out


def shorten(grid: GridMap, blocked: Blocked, points: Sequence[Point]) -> list[Point]:
    """String pulling over the corners of a grid path: from each kept point, jump to the
    farthest later point in sight (galloping, then bisecting: a few visibility tests per kept
    point). Consecutive corners are joined by a run of free cells, so they are kept as
    neighbours even when the sampled segment grazes a blocked cell."""
    if len(points) <= 2:
        return list(points)
    out = [points[0]]
    anchor, last = 0, len(points) - 1
    while anchor < last:
        ok, step, bad = anchor + 1, 1, -1
        while ok < last:
            candidate = min(ok + step, last)
            if grid.line_is_free(blocked, points[anchor], points[candidate]):
                ok, step = candidate, 2 * step
            else:
                bad = candidate
                break
        if bad > 0:
            while bad - ok > 1:
                mid = (ok + bad) // 2
                if grid.line_is_free(blocked, points[anchor], points[mid]):
                    ok = mid
                else:
                    bad = mid
        out.append(points[ok])
        anchor = ok
    return out


#: Grids with more cells than this are searched on blocks first (``plan_path``).
COARSE_ABOVE_CELLS = 10_000


def _coarse_factor(grid: GridMap) -> int:
    """Block side (odd, so a block's centre is a cell's centre): a quarter of the clearance,
    at most 5 cells, and 1 (no blocks) on small grids."""
    if grid.nx * grid.ny <= COARSE_ABOVE_CELLS:
        return 1
    k = max(1, min(5, int(grid.clearance / grid.cell / 4.0)))
    return k if k % 2 else k - 1


def _anchor(grid: GridMap, blocked: Blocked, coarse: Blocked, k: int, cell: Cell) -> Cell | None:
    """The free block nearest the free ``cell`` whose centre is in sight of the cell's."""
    i, j = cell[0] // k, cell[1] // k
    cy, cx = coarse.shape
    here = grid.centre_of(cell)
    candidates = sorted(
        (math.hypot((ii * k + k // 2) - cell[0], (jj * k + k // 2) - cell[1]), jj, ii)
        for jj in range(max(0, j - 2), min(cy, j + 3))
        for ii in range(max(0, i - 2), min(cx, i + 3))
        if not coarse[jj, ii]
    )
    for _, jj, ii in candidates:
        if grid.line_is_free(blocked, here, grid.centre_of((ii * k + k // 2, jj * k + k // 2))):
            return (ii, jj)
    return None


def _cell_path(grid: GridMap, blocked: Blocked, start: Cell, goal: Cell) -> list[Point] | None:
    """Corner points (cell centres) of a free path from cell ``start`` to cell ``goal``:
    searched on blocks when the grid is large (a few ms instead of tens), on cells only when
    the blocks find nothing but a path may still exist (a passage narrower than a block)."""
    k = _coarse_factor(grid)
    if k > 1:
        coarse = coarsen(blocked, k)
        a = _anchor(grid, blocked, coarse, k, start)
        b = _anchor(grid, blocked, coarse, k, goal)
        blocks = None if a is None or b is None else astar_grid(coarse, a, b)
        if blocks is not None:
            centres = [
                grid.centre_of((i * k + k // 2, j * k + k // 2)) for i, j in _corners(blocks)
            ]
            return [grid.centre_of(start), *centres, grid.centre_of(goal)]
        # No path of whole free blocks: is there any path at all, through a narrow passage?
        loose = coarsen(blocked, k, optimistic=True)
        if astar_grid(loose, (start[0] // k, start[1] // k), (goal[0] // k, goal[1] // k)) is None:
            return None
    cells = astar_grid(blocked, start, goal)
    return None if cells is None else [grid.centre_of(c) for c in _corners(cells)]


def plan_path(
    grid: GridMap, blocked: Blocked, start: Point, goal: Point, *, search_cells: int = 40
) -> list[Point] | None:
    """Waypoints from ``start`` to ``goal`` (at least two; both ends exact unless the goal's
    cell is blocked: then the nearest free cell's centre), or ``None`` if no free path exists.
    A blocked start cell (the robot pressed against an obstacle) is left straight towards its
    nearest free cell."""
    own_start, own_goal = grid.cell_of(start), grid.cell_of(goal)
    start_cell = nearest_free(blocked, own_start, search_cells)
    goal_cell = nearest_free(blocked, own_goal, search_cells)
    if start_cell is None or goal_cell is None:
        return None
    points = _cell_path(grid, blocked, start_cell, goal_cell)
    if points is None:
        return None
    if goal_cell == own_goal:
        points[-1] = goal
    if start_cell == own_start:
        points[0] = start
        path = shorten(grid, blocked, points)
    else:
        path = [start, *shorten(grid, blocked, points)]
    deduped = [path[0]]
    for point in path[1:]:
        if point != deduped[-1]:
            deduped.append(point)
    if len(deduped) == 1:
        deduped.append(deduped[0])
    return deduped


@dataclass(frozen=True)
class FollowerParams:
    """Limits and gains of the path follower (SI: m, m/s, rad, rad/s).

    ``deceleration``/``turn_deceleration`` are what the robot can brake with (``math.inf``
    for the kinematic world, which stops at once); ``lookahead`` is the pure-pursuit
    distance; headings further than ``turn_in_place`` off the look-ahead point are first
    turned to on the spot (RemoteHRI's agent turned until its error was below 0.02 rad).
    """

    max_speed: float
    max_turn: float
    deceleration: float = math.inf
    turn_deceleration: float = math.inf
    lookahead: float = 0.30
    turn_in_place: float = math.radians(30.0)
    heading_gain: float = 4.0
    arrive_gain: float = 8.0
    switch_radius: float = 0.03
    arrive_radius: float = 0.01


def turn_rate_towards(error: float, p: FollowerParams) -> float:
    """A turn rate that closes the heading ``error`` (rad) without overshoot: proportional,
    saturated at ``max_turn``, and slow enough to stop in time."""
    rate = min(p.max_turn, p.heading_gain * abs(error))
    if math.isfinite(p.turn_deceleration):
        rate = min(rate, math.sqrt(2.0 * p.turn_deceleration * abs(error)))
    return math.copysign(rate, error)


def follow_path(
    pose: tuple[float, float, float], path: Sequence[Point], index: int, p: FollowerParams
) -> tuple[float, float, int, bool]:
    """One control step along ``path`` (``path[index - 1] -> path[index]`` is the current
    segment): returns the speed ``v``, turn rate ``omega``, the possibly advanced ``index``
    and whether the robot has arrived at the path's end."""
    x, y, theta = pose
    last = len(path) - 1
    index = min(max(index, 1), last)
    # Advance past waypoints that are reached or already behind the robot.
    while index < last:
        ax, ay = path[index - 1]
        bx, by = path[index]
        sx, sy = bx - ax, by - ay
        length2 = sx * sx + sy * sy
        passed = length2 == 0.0 or ((x - ax) * sx + (y - ay) * sy) / length2 >= 1.0
        if passed or math.hypot(bx - x, by - y) <= p.switch_radius:
            index += 1
        else:
            break
    ax, ay = path[index - 1]
    bx, by = path[index]
    remaining = math.hypot(bx - x, by - y)
    if index == last and remaining <= p.arrive_radius:
        return 0.0, 0.0, index, True
    # The look-ahead point: ``lookahead`` beyond the projection, never past the segment's end.
    sx, sy = bx - ax, by - ay
    seg = math.hypot(sx, sy)
    if seg > 0.0 and remaining > p.lookahead:
        t = ((x - ax) * sx + (y - ay) * sy) / (seg * seg)
        t = min(1.0, max(0.0, t) + p.lookahead / seg)
        tx, ty = ax + t * sx, ay + t * sy
    else:
        tx, ty = bx, by
    distance = math.hypot(tx - x, ty - y)
    alpha = wrap_pi_floor(math.atan2(ty - y, tx - x) - theta)
    if abs(alpha) > p.turn_in_place or distance < 1e-9:
        return 0.0, turn_rate_towards(alpha, p), index, False
    # Speed: full, unless the robot must stop at the end or turn in place at the next corner.
    stop_here = index == last
    if not stop_here:
        cx, cy = path[index + 1]
        turn = wrap_pi_floor(math.atan2(cy - by, cx - bx) - math.atan2(by - ay, bx - ax))
        stop_here = abs(turn) > p.turn_in_place
    v = p.max_speed
    if stop_here:
        v = min(v, p.arrive_gain * remaining)
        if math.isfinite(p.deceleration):
            v = min(v, math.sqrt(2.0 * p.deceleration * max(remaining - p.arrive_radius, 0.0)))
    # Pure pursuit: curvature 2 sin(alpha) / L through the look-ahead point.
    curvature = 2.0 * math.sin(alpha) / distance
    omega = v * curvature
    if abs(omega) > p.max_turn:
        omega = math.copysign(p.max_turn, omega)
        v = p.max_turn / abs(curvature)
    return v, omega, index, False
