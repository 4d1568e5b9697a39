"""Kinematics shared by the arm worlds: damped least squares, joint-limit clamping, and the
6-joint chain of ``robot-arm-6dof`` (quaternions and angle wrapping: ``stimuli.geometry``).

numpy only (no mujoco). The chain's numbers are data in ``stimuli.specs.arm6_chain`` (a spec
imports no world).

Resolved-rate control. A Cartesian velocity ``xdot`` of the end effector is turned into joint
rates with the damped least-squares (DLS) inverse of the Jacobian ``J`` (Wampler 1986;
Nakamura & Hanafusa 1986):

    qdot = J^T (J J^T + lambda^2 I)^-1 xdot = sum_i sigma_i / (sigma_i^2 + lambda^2) v_i u_i^T xdot

with the singular value decomposition ``J = U diag(sigma) V^T``. The damping is adaptive
(Nakamura & Hanafusa; Chiaverini 1997, "numerical filtering"):

    lambda^2 = 0                                   if sigma_min >= epsilon
    lambda^2 = (1 - (sigma_min / epsilon)^2) lambda_max^2   otherwise

so the arm tracks the command exactly away from singularities and joint rates stay bounded
(by ``|xdot| / (2 lambda_max)``) at them. Joint limits are kept by the clamping loop of
``resolve_rates``: a joint that would cross a limit during the step is driven exactly onto it
and removed from the Jacobian, and the remaining joints solve for what is left of ``xdot``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

# The 6-joint chain of robot-arm-6dof is data, kept with its spec; re-exported for the worlds.
from stimuli.specs.arm6_chain import ARM6_CHAIN as ARM6_CHAIN
from stimuli.specs.arm6_chain import ARM6_EE_OFFSET as ARM6_EE_OFFSET
from stimuli.specs.arm6_chain import ARM6_HOME as ARM6_HOME
from stimuli.specs.arm6_chain import ARM6_JOINT_NAMES as ARM6_JOINT_NAMES
from stimuli.specs.arm6_chain import ARM6_PEDESTAL as ARM6_PEDESTAL
from stimuli.specs.arm6_chain import ARM6_REACH as ARM6_REACH
from stimuli.specs.arm6_chain import ARM6_SHOULDER as ARM6_SHOULDER
from stimuli.specs.arm6_chain import TURN as TURN
from stimuli.specs.arm6_chain import ChainJoint as ChainJoint

Vector = NDArray[np.float64]
Matrix = NDArray[np.float64]


def dls_inverse_apply(
    jacobian: Matrix, xdot: Vector, epsilon: float, max_damping: float
) -> tuple[Vector, float]:
    """``qdot = J^+_lambda xdot`` with the adaptive damping of the module docstring.

    Returns ``(qdot, lambda)``. Works for any shape of ``J`` (redundant, square or, once
    joints are locked at their limits, tall).
    """
    cols = jacobian.shape[1]
    if cols == 0:
        return np.zeros(0), 0.0
    u, sigma, vt = np.linalg.svd(jacobian, full_matrices=False)
    # A tall J has fewer singular values than rows: the missing directions are unreachable
    # anyway, and sigma_min is the smallest of the min(rows, cols) values.
    sigma_min = float(sigma[-1]) if sigma.size else 0.0
    if sigma_min >= epsilon:
        damping_sq = 0.0
    else:
        damping_sq = (1.0 - (sigma_min / epsilon) ** 2) * max_damping**2
    gains = sigma / (sigma**2 + damping_sq) if damping_sq > 0 else _safe_reciprocal(sigma)
    qdot = vt.T @ (gains * (u.T @ xdot))
    return qdot, math.sqrt(damping_sq)


def _safe_reciprocal(sigma: Vector) -> Vector:
    out = np.zeros_like(sigma)
    nonzero = sigma > 1e-12
    out[nonzero] = 1.0 / sigma[nonzero]
    return out


@dataclass(frozen=True)
class RateSolution:
    """Joint rates for one integration step and what limited them."""

    qdot: Vector
    #: Joints driven onto a limit in this step (indices).
    at_limit: tuple[int, ...]
    #: Common factor (<= 1) applied so that no joint exceeds its rate limit.
    rate_scale: float
    #: The DLS damping of the last solve (0 away from singularities).
    damping: float


def resolve_rates(
    jacobian: Matrix,
    xdot: Vector,
    q: Vector,
    lower: Vector,
    upper: Vector,
    h: float,
    max_rate: float,
    epsilon: float,
    max_damping: float,
) -> RateSolution:
    """Joint rates that realise ``xdot`` (DLS) for a step of ``h`` seconds within the limits.

    Clamping loop: solve with the free joints; any joint whose ``q + qdot h`` would leave
    ``[lower, upper]`` is set to land exactly on the limit, its contribution ``J_i qdot_i`` is
    subtracted from ``xdot``, and the remaining free joints are solved again (at most ``n``
    rounds). Finally all rates are scaled by one common factor so that ``|qdot_i| <=
    max_rate``, which keeps the direction of motion (a scaled step stays within the limits,
    since it lies between ``q`` and the unscaled target).
    """
    n = q.size
    qdot = np.zeros(n)
    free = np.ones(n, dtype=bool)
    at_limit: list[int] = []
    damping = 0.0
    for _ in range(n):
        locked = ~free
        residual = xdot - jacobian[:, locked] @ qdot[locked]
        solved, damping = dls_inverse_apply(jacobian[:, free], residual, epsilon, max_damping)
        qdot[free] = solved
        target = q + qdot * h
        crossing = free & ((target > upper) | (target < lower))
        if not crossing.any():
            break
        for i in np.flatnonzero(crossing):
            qdot[i] = (min(max(target[i], lower[i]), upper[i]) - q[i]) / h
            free[i] = False
            at_limit.append(int(i))
        if not free.any():
            break
    peak = float(np.max(np.abs(qdot))) if n else 0.0
    scale = 1.0 if peak <= max_rate else max_rate / peak
    return RateSolution(qdot * scale, tuple(sorted(at_limit)), scale, damping)
