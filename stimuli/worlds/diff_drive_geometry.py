"""Planar geometry of the differential-drive worlds: axis-aligned rectangles, oriented boxes.

Plain functions over floats in whatever length unit the caller uses (the worlds call them in
metres). Angles are radians, counter-clockwise in a right-handed (x, y) frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

Point = tuple[float, float]


@dataclass(frozen=True)
class Rect:
    """An axis-aligned rectangle given by its minimum corner ``(x, y)`` and its size."""

    x: float
    y: float
    width: float
    height: float

    @property
    def x_max(self) -> float:
        return self.x + self.width

    @property
    def y_max(self) -> float:
        return self.y + self.height

    @property
    def centre(self) -> Point:
        return (self.x + 0.5 * self.width, self.y + 0.5 * self.height)

    def contains(self, p: Point) -> bool:
        return self.x <= p[0] <= self.x_max and self.y <= p[1] <= self.y_max

    def distance_to(self, p: Point) -> float:
        """Euclidean distance from ``p`` to the rectangle (0 inside)."""
        dx = max(self.x - p[0], 0.0, p[0] - self.x_max)
        dy = max(self.y - p[1], 0.0, p[1] - self.y_max)
        return math.hypot(dx, dy)

    def corners(self) -> list[Point]:
        return [
            (self.x, self.y),
            (self.x_max, self.y),
            (self.x_max, self.y_max),
            (self.x, self.y_max),
        ]

    def intersects(self, other: Rect) -> bool:
        return (
            self.x < other.x_max
            and other.x < self.x_max
            and self.y < other.y_max
            and other.y < self.y_max
        )


def box_corners(x: float, y: float, theta: float, length: float, width: float) -> list[Point]:
    """Corners of a box centred at ``(x, y)`` with ``length`` along the heading ``theta`` and
    ``width`` across it, counter-clockwise from the rear right corner."""
    c, s = math.cos(theta), math.sin(theta)
    hl, hw = 0.5 * length, 0.5 * width
    return [
        (x + c * lx - s * ly, y + s * lx + c * ly)
        for lx, ly in ((-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw))
    ]


def _project(points: Sequence[Point], ax: float, ay: float) -> tuple[float, float]:
    values = [px * ax + py * ay for px, py in points]
    return min(values), max(values)


def box_overlaps_rect(corners: Sequence[Point], rect: Rect) -> bool:
    """Whether a convex quadrilateral (an oriented box) and an axis-aligned rectangle share
    interior points (separating-axis test over the four distinct edge normals)."""
    xs = [p[0] for p in corners]
    ys = [p[1] for p in corners]
    if max(xs) <= rect.x or min(xs) >= rect.x_max or max(ys) <= rect.y or min(ys) >= rect.y_max:
        return False
    rect_corners = rect.corners()
    for i in range(2):
        ex = corners[i + 1][0] - corners[i][0]
        ey = corners[i + 1][1] - corners[i][1]
        ax, ay = -ey, ex
        lo_a, hi_a = _project(corners, ax, ay)
        lo_b, hi_b = _project(rect_corners, ax, ay)
        if hi_a <= lo_b or hi_b <= lo_a:
            return False
    return True


def box_inside_rect(corners: Sequence[Point], rect: Rect) -> bool:
    """Whether every corner of the box lies in the (closed) rectangle."""
    return all(rect.contains(p) for p in corners)


def point_segment_distance(p: Point, a: Point, b: Point) -> float:
    """Distance from ``p`` to the segment ``ab``."""
    abx, aby = b[0] - a[0], b[1] - a[1]
    length2 = abx * abx + aby * aby
    t = 0.0 if length2 == 0.0 else ((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / length2
    t = min(1.0, max(0.0, t))
    return math.hypot(p[0] - a[0] - t * abx, p[1] - a[1] - t * aby)


def _segments_cross(a: Point, b: Point, c: Point, d: Point) -> bool:
    def orient(p: Point, q: Point, r: Point) -> float:
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])

    d1, d2 = orient(c, d, a), orient(c, d, b)
    d3, d4 = orient(a, b, c), orient(a, b, d)
    return (d1 > 0) != (d2 > 0) and (d3 > 0) != (d4 > 0)


def segment_rect_distance(a: Point, b: Point, rect: Rect) -> float:
    """Distance between the segment ``ab`` and an axis-aligned rectangle (0 if they meet)."""
    if rect.contains(a) or rect.contains(b):
        return 0.0
    corners = rect.corners()
    for i in range(4):
        if _segments_cross(a, b, corners[i], corners[(i + 1) % 4]):
            return 0.0
    return min(
        rect.distance_to(a),
        rect.distance_to(b),
        *(point_segment_distance(c, a, b) for c in corners),
    )


def wrap_degrees(angle: float) -> float:
    """``angle`` (degrees) wrapped into (-180, 180]."""
    wrapped = math.fmod(angle, 360.0)
    if wrapped <= -180.0:
        wrapped += 360.0
    elif wrapped > 180.0:
        wrapped -= 360.0
    return wrapped
