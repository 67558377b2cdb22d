"""Kinematics of the dVRK PSM and of the thesis's probe PSM, numpy in and out.

Every position and pose is in the PSM base frame (thesis Fig. 4.3, origin at the remote centre
of motion); joints are (outer yaw, outer pitch, insertion, outer roll, wrist pitch, wrist yaw)
for the full PSM and (outer yaw, outer pitch, insertion) for the probe PSM, in rad and m.
Failures raise :class:`probesim.KinematicsError` (unreachable, out of limits) or
:class:`probesim.InvalidArgument` (wrong shape, non-finite input).
"""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

from probesim import _probesim

__all__ = [
    "JOINT_NAMES",
    "LIMITS_MAX",
    "LIMITS_MIN",
    "fk",
    "ik",
    "jacobian",
    "probe_fk",
    "probe_fk_pose",
    "probe_ik",
    "probe_jacobian",
]

_names, _min, _max = _probesim.psm_limits()
#: Joint names of the full PSM, in order.
JOINT_NAMES: Tuple[str, ...] = tuple(_names)
#: Lower joint limits of the dVRK PSM (rad, rad, m, rad, rad, rad).
LIMITS_MIN: npt.NDArray[np.float64] = np.asarray(_min)
#: Upper joint limits of the dVRK PSM.
LIMITS_MAX: npt.NDArray[np.float64] = np.asarray(_max)

ArrayLike = npt.ArrayLike


def _vec(x: ArrayLike) -> list[float]:
    return [float(v) for v in np.asarray(x, dtype=np.float64).reshape(-1)]


def fk(q: ArrayLike) -> npt.NDArray[np.float64]:
    """Pose (4x4) of the tool control point for the 6 joint values ``q``."""
    return _probesim.psm_fk(_vec(q))


def ik(pose: ArrayLike, near: Optional[Sequence[float]] = None) -> npt.NDArray[np.float64]:
    """Joints (6,) reaching ``pose`` (4x4) within the limits; closest to ``near`` if given."""
    matrix = np.ascontiguousarray(np.asarray(pose, dtype=np.float64))
    return _probesim.psm_ik(matrix, None if near is None else _vec(near))


def jacobian(q: ArrayLike) -> npt.NDArray[np.float64]:
    """Geometric Jacobian (6x6: linear then angular velocity) of the control point."""
    return _probesim.psm_jacobian(_vec(q))


def probe_fk(q: ArrayLike) -> npt.NDArray[np.float64]:
    """Ball centre (3,) of the probe PSM for joints (q1, q2, q3) (thesis eqs. 4.2-4.4)."""
    return _probesim.probe_fk(_vec(q))


def probe_fk_pose(q: ArrayLike) -> npt.NDArray[np.float64]:
    """Tip frame (4x4) of the probe PSM: z along the shaft, origin at the ball centre."""
    return _probesim.probe_fk_pose(_vec(q))


def probe_ik(xyz: ArrayLike) -> npt.NDArray[np.float64]:
    """Joints (3,) putting the ball centre at ``xyz`` (thesis eqs. 4.5-4.10)."""
    return _probesim.probe_ik(_vec(xyz))


def probe_jacobian(q: ArrayLike) -> npt.NDArray[np.float64]:
    """Jacobian (3x3) of :func:`probe_fk`: column i is d(ball centre)/d(q_i)."""
    return _probesim.probe_jacobian(_vec(q))
