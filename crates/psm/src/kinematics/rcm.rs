//! The shaft direction about the remote centre of motion and its outer yaw/pitch angles.

use nalgebra::Vector3;

/// Unit direction of the instrument shaft (from the RCM towards the tip) in the PSM base frame
/// for outer yaw `q1` and outer pitch `q2`: the bracket of thesis eqs. 4.2–4.4,
/// `(sin q1 cos q2, −sin q2, −cos q1 cos q2)`.
pub fn shaft_direction(q1: f64, q2: f64) -> Vector3<f64> {
    let (s1, c1) = q1.sin_cos();
    let (s2, c2) = q2.sin_cos();
    Vector3::new(s1 * c2, -s2, -c1 * c2)
}

/// The outer yaw and pitch `(q1, q2)` that point the shaft along `direction` (any length > 0),
/// with q2 in [−π/2, π/2] and q1 in (−π, π].
///
/// These are thesis eqs. 4.8–4.9 written with `atan2`: `asin(X/√(X²+Z²))` equals
/// `atan2(X, −Z)` where Z < 0 (the only half-space eq. 4.8 covers; the yaw limit ±1.588 rad
/// reaches slightly beyond it), and `−asin(Y/r)` equals `atan2(−Y, √(X²+Z²))` but stays accurate
/// near ±π/2.
pub fn outer_angles(direction: &Vector3<f64>) -> (f64, f64) {
    let horizontal = direction.x.hypot(direction.z);
    // `+ 0.0` turns −0.0 into +0.0, so a direction with x = z = 0 gets yaw 0, not atan2(0, −0) = π.
    let q1 = direction.x.atan2(-direction.z + 0.0);
    let q2 = (-direction.y).atan2(horizontal);
    (q1, q2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outer_angles_invert_shaft_direction() {
        for &(q1, q2) in &[(0.0, 0.0), (0.3, -0.2), (-1.5, 0.9), (1.58, -0.92)] {
            let (a, b) = outer_angles(&(0.2 * shaft_direction(q1, q2)));
            // atan2 of exactly rounded sines/cosines: error a few ulps of 1 rad.
            assert!((a - q1).abs() < 1e-14 && (b - q2).abs() < 1e-14, "{q1} {q2} -> {a} {b}");
        }
    }
}
