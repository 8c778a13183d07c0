//! A wall's own `rotation` in a scene (`[[planes]]`, `[[cones]]`, `[[meshes]]`): a
//! schedule of its own from the opening or during the fill, about the silo axis or, for
//! a mesh or a plane, about any line (`axis`, `point`), which the kernel takes as the
//! wall's pose. A mesh turning about a horizontal shaft (the stirred example's paddle)
//! compiles to the file's triangles in the shaft's frame, keeps its particles off it,
//! and runs alike on 3 domains and resumed; a wall's own rotation equal to the
//! bottom's is `turning = true` bit for bit; a rotation that cannot be is refused naming
//! the field, the value, the range and the line, exit status 2.

use common::{advance, domains_and_resume_keep_the_bits, start};
use glam::DVec3;
use silodem::scene::{stl, Scene};
use silodem_core::WallShape;
use std::path::{Path, PathBuf};

mod common;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The tiny preset with the example's paddle at half size over its orifice (x within
/// ±6 mm, 11 to 29 mm above the bottom, the shaft along x at 20 mm), its mesh table ending
/// with `rotation`, a 0.3 s discharge; the paddle file copied into DIR.
fn tiny_with_paddle(dir: &Path, rotation: &str, bottom: f64) -> PathBuf {
    std::fs::copy(
        workspace().join("examples/meshes/paddle.stl"),
        dir.join("paddle.stl"),
    )
    .unwrap();
    common::tiny_scene(
        dir,
        &[
            ("frequency = 0.0", &format!("frequency = {bottom:?}")),
            ("duration = 2.0", "duration = 0.3"),
            (
                "[particles]",
                &format!(
                    "[[meshes]]\nstl = \"paddle.stl\"\nscale = 0.0005\n{rotation}\n\n[particles]"
                ),
            ),
        ],
    )
}

const SHAFT: &str =
    "rotation = { frequency = 2.0, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.02] }";

#[test]
fn the_stirred_example_compiles_to_its_paddle_in_the_shafts_frame() {
    let path = workspace().join("examples/stirred.toml");
    let (scene, text) = Scene::load(path.to_str().unwrap()).unwrap();
    let config = scene.compile_checked(&text).unwrap();
    assert_eq!(config.walls.len(), 3);
    let wall = &config.walls[2];
    let pose = wall.pose.expect("the paddle turns about a line of its own");
    assert_eq!(pose.axis(), DVec3::X);
    assert_eq!(pose.point(), DVec3::new(0.0, 0.0, 0.04));
    let WallShape::Mesh(m) = &wall.shape else {
        panic!("{:?}", wall.shape.name())
    };
    // The file's triangles, back in the world from the shaft's frame.
    let file = stl::read(
        workspace()
            .join("examples/meshes/paddle.stl")
            .to_str()
            .unwrap(),
        0.001,
        [0.0; 3],
        "paddle",
    )
    .unwrap();
    assert_eq!(m.len(), file.len());
    let (lo, hi) = m.bounds();
    // The own frame's x is the world's −z, its z the shaft (the world's x): the lowest
    // corner of the box in the own frame is the blade's top end at x = −12 mm.
    for (got, want) in [
        (pose.world(lo), DVec3::new(-0.012, 0.0, 0.058)),
        (pose.world(hi), DVec3::new(0.012, 0.0, 0.022)),
    ] {
        assert!((got - want).length() < 1e-15, "{got} against {want}");
    }
    // Nothing turns during the fill; the plan says what turns from the opening.
    assert!(wall.rotation.is_none());
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    let described = silodem::run::describe_plan(&scene, &plan);
    assert!(
        described.contains("meshes[0]: mesh, 108 triangles, 70 vertices; turns at 1 Hz (from the opening) about the line through [0.0, 0.0, 0.04] m along [1.0, 0.0, 0.0]")
            && described.contains("walls in frames of their own (turning about lines off the axis): yes")
            && described.contains("(walls turn of their own)"),
        "{described}"
    );
    let parts = silodem::run::fill::insert_particles(&scene).unwrap();
    assert_eq!(parts.len(), 2000);
    for p in &parts {
        let mut n = 0;
        wall.contacts(
            p.position,
            p.radius,
            &silodem_core::walls::Kinematics::REST,
            |_, _| n += 1,
        );
        assert_eq!(n, 0, "particle {} inserted on the paddle", p.id);
    }
}

#[test]
fn a_paddle_on_a_shaft_stirs_and_runs_alike_on_domains_and_resumed() {
    let dir = common::scratch("paddles", "shaft");
    let scene = tiny_with_paddle(&dir, SHAFT, 0.0);
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    // The same paddle at rest is another run: the turn reaches the bed.
    let still = tiny_with_paddle(&dir.join(""), &SHAFT.replace("2.0", "0.0"), 0.0);
    let s = advance(start(&still, &dir.join("still")), None);
    assert_ne!(
        s.state_hash, whole.state_hash,
        "the paddle's turn changes the run"
    );
    let scene = tiny_with_paddle(&dir, SHAFT, 0.0);
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[3], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_walls_own_rotation_equal_to_the_bottoms_is_turning_with_it() {
    let dir = common::scratch("paddles", "with-bottom");
    // The paddle upright about the silo axis (no pose), turning with the bottom at 1 Hz
    // both ways.
    let with = tiny_with_paddle(&dir, "turning = true", 1.0);
    let a = advance(start(&with, &dir.join("turning")), None);
    let own = tiny_with_paddle(&dir, "rotation = { frequency = 1.0 }", 1.0);
    let b = advance(start(&own, &dir.join("own")), None);
    assert!(a.discharged_count > 20, "{a:?}");
    assert_eq!((&a.state_hash, &a.run_hash), (&b.state_hash, &b.run_hash));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rotations_that_cannot_be_are_refused_with_field_value_range_and_line() {
    let dir = common::scratch("paddles", "refused");
    let cases: [(&str, &str, &str, &[&str]); 4] = [
        (
            "frequency = 0.0",
            "frequency = 1.0\naxis = [1.0, 0.0, 0.0]",
            "axis = ",
            &["rotation.axis", "[1.0, 0.0, 0.0]", "the bottom turns about the silo axis"],
        ),
        (
            "[particles]",
            "[[cones]]\nbottom_height = 0.01\nbottom_radius = 0.02\ntop_height = 0.02\ntop_radius = 0.03\nrotation = { frequency = 1.0, point = [0.01, 0.0, 0.0] }\n\n[particles]",
            "rotation = ",
            &["cones[0].rotation.point", "[0.01, 0.0, 0.0]", "the silo axis"],
        ),
        (
            "[particles]",
            "[[meshes]]\nstl = \"paddle.stl\"\nturning = true\nrotation = { frequency = 1.0 }\n\n[particles]",
            "turning = ",
            &["meshes[0].turning", "false (or absent)"],
        ),
        (
            "[particles]",
            "[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nrotation = { frequency = 1.0, axis = [1.0, 0.0, 1.0] }\n\n[particles]",
            "rotation = ",
            &["planes[0].rotation.axis", "parallel to the plane's normal"],
        ),
    ];
    std::fs::copy(
        workspace().join("examples/meshes/paddle.stl"),
        dir.join("paddle.stl"),
    )
    .unwrap();
    for (from, to, at, wants) in cases {
        let scene = common::tiny_scene(&dir, &[(from, to)]);
        common::refused_at(&scene, &dir, at, wants);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
