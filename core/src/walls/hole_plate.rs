//! A flat plate at `height` with several holes: circular orifices and rectangular slots,
//! placed in the plate's frame at rotation angle 0 and turning with it. The plate has
//! zero thickness and two faces, as the bottom plate has.
//!
//! Features (docs/architecture.md, "The next two seams"):
//! * 0 — the face together with the rim of every circular hole (one spring, as on the
//!   bottom plate: over a circular hole the nearest point of the plate is one point of
//!   its rim, and face and rim normals agree at the seam);
//! * 1 + 4h + e — edge e of slot h (h the hole's index in `holes`; e = 0, 1, 2, 3 for
//!   the edges at +u, +v, −u, −v of the slot's own axes, u along its length). Over a
//!   slot's interior the perpendicular foot on each edge lies within that edge, so every
//!   edge closer than the radius is a contact of its own: a sphere wider than the slot
//!   rests on both long edges, two contacts with two springs. Corners are never the
//!   nearest point from inside a rectangle, so no corner is counted twice.
//!
//! A sphere that passes from the face onto an edge changes feature; the face and each
//! edge are [`Shape::adjacent`], so its spring goes with it.

use super::bottom::{face, rim, turn};
use super::{Shape, WallContact, WallContext, WallFrame};
use crate::error::ConfigError;
use crate::fixed::sqrt;
use crate::hash::StateHasher;
use alloc::format;
use alloc::vec::Vec;
use glam::DVec3;

/// One hole of a [`HolePlate`], in the plate's frame at rotation angle 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hole {
    /// A circular orifice.
    Circle {
        /// Centre (x, y) relative to the silo axis, m.
        centre: [f64; 2],
        /// Diameter D, m.
        diameter: f64,
    },
    /// A rectangular slot.
    Slot {
        /// Centre (x, y) relative to the silo axis, m.
        centre: [f64; 2],
        /// Length (along its u axis), m.
        length: f64,
        /// Width (along v), m.
        width: f64,
        /// Angle of u from x, radians.
        angle: f64,
    },
}

impl Hole {
    /// The centre in the plate's frame at angle 0.
    fn centre(&self) -> [f64; 2] {
        match *self {
            Hole::Circle { centre, .. } | Hole::Slot { centre, .. } => centre,
        }
    }

    /// The slot's half extents and axes (cos, sin of its angle).
    fn slot(&self) -> Option<(f64, f64, f64, f64)> {
        match *self {
            Hole::Slot {
                length,
                width,
                angle,
                ..
            } => {
                let (s, c) = libm::sincos(angle);
                Some((0.5 * length, 0.5 * width, c, s))
            }
            Hole::Circle { .. } => None,
        }
    }

    /// The smallest and largest distance from the axis of the hole's points, m.
    fn radial_extent(&self) -> (f64, f64) {
        let [x, y] = self.centre();
        let d = sqrt(x * x + y * y);
        match *self {
            Hole::Circle { diameter, .. } => {
                let r = 0.5 * diameter;
                (if d > r { d - r } else { 0.0 }, d + r)
            }
            Hole::Slot { .. } => {
                let (hu, hv, c, s) = self.slot().expect("a slot");
                // The axis point in the slot's own coordinates; the distance from it to
                // the rectangle, and to its farthest corner.
                let (u, v) = (-(x * c + y * s), -(-x * s + y * c));
                let (du, dv) = (outside(u, hu), outside(v, hv));
                let (fu, fv) = (u.abs() + hu, v.abs() + hv);
                (sqrt(du * du + dv * dv), sqrt(fu * fu + fv * fv))
            }
        }
    }

    /// Whether a point (x, y) of the plate's frame at angle 0 lies strictly inside.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        let [cx, cy] = self.centre();
        let (dx, dy) = (x - cx, y - cy);
        match *self {
            Hole::Circle { diameter, .. } => {
                let r = 0.5 * diameter;
                dx * dx + dy * dy < r * r
            }
            Hole::Slot { .. } => {
                let (hu, hv, c, s) = self.slot().expect("a slot");
                let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
                u.abs() < hu && v.abs() < hv
            }
        }
    }
}

