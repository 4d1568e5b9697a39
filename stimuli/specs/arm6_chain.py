"""The 6-joint chain of ``robot-arm-6dof`` as data: its joints, links, limits and reach.

Plain numbers, no kinematics: the spec (``stimuli.specs.arm6``) checks goals and joint angles
against them, and the world (``stimuli.worlds.arm_kinematics`` and the MuJoCo model) moves the
chain they describe.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ChainJoint:
    """One revolute joint and the link it moves, in the frame of the previous link.

    ``offset`` is where the joint sits in the parent link's frame (m), ``axis`` its rotation
    axis, ``limits`` its range (rad) and ``length``/``radius`` the capsule drawn from the
    joint along the link's local +z (m).
    """

    name: str
    offset: tuple[float, float, float]
    axis: tuple[float, float, float]
    limits: tuple[float, float]
    length: float
    radius: float
    color: str


#: A Kinova MICO-sized 6R arm with a spherical wrist (z up, x forward, y left; base on the
#: table at the origin). Lengths are MICO's: base-to-shoulder D1 = 0.2755 m, upper arm
#: D2 = 0.29 m, hand D6 = 0.16 m; MICO's forearm D3 = 0.1233 m and its two 60-degree wrist
#: segments (D4 = D5 = 0.0741 m) are folded into one straight 0.20 m forearm ending in a
#: spherical wrist (joints 4, 5, 6 meet in one point), which keeps MICO's reach (about
#: 0.65 m from the shoulder) with a textbook-simple inverse kinematics. MICO's joints 1, 4, 5,
#: 6 turn without end; here every joint has a finite range: one full turn either way for
#: the three roll joints 1, 4 and 6 (so crossing the wrist singularity, where joints 4 and 6
#: spin against each other, does not end at a limit), +-115 degrees for the wrist pitch 5
#: (the hand does not fold back onto the forearm), and MICO's shoulder and elbow ranges
#: (47..313 and 19..341 degrees about its zero, i.e. +-133 and +-161 degrees here).
TURN = 2.0 * math.pi
ARM6_CHAIN: tuple[ChainJoint, ...] = (
    ChainJoint(
        "base_yaw", (0.0, 0.0, 0.10), (0.0, 0.0, 1.0), (-TURN, TURN), 0.1755, 0.045, "#5b6770"
    ),
    ChainJoint("shoulder", (0.0, 0.0, 0.1755), (0.0, 1.0, 0.0), (-2.3, 2.3), 0.29, 0.04, "#8a96a0"),
    ChainJoint("elbow", (0.0, 0.0, 0.29), (0.0, 1.0, 0.0), (-2.8, 2.8), 0.12, 0.035, "#5b6770"),
    ChainJoint(
        "forearm_roll", (0.0, 0.0, 0.12), (0.0, 0.0, 1.0), (-TURN, TURN), 0.08, 0.03, "#8a96a0"
    ),
    ChainJoint(
        "wrist_pitch", (0.0, 0.0, 0.08), (0.0, 1.0, 0.0), (-2.0, 2.0), 0.0, 0.035, "#5b6770"
    ),
    ChainJoint("hand_roll", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (-TURN, TURN), 0.16, 0.03, "#c8ced3"),
)
#: The pedestal below joint 1 (m): a cylinder of this height and radius on the table.
ARM6_PEDESTAL = (0.10, 0.05)
#: The end-effector point (fingertip centre) in the hand link's frame (m).
ARM6_EE_OFFSET = (0.0, 0.0, 0.16)
#: The shoulder (joint 2) in the base frame, and the farthest the end effector gets from it.
ARM6_SHOULDER = (0.0, 0.0, 0.2755)
ARM6_REACH = 0.29 + 0.20 + 0.16
#: The start pose (rad): hand in front of the robot, level and pointing forward (+x), wrist
#: bent away from its singularity (joint 5 != 0), elbow up.
ARM6_HOME: tuple[float, ...] = (0.0, 0.5, 1.8, 0.0, -0.7292036732051034, 0.0)
ARM6_JOINT_NAMES = tuple(joint.name for joint in ARM6_CHAIN)
