//! `fill.region`: a fill inserted in a narrower cylinder or a box instead of over the
//! silo's cross-section. Every sphere starts inside the region, the fill from a narrow
//! inlet over the axis settles and discharges, and 2 domains and a resume give the serial bits; a region that is not inside the silo, has
//! no room for a sphere, or comes with `insert_from` is refused naming the field, the
//! value, the range and the line, exit status 2.

use common::{advance, domains_and_resume_keep_the_bits, run_refused, start};
use silodem::scene::Scene;

mod common;

/// The tiny preset poured from an inlet of radius 12 mm over the axis, between 20 and
/// 350 mm above the bottom, a 0.3 s discharge.
fn poured(dir: &std::path::Path, region: &str) -> std::path::PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.3"),
            ("[discharge]", &format!("region = {region}\n\n[discharge]")),
        ],
    )
}

const INLET: &str =
    "{ shape = \"cylinder\", centre = [0.0, 0.0], radius = 0.012, bottom = 0.02, top = 0.35 }";

#[test]
fn a_fill_poured_from_a_narrow_inlet_starts_in_it_and_runs_alike_on_domains_and_resumed() {
    let dir = common::scratch("regions", "inlet");
    let scene = poured(&dir, INLET);
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    parsed.compile_checked(&text).unwrap();
    let parts = silodem::run::fill::insert_particles(&parsed).unwrap();
    assert_eq!(parts.len(), 360);
    for p in &parts {
        let rho = libm::hypot(p.position.x, p.position.y);
        assert!(rho + p.radius <= 0.012, "{p:?} outside the inlet");
        assert!(
            p.position.z - p.radius >= 0.02 && p.position.z + p.radius <= 0.35,
            "{p:?}"
        );
    }
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn regions_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("regions", "refused");
    for (region, wants) in [
        (
            "{ shape = \"cylinder\", centre = [0.01, 0.0], radius = 0.025, bottom = 0.0, top = 0.1 }",
            &["fill.region.radius = 0.025", "a circle inside the silo", "silo.radius = 0.03 m"][..],
        ),
        (
            "{ shape = \"box\", min = [-0.01, -0.01], max = [0.03, 0.01], bottom = 0.0, top = 0.1 }",
            &["fill.region.max", "a region inside the silo"][..],
        ),
        (
            "{ shape = \"box\", min = [-0.01, -0.01], max = [0.01, 0.01], bottom = 0.05, top = 0.052 }",
            &["fill.region.top = 0.052", "bottom + the largest diameter"][..],
        ),
        (
            "{ shape = \"cylinder\", radius = 0.01, min = [0.0, 0.0], bottom = 0.0, top = 0.1 }",
            &["fill.region.min", "absent for shape = \"cylinder\""][..],
        ),
    ] {
        let scene = poured(&dir, region);
        common::refused_at(&scene, &dir, "region =", wants);
    }
    // With insert_from, which the region's heights replace.
    let scene = common::tiny_scene(
        &dir,
        &[(
            "[discharge]",
            &format!("insert_from = 0.01\nregion = {INLET}\n\n[discharge]"),
        )],
    );
    let (code, err) = run_refused(&scene, &dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("fill.insert_from = 0.01") && err.contains("absent with fill.region"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
