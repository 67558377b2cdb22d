"""probesim.psm against independent numpy computations."""

from __future__ import annotations

import numpy as np
import pytest

from probesim import psm

# Joint configurations inside the dVRK limits, away from the wrist singularity.
RNG = np.random.default_rng(7)
Q6 = [
    RNG.uniform(psm.LIMITS_MIN * 0.8, psm.LIMITS_MAX * 0.8) + np.array([0, 0, 0.05, 0, 0, 0]) * 0.5
    for _ in range(20)
]


def test_limits_and_names() -> None:
    assert len(psm.JOINT_NAMES) == 6
    assert np.all(psm.LIMITS_MIN < psm.LIMITS_MAX)


@pytest.mark.parametrize("q", Q6[:10])
def test_full_fk_ik_round_trip(q: np.ndarray) -> None:
    q = np.clip(q, psm.LIMITS_MIN, psm.LIMITS_MAX)
    q[2] = max(q[2], 0.05)  # insertion beyond 2(l_RCC − l_tool): the dVRK solution is unique
    pose = psm.fk(q)
    assert pose.shape == (4, 4)
    # An orthonormal rotation block: round-off of a product of 7 rotations is ~1e-15.
    np.testing.assert_allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-12)
    back = psm.ik(pose)
    # The IK itself refuses solutions whose FK is more than 1e-9 off; the joints agree to
    # the same order (the Jacobian is well conditioned away from the wrist singularity).
    np.testing.assert_allclose(back, q, atol=1e-7)
    np.testing.assert_allclose(psm.fk(back), pose, atol=1e-9)


@pytest.mark.parametrize("q", Q6[10:14])
def test_full_jacobian_matches_finite_differences(q: np.ndarray) -> None:
    q = np.clip(q, psm.LIMITS_MIN, psm.LIMITS_MAX)
    jac = psm.jacobian(q)
    assert jac.shape == (6, 6)
    h = 1e-6
    for i in range(6):
        dq = np.zeros(6)
        dq[i] = h
        plus, minus = psm.fk(q + dq), psm.fk(q - dq)
        dp = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        # Angular velocity from the skew part of dR/dq · Rᵀ.
        dr = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ psm.fk(q)[:3, :3].T
        w = np.array([dr[2, 1], dr[0, 2], dr[1, 0]])
        # Central differences: truncation error ~h²·|d³fk| ≈ 1e-12 on a 0.5 m arm, round-off
        # ~ε/h ≈ 1e-10; 1e-7 bounds both with margin.
        np.testing.assert_allclose(jac[:3, i], dp, atol=1e-7)
        np.testing.assert_allclose(jac[3:, i], w, atol=1e-7)


def test_probe_fk_ik_round_trip_and_jacobian() -> None:
    for q in ([0.0, 0.0, 0.1], [0.3, -0.4, 0.12], [-0.5, 0.2, 0.05]):
        p = psm.probe_fk(q)
        np.testing.assert_allclose(psm.probe_ik(p), q, atol=1e-12)
        np.testing.assert_allclose(psm.probe_fk_pose(q)[:3, 3], p, atol=1e-12)
        jac = psm.probe_jacobian(q)
        h = 1e-6
        num = np.column_stack(
            [(psm.probe_fk(np.add(q, e)) - psm.probe_fk(np.subtract(q, e))) / (2 * h) for e in np.eye(3) * h]
        )
        # Same central-difference bound as for the full arm.
        np.testing.assert_allclose(jac, num, atol=1e-7)


def test_probe_shaft_points_down_at_zero_angles() -> None:
    # Thesis eqs. 4.2–4.4 at q1 = q2 = 0: the ball hangs straight below the RCM, at
    # l_TOOLnew − l_RCC + q3 = 0.4562 − 0.4318 + 0.1 = 0.1244 m.
    np.testing.assert_allclose(psm.probe_fk([0.0, 0.0, 0.1]), [0.0, 0.0, -0.1244], atol=1e-12)
