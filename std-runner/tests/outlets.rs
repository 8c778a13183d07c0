//! `[[discharge.outlets]]`: where the discharge takes particles out. One outlet below
//! the bottom plate runs to the bits of its shorthand, `discharge.removal_depth`; a box
//! under half of the orifice takes out only the particles that fall through it (the rest
//! fall on past it and stay in the run), on 2 domains and resumed as serially; outlets
//! that cannot be are refused naming the field, the value, the range and the line, with
//! exit status 2.

use common::{advance, domains_and_resume_keep_the_bits, start};
use std::path::{Path, PathBuf};

mod common;

/// The tiny preset with a 0.3 s discharge and `removal_depth = 0.01` replaced by `with`.
fn tiny_with(dir: &Path, with: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    common::tiny_scene(
        dir,
        &[
            ("duration = 2.0", "duration = 0.3"),
            ("removal_depth = 0.01\n", with),
        ],
    )
}

/// The outlet table after `[discharge]`'s own keys: moved before `[output]`.
fn outlet_table(dir: &Path, table: &str) -> PathBuf {
    let path = tiny_with(dir, "");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replacen("[output]", &format!("{table}\n\n[output]"), 1),
    )
    .unwrap();
    path
}

#[test]
fn an_outlet_below_the_plate_runs_to_the_bits_of_removal_depth() {
    let dir = common::scratch("outlets", "below");
    let short = tiny_with(&dir.join("short"), "removal_depth = 0.01\n");
    let long = outlet_table(
        &dir.join("long"),
        "[[discharge.outlets]]\nshape = \"below\"\nheight = -0.01",
    );
    let a = advance(start(&short, &dir.join("short/out")), None);
    let b = advance(start(&long, &dir.join("long/out")), None);
    assert!(a.discharged_count > 20, "{a:?}");
    assert_eq!(
        (&a.state_hash, &a.run_hash, a.discharged_count),
        (&b.state_hash, &b.run_hash, b.discharged_count)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_box_under_half_the_orifice_takes_out_only_what_falls_through_it() {
    let dir = common::scratch("outlets", "box");
    // The orifice is 34.8 mm wide about the axis: the box takes x > 0, 2 to 6 cm down.
    let scene = outlet_table(
        &dir,
        "[[discharge.outlets]]\nshape = \"box\"\nmin = [0.0, -0.05, -0.06]\nmax = [0.05, 0.05, -0.02]",
    );
    let mut run = start(&scene, &dir.join("whole"));
    let whole = run
        .advance(&silodem::run::RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    let plane = tiny_with(&dir.join("plane"), "removal_depth = 0.02\n");
    let all = advance(start(&plane, &dir.join("plane/out")), None);
    println!(
        "out through the box: {}; below the plate at 2 cm: {}",
        whole.discharged_count, all.discharged_count
    );
    // Both halves of the orifice flow: the box takes about half of what leaves.
    assert!(whole.discharged_count > 5, "{whole:?}");
    assert!(
        2 * whole.discharged_count < 3 * all.discharged_count / 2
            && 3 * whole.discharged_count > all.discharged_count,
        "box {} of {} below the plate",
        whole.discharged_count,
        all.discharged_count
    );
    // What fell past the box (x < 0) is still in the run, below the plate.
    let world = run.engine.snapshot();
    let below: Vec<_> = (0..world.len())
        .map(|k| world.relative_position(k))
        .filter(|p| p.z < -0.02)
        .collect();
    assert!(!below.is_empty(), "nothing fell past the box");
    assert!(
        below.iter().all(|p| !(p.x > 0.0 && p.z > -0.06)),
        "a particle in the box was not taken out: {below:?}"
    );
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn outlets_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("outlets", "refused");
    for (table, at, wants) in [
        (
            "[[discharge.outlets]]\nshape = \"box\"\nmin = [0.1, -0.01, -0.05]\nmax = [0.2, 0.01, -0.01]",
            "max =",
            &[
                "discharge.outlets[0].max",
                "a box under the orifice",
                "radius 0.0174 m",
            ][..],
        ),
        (
            "[[discharge.outlets]]\nshape = \"box\"\nmin = [-0.01, -0.01, -0.05]\nmax = [0.01, 0.01, 0.01]",
            "max =",
            &["discharge.outlets[0].max", "z <= 0 m"][..],
        ),
        (
            "[[discharge.outlets]]\nshape = \"below\"\nheight = 0.001",
            "height = 0.001",
            &["discharge.outlets[0].height = 0.001", "< 0 m (below the bottom plate)"][..],
        ),
        (
            "[[discharge.outlets]]\nshape = \"below\"\nheight = -0.01\nmin = [0.0, 0.0, -0.1]",
            "min =",
            &["discharge.outlets[0].min = given", "absent for shape = \"below\""][..],
        ),
    ] {
        let scene = outlet_table(&dir, table);
        common::refused_at(&scene, &dir, at, wants);
    }
    // Both the shorthand and outlets; neither.
    let both = tiny_with(&dir, "removal_depth = 0.01\n");
    let text = std::fs::read_to_string(&both).unwrap().replacen(
        "[output]",
        "[[discharge.outlets]]\nshape = \"below\"\nheight = -0.01\n\n[output]",
        1,
    );
    std::fs::write(&both, text).unwrap();
    common::refused_at(
        &both,
        &dir,
        "removal_depth",
        &[
            "discharge.removal_depth = 0.01",
            "absent with [[discharge.outlets]]",
        ],
    );
    let neither = tiny_with(&dir, "");
    common::refused_at(
        &neither,
        &dir,
        "[discharge]",
        &[
            "discharge.removal_depth = absent",
            "or [[discharge.outlets]]",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
