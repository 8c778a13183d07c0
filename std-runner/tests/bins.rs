//! The rectangular bin (`silo.shape = "bin"`): its walls, its slot and its periodic depth
//! as the scene compiles them; insertion without overlap across the periodic faces; a
//! discharge through the slot that 2, 3 and 4 domains and a resumed run give with the
//! serial bits; bad bins refused with field, value, range and line (exit 2).

mod common;

use common::{advance, domains_and_resume_keep_the_bits, run_refused, short_slot_bin, start};
use silodem::run::Summary;
use silodem::scene::Scene;
use silodem_core::WallShape;

#[test]
fn a_bin_compiles_to_side_planes_a_plugged_slot_plate_and_a_periodic_depth() {
    let dir = common::scratch("bins", "compile");
    let (scene, _) = Scene::load(short_slot_bin(&dir).to_str().unwrap()).unwrap();
    let config = scene.config().unwrap();
    // Periodic along y: two sides across x, then the bottom.
    assert_eq!(config.walls.len(), 3);
    assert_eq!(scene.bottom_wall(), 2);
    for (w, nx) in [(0, 1.0), (1, -1.0)] {
        let WallShape::Plane(p) = &config.walls[w].shape else {
            panic!("wall {w} is not a plane");
        };
        assert_eq!(p.normal, [nx, 0.0, 0.0]);
        assert_eq!(p.point[0], -0.03 * nx);
    }
    let WallShape::HolePlate(plate) = &config.walls[2].shape else {
        panic!("the bottom is not a plate with holes");
    };
    assert!(plate.plugged);
    assert_eq!(plate.open_area(), 3.0 * 0.024 * 0.0203);
    let y = config.periodic.y.expect("periodic along y");
    assert_eq!((y.low, y.length), (-0.012, 0.024));
    assert!(config.periodic.x.is_none());
    // Without the periodic depth, walls across y too and no box.
    let mut walled = scene.clone();
    walled.silo.periodic_depth = false;
    let c = walled.config().unwrap();
    assert_eq!(c.walls.len(), 5);
    assert_eq!(walled.bottom_wall(), 4);
    assert!(!c.periodic.any());

    // Insertion: inside the width, anywhere in the depth, and no two spheres overlapping
    // through a periodic face (the nearest image of every pair).
    let placed = silodem::run::fill::insert_particles(&scene).unwrap();
    assert_eq!(placed.len(), 400);
    let mut near_face = 0;
    for (k, a) in placed.iter().enumerate() {
        assert!(a.position.x.abs() <= 0.03 - a.radius);
        assert!(a.position.y.abs() <= 0.012);
        near_face += (a.position.y.abs() > 0.012 - a.radius) as usize;
        for b in &placed[..k] {
            let mut d = a.position - b.position;
            d.y -= 0.024 * (d.y / 0.024).round();
            assert!(d.length() >= a.radius + b.radius, "{} and {}", a.id, b.id);
        }
    }
    assert!(near_face > 10, "{near_face} spheres straddle a face");
}

#[test]
fn a_periodic_bin_discharges_through_its_slot_alike_on_domains_and_resumed() {
    let dir = common::scratch("bins", "runs");
    let scene = short_slot_bin(&dir);
    let whole: Summary = advance(start(&scene, &dir.join("serial")), None);
    assert!(whole.finished);
    assert!(
        whole.discharged_count > 50,
        "{} out",
        whole.discharged_count
    );
    assert!(!whole.clogged);
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2, 3, 4], whole.steps - 3_000);
}

#[test]
fn bad_bins_are_refused_with_their_field_value_range_and_line() {
    let dir = common::scratch("bins", "refused");
    let good = std::fs::read_to_string(short_slot_bin(&dir)).unwrap();
    for (from, to, field, allowed) in [
        (
            "orifice_diameter = 0.0203",
            "orifice_diameter = 0.07",
            "silo.orifice_diameter",
            "0 < D < silo.width",
        ),
        (
            "depth = 0.024",
            "depth = 0.015",
            "silo.depth",
            "three neighbour cells",
        ),
        (
            "shape = \"bin\"",
            "shape = \"bin\"\nradius = 0.03",
            "silo.radius",
            "absent for a bin",
        ),
        ("width = 0.06", "width = -0.06", "silo.width", "> 0 m"),
        (
            "[particles]",
            "[rotation]\nfrequency = 1.0\n\n[particles]",
            "rotation.frequency",
            "0 for a bin",
        ),
    ] {
        assert!(good.contains(from), "{from}");
        let text = good.replacen(from, to, 1);
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, &text).unwrap();
        let (code, err) = run_refused(&bad, &dir);
        assert_eq!(code, Some(2), "{field}: {err}");
        assert!(
            err.contains(field) && err.contains(allowed),
            "{field}: {err}"
        );
        let key = field.rsplit('.').next().unwrap();
        let line = text
            .lines()
            .position(|l| l.trim_start().starts_with(&format!("{key} =")))
            .map(|k| k + 1)
            .unwrap();
        assert!(
            err.contains(&format!("line {line}")),
            "{field} at line {line}: {err}"
        );
    }
}
