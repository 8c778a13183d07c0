//! A static plane, one-sided: the half-space behind it is solid (boxes, lids).

use super::{Shape, WallContact, WallContext, WallFrame};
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

impl Shape for Plane {
    const TAG: u64 = 3;
    const NAME: &'static str = "plane";

    /// Check wall `w`: a finite point and a unit normal.
    fn validate(&self, w: usize, _: &WallContext) -> Result<(), ConfigError> {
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
    fn validate_rotation(&self, w: usize) -> Result<(), ConfigError> {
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

    /// A plane is the same all along any axis its normal has no component on.
    fn repeats_along(&self, axis: usize, _span: (f64, f64)) -> bool {
        self.normal[axis] == 0.0
    }

    fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        for x in self.point.iter().chain(self.normal.iter()) {
            h.f64(*x);
        }
    }

    /// Feature 0 when the sphere (centre `rel`, radius r) is within `margin` of touching.
    #[inline]
    fn near(&self, rel: DVec3, r: f64, margin: f64, _: &WallFrame, mut feature: impl FnMut(u32)) {
        let n = DVec3::from_array(self.normal);
        if (rel - DVec3::from_array(self.point)).dot(n) < r + margin {
            feature(0);
        }
    }

    /// Contact of a sphere (centre `rel`, radius r) with the plane.
    #[inline]
    fn touch(&self, rel: DVec3, r: f64, _: u32, _frame: &WallFrame) -> Option<WallContact> {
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
