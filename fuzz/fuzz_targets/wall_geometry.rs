//! Wall and rim geometry: for any sphere and any bottom plate (orifice size, offset,
//! angle, plug) or cylinder, a reported contact has a unit normal, an overlap in (0, r],
//! and a contact point on the wall surface (on the plate outside the hole, or on the rim).
#![no_main]

mod common;

use common::Bytes;
use glam::DVec3;
use libfuzzer_sys::fuzz_target;
use silodem_core::walls::{BottomPlate, Cylinder, Kinematics};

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
    };
    let plate = BottomPlate {
        height: 0.0,
        orifice_diameter: d,
        orifice_offset: offset,
        plugged: b.u8() % 4 == 0,
    };
    if let Some(c) = plate.touch(centre, r, &frame) {
        assert!((c.normal.length() - 1.0).abs() < 1e-9, "{c:?}");
        assert!(c.overlap > 0.0 && c.overlap <= r * (1.0 + 1e-12), "{c:?}");
        let p = centre - c.normal * (r - c.overlap);
        assert!(p.z.abs() <= 1e-9, "contact point off the plate: {p:?}");
        if !plate.plugged && d > 0.0 {
            let (ox, oy) = (
                frame.cos * offset[0] - frame.sin * offset[1],
                frame.sin * offset[0] + frame.cos * offset[1],
            );
            let s = ((p.x - ox).powi(2) + (p.y - oy).powi(2)).sqrt();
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
    if let Some(c) = cyl.touch(centre, r, &frame) {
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
});
