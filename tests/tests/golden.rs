//! Golden-hash regression tests: each reference scene of `silodem_tests::golden` must
//! reproduce the committed `state_hash()` at every checkpoint, bit for bit. `.ci/run`
//! runs this file in three builds — the test profile (opt-level 3), `--profile dev-debug`
//! (opt-level 0) and `RUSTFLAGS="-C target-cpu=native"` — so a hash that depends on
//! optimisation, instruction selection or FMA contraction fails here.
//!
//! After a deliberate change of the physics, re-bless with
//! `cargo run --release -p silodem-tests --example print_golden` (docs/reproducibility.md).

use silodem_core::history::WALL_KEY;
use silodem_core::World;
use silodem_tests::golden;

/// Run scene `name` through its checkpoints and compare with the committed table.
/// Returns the world at the last checkpoint and the contact-steps seen on the way.
fn check(name: &str) -> (World, u64) {
    let mut world = golden::scene(name);
    let (got, contact_steps) = golden::checkpoint_hashes(&mut world, golden::checkpoints(name));
    let want = golden::expected(name);
    assert!(
        got == want,
        "golden scene {name:?}: state hashes differ from tests/src/golden.rs\n\
         expected {want:x?}\n     got {got:x?}\n\
         If the physics changed on purpose, re-bless (docs/reproducibility.md):\n{}",
        golden::format_row(name, &got)
    );
    (world, contact_steps)
}

#[test]
fn table_covers_every_scene_and_checkpoint() {
    let names: Vec<&str> = golden::scenes().iter().map(|(n, _)| *n).collect();
    assert_eq!(names.len(), 5);
    let expected: Vec<&str> = golden::EXPECTED.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, expected, "EXPECTED must list every scene, in order");
    for (name, rows) in golden::EXPECTED {
        let steps: Vec<u64> = rows.iter().map(|(s, _)| *s).collect();
        assert_eq!(steps, golden::checkpoints(name), "{name}: checkpoints");
        // Distinct hashes: a scene whose state never changes would prove nothing.
        for (k, a) in rows.iter().enumerate() {
            assert!(
                rows[k + 1..].iter().all(|b| b.1 != a.1),
                "{name}: repeated hash"
            );
        }
    }
}

#[test]
fn collision_box() {
    let (w, contact_steps) = check("collision-box");
    assert_eq!(w.len(), 100);
    assert!(contact_steps > 5_000, "too few contacts: {contact_steps}");
    // Friction on: the particles own springs, some with the box walls.
    assert!(w.spring_count() > 0);
}

#[test]
fn small_silo() {
    let (w, contact_steps) = check("small-silo");
    assert!((130..=170).contains(&w.len()), "{} particles", w.len());
    assert!(contact_steps > 5_000, "too few contacts: {contact_steps}");
    assert!(w.plan().models.orientation && w.plan().models.wall_velocity);
    // The bottom (wall 1) has spun up and particles touch it with a spring.
    assert!(w.wall_frames()[1].omega > 12.0);
    let bottom = WALL_KEY + 1;
    let p = w.particles();
    assert!((0..w.len()).any(|k| w.springs(k).iter().any(|s| s.key == bottom)));
    assert!(p.quat.iter().any(|q| q.w < 0.999_999));
}

#[test]
fn discharge() {
    let start = golden::scene("discharge");
    assert!((0..start.len()).all(|k| start.relative_position(k).z > 0.0));
    let (w, contact_steps) = check("discharge");
    assert!(contact_steps > 3_000, "too few contacts: {contact_steps}");
    // Spheres have left through the orifice, wholly below the plate.
    let out = (0..w.len())
        .filter(|&k| w.relative_position(k).z < -w.particles().radius[k])
        .count();
    assert!(out >= 5, "only {out} spheres discharged");
}

#[test]
fn cortex_m4f_reference() {
    let (w, contact_steps) = check("cortex-m4f-reference");
    assert_eq!(w.len(), 100);
    assert!(contact_steps > 5_000, "too few contacts: {contact_steps}");
}

#[test]
fn cortex_m4f_mesh() {
    let (w, contact_steps) = check("cortex-m4f-mesh");
    // Four of the lattice's 100 would start on the pyramid.
    assert_eq!(w.len(), 96);
    assert!(contact_steps > 5_000, "too few contacts: {contact_steps}");
    assert!(
        w.plan().models.wall_features,
        "the pyramid is a multi-feature wall"
    );
}
