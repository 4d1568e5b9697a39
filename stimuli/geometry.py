"""Shared angle and quaternion math for the worlds and the shared-control algorithms.

Angles. Two wrapping conventions are in use, each with its own name:

- ``wrap_pi``: to (-pi, pi] (``-pi`` becomes ``pi``), exact (IEEE remainder); the headings of
  ``point_robot`` and the arms, and what the turn-taking protocol compares.
- ``wrap_pi_floor``: to [-pi, pi) by the floor modulo (``pi`` becomes ``-pi``); the
  differential-drive world's angles (its pymunk body angle, its planner's turns).

Quaternions are [w, x, y, z] (MuJoCo's convention). The "quaternion difference" of Sec. 5.5,
footnote 4, is the rotation vector (axis * angle, world frame, angle in [0, pi]) of
q_t q_c^*, the shortest rotation that takes the current orientation q_c onto a target q_t:
``quat_error`` for one pair (the arm world's per-tick use), ``rotation_vectors`` for a batch
of targets against one or many current orientations (the disambiguation heuristic), and
``rotation_vectors_against`` for a batch against one orientation as a matrix product (the
potential field's; the same values, its last bits its own, kept so trials replay bit for bit).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

Vector = npt.NDArray[np.float64]
FloatArray = npt.NDArray[np.float64]

TWO_PI = 2.0 * math.pi
#: Below this ``sin(angle / 2)`` a batched rotation vector is ~0 (no division by zero).
_TINY = 1e-12


# -- angles -------------------------------------------------------------------------------------


def wrap_pi(angle: float) -> float:
    """``angle`` wrapped to (-pi, pi] (so -pi becomes pi)."""
    # IEEE remainder is exact and lands in [-pi, pi]; only -pi needs moving.
    wrapped = math.remainder(angle, TWO_PI)
    return math.pi if wrapped <= -math.pi else wrapped


def wrap_pi_floor(angle: float) -> float:
    """``angle`` wrapped into [-pi, pi) by the floor modulo (``(angle + pi) mod 2 pi - pi``).

    Not exact: the sum rounds, and an angle just below -pi can round up to pi."""
    return (angle + math.pi) % TWO_PI - math.pi


# -- one quaternion at a time ---------------------------------------------------------------------


def quat_normalise(q: Vector) -> Vector:
    norm = float(np.linalg.norm(q))
    if norm < 1e-12:
        raise ValueError("a zero quaternion has no orientation")
    out: Vector = q / norm
    return out


def quat_mul(a: Vector, b: Vector) -> Vector:
    """The Hamilton product ``a b`` (rotate by ``b``, then by ``a``)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def quat_conj(q: Vector) -> Vector:
    return np.array([q[0], -q[1], -q[2], -q[3]])


def quat_from_axis_angle(axis: Vector, angle: float) -> Vector:
    axis = np.asarray(axis, dtype=float)
    norm = float(np.linalg.norm(axis))
    if norm < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    half = 0.5 * angle
    return np.concatenate(([math.cos(half)], math.sin(half) * axis / norm))


def quat_error(target: Vector, current: Vector) -> Vector:
    """The rotation vector (axis * angle, world frame, |angle| <= pi) that takes ``current``
    onto ``target``: the orientation part of the "quaternion difference" of Sec. 5.5,
    footnote 4. A proportional angular velocity along it turns the hand towards ``target``."""
    delta = quat_mul(target, quat_conj(current))
    if delta[0] < 0:  # q and -q are the same rotation: take the short way round
        delta = -delta
    vec = delta[1:]
    sin_half = float(np.linalg.norm(vec))
    if sin_half < 1e-12:
        return np.zeros(3)
    angle = 2.0 * math.atan2(sin_half, float(delta[0]))
    out: Vector = vec / sin_half * angle
    return out


def quat_angle(a: Vector, b: Vector) -> float:
    """The angle in [0, pi] of the rotation between orientations ``a`` and ``b``."""
    return float(np.linalg.norm(quat_error(a, b)))


# -- batches ------------------------------------------------------------------------------------


def quat_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """The Hamilton product a (x) b of quaternions [w, x, y, z], broadcast over leading axes."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        (
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ),
        axis=-1,
    )


def rotation_vectors(targets: FloatArray, current: FloatArray) -> FloatArray:
    """The quaternion difference of footnote 4 for a batch: axis * angle of q_t (x) q_c^* for
    unit ``targets`` (n, 4) and unit ``current`` (..., 4); shape (..., n, 3), the short way
    round (``quat_error`` for every pair)."""
    conj = current * np.array([1.0, -1.0, -1.0, -1.0])
    deltas = quat_multiply(targets, conj[..., None, :])
    w, v = deltas[..., 0], deltas[..., 1:]
    sin_half = np.sqrt(np.einsum("...i,...i->...", v, v))
    # q and -q are one rotation: |w| takes the short way round, copysign flips the axis with
    # it. angle / sin(angle / 2) -> 2 as the angle -> 0; below _TINY the vector is ~0 anyway.
    scale = 2.0 * np.arctan2(sin_half, np.abs(w)) / np.maximum(sin_half, _TINY)
    result: FloatArray = v * np.copysign(scale, w)[..., None]
    return result


# a @ (c[_INDEX] * _SIGN) is the Hamilton product a c^* for every row quaternion a.
_INDEX = np.array([[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]])
_SIGN = np.array([[1, -1, -1, -1], [1, 1, 1, -1], [1, -1, 1, 1], [1, 1, -1, 1]], dtype=float)


def rotation_vectors_against(targets: FloatArray, current: FloatArray) -> FloatArray:
    """``rotation_vectors`` for unit targets q_t (n, 4) against one unit ``current`` (4,):
    shape (n, 3), the short way round, the Hamilton products as one matrix product (the
    potential field's, per tick; its last bits can differ from ``rotation_vectors``')."""
    if current.shape != (4,):
        raise ValueError(f"current must be one quaternion, got shape {current.shape}")
    deltas = targets @ (current[_INDEX] * _SIGN)
    w, v = deltas[:, 0], deltas[:, 1:]
    sin_half = np.sqrt(np.einsum("ij,ij->i", v, v))
    # q and -q are one rotation: |w| takes the short way round, copysign flips the axis with
    # it. angle / sin(angle / 2) -> 2 as the angle -> 0; below _TINY the vector is ~0 anyway.
    scale = 2.0 * np.arctan2(sin_half, np.abs(w)) / np.maximum(sin_half, _TINY)
    out: FloatArray = v * np.copysign(scale, w)[:, None]
    return out
