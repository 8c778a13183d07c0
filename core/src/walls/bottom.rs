//! The silo's bottom: a flat plate at height z₀ holding a circular orifice of diameter D,
//! closed by a plug while filling. The rim circle is a contact feature of its own: a
//! sphere whose centre lies over the hole touches the plate only at its rim, with the
//! normal from the nearest rim point to the centre.
//!
//! The plate has zero thickness and two faces (a sphere under the plate is pushed down).
//! With the plug in, the bottom is one closed plane (no rim and plug features side by
//! side, so no phantom double contact at their junction).
//!
//! A plate that is only its plug (`plug_only`: the floor is another wall, a mesh) is the
//! disc of the orifice while plugged — its face over the disc, its rim circle round it —
//! and nothing once unplugged: the plug that closes a mesh silo's orifice during the fill.

use super::{Shape, WallContact, WallContext, WallFrame};
use crate::error::ConfigError;
use crate::fixed::sqrt;
use crate::hash::StateHasher;
use alloc::format;
use glam::DVec3;

/// A flat bottom at `height` with an orifice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BottomPlate {
    /// Height z₀ of the plate, m.
    pub height: f64,
    /// Orifice diameter D, m (0: no orifice).
    pub orifice_diameter: f64,
    /// Orifice centre relative to the silo axis at rotation angle 0, m (x, y).
    pub orifice_offset: [f64; 2],
    /// Whether the plug closes the orifice.
    pub plugged: bool,
    /// Whether the plate is only its plug: the orifice's disc while plugged, no wall
    /// once unplugged (the floor round the orifice is another wall).
    pub plug_only: bool,
}

impl Shape for BottomPlate {
    const TAG: u64 = 2;
    const NAME: &'static str = "bottom";

    /// Check wall `w`: a finite height, and an orifice that fits inside the narrowest
    /// cylinder of the scene (infinite without one).
    fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
        let cylinder_radius = ctx.confining_radius;
        if !self.height.is_finite() {
            return Err(ConfigError::new(
                format!("walls[{w}].height"),
                self.height,
                "a finite number",
            ));
        }
        let d = self.orifice_diameter;
        if self.plug_only && !(d > 0.0) {
            return Err(ConfigError::new(
                format!("walls[{w}].orifice_diameter"),
                d,
                "D > 0 for a plate that is only its plug",
            ));
        }
        if !(d.is_finite() && d >= 0.0 && d < 2.0 * cylinder_radius) {
            return Err(ConfigError::new(
                format!("walls[{w}].orifice_diameter"),
                d,
                format!("0 <= D < 2 R_c = {} m", 2.0 * cylinder_radius),
            ));
        }
        let [ox, oy] = self.orifice_offset;
        for (k, o) in [ox, oy].into_iter().enumerate() {
            if !o.is_finite() {
                return Err(ConfigError::new(
                    format!("walls[{w}].orifice_offset[{k}]"),
                    o,
                    "a finite number",
                ));
            }
        }
        let reach = libm::sqrt(ox * ox + oy * oy) + 0.5 * d;
        if !(reach <= cylinder_radius) {
            return Err(ConfigError::new(
                format!("walls[{w}].orifice_offset"),
                format!("[{ox}, {oy}]"),
                format!("|offset| + D/2 <= R_c = {cylinder_radius} m"),
            ));
        }
        Ok(())
    }

    /// Add the geometry to a checkpoint fingerprint (the plug is runtime state; a plate
    /// that is only its plug adds one word, so the whole plate's fingerprint is as before).
    fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        h.f64(self.height);
        h.f64(self.orifice_diameter);
        h.f64(self.orifice_offset[0]);
        h.f64(self.orifice_offset[1]);
        if self.plug_only {
            h.word(PLUG_ONLY);
        }
    }

    /// A plugged plate (not one that is only its plug, whose disc is the orifice) reads
    /// no orifice: behind the plug, D = 0 at the axis.
    fn behind_plug(&self) -> Option<Self> {
        (self.plugged && !self.plug_only).then_some(BottomPlate {
            orifice_diameter: 0.0,
            orifice_offset: [0.0; 2],
            ..*self
        })
    }

    /// Feature 0 (face and rim) when the sphere (centre `rel`, radius r) is within
    /// `margin` of touching (the rim lies in the plate's plane, so the plane's distance
    /// decides for both).
    #[inline]
    fn near(&self, rel: DVec3, r: f64, margin: f64, _: &WallFrame, mut feature: impl FnMut(u32)) {
        if self.plug_only && !self.plugged {
            return;
        }
        if (rel.z - self.height).abs() < r + margin {
            feature(0);
        }
    }

    /// Contact of a sphere (centre `rel` relative to the axis point at z = 0, radius r).
    #[inline]
    fn touch(&self, rel: DVec3, r: f64, _: u32, frame: &WallFrame) -> Option<WallContact> {
        let dz = rel.z - self.height;
        if !(dz.abs() < r) {
            // Not even the plane is reached; the rim lies in the plane, so it is not either.
            return None;
        }
        let radius = 0.5 * self.orifice_diameter;
        if self.plug_only {
            return self.plug_touch(rel, r, dz, radius, frame);
        }
        if self.plugged || radius <= 0.0 {
            return Some(face(dz, r));
        }
        // The orifice centre turns with the plate.
        let [ox, oy] = self.orifice_centre(frame);
        let sx = rel.x - ox;
        let sy = rel.y - oy;
        let s2 = sx * sx + sy * sy;
        if s2 >= radius * radius {
            return Some(face(dz, r));
        }
        rim(sx, sy, s2, radius, dz, r)
    }
}

