"""Potential-field autonomy u_a,g for every goal at once (Sec. 5.5).

Each goal g has a field gamma_g that attracts to g and repels from every other goal:

    x_dot_attract = x_g - x_r
    x_dot_repel   = sum_{i in G \\ g} (x_r - x_g^i) / (mu ||x_r - x_g^i||^2)
    u_a,g         = x_dot_attract + x_dot_repel

Position and orientation are independent fields (Sec. 5.5, "treated position and orientation
as independent potential fields"). In position space '-' is the vector difference in R^d; in
orientation space it is the quaternion difference (footnote 4), which we take as the rotation
vector (axis * angle, world frame, shortest arc: q and -q are the same orientation) of
q_g q_r^*, the rotation that takes the current orientation q_r onto q_g -- an angular
velocity along it turns the hand towards q_g. Quaternions are [w, x, y, z] (scalar first),
MuJoCo's convention as in ``stimuli.geometry`` and the ``robot-arm-6dof`` spec;
angular velocities are about the world axes, as that world's (roll, pitch, yaw) command. A
6-D twist is [v_x, v_y, v_z, omega_x, omega_y, omega_z], that world's ``control_axes`` order.

Implementation choices (this platform's, the dissertation does not say):

* **Repeller singularity.** ||x_r - x_g^i||^2 is floored at ``min_distance``^2 (orientation:
  ``min_angle``^2), so near goal i the repeller falls linearly to 0 at x_g^i instead of
  growing without bound (at most 1 / (mu min_distance)), and is exactly 0 there: no division
  by zero, no NaN, continuous everywhere.
* **Coincident goals.** A goal i that coincides with g in a subspace (closer than
  ``min_distance`` / ``min_angle``, e.g. two objects grasped with the same orientation) does
  not repel in gamma_g: attraction and repulsion about the same point would leave a ring of
  equilibria of radius 1/sqrt(mu) around g, inside which the field pushes away from g.
  Goals farther apart than the tolerance but closer than about 1/sqrt(mu) (4.5 cm, 0.14 rad
  at the defaults) still distort each other's fields that way.
* **Speed cap.** Each goal's linear (angular) command is scaled down, direction kept, so its
  norm is at most ``max_speed`` (``max_angular_speed``); keeping the direction keeps the
  alignment term u_h . u_a of eq. 7.6 meaningful. ``None`` disables a cap.
* **Defaults** are for the 6-DoF arm in SI units (m, rad, s). The caps are the arm's default
  ``maxLinearSpeed`` 0.2 m/s (Sec. 7.3: 20 cm/s) and ``maxAngularSpeed`` 0.6 rad/s. The field
  of g has its equilibrium off x_g by about 1 / (mu D) for another goal D away (the
  repellers do not vanish at g); mu = 500 s/m^2 keeps that under 1 cm for goals at least
  0.2 m apart (the arm's ``positionThreshold`` is 3 cm) and mu_angular = 50 s/rad^2 under
  0.04 rad for orientations 0.5 rad apart (``orientationThreshold`` 0.25 rad). Other worlds
  (other units) need their own mu.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from stimuli.geometry import rotation_vectors_against

FloatArray = npt.NDArray[np.float64]
JSON = dict[str, Any]

_TINY = 1e-12


def _unit_quats(q: npt.ArrayLike, name: str) -> FloatArray:
    arr = np.asarray(q, dtype=float)
    if arr.shape[-1:] != (4,):
        raise ValueError(f"{name} must be quaternions [w, x, y, z], got shape {arr.shape}")
    sq = np.einsum("...i,...i->...", arr, arr)
    if not np.all((sq > _TINY * _TINY) & (sq < math.inf)):  # NaN fails both
        raise ValueError(f"{name} must be finite, non-zero quaternions")
    out: FloatArray = arr / np.sqrt(sq)[..., None]
    return out


def quat_difference(targets: npt.ArrayLike, current: npt.ArrayLike) -> FloatArray:
    """The quaternion difference of footnote 4 as rotation vectors: for each target q_t
    (rows of ``targets``, shape (n, 4) or (4,)), the axis * angle (world frame, angle in
    [0, pi]) of q_t q_c^*, the shortest rotation taking ``current`` q_c onto q_t. Same as
    ``stimuli.geometry.quat_error(q_t, q_c)``, for many targets at once."""
    t = _unit_quats(targets, "targets")
    rot = rotation_vectors_against(np.atleast_2d(t), _unit_quats(current, "current"))
    result: FloatArray = rot if t.ndim == 2 else rot[0]
    return result


def _field(
    to_goals: FloatArray, others: FloatArray, mu: float, floor: float, cap: float | None
) -> FloatArray:
    """u_a,g for all g from the differences x_g - x_r (rows); ``others[g, i]`` is 1 where
    goal i repels in gamma_g (i != g, not coincident with g), else 0."""
    sq = np.maximum(np.einsum("ij,ij->i", to_goals, to_goals), floor * floor)
    repel = to_goals / (-mu * sq)[:, None]  # (x_r - x_g^i) / (mu ||x_r - x_g^i||^2) per goal i
    u: FloatArray = to_goals + others @ repel
    if cap is not None:
        norm = np.sqrt(np.einsum("ij,ij->i", u, u))
        u *= (cap / np.maximum(norm, cap))[:, None]
    return u


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return value


@dataclass(frozen=True, slots=True)
class PotentialField:
    """The potential fields gamma_g of Sec. 5.5 for all goals; see the module docstring.

    ``mu``: repeller scale in position space (default 500, s/m^2 for positions in m);
    ``mu_angular``: the same in orientation space (default 50, s/rad^2); ``min_distance``
    (default 0.01 m) and ``min_angle`` (default 0.05 rad): floors of the repeller's distance
    and the coincident-goal tolerance; ``max_speed`` (default 0.2 m/s) and
    ``max_angular_speed`` (default 0.6 rad/s): caps on each goal's command norm, ``None``
    for none. What depends on the goals alone is computed once per goal set (cached by
    content), so a tick pays only for the robot's pose.
    """

    mu: float = 500.0
    mu_angular: float = 50.0
    min_distance: float = 0.01
    min_angle: float = 0.05
    max_speed: float | None = 0.2
    max_angular_speed: float | None = 0.6
    # What depends on the goals alone, (goals as used, which goals repel in which field), keyed
    # by the goals' bytes: goals stay put during a trial, and a key by content cannot go stale
    # when an array is changed in place.
    _goal_cache: dict[tuple[str, tuple[int, ...], bytes], tuple[FloatArray, FloatArray]] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        for name in ("mu", "mu_angular", "min_distance", "min_angle"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("max_speed", "max_angular_speed"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _positive(name, getattr(self, name)))

    def position(self, x_r: npt.ArrayLike, goals: npt.ArrayLike) -> FloatArray:
        """u_a,g in position space for every goal: shape (n_g, d), for ``x_r`` (d,) and
        ``goals`` (n_g, d) in any R^d."""
        x = np.asarray(x_r, dtype=float)
        g = np.asarray(goals, dtype=float)
        if g.ndim != 2 or x.shape != g.shape[1:]:
            raise ValueError(f"goals must be (n_g, {x.shape}), got {g.shape}")
        to_goals = g - x
        if not np.isfinite(to_goals).all():
            raise ValueError("x_r and goals must be finite")
        key = ("position", g.shape, g.tobytes())
        cached = self._goal_cache.get(key)
        if cached is None:
            gaps = g[:, None, :] - g[None, :, :]
            apart = np.einsum("ijk,ijk->ij", gaps, gaps) > self.min_distance**2  # diagonal: no
            cached = self._remember(key, (g.copy(), apart.astype(float)))
        return _field(to_goals, cached[1], self.mu, self.min_distance, self.max_speed)

    def orientation(self, q_r: npt.ArrayLike, goal_quats: npt.ArrayLike) -> FloatArray:
        """u_a,g in orientation space for every goal: angular velocities, shape (n_g, 3), for
        the current orientation ``q_r`` (4,) and ``goal_quats`` (n_g, 4), [w, x, y, z]."""
        raw = np.asarray(goal_quats, dtype=float)
        key = ("orientation", raw.shape, raw.tobytes())
        cached = self._goal_cache.get(key)
        if cached is None:
            q = _unit_quats(raw, "goal_quats")
            if q.ndim != 2:
                raise ValueError(f"goal_quats must be (n_g, 4), got {q.shape}")
            # The angle between q_g and q_i exceeds min_angle iff |<q_g, q_i>| < cos(angle / 2).
            apart = np.abs(q @ q.T) < math.cos(0.5 * self.min_angle)
            cached = self._remember(key, (q, apart.astype(float)))
        q, others = cached
        to_goals = rotation_vectors_against(q, _unit_quats(q_r, "q_r"))
        return _field(to_goals, others, self.mu_angular, self.min_angle, self.max_angular_speed)

    def _remember(
        self, key: tuple[str, tuple[int, ...], bytes], value: tuple[FloatArray, FloatArray]
    ) -> tuple[FloatArray, FloatArray]:
        if len(self._goal_cache) >= 16:  # a handful of goal sets per trial at most
            self._goal_cache.clear()
        self._goal_cache[key] = value
        return value

    def twist(
        self,
        x_r: npt.ArrayLike,
        q_r: npt.ArrayLike,
        goal_positions: npt.ArrayLike,
        goal_quats: npt.ArrayLike,
    ) -> FloatArray:
        """The 6-D u_a,g = [v; omega] for every goal: shape (n_g, 6), position field for the
        end-effector position ``x_r`` (3,), orientation field for its quaternion ``q_r``."""
        linear = self.position(x_r, goal_positions)
        angular = self.orientation(q_r, goal_quats)
        if linear.shape[0] != angular.shape[0]:
            raise ValueError(
                f"{linear.shape[0]} goal positions but {angular.shape[0]} goal orientations"
            )
        return np.concatenate((linear, angular), axis=1)

    def to_json(self) -> JSON:
        return {
            "mu": self.mu,
            "mu_angular": self.mu_angular,
            "min_distance": self.min_distance,
            "min_angle": self.min_angle,
            "max_speed": self.max_speed,
            "max_angular_speed": self.max_angular_speed,
        }

    @classmethod
    def from_json(cls, data: JSON) -> PotentialField:
        """The inverse of ``to_json``; missing keys take the defaults."""
        default = cls()

        def cap(key: str) -> float | None:
            if key not in data:
                value: float | None = getattr(default, key)
                return value
            return None if data[key] is None else float(data[key])

        return cls(
            mu=float(data.get("mu", default.mu)),
            mu_angular=float(data.get("mu_angular", default.mu_angular)),
            min_distance=float(data.get("min_distance", default.min_distance)),
            min_angle=float(data.get("min_angle", default.min_angle)),
            max_speed=cap("max_speed"),
            max_angular_speed=cap("max_angular_speed"),
        )