/// How far `x` lies outside [−h, h] (0 inside).
fn outside(x: f64, h: f64) -> f64 {
    let a = x.abs();
    if a > h {
        a - h
    } else {
        0.0
    }
}

/// A flat plate at `height` with holes.
#[derive(Clone, Debug, PartialEq)]
pub struct HolePlate {
    /// Height z₀ of the plate, m.
    pub height: f64,
    /// The holes; they may not overlap.
    pub holes: Vec<Hole>,
    /// Every hole closed (runtime state, as the bottom plate's plug: a plugged plate
    /// touches with its whole face, feature 0 only, and reads no hole).
    pub plugged: bool,
}

impl HolePlate {
    /// A point (x, y) of the world at the frame's rotation, taken into the plate's frame
    /// at angle 0 (the inverse of [`turn`]).
    #[inline]
    fn unturn(x: f64, y: f64, frame: &WallFrame) -> (f64, f64) {
        (
            frame.cos * x + frame.sin * y,
            -frame.sin * x + frame.cos * y,
        )
    }

    /// The centre of hole `h` at the frame's rotation (for reports and slices).
    pub fn hole_centre(&self, h: usize, frame: &WallFrame) -> [f64; 2] {
        turn(self.holes[h].centre(), frame)
    }

    /// The total open area of the holes, m².
    pub fn open_area(&self) -> f64 {
        self.holes
            .iter()
            .map(|h| match *h {
                Hole::Circle { diameter, .. } => 0.25 * core::f64::consts::PI * diameter * diameter,
                Hole::Slot { length, width, .. } => length * width,
            })
            .sum()
    }
}

