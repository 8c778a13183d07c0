//! `[[walls]]` in a scene: each entry names its `shape` (plane, cone, mesh) and takes the
//! fields of `[[planes]]`, `[[cones]]` and `[[meshes]]`, which are the same entries with
//! the shape implied. A scene written either way compiles to the same kernel walls and
//! runs to the same bits; a wall's bad field is refused naming the table it was written
//! in, the value, the range and the line, with exit status 2.

use silodem::scene::Scene;
use std::path::{Path, PathBuf};

mod common;

/// The tiny silo with a plane (drawn upwards from far below), a roof cone turning with
/// the bottom during the fill and the roof mesh above it turning on its own from t = 0,
/// written in the shorthand tables or, with `walls`, in `[[walls]]` (mixed with a
/// shorthand table for the plane: the order of the kernel's list is the same).
fn tiny_with_walls(dir: &Path, walls: bool) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let stl = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/meshes/roof.stl");
    let (cone, mesh) = if walls {
        ("[[walls]]\nshape = \"cone\"", "[[walls]]\nshape = \"mesh\"")
    } else {
        ("[[cones]]", "[[meshes]]")
    };
    let tables = format!(
        "[[planes]]\npoint = [0.0, 0.0, -0.5]\nnormal = [0.0, 0.0, 1.0]\n\
         translation = {{ velocity = [0.0, 0.0, 0.01], during_fill = true }}\n\n\
         {cone}\nbottom_height = 0.012\nbottom_radius = 0.009\ntop_height = 0.02\n\
         top_radius = 0.0\nturning = true\n\n\
         {mesh}\nstl = {stl:?}\nscale = 0.001\noffset = [0.0, 0.0, 0.02]\n\
         rotation = {{ frequency = 2.0, during_fill = true }}\n\n[particles]",
        stl = stl.to_string_lossy()
    );
    let scene = common::tiny_scene(
        dir,
        &[
            (
                "[rotation]\nfrequency = 0.0",
                "[rotation]\nfrequency = 1.0\nduring_fill = true",
            ),
            ("[particles]", &tables),
        ],
    );
    let text = std::fs::read_to_string(&scene).unwrap();
    assert_eq!(text.contains("[[walls]]"), walls);
    scene
}

/// Each kernel wall's fingerprint, from the scene file at `path`.
fn fingerprints(path: &Path) -> Vec<u64> {
    let (scene, text) = Scene::load(path.to_str().unwrap()).unwrap();
    let config = scene.compile_checked(&text).unwrap();
    assert_eq!(config.walls.len(), 5, "cylinder, bottom, plane, cone, mesh");
    config
        .walls
        .iter()
        .map(|w| {
            let mut h = silodem_core::hash::StateHasher::new();
            w.fingerprint(&mut h);
            h.finish()
        })
        .collect()
}

#[test]
fn walls_written_in_walls_or_in_the_shorthand_tables_run_to_the_same_bits() {
    let dir = common::scratch("walls", "same");
    let short = tiny_with_walls(&dir.join("short"), false);
    let long = tiny_with_walls(&dir.join("walls"), true);
    assert_eq!(fingerprints(&short), fingerprints(&long));
    // The cone turns with the bottom and the mesh on its own, in both.
    for path in [&short, &long] {
        let (scene, _) = Scene::load(path.to_str().unwrap()).unwrap();
        let turning: Vec<usize> = scene.wall_rotations().iter().map(|r| r.0).collect();
        assert_eq!(turning, [1, 3, 4], "{}", path.display());
        let moving: Vec<usize> = scene.wall_translations().iter().map(|t| t.0).collect();
        assert_eq!(moving, [2], "{}", path.display());
    }
    // 1500 steps of the fill: the spheres fall onto the turning roofs.
    let a = common::run_steps(&short, &dir.join("short/out"), 1500);
    let b = common::run_steps(&long, &dir.join("walls/out"), 1500);
    for key in ["state_hash", "run_hash"] {
        assert_eq!(a[key], b[key], "{key}");
    }
    // The run folder keeps the mesh as its copy, in the table it was written in.
    let saved = std::fs::read_to_string(dir.join("walls/out/scene.toml")).unwrap();
    assert!(
        saved.contains("[[walls]]") && saved.contains("stl = \"mesh_0.stl\""),
        "{saved}"
    );
    assert!(dir.join("walls/out/mesh_0.stl").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The tiny scene with `table` before `[particles]`; the error of checking it.
fn refusal(table: &str) -> (String, Option<usize>) {
    let text =
        silodem::scene::TINY_SCENE.replacen("[particles]", &format!("{table}\n\n[particles]"), 1);
    let scene = Scene::parse(&text).unwrap();
    let e = silodem::run::plan::plan_scene(&scene, &text).unwrap_err();
    (e.message, e.line)
}

/// The 1-based line of the first line of `text` (with `table` inserted as in [`refusal`])
/// that starts with `start`.
fn line_of(table: &str, start: &str) -> usize {
    let text =
        silodem::scene::TINY_SCENE.replacen("[particles]", &format!("{table}\n\n[particles]"), 1);
    text.lines().position(|l| l.starts_with(start)).unwrap() + 1
}

#[test]
fn a_bad_wall_is_refused_naming_its_table_field_value_range_and_line() {
    let cases: [(&str, &str, &[&str]); 6] = [
        // No shape in [[walls]]: named, with the entry's header line.
        (
            "[[walls]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]",
            "[[walls]]",
            &["walls[0].shape = absent", "\"plane\", \"cone\" or \"mesh\""],
        ),
        // A shape in a shorthand table.
        (
            "[[cones]]\nshape = \"cone\"\nbottom_height = 0.0\nbottom_radius = 0.01\ntop_height = 0.01\ntop_radius = 0.02",
            "shape",
            &["cones[0].shape", "absent in [[cones]]"],
        ),
        // Another shape's field.
        (
            "[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nstl = \"roof.stl\"",
            "stl",
            &["planes[0].stl = given", "absent for a plane (a field of a mesh)"],
        ),
        // A field of its shape missing: the entry's header line.
        (
            "[[walls]]\nshape = \"cone\"\nbottom_height = 0.0\nbottom_radius = 0.01\ntop_height = 0.01",
            "[[walls]]",
            &["walls[0].top_radius = absent", "upper circle's radius"],
        ),
        // The kernel's check of a cone, named in [[walls]].
        (
            "[[walls]]\nshape = \"cone\"\nbottom_height = 0.05\nbottom_radius = 0.01\ntop_height = 0.02\ntop_radius = 0.03",
            "top_height",
            &["walls[0].top_height = 0.02", ">= bottom_height = 0.05 m"],
        ),
        // A plane does not turn with the bottom.
        (
            "[[walls]]\nshape = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\nturning = true",
            "turning",
            &["walls[0].turning = true", "a plane turns by a rotation of its own"],
        ),
    ];
    for (table, start, wants) in cases {
        let (message, line) = refusal(table);
        assert_eq!(line, Some(line_of(table, start)), "{table}: {message}");
        for w in wants {
            assert!(message.contains(w), "{table}: {message} lacks {w}");
        }
    }
}

#[test]
fn a_bad_wall_exits_with_status_2() {
    let dir = common::scratch("walls", "refused");
    let scene = common::tiny_scene(
        &dir,
        &[(
            "[particles]",
            "[[walls]]\nshape = \"hopper\"\nbottom_height = 0.0\n\n[particles]",
        )],
    );
    let (code, err) = common::run_refused(&scene, &dir);
    assert_eq!(code, Some(2));
    assert!(err.contains("hopper") && err.contains("plane"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
