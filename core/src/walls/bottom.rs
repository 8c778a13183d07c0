//! The silo's bottom: a flat plate at height z₀ holding a circular orifice of diameter D,
//! closed by a plug while filling. The rim circle is a contact feature of its own: a
//! sphere whose centre lies over the hole touches the plate only at its rim, with the
//! normal from the nearest rim point to the centre.
//!
//! The plate has zero thickness and two faces (a sphere under the plate is pushed down).
//! With the plug in, the bottom is one closed plane (no rim and plug features side by
//! side, so no phantom double contact at their junction).

use super::{WallContact, WallFrame};
use crate::fixed::sqrt;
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
}

impl BottomPlate {
    /// Contact of a sphere (centre `rel` relative to the axis point at z = 0, radius r).
    #[inline]
    pub fn touch(&self, rel: DVec3, r: f64, frame: &WallFrame) -> Option<WallContact> {
        let dz = rel.z - self.height;
        if !(dz.abs() < r) {
            // Not even the plane is reached; the rim lies in the plane, so it is not either.
            return None;
        }
        let radius = 0.5 * self.orifice_diameter;
        if self.plugged || radius <= 0.0 {
            return Some(face(dz, r));
        }
        // The orifice centre turns with the plate.
        let [ox0, oy0] = self.orifice_offset;
        let ox = frame.cos * ox0 - frame.sin * oy0;
        let oy = frame.sin * ox0 + frame.cos * oy0;
        let sx = rel.x - ox;
        let sy = rel.y - oy;
        let s2 = sx * sx + sy * sy;
        if s2 >= radius * radius {
            return Some(face(dz, r));
        }
        // Over the hole: the nearest point of the plate is on the rim circle.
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
}

/// Contact with the flat face, from the side the centre is on.
#[inline]
fn face(dz: f64, r: f64) -> WallContact {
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
