//! Where a wall's own frame stands in the world ([`Pose`]): a point and the direction of
//! the frame's z axis. A shape is written about its own z axis through its own origin
//! (the cylinder, the cone, the plates, the turning mesh), and a wall turns about that
//! axis; a pose puts the axis anywhere, pointing anywhere, so a wall may turn about any
//! line (a paddle on a horizontal shaft, a drum, a tilted turning floor). A point x of
//! the world (relative to the world's axis point, less the wall's translation) is at
//! `local(x) = Bᵀ (x − c)` in the own frame, and a vector of the own frame is `B v` in
//! the world, B the basis whose third column is the axis.
//!
//! The basis is the shortest rotation that takes ẑ to the axis, built from the axis's
//! components with +, −, × and ÷ alone (no trigonometry, no square root), so it has the
//! same bits on every platform; for ẑ itself it is the identity exactly.

use crate::error::ConfigError;
use crate::hash::StateHasher;
use alloc::format;
use glam::DVec3;

/// A wall's own frame in the world: its origin and its orthonormal axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    point: DVec3,
    /// The own frame's x, y and z axes in world coordinates (z: the axis).
    basis: [DVec3; 3],
}

/// Fingerprint tag of a pose (added only for a wall that has one).
const TAG: u64 = 0x504f_5345;

impl Pose {
    /// The frame whose z axis is the unit vector `axis` through `point` (m, relative to
    /// the world's axis point); [`Pose::validate`] checks both.
    pub fn new(point: [f64; 3], axis: [f64; 3]) -> Pose {
        let a = DVec3::from_array(axis);
        // R(ẑ → a) = I + [v]× + [v]×² / (1 + c), v = ẑ × a, c = a_z: exact where 1 + c
        // is not small. For an axis pointing down, R(ẑ → −a) followed by a half turn
        // about x (which takes ẑ to −ẑ) keeps 1 + c ≥ 1.
        let (b, flip) = if a.z >= 0.0 { (a, false) } else { (-a, true) };
        let k = 1.0 / (1.0 + b.z);
        let (x, y) = (b.x, b.y);
        let mut ex = DVec3::new(1.0 - x * x * k, -x * y * k, -x);
        let mut ey = DVec3::new(-x * y * k, 1.0 - y * y * k, -y);
        let ez = a;
        if flip {
            // Columns of R' · diag(1, −1, −1): the first kept, the second negated (the
            // third is a = −R'ẑ).
            ey = -ey;
        }
        // For a = ẑ: ex = (1, 0, -0), ey = (0, 1, -0); make the zeros plain.
        ex.z += 0.0;
        ey.z += 0.0;
        Pose {
            point: DVec3::from_array(point),
            basis: [ex, ey, ez],
        }
    }

    /// Check a pose given by `point` and `axis` (wall `w`): finite, the axis a unit
    /// vector within 1e-9.
    pub fn validate(point: [f64; 3], axis: [f64; 3], w: usize) -> Result<(), ConfigError> {
        for (k, x) in point.iter().enumerate() {
            if !x.is_finite() {
                return Err(ConfigError::new(
                    format!("walls[{w}].pose.point[{k}]"),
                    *x,
                    "a finite number",
                ));
            }
        }
        let a = DVec3::from_array(axis);
        let len = libm::sqrt(a.dot(a));
        if !(a.is_finite() && (len - 1.0).abs() <= 1e-9) {
            return Err(ConfigError::new(
                format!("walls[{w}].pose.axis"),
                format!("{axis:?} (length {len})"),
                "a unit vector (length 1 ± 1e-9)",
            ));
        }
        Ok(())
    }

    /// The origin of the own frame, m.
    pub fn point(&self) -> DVec3 {
        self.point
    }

    /// The axis (the own frame's z axis, a unit vector).
    pub fn axis(&self) -> DVec3 {
        self.basis[2]
    }

    /// The point x of the world in the own frame: Bᵀ (x − c).
    #[inline]
    pub fn local(&self, x: DVec3) -> DVec3 {
        let d = x - self.point;
        DVec3::new(
            self.basis[0].dot(d),
            self.basis[1].dot(d),
            self.basis[2].dot(d),
        )
    }

    /// The vector v of the own frame in the world: B v.
    #[inline]
    pub fn vector(&self, v: DVec3) -> DVec3 {
        self.basis[0] * v.x + self.basis[1] * v.y + self.basis[2] * v.z
    }

    /// The point p of the own frame in the world: c + B p.
    #[inline]
    pub fn world(&self, p: DVec3) -> DVec3 {
        self.point + self.vector(p)
    }

    /// The vector v of the world in the own frame: Bᵀ v.
    #[inline]
    pub fn local_vector(&self, v: DVec3) -> DVec3 {
        DVec3::new(
            self.basis[0].dot(v),
            self.basis[1].dot(v),
            self.basis[2].dot(v),
        )
    }

    /// Add the pose to a checkpoint fingerprint.
    pub fn fingerprint(&self, h: &mut StateHasher) {
        h.word(TAG);
        for x in self
            .point
            .to_array()
            .iter()
            .chain(&self.basis[2].to_array())
        {
            h.f64(*x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_basis_is_orthonormal_right_handed_and_the_identity_for_z() {
        let id = Pose::new([0.0; 3], [0.0, 0.0, 1.0]);
        let x = DVec3::new(0.3, -1.7, 2.5);
        assert_eq!(id.local(x).to_array(), x.to_array());
        assert_eq!(id.vector(x).to_array(), x.to_array());
        let s = libm::sqrt(0.5);
        let third = libm::sqrt(1.0 / 3.0);
        for axis in [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
            [s, 0.0, -s],
            [third, -third, third],
            [0.6, 0.0, -0.8],
            [1e-9, 0.0, -libm::sqrt(1.0 - 1e-18)],
        ] {
            let p = Pose::new([0.1, 0.2, 0.3], axis);
            let [ex, ey, ez] = p.basis;
            for (u, v) in [(ex, ey), (ey, ez), (ez, ex)] {
                assert!(u.dot(v).abs() < 1e-15, "{axis:?}");
            }
            for u in [ex, ey, ez] {
                assert!((u.length() - 1.0).abs() < 1e-15, "{axis:?}");
            }
            assert!((ex.cross(ey) - ez).length() < 1e-15, "{axis:?}");
            assert_eq!(p.axis().to_array(), axis);
            // There and back.
            let y = p.world(p.local(x));
            assert!((y - x).length() < 1e-15, "{axis:?}");
            // The own z axis through the own origin is the line through point along axis.
            let on = p.world(DVec3::new(0.0, 0.0, 2.0));
            assert!((on - (p.point() + 2.0 * DVec3::from_array(axis))).length() < 1e-15);
        }
    }

    #[test]
    fn bad_poses_name_their_field() {
        let bad = |point, axis| Pose::validate(point, axis, 3).unwrap_err().field;
        assert_eq!(
            bad([0.0, f64::NAN, 0.0], [0.0, 0.0, 1.0]),
            "walls[3].pose.point[1]"
        );
        assert_eq!(bad([0.0; 3], [0.0, 0.0, 2.0]), "walls[3].pose.axis");
        assert_eq!(bad([0.0; 3], [f64::NAN, 0.0, 1.0]), "walls[3].pose.axis");
        assert!(Pose::validate([1.0, 2.0, 3.0], [0.0, 1.0, 0.0], 3).is_ok());
    }
}