/// The fingerprint word of a plate that is only its plug ("plugonly").
const PLUG_ONLY: u64 = 0x706c_7567_6f6e_6c79;

impl BottomPlate {
    /// Contact of a sphere with the plug of a plate that is only its plug: none once
    /// unplugged; the face when the centre lies over the orifice's disc, else the disc's
    /// rim circle (the nearest point of the disc).
    #[inline]
    fn plug_touch(
        &self,
        rel: DVec3,
        r: f64,
        dz: f64,
        radius: f64,
        frame: &WallFrame,
    ) -> Option<WallContact> {
        if !self.plugged || radius <= 0.0 {
            return None;
        }
        let [ox, oy] = self.orifice_centre(frame);
        let sx = rel.x - ox;
        let sy = rel.y - oy;
        let s2 = sx * sx + sy * sy;
        if s2 <= radius * radius {
            return Some(face(dz, r));
        }
        rim(sx, sy, s2, radius, dz, r)
    }

    /// The orifice centre (x, y) relative to the axis in the frame's rotation: the
    /// orifice turns with the plate.
    #[inline]
    pub fn orifice_centre(&self, frame: &WallFrame) -> [f64; 2] {
        turn(self.orifice_offset, frame)
    }
}

/// A point (x, y) of a plate at rotation angle 0, turned to the frame's angle.
#[inline]
pub(crate) fn turn([x0, y0]: [f64; 2], frame: &WallFrame) -> [f64; 2] {
    [
        frame.cos * x0 - frame.sin * y0,
        frame.sin * x0 + frame.cos * y0,
    ]
}

/// Contact with the rim circle of radius `radius` of a sphere (radius r) whose centre
/// lies over the hole at (sx, sy) from the hole's centre (s2 = sx² + sy²) and dz above
/// the plate: the nearest point of the plate is on the rim. The same for a centre
/// outside a disc of that radius (a plug alone): the nearest point of the disc.
#[inline]
pub(crate) fn rim(sx: f64, sy: f64, s2: f64, radius: f64, dz: f64, r: f64) -> Option<WallContact> {
    let s = sqrt(s2);
    let (ux, uy) = if s > 0.0 {
        (sx / s, sy / s)
    } else {
        (1.0, 0.0)
    };
    let d = DVec3::new((s - radius) * ux, (s - radius) * uy, dz);
    let dist2 = d.dot(d);
    if dist2 >= r * r {
        return None;
    }
    let dist = sqrt(dist2);
    let normal = if dist > 0.0 {
        d * (1.0 / dist)
    } else {
        DVec3::Z
    };
    Some(WallContact {
        normal,
        overlap: r - dist,
    })
}

/// Contact with the flat face, from the side the centre is on.
#[inline]
pub(crate) fn face(dz: f64, r: f64) -> WallContact {
    let (normal, gap) = if dz >= 0.0 {
        (DVec3::Z, dz)
    } else {
        (DVec3::NEG_Z, -dz)
    };
    WallContact {
        normal,
        overlap: r - gap,
    }
}
