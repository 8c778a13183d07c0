//! The inner face of a cone or frustum about the silo axis: a hopper. Its surface is the
//! revolution about z of the segment (generatrix) from (ρ, z) = (`bottom_radius`,
//! `bottom_height`) to (`top_radius`, `top_height`); a half-angle α from the axis gives
//! top_radius − bottom_radius = (top_height − bottom_height) tan α, so α = 0 is a
//! cylinder's band and α = 90° a flat annulus.
//!
//! The nearest point of a surface of revolution to a sphere centre lies in the centre's
//! own meridian half-plane (for every other azimuth the horizontal distance is larger),
//! so the contact is a problem in the (ρ, z) plane: the nearest point of the generatrix.
//! Along the segment the normal is the generatrix's inward normal (towards the axis,
//! upwards for a hopper); past either end the nearest point is the end's circle — the
//! hopper's outlet rim or its upper edge — with the normal from the rim to the centre.
//! Face and rims are one feature (0), so a sphere rolling out through the outlet keeps
//! its spring; at the seam the two normals agree.
//!
//! The face is a shell of zero thickness with two sides, as the plates are: a sphere
//! under a hopper, outside its face, is pushed outwards, not pulled through. (A
//! one-sided face would make the distance jump where the face's side meets the outlet
//! rim's region, and a neighbour list built before the jump would miss it.) Across the
//! seam between face and rims the distance and the normal are continuous on both sides.
//! The shape is symmetric about the axis, so it may turn.

use super::{Shape, WallContact, WallContext, WallFrame};
use crate::error::ConfigError;
use crate::fixed::sqrt;
use crate::hash::StateHasher;
use alloc::format;
use glam::DVec3;

/// A cone or frustum about the silo axis, contact on its inner face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Height of the lower circle, m.
    pub bottom_height: f64,
    /// Radius of the lower circle (the outlet of a hopper), m, ≥ 0.
    pub bottom_radius: f64,
    /// Height of the upper circle, m, ≥ `bottom_height`.
    pub top_height: f64,
    /// Radius of the upper circle, m, ≥ 0.
    pub top_radius: f64,
}

/// Where the nearest point of the generatrix to a centre lies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Nearest {
    /// Along the segment: the signed distance to the surface (negative behind it).
    Face(f64),
    /// At the lower (false) or upper (true) circle: the horizontal and vertical offsets
    /// of the centre from it in the meridian plane.
    End(bool, f64, f64),
}

impl Cone {
    /// The segment's direction (Δρ, Δz) and length.
    #[inline]
    fn generatrix(&self) -> (f64, f64, f64) {
        let dr = self.top_radius - self.bottom_radius;
        let dz = self.top_height - self.bottom_height;
        (dr, dz, sqrt(dr * dr + dz * dz))
    }

    /// The half-angle α from the axis, degrees (0: a cylinder band, 90: an annulus;
    /// negative for a cone that narrows upwards).
    pub fn half_angle_degrees(&self) -> f64 {
        let (dr, dz, _) = self.generatrix();
        libm::atan2(dr, dz) * (180.0 / core::f64::consts::PI)
    }

    /// The nearest point of the generatrix to a centre at (ρ, z).
    #[inline]
    fn nearest(&self, rho: f64, z: f64) -> Nearest {
        let (dr, dz, len) = self.generatrix();
        let (pr, pz) = (rho - self.bottom_radius, z - self.bottom_height);
        // Position along the segment, in units of its length squared.
        let along = pr * dr + pz * dz;
        if along < 0.0 {
            return Nearest::End(false, pr, pz);
        }
        if along > len * len {
            return Nearest::End(true, rho - self.top_radius, z - self.top_height);
        }
        // Inward normal (−Δz, Δρ)/L: towards the axis, upwards for a hopper.
        Nearest::Face((dr * pz - dz * pr) / len)
    }
}

impl Shape for Cone {
    const TAG: u64 = 4;
    const NAME: &'static str = "cone";

