"""MuJoCo models of the arm worlds, generated as MJCF strings (nothing is read from disk), and
a thin kinematic wrapper around ``MjModel``/``MjData``.

The arms are *kinematic*: joint angles are integrated from resolved joint rates
(``stimuli.worlds.arm_kinematics``) and MuJoCo computes forward kinematics
(``mj_kinematics`` + ``mj_comPos``) and the end-effector Jacobian (``mj_jacSite``). No
dynamics are simulated, so there is no gravity, inertia or contact to tune, and a state is
exactly its joint vector.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Sequence

# Nothing here renders (browsers draw the arms): without a GL backend, importing MuJoCo skips
# loading GLFW and probing OpenGL, about half of its own import time. A value set is kept.
os.environ.setdefault("MUJOCO_GL", "disable")

import mujoco  # type: ignore[import-untyped]
import numpy as np

from stimuli.worlds.arm_kinematics import (
    ARM6_CHAIN,
    ARM6_EE_OFFSET,
    ARM6_PEDESTAL,
    Matrix,
    Vector,
)

#: The site whose pose is the end effector in both models.
EE_SITE = "hand"


def _f(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def planar_arm_xml(
    base: tuple[float, float],
    spacings: Sequence[float],
    hand_offset: float,
    hand_size: float,
    link_width: float,
    limits: Sequence[tuple[float, float]],
    timestep: float,
) -> str:
    """RemoteHRI's planar arm in the x-y plane (y up), hinges about +z.

    ``spacings[i]`` is the distance from joint ``i`` to joint ``i + 1`` (link ``i``); one
    more joint (the wrist, ``len(spacings)``) turns the square hand, whose centre, the site
    ``hand``, lies ``hand_offset`` beyond the wrist. In the zero pose every link points up.
    ``limits`` has one (lower, upper) pair per joint, in radians.
    """
    if len(limits) != len(spacings) + 1:
        raise ValueError("one joint limit per link plus one for the wrist")
    radius = link_width / 2.0
    half = hand_size / 2.0
    lines = [
        '<mujoco model="planar_arm">',
        '  <compiler angle="radian"/>',
        f'  <option timestep="{timestep!r}" gravity="0 0 0"/>',
        "  <worldbody>",
    ]
    depth = 2
    position = (base[0], base[1], 0.0)
    for i, spacing in enumerate(spacings):
        pad = "  " * depth
        lo, hi = limits[i]
        lines += [
            f'{pad}<body name="link{i}" pos="{_f(*position)}">',
            f'{pad}  <joint name="joint{i}" type="hinge" axis="0 0 1" limited="true" '
            f'range="{_f(lo, hi)}"/>',
            f'{pad}  <geom type="capsule" fromto="{_f(0, 0, 0, 0, spacing, 0)}" '
            f'size="{radius!r}"/>',
        ]
        position = (0.0, spacing, 0.0)
        depth += 1
    pad = "  " * depth
    lo, hi = limits[-1]
    lines += [
        f'{pad}<body name="hand_link" pos="{_f(*position)}">',
        f'{pad}  <joint name="wrist" type="hinge" axis="0 0 1" limited="true" '
        f'range="{_f(lo, hi)}"/>',
        f'{pad}  <geom type="box" pos="{_f(0, hand_offset, 0)}" size="{_f(half, half, 0.01)}"/>',
        f'{pad}  <site name="{EE_SITE}" pos="{_f(0, hand_offset, 0)}"/>',
        f"{pad}</body>",
    ]
    for d in range(depth - 1, 1, -1):
        lines.append("  " * d + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines)


def arm6_xml(timestep: float) -> str:
    """The 6-joint chain of ``ARM6_CHAIN`` on its pedestal, z up, with the site ``hand`` at
    the fingertips. Capsules are drawn from each joint along the link's local +z."""
    height, radius = ARM6_PEDESTAL
    lines = [
        '<mujoco model="arm6">',
        '  <compiler angle="radian"/>',
        f'  <option timestep="{timestep!r}" gravity="0 0 0"/>',
        "  <worldbody>",
        f'    <geom name="pedestal" type="cylinder" pos="{_f(0, 0, height / 2)}" '
        f'size="{_f(radius, height / 2)}"/>',
    ]
    depth = 2
    for joint in ARM6_CHAIN:
        pad = "  " * depth
        lines += [
            f'{pad}<body name="{joint.name}" pos="{_f(*joint.offset)}">',
            f'{pad}  <joint name="{joint.name}" type="hinge" axis="{_f(*joint.axis)}" '
            f'limited="true" range="{_f(*joint.limits)}"/>',
        ]
        if joint.length > 0:
            lines.append(
                f'{pad}  <geom type="capsule" fromto="{_f(0, 0, 0, 0, 0, joint.length)}" '
                f'size="{joint.radius!r}"/>'
            )
        else:
            lines.append(f'{pad}  <geom type="sphere" size="{joint.radius!r}"/>')
        depth += 1
    lines.append("  " * depth + f'<site name="{EE_SITE}" pos="{_f(*ARM6_EE_OFFSET)}"/>')
    for d in range(depth - 1, 1, -1):
        lines.append("  " * d + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines)