/// Whether two holes overlap (share interior points).
fn overlap(a: &Hole, b: &Hole) -> bool {
    match (a, b) {
        (
            Hole::Circle {
                centre: ca,
                diameter: da,
            },
            Hole::Circle {
                centre: cb,
                diameter: db,
            },
        ) => {
            let (dx, dy) = (ca[0] - cb[0], ca[1] - cb[1]);
            let r = 0.5 * (da + db);
            dx * dx + dy * dy < r * r
        }
        (Hole::Circle { centre, diameter }, slot @ Hole::Slot { .. })
        | (slot @ Hole::Slot { .. }, Hole::Circle { centre, diameter }) => {
            let (hu, hv, c, s) = slot.slot().expect("a slot");
            let [sx, sy] = slot.centre();
            let (dx, dy) = (centre[0] - sx, centre[1] - sy);
            let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
            let (du, dv) = (outside(u, hu), outside(v, hv));
            let r = 0.5 * diameter;
            du * du + dv * dv < r * r
        }
        (Hole::Slot { .. }, Hole::Slot { .. }) => {
            // Separating axes: the two slots' own axes.
            let corners = |h: &Hole| {
                let (hu, hv, c, s) = h.slot().expect("a slot");
                let [x, y] = h.centre();
                [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                    .map(|(a, b)| (x + a * hu * c - b * hv * s, y + a * hu * s + b * hv * c))
            };
            let (pa, pb) = (corners(a), corners(b));
            let separated = |h: &Hole, other: &[(f64, f64); 4]| {
                let (hu, hv, c, s) = h.slot().expect("a slot");
                let [x, y] = h.centre();
                [(c, s, hu), (-s, c, hv)].iter().any(|&(ax, ay, half)| {
                    let proj = other.map(|(px, py)| (px - x) * ax + (py - y) * ay);
                    let lo = proj
                        .iter()
                        .fold(f64::INFINITY, |m, &p| if p < m { p } else { m });
                    let hi = proj
                        .iter()
                        .fold(f64::NEG_INFINITY, |m, &p| if p > m { p } else { m });
                    lo >= half || hi <= -half
                })
            };
            !(separated(a, &pb) || separated(b, &pa))
        }
    }
}

impl Shape for HolePlate {
    const TAG: u64 = 5;
    const NAME: &'static str = "hole plate";

    fn multi_feature(&self) -> bool {
        self.holes.iter().any(|h| matches!(h, Hole::Slot { .. }))
    }

    /// Check wall `w`: a finite height; holes of finite positive size at finite places,
    /// inside the narrowest confining cylinder, not overlapping each other.
    fn validate(&self, w: usize, ctx: &WallContext) -> Result<(), ConfigError> {
        if !self.height.is_finite() {
            return Err(ConfigError::new(
                format!("walls[{w}].height"),
                self.height,
                "a finite number",
            ));
        }
        for (h, hole) in self.holes.iter().enumerate() {
            let field = |name: &str| format!("walls[{w}].holes[{h}].{name}");
            for (k, c) in hole.centre().into_iter().enumerate() {
                if !c.is_finite() {
                    return Err(ConfigError::new(
                        field(&format!("centre[{k}]")),
                        c,
                        "a finite number",
                    ));
                }
            }
            let sizes: &[(&str, f64)] = match *hole {
                Hole::Circle { diameter, .. } => &[("diameter", diameter)],
                Hole::Slot {
                    length,
                    width,
                    angle,
                    ..
                } => {
                    if !angle.is_finite() {
                        return Err(ConfigError::new(field("angle"), angle, "a finite angle"));
                    }
                    &[("length", length), ("width", width)]
                }
            };
            for &(name, x) in sizes {
                if !(x.is_finite() && x > 0.0) {
                    return Err(ConfigError::new(field(name), x, "a finite length > 0 m"));
                }
            }
            let (_, reach) = hole.radial_extent();
            if !(reach <= ctx.confining_radius) {
                let [x, y] = hole.centre();
                return Err(ConfigError::new(
                    field("centre"),
                    format!("[{x}, {y}] (reaching {reach} m from the axis)"),
                    format!(
                        "a hole inside the narrowest cylinder: every point within R_c = {} m of the axis",
                        ctx.confining_radius
                    ),
                ));
            }
            for (g, other) in self.holes[..h].iter().enumerate() {
                if overlap(hole, other) {
                    return Err(ConfigError::new(
                        format!("walls[{w}].holes[{h}]"),
                        format!("{hole:?}"),
                        format!("a hole that does not overlap holes[{g}]"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The plate is the same all along `axis` when every hole is a slot whose length
    /// runs along it (to 1e-12 in direction) and past both ends of `span`: a sphere in
    /// the box then meets only the face and the slots' long edges.
    fn repeats_along(&self, axis: usize, (lo, hi): (f64, f64)) -> bool {
        // Whether plugged or not (the plug is taken out during a run).
        self.holes.iter().all(|h| match h.slot() {
            Some((hu, _, c, s)) => {
                let (along, across) = if axis == 0 { (c, s) } else { (s, c) };
                let centre = h.centre()[axis];
                (along.abs() - 1.0).abs() <= 1e-12
                    && across.abs() <= 1e-12
                    && centre - hu <= lo
                    && centre + hu >= hi
            }
            None => false,
        })
    }

    fn fingerprint(&self, h: &mut StateHasher) {
        h.word(Self::TAG);
        h.f64(self.height);
        h.word(self.holes.len() as u64);
        for hole in &self.holes {
            match *hole {
                Hole::Circle { centre, diameter } => {
                    h.word(0);
                    h.f64(centre[0]);
                    h.f64(centre[1]);
                    h.f64(diameter);
                }
                Hole::Slot {
                    centre,
                    length,
                    width,
                    angle,
                } => {
                    h.word(1);
                    h.f64(centre[0]);
                    h.f64(centre[1]);
                    h.f64(length);
                    h.f64(width);
                    h.f64(angle);
                }
            }
        }
    }

    /// A plugged plate reads no hole: behind the plug, a plate without holes.
    fn behind_plug(&self) -> Option<Self> {
        self.plugged.then(|| HolePlate {
            holes: Vec::new(),
            ..self.clone()
        })
    }

    /// Feature 0 when the plane is within reach, and the four edges of every slot
    /// whose ring of radii about the axis (the places it takes in any rotation) the
    /// sphere's centre is within reach of.
    #[inline]
    fn near(&self, rel: DVec3, r: f64, margin: f64, _: &WallFrame, mut feature: impl FnMut(u32)) {
        let reach = r + margin;
        if !((rel.z - self.height).abs() < reach) {
            return;
        }
        // The slots' edges whether plugged or not (they touch nothing while plugged), so
        // that taking the plug out leaves the candidates valid.
        feature(0);
        let rho = sqrt(rel.x * rel.x + rel.y * rel.y);
        for (h, hole) in self.holes.iter().enumerate() {
            if let Hole::Slot { .. } = hole {
                let (lo, hi) = hole.radial_extent();
                if rho > lo - reach && rho < hi + reach {
                    for e in 0..4 {
                        feature(1 + 4 * h as u32 + e);
                    }
                }
            }
        }
    }

    /// Contact of a sphere (centre `rel` relative to the axis point, radius r) with one
    /// feature.
    #[inline]
    fn touch(&self, rel: DVec3, r: f64, feature: u32, frame: &WallFrame) -> Option<WallContact> {
        let dz = rel.z - self.height;
        if !(dz.abs() < r) {
            return None;
        }
        if self.plugged {
            return (feature == 0).then(|| face(dz, r));
        }
        let (x, y) = Self::unturn(rel.x, rel.y, frame);
        if feature == 0 {
            for hole in &self.holes {
                if !hole.contains(x, y) {
                    continue;
                }
                return match *hole {
                    Hole::Circle { centre, diameter } => {
                        let (sx, sy) = (x - centre[0], y - centre[1]);
                        let c = rim(sx, sy, sx * sx + sy * sy, 0.5 * diameter, dz, r)?;
                        // The rim's normal was found in the plate's frame: turn it back.
                        let [nx, ny] = turn([c.normal.x, c.normal.y], frame);
                        Some(WallContact {
                            normal: DVec3::new(nx, ny, c.normal.z),
                            overlap: c.overlap,
                        })
                    }
                    // Over a slot the edges are the contacts.
                    Hole::Slot { .. } => None,
                };
            }
            return Some(face(dz, r));
        }
        let k = (feature - 1) as usize;
        let (h, e) = (k / 4, k % 4);
        let hole = self.holes.get(h)?;
        let (hu, hv, c, s) = hole.slot()?;
        let [cx, cy] = hole.centre();
        let (dx, dy) = (x - cx, y - cy);
        let (u, v) = (dx * c + dy * s, -dx * s + dy * c);
        if !(u.abs() < hu && v.abs() < hv) {
            return None;
        }
        // Horizontal distance to the edge and the direction from it into the slot, in
        // the slot's (u, v) axes.
        let (gap, du, dv) = match e {
            0 => (hu - u, -1.0, 0.0),
            1 => (hv - v, 0.0, -1.0),
            2 => (hu + u, 1.0, 0.0),
            _ => (hv + v, 0.0, 1.0),
        };
        let dist2 = gap * gap + dz * dz;
        if !(dist2 < r * r) {
            return None;
        }
        let dist = sqrt(dist2);
        if !(dist > 0.0) {
            return None;
        }
        // (u, v) axes to the plate's (x, y), then to the world's by the frame.
        let (px, py) = (du * c - dv * s, du * s + dv * c);
        let [wx, wy] = turn([px, py], frame);
        Some(WallContact {
            normal: DVec3::new(wx * gap / dist, wy * gap / dist, dz / dist),
            overlap: r - dist,
        })
    }

    fn adjacent(&self, a: u32, b: u32) -> bool {
        (a == 0) != (b == 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::walls::Kinematics;
    use alloc::vec;

    fn slot_plate() -> HolePlate {
        HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![
                Hole::Slot {
                    centre: [0.0, 0.0],
                    length: 0.04,
                    width: 0.008,
                    angle: 0.0,
                },
                Hole::Circle {
                    centre: [0.05, 0.0],
                    diameter: 0.01,
                },
            ],
        }
    }

    fn contacts(p: &HolePlate, x: DVec3, r: f64, frame: &Kinematics) -> Vec<(u32, WallContact)> {
        let mut out = Vec::new();
        p.near(x, r, 0.0, frame, |f| {
            if let Some(c) = p.touch(x, r, f, frame) {
                out.push((f, c));
            }
        });
        out
    }

    #[test]
    fn a_sphere_wider_than_the_slot_rests_on_both_long_edges() {
        let p = slot_plate();
        let r = 0.005;
        // Centred over the slot at height h: both long edges (±v, 4 mm away) touch at
        // distance √(0.004² + h²).
        let h = 0.002;
        let c = contacts(&p, DVec3::new(0.0, 0.0, h), r, &Kinematics::REST);
        let features: Vec<u32> = c.iter().map(|(f, _)| *f).collect();
        assert_eq!(features, vec![2, 4]);
        let d = libm::sqrt(0.004 * 0.004 + h * h);
        for (_, k) in &c {
            assert!((k.overlap - (r - d)).abs() < 1e-15, "{k:?}");
        }
        // The two normals mirror each other about y; together they push straight up.
        let up = c[0].1.normal + c[1].1.normal;
        assert!(up.x.abs() < 1e-15 && up.y.abs() < 1e-15 && up.z > 0.0);
    }

    #[test]
    fn a_plugged_plate_is_its_whole_face() {
        let mut p = slot_plate();
        p.plugged = true;
        let r = 0.005;
        // Over the slot and over the circle: the face alone, with the plane's overlap.
        for x in [DVec3::new(0.0, 0.0, 0.002), DVec3::new(0.05, 0.0, 0.002)] {
            let c = contacts(&p, x, r, &Kinematics::REST);
            assert_eq!(c.len(), 1, "{x}");
            assert_eq!(c[0].0, 0);
            assert_eq!(c[0].1.normal, DVec3::Z);
            assert_eq!(c[0].1.overlap, r - 0.002);
        }
        p.plugged = false;
        assert_eq!(
            contacts(&p, DVec3::new(0.0, 0.0, 0.002), r, &Kinematics::REST).len(),
            2
        );
    }

    #[test]
    fn face_edge_and_rim_take_over_from_each_other_continuously() {
        let p = slot_plate();
        let r = 0.003;
        let rest = Kinematics::REST;
        // Crossing the +v edge (y = 4 mm) at height 1 mm: the face just outside, the
        // edge just inside, with the same normal and overlap at the seam.
        let out = contacts(&p, DVec3::new(0.0, 0.004 + 1e-12, 0.001), r, &rest);
        let inn = contacts(&p, DVec3::new(0.0, 0.004 - 1e-12, 0.001), r, &rest);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].0, 0);
        assert_eq!(inn.iter().map(|c| c.0).collect::<Vec<_>>(), vec![2]);
        assert!((out[0].1.normal - inn[0].1.normal).length() < 1e-8);
        assert!((out[0].1.overlap - inn[0].1.overlap).abs() < 1e-12);
        assert!(p.adjacent(0, 2) && p.adjacent(2, 0) && !p.adjacent(1, 2) && !p.adjacent(0, 0));
        // Over the circular hole: the rim, feature 0, as on the bottom plate.
        let rim = contacts(&p, DVec3::new(0.05 + 0.004, 0.0, 0.001), r, &rest);
        assert_eq!(rim.len(), 1);
        assert_eq!(rim[0].0, 0);
        let d = libm::sqrt(0.001f64 * 0.001 + 0.001 * 0.001);
        assert!((rim[0].1.overlap - (r - d)).abs() < 1e-15);
    }

    #[test]
    fn the_holes_turn_with_the_plate() {
        let p = slot_plate();
        let r = 0.003;
        // A quarter turn puts the circular hole at (0, 0.05) and the slot along y.
        let quarter = Kinematics {
            omega: 1.0,
            cos: 0.0,
            sin: 1.0,
            ..Kinematics::REST
        };
        let rim = contacts(&p, DVec3::new(0.0, 0.05 + 0.004, 0.001), r, &quarter);
        assert_eq!(rim.len(), 1);
        assert!(rim[0].1.normal.y < 0.0 && rim[0].1.normal.x.abs() < 1e-15);
        // Over the turned slot near its (now) x-facing long edge: an edge contact whose
        // normal points back into the slot, along −x.
        let edge = contacts(&p, DVec3::new(0.003, 0.01, 0.0), r, &quarter);
        assert_eq!(edge.len(), 1);
        assert!(
            (edge[0].1.normal - DVec3::NEG_X).length() < 1e-15,
            "{edge:?}"
        );
        assert!((edge[0].1.overlap - (r - 0.001)).abs() < 1e-15);
    }

    #[test]
    fn holes_that_overlap_or_leave_the_cylinder_are_refused() {
        let ctx = WallContext {
            r_max: 0.001,
            confining_radius: 0.1,
            margin: 0.0,
        };
        assert!(slot_plate().validate(1, &ctx).is_ok());
        let mut p = slot_plate();
        p.holes.push(Hole::Circle {
            centre: [0.024, 0.0],
            diameter: 0.01,
        });
        let e = p.validate(1, &ctx).unwrap_err();
        assert_eq!(e.field, "walls[1].holes[2]");
        assert!(e.allowed.contains("holes[0]"), "{e}");
        let mut p = slot_plate();
        p.holes.push(Hole::Slot {
            centre: [0.0, 0.0],
            length: 0.01,
            width: 0.03,
            angle: 0.3,
        });
        assert_eq!(p.validate(1, &ctx).unwrap_err().field, "walls[1].holes[2]");
        let mut p = slot_plate();
        p.holes[1] = Hole::Circle {
            centre: [0.097, 0.0],
            diameter: 0.01,
        };
        assert_eq!(
            p.validate(1, &ctx).unwrap_err().field,
            "walls[1].holes[1].centre"
        );
        let mut p = slot_plate();
        p.holes[0] = Hole::Slot {
            centre: [0.0, 0.0],
            length: 0.0,
            width: 0.008,
            angle: 0.0,
        };
        assert_eq!(
            p.validate(1, &ctx).unwrap_err().field,
            "walls[1].holes[0].length"
        );
        // Slots far apart along a diagonal do not overlap, though their boxes would.
        let p = HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![
                Hole::Slot {
                    centre: [0.0, 0.0],
                    length: 0.05,
                    width: 0.002,
                    angle: core::f64::consts::FRAC_PI_4,
                },
                Hole::Slot {
                    centre: [0.02, -0.02],
                    length: 0.05,
                    width: 0.002,
                    angle: core::f64::consts::FRAC_PI_4,
                },
            ],
        };
        assert!(p.validate(0, &ctx).is_ok());
    }

    #[test]
    fn a_plate_with_only_circular_holes_has_one_feature() {
        let p = HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![Hole::Circle {
                centre: [0.0, 0.0],
                diameter: 0.01,
            }],
        };
        assert!(!p.multi_feature());
        assert!(slot_plate().multi_feature());
        assert!(
            (slot_plate().open_area() - (0.04 * 0.008 + 0.25 * core::f64::consts::PI * 1e-4)).abs()
                < 1e-18
        );
    }
}
