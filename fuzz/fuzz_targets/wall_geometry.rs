//! Wall and rim geometry: for any sphere and any bottom plate (orifice size, offset,
//! angle, plug), cylinder, cone (a hopper) or plate with a circular hole and a slot, a
//! reported contact has a unit normal, an overlap in (0, r], and a contact point on the
//! wall surface (on the plate outside its holes, on a rim or a slot's edge, on the cone's
//! face or one of its circles), or a triangle mesh of up to eight triangles on a coarse
//! grid of corners (shared corners, edges and flat or folded neighbours occur): its
//! candidates come in increasing order, each of its contacts lies on one of its
//! triangles, and its deepest contact is the nearest point of a brute-force search over
//! the triangles, within 1e-12 m, none where that point is out of reach (that a flat
//! tessellation gives one contact is a proptest in the core).
#![no_main]

mod common;

use common::Bytes;
use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use silodem_core::walls::{BottomPlate, Cone, Cylinder, Hole, HolePlate, Kinematics, Mesh, Shape};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data);
    let r = b.unit(1e-4, 0.01);
    let centre = DVec3::new(b.unit(-0.1, 0.1), b.unit(-0.1, 0.1), b.unit(-0.02, 0.02));
    let d = b.unit(0.0, 0.1);
    let offset = [b.unit(-0.02, 0.02), b.unit(-0.02, 0.02)];
    let angle = b.unit(0.0, 7.0);
    let frame = Kinematics {
        omega: b.unit(-60.0, 60.0),
        cos: libm::cos(angle),
        sin: libm::sin(angle),
        ..Kinematics::REST
    };
    // Plugged one time in four; a plate that is only its plug one time in four too.
    let mode = b.u8();
    let plate = BottomPlate {
        height: 0.0,
        orifice_diameter: d,
        orifice_offset: offset,
        plugged: mode % 4 == 0,
        plug_only: mode % 16 >= 12,
    };
    if let Some(c) = plate.touch(centre, r, 0, &frame) {
        assert!((c.normal.length() - 1.0).abs() < 1e-9, "{c:?}");
        assert!(c.overlap > 0.0 && c.overlap <= r * (1.0 + 1e-12), "{c:?}");
        let p = centre - c.normal * (r - c.overlap);
        assert!(p.z.abs() <= 1e-9, "contact point off the plate: {p:?}");
        let (ox, oy) = (
            frame.cos * offset[0] - frame.sin * offset[1],
            frame.sin * offset[0] + frame.cos * offset[1],
        );
        let s = ((p.x - ox).powi(2) + (p.y - oy).powi(2)).sqrt();
        // A plug alone touches only while in, and only on its disc.
        assert!(
            !plate.plug_only || plate.plugged,
            "an unplugged plug alone touched"
        );
        if plate.plug_only {
            assert!(
                s <= 0.5 * d + 1e-9,
                "contact point off the plug: s = {s}, D/2 = {}",
                0.5 * d
            );
        } else if !plate.plugged && d > 0.0 {
            assert!(
                s >= 0.5 * d - 1e-9,
                "contact point inside the hole: s = {s}, D/2 = {}",
                0.5 * d
            );
        }
    }
    let cyl = Cylinder {
        radius: b.unit(0.011, 0.2),
    };
    if let Some(c) = cyl.touch(centre, r, 0, &frame) {
        assert!((c.normal.length() - 1.0).abs() < 1e-9);
        assert!(c.overlap > 0.0);
        let p = centre - c.normal * (r - c.overlap);
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        assert!(
            (rho - cyl.radius).abs() <= 1e-9 * cyl.radius.max(1.0),
            "{rho} vs {}",
            cyl.radius
        );
    }
    let (lo, hi) = (b.unit(-0.02, 0.0), b.unit(0.0, 0.05));
    let cone = Cone {
        bottom_height: lo,
        bottom_radius: b.unit(0.0, 0.05),
        top_height: hi,
        top_radius: b.unit(0.0, 0.1),
    };
    let degenerate = (cone.top_radius - cone.bottom_radius).abs() + (hi - lo) < 1e-6;
    if let Some(c) = (!degenerate)
        .then(|| cone.touch(centre, r, 0, &frame))
        .flatten()
    {
        assert!((c.normal.length() - 1.0).abs() < 1e-9, "{c:?}");
        // A two-sided shell: the overlap never exceeds the radius.
        assert!(c.overlap > 0.0 && c.overlap <= r * (1.0 + 1e-12), "{c:?}");
        let p = centre - c.normal * (r - c.overlap);
        // On the generatrix: between the two heights, at the radius the segment has there.
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let tol = 1e-9 * (1.0 + rho + p.z.abs());
        assert!(p.z >= lo - tol && p.z <= hi + tol, "{p:?} off [{lo}, {hi}]");
        let (dr, dz) = (
            cone.top_radius - cone.bottom_radius,
            cone.top_height - cone.bottom_height,
        );
        let off = (rho - cone.bottom_radius) * dz - (p.z - cone.bottom_height) * dr;
        assert!(
            off.abs() <= tol * (dr.abs() + dz.abs()).max(1e-12) * 10.0,
            "contact point off the cone: {p:?}, {off}"
        );
    }
    let holes = vec![
        Hole::Circle {
            centre: [b.unit(-0.03, -0.015), 0.0],
            diameter: b.unit(0.0, 0.012),
        },
        Hole::Slot {
            centre: [b.unit(0.015, 0.03), 0.0],
            length: b.unit(0.0, 0.012),
            width: b.unit(0.0, 0.012),
            angle: b.unit(0.0, 7.0),
        },
    ];
    let slotted = HolePlate {
        plugged: false,
        height: 0.0,
        holes: holes.clone(),
    };
    let mut features = Vec::new();
    slotted.near(centre, r, 0.0, &frame, |f| features.push(f));
    for f in features {
        let Some(c) = slotted.touch(centre, r, f, &frame) else {
            continue;
        };
        assert!((c.normal.length() - 1.0).abs() < 1e-9, "{f}: {c:?}");
        assert!(
            c.overlap > 0.0 && c.overlap <= r * (1.0 + 1e-12),
            "{f}: {c:?}"
        );
        let p = centre - c.normal * (r - c.overlap);
        assert!(p.z.abs() <= 1e-9, "contact point off the plate: {p:?}");
        // Back in the plate's frame at angle 0, the point is in no hole's interior.
        let (x, y) = (
            frame.cos * p.x + frame.sin * p.y,
            -frame.sin * p.x + frame.cos * p.y,
        );
        for h in &holes {
            let inside = match *h {
                Hole::Circle { centre, diameter } => {
                    let s = ((x - centre[0]).powi(2) + (y - centre[1]).powi(2)).sqrt();
                    s < 0.5 * diameter - 1e-9
                }
                Hole::Slot {
                    centre,
                    length,
                    width,
                    angle,
                } => {
                    let (dx, dy) = (x - centre[0], y - centre[1]);
                    let (u, v) = (
                        dx * angle.cos() + dy * angle.sin(),
                        -dx * angle.sin() + dy * angle.cos(),
                    );
                    u.abs() < 0.5 * length - 1e-9 && v.abs() < 0.5 * width - 1e-9
                }
            };
            assert!(
                !inside,
                "feature {f}: contact point inside {h:?}: ({x}, {y})"
            );
        }
    }
    // A small mesh: corners on a grid of 3 x 3 x 2 points in a 2 cm box, so triangles
    // share corners and edges, lie flat side by side or fold.
    let corner = |b: &mut Bytes| {
        let k = b.u8();
        [
            0.01 * (k % 3) as f64 - 0.01,
            0.01 * ((k / 3) % 3) as f64 - 0.01,
            0.005 * ((k / 9) % 2) as f64,
        ]
    };
    let n = 1 + (b.u8() % 8) as usize;
    let tris: Vec<[[f64; 3]; 3]> = (0..n)
        .map(|_| [corner(&mut b), corner(&mut b), corner(&mut b)])
        .collect();
    let mesh = Mesh::new(&tris);
    let ctx = silodem_core::walls::WallContext {
        r_max: r,
        confining_radius: f64::INFINITY,
        margin: 0.0,
    };
    if mesh.validate(0, &ctx).is_ok() {
        let mut features = Vec::new();
        mesh.near(centre, r, 0.0, &Kinematics::REST, |f| features.push(f));
        assert!(features.windows(2).all(|w| w[0] < w[1]), "{features:?}");
        // The nearest point of the mesh, by brute force over every triangle: the deepest
        // contact reported is that point's, within 1e-12 m, and a sphere clear of the
        // mesh by more than that gets none (the mesh's rejects say None only where its
        // full tests would). A centre on the shell itself (distance 0: it has passed
        // through it) has no normal there, and that triangle reports nothing.
        let nearest = (tris.iter())
            .map(|t| nearest_on_triangle(centre, t.map(DVec3::from_array)))
            .fold(f64::INFINITY, f64::min);
        let deepest = (features.iter())
            .filter_map(|&f| mesh.touch(centre, r, f, &Kinematics::REST))
            .map(|c| c.overlap)
            .fold(None, |m: Option<f64>, o| Some(m.map_or(o, |m| m.max(o))));
        match deepest {
            _ if nearest <= 1e-12 => {}
            Some(o) => assert!(
                ((r - o) - nearest).abs() < 1e-12,
                "deepest overlap {o}, brute force {}: r {r}, centre {centre:?}, {tris:?}",
                r - nearest
            ),
            None => assert!(
                nearest > r - 1e-12,
                "no contact at distance {nearest} < r = {r}: centre {centre:?}, {tris:?}"
            ),
        }
        for f in features {
            let Some(c) = mesh.touch(centre, r, f, &Kinematics::REST) else {
                continue;
            };
            assert!((c.normal.length() - 1.0).abs() < 1e-9, "{f}: {c:?}");
            assert!(c.overlap > 0.0 && c.overlap <= r, "{f}: {c:?}");
            let p = centre - c.normal * (r - c.overlap);
            let on = tris.iter().any(|t| {
                let [a, b2, c2] = t.map(DVec3::from_array);
                let n = (b2 - a).cross(c2 - a).normalize();
                let inside = |u: DVec3, v: DVec3| (v - u).cross(p - u).dot(n) >= -1e-9;
                (p - a).dot(n).abs() <= 1e-9 && inside(a, b2) && inside(b2, c2) && inside(c2, a)
            });
            assert!(on, "triangle {f}: contact point {p:?} on no triangle");
        }
    }
});

/// The distance from p to the triangle (a, b, c): to its plane where p projects inside
/// it, else to the nearest of its three edges (the reference the mesh is checked against).
fn nearest_on_triangle(p: DVec3, [a, b, c]: [DVec3; 3]) -> f64 {
    let n = (b - a).cross(c - a).normalize();
    let inside = |u: DVec3, v: DVec3| (v - u).cross(p - u).dot(n) >= 0.0;
    if inside(a, b) && inside(b, c) && inside(c, a) {
        return (p - a).dot(n).abs();
    }
    let segment = |u: DVec3, v: DVec3| {
        let d = v - u;
        let t = ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        (p - (u + d * t)).length()
    };
    segment(a, b).min(segment(b, c)).min(segment(c, a))
}