@functools.lru_cache(maxsize=64)
def compiled(xml: str) -> mujoco.MjModel:
    """The model of an MJCF string, compiled once per string: compiling costs milliseconds,
    and every trial of an arm type (and every validation of its file) builds the same one.
    Models are only read (kinematics write to ``MjData``), so worlds may share them."""
    return mujoco.MjModel.from_xml_string(xml)


class KinematicChain:
    """A serial chain of hinge joints in MuJoCo: set ``q``, read poses and the Jacobian.

    Every query refers to the configuration of the last ``set_q``.
    """

    def __init__(self, xml: str, site: str = EE_SITE) -> None:
        self.model = compiled(xml)
        self.data = mujoco.MjData(self.model)
        self.site_id = int(mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_SITE, site))
        if self.site_id < 0:
            raise ValueError(f"the model has no site {site!r}")
        self.n = int(self.model.nq)
        self.lower: Vector = np.array(self.model.jnt_range[:, 0], dtype=float)
        self.upper: Vector = np.array(self.model.jnt_range[:, 1], dtype=float)
        self.timestep = float(self.model.opt.timestep)
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self._quat = np.zeros(4)

    def set_q(self, q: Vector) -> None:
        """Forward kinematics at ``q`` (``mj_kinematics`` and ``mj_comPos``, which the
        Jacobian needs)."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)

    @property
    def q(self) -> Vector:
        return np.array(self.data.qpos, dtype=float)

    def site_position(self) -> Vector:
        return np.array(self.data.site_xpos[self.site_id], dtype=float)

    def site_matrix(self) -> Matrix:
        return np.array(self.data.site_xmat[self.site_id], dtype=float).reshape(3, 3)

    def site_quat(self) -> Vector:
        """The end effector's orientation as a unit quaternion (w, x, y, z), w >= 0."""
        mujoco.mju_mat2Quat(self._quat, self.data.site_xmat[self.site_id])
        quat = np.array(self._quat, dtype=float)
        return -quat if quat[0] < 0 else quat

    def jacobian(self) -> Matrix:
        """The 6 x n geometric Jacobian of the end-effector site: rows 0-2 the point's linear
        velocity, rows 3-5 the angular velocity, both in the world frame (``mj_jacSite``)."""
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, self.site_id)
        return np.vstack((self._jacp, self._jacr))

    def body_positions(self) -> Matrix:
        """World positions of the bodies' frames (row 0 is the world body)."""
        return np.array(self.data.xpos, dtype=float)

    def body_quats(self) -> Matrix:
        return np.array(self.data.xquat, dtype=float)
