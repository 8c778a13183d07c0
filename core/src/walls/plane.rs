//! A static plane, one-sided: the half-space behind it is solid (boxes, lids).

use super::{WallContact, WallFrame};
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
