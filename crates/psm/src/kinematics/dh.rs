//! Modified (Craig) Denavit–Hartenberg parameters of the dVRK PSM (thesis Table B.2).
//!
//! Each row i gives the transform from frame i−1 to frame i as
//! `Rx(alpha) · Tx(a) · Rz(theta) · Tz(d)`, with the joint variable added to `theta`
//! (revolute) or to `d` (prismatic). This is the convention of the dVRK's cisst
//! `robDH` "modified" rows; with it Table 4.2 reproduces the thesis's eqs. 4.2–4.4 exactly
//! (checked by a unit test in [`super::probe`]).

use super::{L_PITCH_TO_YAW, L_RCC, L_TOOL, L_YAW_TO_CONTROL_POINT};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

/// What a DH row's joint variable moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// The joint variable is added to `theta` (rad).
    Revolute,
    /// The joint variable is added to `d` (m).
    Prismatic,
    /// No joint variable: a constant offset.
    Fixed,
}

/// One row of a modified DH table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    /// Link twist about the previous frame's x axis (rad).
    pub alpha: f64,
    /// Link length along the previous frame's x axis (m).
    pub a: f64,
    /// Joint angle offset about the new z axis (rad).
    pub theta: f64,
    /// Link offset along the new z axis (m).
    pub d: f64,
    /// How the joint variable enters.
    pub kind: JointKind,
}

impl DhRow {
    /// The transform from frame i−1 to frame i for joint value `q` (ignored for a fixed row).
    pub fn transform(&self, q: f64) -> Isometry3<f64> {
        let (theta, d) = match self.kind {
            JointKind::Revolute => (self.theta + q, self.d),
            JointKind::Prismatic => (self.theta, self.d + q),
            JointKind::Fixed => (self.theta, self.d),
        };
        let twist = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.alpha);
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
        let rotation = twist * turn;
        // Rx(alpha)·Tx(a) keeps the x offset, then Rz(theta)·Tz(d) moves d along the new z.
        let translation = Vector3::new(self.a, 0.0, 0.0) + rotation * Vector3::new(0.0, 0.0, d);
        Isometry3::from_parts(Translation3::from(translation), rotation)
    }
}

/// The dVRK PSM, thesis Table B.2: outer yaw, outer pitch, insertion, outer roll, wrist pitch,
/// wrist yaw, then the fixed offset to the tool control point (the jaw is not modelled).
pub const PSM_DH: [DhRow; 7] = [
    DhRow { alpha: FRAC_PI_2, a: 0.0, theta: FRAC_PI_2, d: 0.0, kind: JointKind::Revolute },
    DhRow { alpha: -FRAC_PI_2, a: 0.0, theta: -FRAC_PI_2, d: 0.0, kind: JointKind::Revolute },
    DhRow { alpha: FRAC_PI_2, a: 0.0, theta: 0.0, d: -L_RCC, kind: JointKind::Prismatic },
    DhRow { alpha: 0.0, a: 0.0, theta: 0.0, d: L_TOOL, kind: JointKind::Revolute },
    DhRow { alpha: -FRAC_PI_2, a: 0.0, theta: -FRAC_PI_2, d: 0.0, kind: JointKind::Revolute },
    DhRow { alpha: -FRAC_PI_2, a: L_PITCH_TO_YAW, theta: -FRAC_PI_2, d: 0.0, kind: JointKind::Revolute },
    DhRow { alpha: -FRAC_PI_2, a: 0.0, theta: 0.0, d: L_YAW_TO_CONTROL_POINT, kind: JointKind::Fixed },
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off of a handful of products of unit quaternions and ~0.5 m lengths is ~1e-16;
    /// 1e-14 only bounds it.
    const TOL: f64 = 1e-14;

    #[test]
    fn revolute_row_matches_the_textbook_matrix() {
        let row = DhRow { alpha: 0.3, a: 0.2, theta: 0.1, d: 0.05, kind: JointKind::Revolute };
        let q = 0.7;
        let (ca, sa) = (0.3f64.cos(), 0.3f64.sin());
        let (ct, st) = ((0.1f64 + q).cos(), (0.1f64 + q).sin());
        // Craig (3.6): the modified-DH link transform written out element by element.
        #[rustfmt::skip]
        let expected = nalgebra::Matrix4::new(
            ct,      -st,      0.0,  0.2,
            st * ca, ct * ca, -sa,  -sa * 0.05,
            st * sa, ct * sa,  ca,   ca * 0.05,
            0.0,     0.0,      0.0,  1.0,
        );
        let got = row.transform(q).to_homogeneous();
        assert!((got - expected).abs().max() < TOL, "{got} vs {expected}");
    }

    #[test]
    fn prismatic_row_adds_the_joint_to_d() {
        let row = PSM_DH[2];
        let t = row.transform(0.1);
        // alpha = π/2 maps the new z onto the old −y.
        assert!((t.translation.vector - Vector3::new(0.0, -(0.1 - L_RCC), 0.0)).norm() < TOL);
    }

    #[test]
    fn fixed_row_ignores_the_joint_value() {
        assert_eq!(PSM_DH[6].transform(0.0), PSM_DH[6].transform(1.0));
    }
}
