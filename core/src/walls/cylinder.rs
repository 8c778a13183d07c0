//! The silo's lateral wall: the inner surface of a circular cylinder about the z axis.

use super::{Shape, WallContact, WallContext, WallFrame};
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

impl Shape for Cylinder {
    const TAG: u64 = 1;
    const NAME: &'static str = "cylinder";

    fn confining_radius(&self) -> Option<f64> {
        Some(self.radius)
    }

    /// Check wall `w`: a finite radius larger than the largest particle.
    fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
        let r_max = ctx.r_max;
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

    fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        h.f64(self.radius);
    }

    /// Feature 0 when the sphere (centre `rel`, radius r) is within `margin` of touching.
    #[inline]
    fn near(&self, rel: DVec3, r: f64, margin: f64, _: &WallFrame, mut feature: impl FnMut(u32)) {
        let inner = self.radius - r - margin;
        if !(inner > 0.0 && rel.x * rel.x + rel.y * rel.y <= inner * inner) {
            feature(0);
        }
    }

    /// Contact of a sphere (centre `rel` relative to the axis point, radius r) with the
    /// inside of the cylinder.
    #[inline]
    fn touch(&self, rel: DVec3, r: f64, _: u32, _frame: &WallFrame) -> Option<WallContact> {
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
