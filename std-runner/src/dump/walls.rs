//! The walls of a world as VTK poly-data surfaces, placed and turned as they are at the
//! world's time: one tessellation function per wall kind of the kernel
//! (`silodem_core::walls`), dispatched by [`surface`]; a new wall kind needs its own
//! function and its arm there.

use crate::vtk::{Array, Compression, XmlFile};
use glam::DVec3;
use silodem_core::walls::{Kinematics, WallShape};
use silodem_core::{BottomPlate, Cone, Cylinder, HolePlate, Plane, Wall, World};
use std::f64::consts::PI;

/// Segments of a full circle.
pub const SEGMENTS: usize = 96;

/// What a surface is (the cell array `part`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Part {
    /// The lateral wall.
    Cylinder = 0,
    /// The bottom plate (with its orifice hole when open).
    Bottom = 1,
    /// The plug closing the orifice.
    Plug = 2,
    /// A static plane.
    Plane = 3,
    /// The inner face of a cone or frustum (a hopper).
    Cone = 4,
    /// A plate with holes (circular orifices and slots).
    HolePlate = 5,
    /// A triangle of a mesh.
    Mesh = 6,
}

/// Polygons over points (m, relative to the silo axis point).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    /// The points.
    pub points: Vec<DVec3>,
    /// Each polygon's point indices, counter-clockwise seen from the particles' side,
    /// and what it is part of.
    pub polygons: Vec<(Vec<usize>, Part)>,
}

impl Surface {
    fn point(&mut self, p: DVec3) -> usize {
        self.points.push(p);
        self.points.len() - 1
    }
}

/// How far walls without an edge of their own are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extent {
    /// Height of the top of the lateral wall (relative to the axis point), m.
    pub top: f64,
    /// Outer radius of a bottom plate and half the side of a plane's square, m.
    pub reach: f64,
}

/// The rotation angle of a frame, rad.
fn angle(frame: &Kinematics) -> f64 {
    libm::atan2(frame.sin, frame.cos)
}

/// The unit vector at angle `a` in the x–y plane.
fn ray(a: f64) -> DVec3 {
    let (s, c) = libm::sincos(a);
    DVec3::new(c, s, 0.0)
}

/// The lateral wall from the lowest bottom plate (`bottom`) to `extent.top`: quads
/// around, turned by the frame's angle (a turning cylinder is seen turning).
pub fn cylinder(c: &Cylinder, frame: &Kinematics, bottom: f64, extent: &Extent) -> Surface {
    let mut s = Surface::default();
    let a0 = angle(frame);
    for k in 0..SEGMENTS {
        let u = ray(a0 + 2.0 * PI * k as f64 / SEGMENTS as f64) * c.radius;
        s.point(DVec3::new(u.x, u.y, bottom));
        s.point(DVec3::new(u.x, u.y, extent.top));
    }
    for k in 0..SEGMENTS {
        let m = (k + 1) % SEGMENTS;
        // Seen from inside (the particles' side).
        s.polygons
            .push((vec![2 * k, 2 * k + 1, 2 * m + 1, 2 * m], Part::Cylinder));
    }
    s
}

/// The bottom plate out to `extent.reach`: an annulus around the orifice where it is at
/// the frame's angle (its centre turns with the plate), rays from the orifice centre
/// joining the hole's edge to the outer edge; and with the plug in, the plug as a disc
/// in the hole. Without an orifice, one disc. A plate that is only its plug draws the plug
/// while it is in, and nothing once it is out.
pub fn bottom(b: &BottomPlate, frame: &Kinematics, extent: &Extent) -> Surface {
    let mut s = Surface::default();
    let [cx, cy] = b.orifice_centre(frame);
    let c = DVec3::new(cx, cy, 0.0);
    let hole = 0.5 * b.orifice_diameter;
    let outer = extent.reach;
    let z = DVec3::new(0.0, 0.0, b.height);
    let a0 = angle(frame);
    let mut rim = Vec::with_capacity(SEGMENTS);
    let mut edge = Vec::with_capacity(SEGMENTS);
    for k in 0..SEGMENTS {
        let u = ray(a0 + 2.0 * PI * k as f64 / SEGMENTS as f64);
        // Where the ray from c along u leaves the circle of radius `outer` about the axis.
        let cu = c.dot(u);
        let t = -cu + (cu * cu - c.dot(c) + outer * outer).sqrt();
        rim.push(s.point(z + c + u * hole));
        edge.push(s.point(z + c + u * t));
    }
    if b.plug_only {
        // Only the plug, while it is in (the floor round it is a mesh, drawn as one).
        if b.plugged {
            s.polygons.push((rim, Part::Plug));
        }
    } else if hole > 0.0 {
        for k in 0..SEGMENTS {
            let m = (k + 1) % SEGMENTS;
            s.polygons
                .push((vec![rim[k], edge[k], edge[m], rim[m]], Part::Bottom));
        }
        if b.plugged {
            s.polygons.push((rim.clone(), Part::Plug));
        }
    } else {
        s.polygons.push((edge, Part::Bottom));
    }
    s
}

