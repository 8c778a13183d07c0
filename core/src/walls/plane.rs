//! A static plane, one-sided: the half-space behind it is solid (boxes, lids).

use super::{WallContact, WallFrame};
use crate::error::ConfigError;
use crate::hash::StateHasher;
use alloc::format;
use glam::DVec3;

/// The plane through `point` with unit `normal` pointing into the free side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// A point on the plane relative to the silo axis point, m.
    pub point: [f64; 3],
    /// Unit normal towards the particles.
    pub normal: [f64; 3],
}

impl Plane {
    /// Fingerprint tag of this kind (checkpoints refuse a scene whose walls differ).
    pub const TAG: u64 = 3;

    /// Check wall `w`: a finite point and a unit normal.
    pub fn validate(&self, w: usize) -> Result<(), ConfigError> {
        for k in 0..3 {
            for (name, x) in [("point", self.point[k]), ("normal", self.normal[k])] {
                if !x.is_finite() {
                    return Err(ConfigError::new(
                        format!("walls[{w}].{name}[{k}]"),
                        x,
                        "a finite number",
                    ));
                }
            }
        }
        let [nx, ny, nz] = self.normal;
        let len = libm::sqrt(nx * nx + ny * ny + nz * nz);
        if !((len - 1.0).abs() < 1e-9) {
            return Err(ConfigError::new(
                format!("walls[{w}].normal"),
                format!("[{nx}, {ny}, {nz}] (length {len})"),
                "a unit vector (length 1 ± 1e-9)",
            ));
        }
        Ok(())
    }

    /// Only a plane with normal ±z may rotate about the silo axis (it maps onto itself).
    pub fn validate_rotation(&self, w: usize) -> Result<(), ConfigError> {
        if self.normal[0] == 0.0 && self.normal[1] == 0.0 {
            Ok(())
        } else {
            Err(ConfigError::new(
                format!("walls[{w}].rotation"),
                "set on a non-horizontal plane",
                "rotation only for cylinders, bottoms and planes with normal ±z",
            ))
        }
    }

    /// Add the geometry to a checkpoint fingerprint.
    pub fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        for x in self.point.iter().chain(self.normal.iter()) {
            h.f64(*x);
        }
    }

    /// Whether a sphere (centre `rel`, radius r) is within `margin` of touching.
    #[inline]
    pub fn near(&self, rel: DVec3, r: f64, margin: f64) -> bool {
        let n = DVec3::from_array(self.normal);
        (rel - DVec3::from_array(self.point)).dot(n) < r + margin
    }

    /// Contact of a sphere (centre `rel`, radius r) with the plane.
    #[inline]
    pub fn touch(&self, rel: DVec3, r: f64, _frame: &WallFrame) -> Option<WallContact> {
        let n = DVec3::from_array(self.normal);
        let gap = (rel - DVec3::from_array(self.point)).dot(n);
        let overlap = r - gap;
        if overlap > 0.0 {
            Some(WallContact { normal: n, overlap })
        } else {
            None
        }
    }
}