    /// Check wall `w`: finite heights and radii, radii ≥ 0, the upper circle not below
    /// the lower one, and a generatrix of non-zero length.
    fn validate(&self, w: usize, _: &WallContext) -> Result<(), ConfigError> {
        for (name, x) in [
            ("bottom_height", self.bottom_height),
            ("top_height", self.top_height),
        ] {
            if !x.is_finite() {
                return Err(ConfigError::new(
                    format!("walls[{w}].{name}"),
                    x,
                    "a finite number",
                ));
            }
        }
        for (name, x) in [
            ("bottom_radius", self.bottom_radius),
            ("top_radius", self.top_radius),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return Err(ConfigError::new(
                    format!("walls[{w}].{name}"),
                    x,
                    "a finite radius >= 0 m",
                ));
            }
        }
        if !(self.top_height >= self.bottom_height) {
            return Err(ConfigError::new(
                format!("walls[{w}].top_height"),
                self.top_height,
                format!(">= bottom_height = {} m", self.bottom_height),
            ));
        }
        let (_, _, len) = self.generatrix();
        if !(len > 0.0) {
            return Err(ConfigError::new(
                format!("walls[{w}].top_radius"),
                self.top_radius,
                "a radius other than bottom_radius when the heights are equal (a cone of zero size)",
            ));
        }
        Ok(())
    }

    fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        h.f64(self.bottom_height);
        h.f64(self.bottom_radius);
        h.f64(self.top_height);
        h.f64(self.top_radius);
    }

    /// Feature 0 when the sphere (centre `rel`, radius r) is within `margin` of the
    /// surface or its rims (the distance does not depend on the rotation).
    #[inline]
    fn near(&self, rel: DVec3, r: f64, margin: f64, _: &WallFrame, mut feature: impl FnMut(u32)) {
        let rho = sqrt(rel.x * rel.x + rel.y * rel.y);
        let reach = r + margin;
        let near = match self.nearest(rho, rel.z) {
            Nearest::Face(s) => s.abs() < reach,
            Nearest::End(_, er, ez) => er * er + ez * ez < reach * reach,
        };
        if near {
            feature(0);
        }
    }

    /// Contact of a sphere (centre `rel` relative to the axis point, radius r).
    #[inline]
    fn touch(&self, rel: DVec3, r: f64, _: u32, _frame: &WallFrame) -> Option<WallContact> {
        let rho2 = rel.x * rel.x + rel.y * rel.y;
        let rho = sqrt(rho2);
        // The centre's own meridian direction (x̂ on the axis, where every one is).
        let (ux, uy) = if rho > 0.0 {
            (rel.x / rho, rel.y / rho)
        } else {
            (1.0, 0.0)
        };
        match self.nearest(rho, rel.z) {
            Nearest::Face(s) => {
                let d = s.abs();
                if !(d < r) {
                    return None;
                }
                let (dr, dz, len) = self.generatrix();
                // The inward normal on the inner side (and on the face itself), the
                // outward one behind it.
                let side = if s < 0.0 { -1.0 } else { 1.0 };
                let (nr, nz) = (-side * dz / len, side * dr / len);
                Some(WallContact {
                    normal: DVec3::new(nr * ux, nr * uy, nz),
                    overlap: r - d,
                })
            }
            Nearest::End(_, er, ez) => {
                let d2 = er * er + ez * ez;
                if !(d2 < r * r) {
                    return None;
                }
                let d = sqrt(d2);
                if !(d > 0.0) {
                    // The centre on the rim circle itself: no direction to push along.
                    return None;
                }
                Some(WallContact {
                    normal: DVec3::new(er / d * ux, er / d * uy, ez / d),
                    overlap: r - d,
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::Kinematics;

    const HOPPER: Cone = Cone {
        bottom_height: 0.0,
        bottom_radius: 0.02,
        top_height: 0.08,
        top_radius: 0.10,
    };

    fn touch(c: &Cone, p: DVec3, r: f64) -> Option<WallContact> {
        c.touch(p, r, 0, &Kinematics::REST)
    }

    #[test]
    fn a_hopper_of_45_degrees_pushes_along_its_inward_normal() {
        assert!((HOPPER.half_angle_degrees() - 45.0).abs() < 1e-12);
        // A point of the surface at ρ = 0.06, z = 0.04, moved 1 mm inwards along the
        // normal (−1, 1)/√2 in (ρ, z): a sphere of radius 3 mm there overlaps 2 mm.
        let s = core::f64::consts::FRAC_1_SQRT_2;
        let azimuth = 0.7f64;
        let (ca, sa) = (libm::cos(azimuth), libm::sin(azimuth));
        let (rho, z) = (0.06 - 1e-3 * s, 0.04 + 1e-3 * s);
        let c = touch(&HOPPER, DVec3::new(rho * ca, rho * sa, z), 3e-3).expect("touches");
        assert!((c.overlap - 2e-3).abs() < 1e-15, "{c:?}");
        let n = DVec3::new(-s * ca, -s * sa, s);
        assert!((c.normal - n).length() < 1e-15, "{c:?}");
        // Farther than its radius along the normal: no contact, and not near within a
        // margin smaller than the gap.
        let far = DVec3::new(
            (0.06 - 5e-3 * s) * ca,
            (0.06 - 5e-3 * s) * sa,
            0.04 + 5e-3 * s,
        );
        assert!(touch(&HOPPER, far, 3e-3).is_none());
        let mut named = 0;
        HOPPER.near(far, 3e-3, 1e-3, &WallFrame::REST, |_| named += 1);
        assert_eq!(named, 0);
        HOPPER.near(far, 3e-3, 2.5e-3, &WallFrame::REST, |_| named += 1);
        assert_eq!(named, 1);
    }

    #[test]
    fn the_outlet_rim_takes_over_continuously_below_the_lowest_circle() {
        // A sphere just inside the outlet, below the segment's reach: the rim pushes it
        // from the rim point; at the seam (the normal through the rim) both agree.
        let r = 3e-3;
        let s = core::f64::consts::FRAC_1_SQRT_2;
        let at_seam = |t: f64| DVec3::new(0.02 - t * s, 0.0, t * s);
        let face = touch(&HOPPER, at_seam(2e-3) + DVec3::new(1e-12, 0.0, 1e-12), r).unwrap();
        let rim = touch(&HOPPER, at_seam(2e-3) - DVec3::new(1e-12, 0.0, 1e-12), r).unwrap();
        assert!((face.normal - rim.normal).length() < 1e-9);
        assert!((face.overlap - rim.overlap).abs() < 1e-9);
        // Straight below the rim: pushed downwards.
        let below = touch(&HOPPER, DVec3::new(0.02, 0.0, -2e-3), r).unwrap();
        assert!((below.normal - DVec3::NEG_Z).length() < 1e-15);
        assert!((below.overlap - 1e-3).abs() < 1e-15);
        // In the middle of the outlet, a small sphere touches nothing.
        assert!(touch(&HOPPER, DVec3::new(0.0, 0.0, -1e-3), r).is_none());
    }

    #[test]
    fn a_sphere_under_the_hopper_outside_its_face_is_pushed_outwards() {
        // 2 mm outside the face at ρ = 0.06, z = 0.04 (along the outward normal
        // (1, −1)/√2): a sphere of radius 3 mm overlaps 1 mm and is pushed away from it.
        let s = core::f64::consts::FRAC_1_SQRT_2;
        let (rho, z) = (0.06 + 2e-3 * s, 0.04 - 2e-3 * s);
        let c = touch(&HOPPER, DVec3::new(rho, 0.0, z), 3e-3).expect("touches");
        assert!((c.overlap - 1e-3).abs() < 1e-15, "{c:?}");
        assert!(
            (c.normal - DVec3::new(s, 0.0, -s)).length() < 1e-15,
            "{c:?}"
        );
        // Where the outer side meets the outlet rim's region (the normal to the
        // generatrix through the lowest circle), distance and normal agree on both sides.
        let seam = |t: f64| DVec3::new(0.02 + t * s, 0.0, -t * s);
        let eps = DVec3::new(1e-12, 0.0, 1e-12);
        let face = touch(&HOPPER, seam(2e-3) + eps, 3e-3).unwrap();
        let rim = touch(&HOPPER, seam(2e-3) - eps, 3e-3).unwrap();
        assert!((face.normal - rim.normal).length() < 1e-9);
        assert!((face.overlap - rim.overlap).abs() < 1e-9);
    }

    #[test]
    fn half_angles_of_zero_and_ninety_degrees_are_a_band_and_an_annulus() {
        let band = Cone {
            bottom_height: 0.0,
            bottom_radius: 0.05,
            top_height: 0.1,
            top_radius: 0.05,
        };
        assert_eq!(band.half_angle_degrees(), 0.0);
        let c = touch(&band, DVec3::new(0.048, 0.0, 0.05), 3e-3).unwrap();
        assert_eq!(c.normal, DVec3::NEG_X);
        assert!((c.overlap - 1e-3).abs() < 1e-15);
        let annulus = Cone {
            bottom_height: 0.0,
            bottom_radius: 0.01,
            top_height: 0.0,
            top_radius: 0.05,
        };
        assert!((annulus.half_angle_degrees() - 90.0).abs() < 1e-12);
        let c = touch(&annulus, DVec3::new(0.0, 0.03, 2e-3), 3e-3).unwrap();
        assert_eq!(c.normal, DVec3::Z);
        assert!((c.overlap - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn a_cone_of_zero_size_or_upside_down_heights_is_refused() {
        let ctx = WallContext {
            r_max: 1e-3,
            confining_radius: f64::INFINITY,
            margin: 0.0,
        };
        let point = Cone {
            bottom_height: 0.0,
            bottom_radius: 0.02,
            top_height: 0.0,
            top_radius: 0.02,
        };
        let e = point.validate(3, &ctx).unwrap_err();
        assert_eq!(e.field, "walls[3].top_radius");
        let upside = Cone {
            top_height: -0.1,
            ..HOPPER
        };
        assert_eq!(
            upside.validate(0, &ctx).unwrap_err().field,
            "walls[0].top_height"
        );
        let negative = Cone {
            bottom_radius: -1.0,
            ..HOPPER
        };
        assert_eq!(
            negative.validate(0, &ctx).unwrap_err().field,
            "walls[0].bottom_radius"
        );
        assert!(HOPPER.validate(0, &ctx).is_ok());
    }
}
