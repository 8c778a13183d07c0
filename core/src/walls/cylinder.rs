//! The silo's lateral wall: the inner surface of a circular cylinder about the z axis.

use super::{WallContact, WallFrame};
use crate::fixed::sqrt;
use glam::DVec3;

/// Inner surface of a cylinder of radius `radius` whose axis is the silo axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Inner radius R_c, m.
    pub radius: f64,
}

impl Cylinder {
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
