//! `[[cones]]` in a scene: a cone or frustum about the silo axis (a hopper, or a roof
//! over the orifice) compiles to the kernel's `Cone` after the silo's walls, the fill
//! inserts no particle on it, a bad cone is refused naming its field, value, range and
//! line with exit status 2, and the committed examples with an obstacle and a hopper (its
//! spheres poured from above the cone, `fill.insert_from`) run.

use silodem::scene::Scene;
use silodem_core::WallShape;

mod common;

fn example() -> (String, std::path::PathBuf) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/obstacle.toml");
    (std::fs::read_to_string(&path).unwrap(), path)
}

#[test]
fn the_obstacle_compiles_to_a_cone_after_the_silo_walls_and_no_particle_starts_on_it() {
    let (text, _) = example();
    let scene = Scene::parse(&text).unwrap();
    let config = scene.compile_checked(&text).unwrap();
    assert_eq!(config.walls.len(), 3);
    let WallShape::Cone(c) = &config.walls[2].shape else {
        panic!("{:?}", config.walls[2].shape)
    };
    assert_eq!(
        (c.bottom_height, c.bottom_radius, c.top_height, c.top_radius),
        (0.012, 0.009, 0.020, 0.0)
    );
    let parts = silodem::run::fill::insert_particles(&scene).unwrap();
    assert_eq!(parts.len(), 2000);
    let frame = silodem_core::walls::Kinematics::REST;
    for p in &parts {
        assert!(
            silodem_core::walls::Shape::touch(c, p.position, p.radius, 0, &frame).is_none(),
            "particle {} inserted on the cone at {:?}",
            p.id,
            p.position
        );
    }
    // Some are drawn in the cone's height range, around it.
    assert!(parts
        .iter()
        .any(|p| p.position.z > 0.012 && p.position.z < 0.020));
}

#[test]
fn a_cone_upside_down_is_refused_with_its_field_value_range_and_line() {
    let dir = common::scratch("cones", "bad");
    let scene = common::tiny_scene(
        &dir,
        &[(
            "[particles]",
            "[[cones]]\nbottom_height = 0.05\nbottom_radius = 0.01\ntop_height = 0.02\ntop_radius = 0.03\n\n[particles]",
        )],
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    let line = text
        .lines()
        .position(|l| l.starts_with("top_height"))
        .unwrap()
        + 1;
    let (code, err) = common::run_refused(&scene, &dir);
    assert_eq!(code, Some(2));
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("cones[0].top_height = 0.02")
            && err.contains(">= bottom_height = 0.05 m"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_obstacle_example_runs_and_its_saved_scene_keeps_the_cone() {
    let (_, path) = example();
    let dir = common::scratch("cones", "example");
    let out = dir.join("out");
    common::run_steps(&path, &out, 4000);
    // The saved scene keeps the cone, so the run resumes with it.
    let saved = std::fs::read_to_string(out.join("scene.toml")).unwrap();
    assert!(saved.contains("[[cones]]"), "{saved}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_hopper_example_pours_its_spheres_from_above_the_cone_and_runs() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/hopper.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut scene = Scene::parse(&text).unwrap();
    scene.compile_checked(&text).unwrap();
    let parts = silodem::run::fill::insert_particles(&scene).unwrap();
    assert_eq!(parts.len(), 5000);
    // None below the insertion height, none outside the cylinder.
    for p in &parts {
        assert!(p.position.z > 0.085 + p.radius, "{:?}", p.position);
        assert!(p.position.truncate().length() < 0.1 - p.radius);
    }
    // An insertion height at or above the silo's top is refused, naming it.
    scene.fill.insert_from = 0.2;
    let e = scene.check_ranges().unwrap_err();
    assert_eq!(e.field, "fill.insert_from", "{e}");
    let dir = common::scratch("cones", "hopper");
    common::run_steps(&path, &dir.join("out"), 2000);
    let _ = std::fs::remove_dir_all(&dir);
}
