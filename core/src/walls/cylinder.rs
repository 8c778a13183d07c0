//! The silo's lateral wall: the inner surface of a circular cylinder about the z axis.

use super::{WallContact, WallFrame};
use crate::error::ConfigError;
use crate::fixed::sqrt;
use crate::hash::StateHasher;
use alloc::format;
use glam::DVec3;

/// Inner surface of a cylinder of radius `radius` whose axis is the silo axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Inner radius R_c, m.
    pub radius: f64,
}

impl Cylinder {
    /// Fingerprint tag of this kind (checkpoints refuse a scene whose walls differ).
    pub const TAG: u64 = 1;

    /// Check wall `w`: a finite radius larger than the largest particle (`r_max`).
    pub fn validate(&self, w: usize, r_max: f64) -> Result<(), ConfigError> {
        if !(self.radius.is_finite() && self.radius > 0.0) {
            return Err(ConfigError::new(
                format!("walls[{w}].radius"),
                self.radius,
                "a finite number > 0",
            ));
        }
        if self.radius <= r_max {
            return Err(ConfigError::new(
                format!("walls[{w}].radius"),
                self.radius,
                format!("> the largest particle radius {r_max} m"),
            ));
        }
        Ok(())
    }

    /// Add the geometry to a checkpoint fingerprint.
    pub fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        h.f64(self.radius);
    }

    /// Whether a sphere (centre `rel`, radius r) is within `margin` of touching.
    #[inline]
    pub fn near(&self, rel: DVec3, r: f64, margin: f64) -> bool {
        let inner = self.radius - r - margin;
        !(inner > 0.0 && rel.x * rel.x + rel.y * rel.y <= inner * inner)
    }

    /// Contact of a sphere (centre `rel` relative to the axis point, radius r) with the
    /// inside of the cylinder.
    #[inline]
    pub fn touch(&self, rel: DVec3, r: f64, _frame: &WallFrame) -> Option<WallContact> {
        let rho2 = rel.x * rel.x + rel.y * rel.y;
        let inner = self.radius - r;
        if inner > 0.0 && rho2 <= inner * inner {
            return None;
        }
        let rho = sqrt(rho2);
        let overlap = r - (self.radius - rho);
        if !(overlap > 0.0) || rho == 0.0 {
            return None;
        }
        let normal = DVec3::new(-rel.x / rho, -rel.y / rho, 0.0);
        Some(WallContact { normal, overlap })
    }
}