/// A static plane as a square of side 2 `extent.reach` centred on its point.
pub fn plane(p: &Plane, extent: &Extent) -> Surface {
    let n = DVec3::from_array(p.normal);
    let helper = if n.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
    let u = n.cross(helper).normalize() * extent.reach;
    let v = n.cross(u);
    let o = DVec3::from_array(p.point);
    let mut s = Surface::default();
    let corners = [o - u - v, o + u - v, o + u + v, o - u + v];
    let idx: Vec<usize> = corners.into_iter().map(|c| s.point(c)).collect();
    s.polygons.push((idx, Part::Plane));
    s
}

/// A cone or frustum's face: quads between its two circles, turned by the frame's angle.
pub fn cone(c: &Cone, frame: &Kinematics) -> Surface {
    let mut s = Surface::default();
    let a0 = angle(frame);
    for k in 0..SEGMENTS {
        let u = ray(a0 + 2.0 * PI * k as f64 / SEGMENTS as f64);
        s.point(u * c.bottom_radius + DVec3::new(0.0, 0.0, c.bottom_height));
        s.point(u * c.top_radius + DVec3::new(0.0, 0.0, c.top_height));
    }
    for k in 0..SEGMENTS {
        let m = (k + 1) % SEGMENTS;
        s.polygons
            .push((vec![2 * k, 2 * k + 1, 2 * m + 1, 2 * m], Part::Cone));
    }
    s
}

/// Cells along each side of the square a plate with holes is drawn on.
pub const PLATE_CELLS: usize = 96;

/// A plate with holes out to `extent.reach`: the square cells of a grid of
/// [`PLATE_CELLS`]² over the disc whose centres lie on the plate (within the reach, in
/// no hole at the frame's angle), so each hole shows as a gap of its shape to within a
/// cell (2 reach / `PLATE_CELLS`).
pub fn hole_plate(p: &HolePlate, frame: &Kinematics, extent: &Extent) -> Surface {
    let mut s = Surface::default();
    let r = extent.reach;
    let h = 2.0 * r / PLATE_CELLS as f64;
    for i in 0..PLATE_CELLS {
        for j in 0..PLATE_CELLS {
            let (x0, y0) = (-r + i as f64 * h, -r + j as f64 * h);
            let (x, y) = (x0 + 0.5 * h, y0 + 0.5 * h);
            // The cell's centre in the plate's frame at angle 0.
            let (u, v) = (
                frame.cos * x + frame.sin * y,
                -frame.sin * x + frame.cos * y,
            );
            if x * x + y * y > r * r || p.holes.iter().any(|hole| hole.contains(u, v)) {
                continue;
            }
            let z = p.height;
            let q = [
                s.point(DVec3::new(x0, y0, z)),
                s.point(DVec3::new(x0 + h, y0, z)),
                s.point(DVec3::new(x0 + h, y0 + h, z)),
                s.point(DVec3::new(x0, y0 + h, z)),
            ];
            s.polygons.push((q.to_vec(), Part::HolePlate));
        }
    }
    s
}

/// A mesh: its own triangles.
pub fn mesh(m: &silodem_core::Mesh) -> Surface {
    let mut s = Surface::default();
    let ids: Vec<usize> = m.vertices().iter().map(|v| s.point(*v)).collect();
    for k in 0..m.len() {
        let v = m.triangle(k).map(|i| ids[i as usize]);
        s.polygons.push((v.to_vec(), Part::Mesh));
    }
    s
}

