"""A world as shared control sees it: robot and goal poses in SI units, and the control axes.

Shared control reasons in the world's control space (``World.control_axes``): the human command
u_h is the normalised ``Command.velocity`` (each component in [-1, 1] of that axis's speed
limit), and the autonomy's SI velocities are divided by ``speed_limits`` to join it. Axes are
either translational (their positions are ``position``/``goal_positions``) or rotational
(orientation: a planar heading angle, or a unit quaternion ``[w, x, y, z]`` for a 3-D hand).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class TaskView:
    """One tick's view of a goal-reaching world.

    ``position`` x_r (d_t,) and ``goal_positions`` x_g (n_g, d_t) over the translational axes;
    ``orientation`` is ``(theta,)`` for a planar robot or ``(w, x, y, z)`` for a 3-D hand, and
    ``goal_orientations`` the same per goal (n_g, 1 or 4). ``translational`` and ``rotational``
    index ``control_axes``; ``mode_axes`` are the axes the human moves in the active control
    mode (Sec. 3.1.2: |m| <= d), ``mode`` its index and ``modes`` every mode's axes.
    ``tolerances`` is, per control axis, the error under which that axis counts as done (what
    a user policy p(a | s) aims for), and ``waypoint`` the (position, orientation) the robot
    must pass before any goal counts (a turn location of Sec. 4.4.3), if any.
    """

    control_axes: tuple[str, ...]
    translational: tuple[int, ...]
    rotational: tuple[int, ...]
    speed_limits: FloatArray
    position: FloatArray
    orientation: FloatArray
    goal_positions: FloatArray
    goal_orientations: FloatArray
    mode_axes: tuple[int, ...]
    mode: int = 0
    modes: tuple[tuple[int, ...], ...] = ()
    tolerances: FloatArray | None = None
    waypoint: tuple[FloatArray, FloatArray] | None = None

    @property
    def n_goals(self) -> int:
        return int(self.goal_positions.shape[0])

    def mode_mask(self) -> FloatArray:
        """1 on the axes of the active mode, 0 elsewhere (restricts u_h to what the human moves)."""
        mask = np.zeros(len(self.control_axes))
        mask[list(self.mode_axes)] = 1.0
        return mask