/// The surface of `wall` in `frame` (dispatch over the kernel's wall kinds);
/// `bottom`: the height the lateral wall starts at.
pub fn surface(wall: &Wall, frame: &Kinematics, bottom_height: f64, extent: &Extent) -> Surface {
    match &wall.shape {
        WallShape::Cylinder(c) => cylinder(c, frame, bottom_height, extent),
        WallShape::Bottom(b) => bottom(b, frame, extent),
        WallShape::Plane(p) => plane(p, extent),
        WallShape::Cone(c) => cone(c, frame),
        WallShape::HolePlate(p) => hole_plate(p, frame, extent),
        WallShape::Mesh(m) => mesh(m),
    }
}

/// The extent of the walls of `world` up to the height `top` (m): bottom plates reach
/// the widest cylinder (or `top` without one), planes as far.
pub fn extent_of(world: &World, top: f64) -> Extent {
    let reach = world
        .walls()
        .iter()
        .filter_map(|w| match w.shape {
            WallShape::Cylinder(c) => Some(c.radius),
            _ => None,
        })
        .fold(0.0, crate::maths::max);
    Extent {
        top,
        reach: if reach > 0.0 { reach } else { top },
    }
}

/// Every wall of `world` at its time as VTK poly data, up to the height `top` (m,
/// relative to the silo axis point; the scene's silo height): points in the scene's
/// coordinates, cell arrays `wall` (index in the scene's wall list), `part` (0
/// cylinder, 1 bottom plate, 2 plug, 3 plane, 4 cone, 5 plate with holes, 6 mesh) and `angular_velocity` (rad/s about +z).
pub fn walls_vtp(world: &World, top: f64, compression: Compression) -> Vec<u8> {
    let extent = extent_of(world, top);
    let bottom_height = world
        .walls()
        .iter()
        .filter_map(|w| match w.shape {
            WallShape::Bottom(b) => Some(b.height),
            WallShape::HolePlate(ref p) => Some(p.height),
            _ => None,
        })
        .fold(f64::INFINITY, crate::maths::min);
    let bottom_height = if bottom_height.is_finite() {
        bottom_height
    } else {
        0.0
    };
    let origin = world.plan().config.origin;
    let (mut points, mut connectivity, mut offsets) = (Vec::new(), Vec::new(), Vec::new());
    let (mut wall_of, mut part, mut omega) = (Vec::new(), Vec::new(), Vec::new());
    for (w, (wall, frame)) in world.walls().iter().zip(world.wall_frames()).enumerate() {
        let s = surface(wall, frame, bottom_height, &extent);
        let base = points.len() as i64;
        // A translated or posed wall is drawn where it is (its tessellation is of its
        // own place, in its own frame).
        points.extend(s.points.iter().map(|p| {
            let own = wall.pose.map_or(*p, |pose| pose.world(*p));
            (origin + frame.offset + own).to_array()
        }));
        for (poly, p) in &s.polygons {
            connectivity.extend(poly.iter().map(|&k| base + k as i64));
            offsets.push(connectivity.len() as i64);
            wall_of.push(w as i64);
            part.push(*p as u8);
            omega.push(frame.omega);
        }
    }
    let mut f = XmlFile::new("PolyData", "", compression);
    f.time_value(world.time());
    f.tag(&format!(
        "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" \
         NumberOfStrips=\"0\" NumberOfPolys=\"{}\">",
        points.len(),
        offsets.len()
    ));
    f.tag("<CellData Scalars=\"part\">");
    f.array(&Array::i64("wall", 1, &wall_of));
    f.array(&Array::u8("part", &part));
    f.array(&Array::f64("angular_velocity", 1, &omega));
    f.tag("</CellData>");
    f.tag("<Points>");
    f.array(&Array::vec3("Points", &points));
    f.tag("</Points>");
    f.tag("<Polys>");
    f.array(&Array::i64("connectivity", 1, &connectivity));
    f.array(&Array::i64("offsets", 1, &offsets));
    f.tag("</Polys>");
    f.tag("</Piece>");
    f.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(a: f64) -> Kinematics {
        let (sin, cos) = libm::sincos(a);
        Kinematics {
            omega: 1.0,
            cos,
            sin,
            ..Kinematics::REST
        }
    }

    const EXTENT: Extent = Extent {
        top: 0.2,
        reach: 0.05,
    };

    #[test]
    fn the_orifice_hole_is_where_the_turned_plate_has_it() {
        let b = BottomPlate {
            height: 0.0,
            orifice_diameter: 0.02,
            orifice_offset: [0.02, 0.0],
            plugged: false,
            plug_only: false,
        };
        // A quarter turn puts the orifice centre on +y.
        let s = bottom(&b, &frame(0.5 * PI), &EXTENT);
        assert_eq!(s.polygons.len(), SEGMENTS);
        assert!(s.polygons.iter().all(|(_, p)| *p == Part::Bottom));
        let centre = DVec3::new(0.0, 0.02, 0.0);
        for (poly, _) in &s.polygons {
            let (rim, edge) = (s.points[poly[0]], s.points[poly[1]]);
            assert!(((rim - centre).length() - 0.01).abs() < 1e-12, "{rim}");
            assert!((edge.length() - 0.05).abs() < 1e-12, "{edge}");
        }
        // Plugged: the plug fills the hole as one more polygon.
        let s = bottom(&BottomPlate { plugged: true, ..b }, &frame(0.0), &EXTENT);
        assert_eq!(s.polygons.last().unwrap().1, Part::Plug);
        assert_eq!(s.polygons.len(), SEGMENTS + 1);
        // The plug alone: its disc while in, nothing once out.
        let alone = BottomPlate {
            plug_only: true,
            ..b
        };
        let s = bottom(
            &BottomPlate {
                plugged: true,
                ..alone
            },
            &frame(0.0),
            &EXTENT,
        );
        assert_eq!(s.polygons.len(), 1);
        assert_eq!(s.polygons[0].1, Part::Plug);
        assert!(bottom(&alone, &frame(0.0), &EXTENT).polygons.is_empty());
    }

    #[test]
    fn the_cylinder_spans_the_bottom_to_the_top_at_its_radius() {
        let s = cylinder(&Cylinder { radius: 0.05 }, &frame(0.3), -0.01, &EXTENT);
        assert_eq!(s.polygons.len(), SEGMENTS);
        for p in &s.points {
            assert!((p.truncate().length() - 0.05).abs() < 1e-12);
            assert!(p.z == -0.01 || p.z == 0.2);
        }
        // Turned: the first point lies at the frame's angle.
        let a = libm::atan2(s.points[0].y, s.points[0].x);
        assert!((a - 0.3).abs() < 1e-12);
    }

    #[test]
    fn a_cone_joins_its_two_circles_and_a_plate_shows_its_holes() {
        let c = Cone {
            bottom_height: 0.0,
            bottom_radius: 0.01,
            top_height: 0.04,
            top_radius: 0.05,
        };
        let s = cone(&c, &frame(0.0));
        assert_eq!(s.polygons.len(), SEGMENTS);
        for p in &s.points {
            let rho = p.truncate().length();
            assert!(
                (p.z == 0.0 && (rho - 0.01).abs() < 1e-12)
                    || (p.z == 0.04 && (rho - 0.05).abs() < 1e-12)
            );
        }
        let plate = HolePlate {
            plugged: false,
            height: 0.0,
            holes: vec![silodem_core::Hole::Slot {
                centre: [0.02, 0.0],
                length: 0.02,
                width: 0.01,
                angle: 0.0,
            }],
        };
        // A quarter turn puts the slot on +y: no cell there, cells at its old place.
        let s = hole_plate(&plate, &frame(0.5 * PI), &EXTENT);
        let covered = |x: f64, y: f64| {
            s.polygons.iter().any(|(q, _)| {
                let (a, b) = (s.points[q[0]], s.points[q[2]]);
                a.x <= x && x <= b.x && a.y <= y && y <= b.y
            })
        };
        assert!(!covered(0.0, 0.02) && !covered(0.003, 0.028));
        assert!(covered(0.02, 0.0) && covered(-0.02, 0.0));
        assert!(s.polygons.iter().all(|(_, p)| *p == Part::HolePlate));
    }

    #[test]
    fn a_plane_is_a_square_in_the_plane() {
        let p = Plane {
            point: [0.0, 0.0, 0.1],
            normal: [0.0, 0.0, -1.0],
        };
        let s = plane(&p, &EXTENT);
        assert_eq!(s.points.len(), 4);
        for q in &s.points {
            assert_eq!(q.z, 0.1);
            assert!((q.x.abs() - 0.05).abs() < 1e-12 && (q.y.abs() - 0.05).abs() < 1e-12);
        }
    }
}
