//! `[[meshes]]` in a scene: an STL file (ASCII or binary, relative to the scene file)
//! compiles to the kernel's `Mesh` after the silo's walls, the planes and the cones; the
//! fill inserts no particle on it; ASCII and binary files of the same triangles give the
//! same run; the run folder keeps a copy, so a run started from another directory
//! resumes to the uninterrupted bits, and 2 and 3 domains give the serial bits; a file
//! that is missing, broken or holds a degenerate triangle is refused naming the field,
//! the value, the range and the line, with exit status 2.
//!
//! A silo given as meshes (`silo.walls = "meshes"`: the cylinder and the floor round the
//! orifice as STL, the bottom plate only the plug of the orifice): the fill settles on the
//! plug and inside the meshes, the opening removes the plug and the bed discharges through
//! the floor's hole; 2 domains and a resumed run give the serial bits; `"meshes"` without
//! a mesh is refused.

use common::{advance, domains_and_resume_keep_the_bits, start};
use silodem::run::Run;
use silodem::scene::{stl, Scene};
use silodem_core::WallShape;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_silodem");

mod common;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The triangles of the committed roof, m.
fn roof() -> Vec<stl::Triangle> {
    let path = workspace().join("examples/meshes/roof.stl");
    stl::read(path.to_str().unwrap(), 0.001, [0.0; 3], "roof").unwrap()
}

/// The tiny preset (a 6 d orifice, 360 spheres) with the roof over its orifice as the
/// mesh `stl` (a path relative to DIR), the bottom turning at 1 Hz, a 0.3 s discharge.
fn tiny_with_mesh(dir: &Path, stl: &str) -> PathBuf {
    tiny_with_mesh_and(dir, stl, "")
}

/// [`tiny_with_mesh`] with `more` lines in the mesh's table.
fn tiny_with_mesh_and(dir: &Path, stl: &str, more: &str) -> PathBuf {
    common::tiny_scene(
        dir,
        &[
            ("frequency = 0.0", "frequency = 1.0"),
            ("duration = 2.0", "duration = 0.3"),
            (
                "[particles]",
                &format!("[[meshes]]\nstl = \"{stl}\"\n{more}\n[particles]"),
            ),
        ],
    )
}

#[test]
fn the_example_compiles_to_a_mesh_after_the_silo_and_no_particle_starts_on_it() {
    let path = workspace().join("examples/obstacle-mesh.toml");
    let (scene, text) = Scene::load(path.to_str().unwrap()).unwrap();
    let config = scene.compile_checked(&text).unwrap();
    assert_eq!(config.walls.len(), 3);
    let WallShape::Mesh(m) = &config.walls[2].shape else {
        panic!("{:?}", config.walls[2].shape.name())
    };
    assert_eq!(m.len(), 144);
    // Welded: the apex, two rings of 48.
    assert_eq!(m.vertices().len(), 97);
    let (lo, hi) = m.bounds();
    assert!(
        (hi.z - 0.020).abs() < 1e-9 && (lo.z - 0.012).abs() < 1e-9,
        "{lo} {hi}"
    );
    // `silodem plan` names it.
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    let described = silodem::run::describe_plan(&scene, &plan);
    assert!(
        described.contains("  meshes[0]: mesh, 144 triangles, 97 vertices\n")
            && described.contains("several contacts per sphere and wall (slots, meshes): yes"),
        "{described}"
    );
    let parts = silodem::run::fill::insert_particles(&scene).unwrap();
    assert_eq!(parts.len(), 2000);
    let w = &config.walls[2];
    for p in &parts {
        let mut n = 0;
        w.contacts(
            p.position,
            p.radius,
            &silodem_core::walls::Kinematics::REST,
            |_, _| n += 1,
        );
        assert_eq!(n, 0, "particle {} inserted on the roof", p.id);
    }
}

#[test]
fn a_turning_mesh_runs_alike_on_domains_resumed_and_branched_from_a_sweep_bed() {
    let dir = common::scratch("meshes", "turning");
    std::fs::write(dir.join("roof.stl"), stl::write_binary(&roof())).unwrap();
    // The roof turns with the bottom from the opening.
    let scene = tiny_with_mesh_and(&dir, "roof.stl", "turning = true\n");
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    let still = advance(
        start(&tiny_with_mesh(&dir, "roof.stl"), &dir.join("still")),
        None,
    );
    assert_ne!(
        still.state_hash, whole.state_hash,
        "the roof's turn changes the run"
    );
    // tiny_with_mesh rewrote scene.toml: the turning one again.
    let scene = tiny_with_mesh_and(&dir, "roof.stl", "turning = true\n");
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2, 3], whole.steps - 2_000);
    // A sweep over the bottom's frequency fills once and branches: its 1 Hz run is this
    // one, started from another directory.
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"roof\"\nbase = \"scene.toml\"\nparallel = 2\n\n[grid]\n\"rotation.frequency\" = [0.5, 1.0]\n",
    )
    .unwrap();
    let out = Command::new(BIN)
        .current_dir(std::env::temp_dir())
        .args(["sweep", "--out"])
        .arg(dir.join("sweep"))
        .arg(dir.join("sweep.toml"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("2 runs start from 1 settled beds"), "{text}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("sweep/runs/f=1.0/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(
        summary["state_hash"].as_str(),
        Some(whole.state_hash.as_str())
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ascii_and_binary_stl_run_alike_and_resume_and_domains_keep_the_bits() {
    let dir = common::scratch("meshes", "runs");
    std::fs::create_dir_all(dir.join("geometry")).unwrap();
    std::fs::write(
        dir.join("geometry/roof.stl"),
        stl::write_ascii("roof", &roof()),
    )
    .unwrap();
    std::fs::write(
        dir.join("geometry/roof-bin.stl"),
        stl::write_binary(&roof()),
    )
    .unwrap();
    let ascii = tiny_with_mesh(&dir, "geometry/roof.stl");
    let whole = advance(start(&ascii, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    // The run folder holds its own copy of the mesh.
    assert!(dir.join("whole/mesh_0.stl").exists());
    let binary_dir = dir.join("b");
    std::fs::create_dir_all(&binary_dir).unwrap();
    let binary = tiny_with_mesh(&binary_dir, "../geometry/roof-bin.stl");
    let b = advance(start(&binary, &dir.join("binary")), None);
    assert_eq!(
        (&b.state_hash, b.discharged_count),
        (&whole.state_hash, whole.discharged_count)
    );
    for domains in [2, 3] {
        let mut run = start(&ascii, &dir.join(format!("d{domains}")));
        run.set_domains(domains);
        let d = advance(run, None);
        assert_eq!(
            (&d.state_hash, &d.run_hash),
            (&whole.state_hash, &whole.run_hash),
            "{domains} domains"
        );
    }
    // Started from another directory by the binary, stopped in the discharge, resumed.
    let part = dir.join("part");
    let out = Command::new(BIN)
        .current_dir(std::env::temp_dir())
        .args([
            "run",
            "--quiet",
            "--max-steps",
            &(whole.steps - 3_000).to_string(),
            "--out",
        ])
        .arg(&part)
        .arg(&ascii)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let done = advance(Run::resume(&part).unwrap(), None);
    assert_eq!(
        (&done.state_hash, &done.run_hash),
        (&whole.state_hash, &whole.run_hash),
        "resumed"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Run a tiny scene whose mesh is the file `stl` (written with `contents` when given);
/// the status, stderr and the line of the mesh's `stl` key.
fn refused(name: &str, contents: Option<&[u8]>) -> (Option<i32>, String, usize) {
    let dir = common::scratch("meshes", name);
    if let Some(c) = contents {
        std::fs::write(dir.join("bad.stl"), c).unwrap();
    }
    let scene = tiny_with_mesh(&dir, "bad.stl");
    let text = std::fs::read_to_string(&scene).unwrap();
    let line = text.lines().position(|l| l.starts_with("stl =")).unwrap() + 1;
    let (code, err) = common::run_refused(&scene, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    (code, err, line)
}

#[test]
fn a_missing_broken_or_degenerate_mesh_is_refused_with_its_field_value_range_and_line() {
    let (code, err, line) = refused("missing", None);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("meshes[0].stl")
            && err.contains("bad.stl")
            && err.contains("a readable STL file"),
        "{err}"
    );
    let broken = b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n";
    let (code, err, line) = refused("broken", Some(broken));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("meshes[0].stl")
            && err.contains("line 5: a vertex that is not three finite numbers"),
        "{err}"
    );
    let flat = stl::write_ascii(
        "flat",
        &[
            [[0.0, 0.0, 0.01], [0.01, 0.0, 0.01], [0.0, 0.01, 0.01]],
            [[0.0, 0.0, 0.02], [0.01, 0.0, 0.02], [0.02, 0.0, 0.02]],
        ],
    );
    let (code, err, line) = refused("degenerate", Some(flat.as_bytes()));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("meshes[0].triangles[1]")
            && err.contains("zero area"),
        "{err}"
    );
}

/// The tiny preset's silo as triangles: a prism of `SEGMENTS` faces whose middles touch
/// the cylinder of R_c = 30 mm (0.2 m tall, in four bands), and the floor at z = 0 from
/// a polygon round the orifice (D = 34.8 mm; the plug's disc fits inside it) out to
/// R_c + 5 mm.
fn tiny_silo_triangles() -> (Vec<stl::Triangle>, Vec<stl::Triangle>) {
    const SEGMENTS: usize = 48;
    let ring = |radius: f64, z: f64| -> Vec<[f64; 3]> {
        let corner = radius / libm::cos(std::f64::consts::PI / SEGMENTS as f64);
        (0..SEGMENTS)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
                [corner * libm::cos(a), corner * libm::sin(a), z]
            })
            .collect()
    };
    let band = |lower: &[[f64; 3]], upper: &[[f64; 3]]| -> Vec<stl::Triangle> {
        (0..SEGMENTS)
            .flat_map(|k| {
                let m = (k + 1) % SEGMENTS;
                [
                    [lower[k], lower[m], upper[m]],
                    [lower[k], upper[m], upper[k]],
                ]
            })
            .collect()
    };
    let rings: Vec<_> = (0..=4).map(|b| ring(0.03, 0.05 * b as f64)).collect();
    let cylinder = (0..4)
        .flat_map(|b| band(&rings[b], &rings[b + 1]))
        .collect();
    let floor = band(&ring(0.0174, 0.0), &ring(0.035, 0.0));
    (cylinder, floor)
}

/// The tiny preset with its silo as meshes (`cylinder.stl`, `floor.stl` in DIR, the floor
/// turning with the bottom), the bottom turning at 1 Hz from the opening, 0.3 s of
/// discharge, a dump at the opening; `walls` is the value of `silo.walls`.
fn tiny_silo_as_meshes(dir: &Path, walls: &str, meshes: bool) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let (cylinder, floor) = tiny_silo_triangles();
    std::fs::write(dir.join("cylinder.stl"), stl::write_binary(&cylinder)).unwrap();
    std::fs::write(dir.join("floor.stl"), stl::write_binary(&floor)).unwrap();
    let tables = if meshes {
        "[[meshes]]\nstl = \"cylinder.stl\"\n\n[[meshes]]\nstl = \"floor.stl\"\nturning = true\n\n"
    } else {
        ""
    };
    common::tiny_scene(
        dir,
        &[
            (
                "orifice_diameter = 0.0348      # 6 d",
                &format!("orifice_diameter = 0.0348\nwalls = \"{walls}\""),
            ),
            ("frequency = 0.0", "frequency = 1.0"),
            ("duration = 2.0", "duration = 0.3"),
            ("[particles]", &format!("{tables}[particles]")),
            ("[output]", "[output]\ndump_interval = 10.0"),
        ],
    )
}

#[test]
fn a_silo_given_as_meshes_fills_on_its_plug_and_discharges_through_its_floor() {
    let dir = common::scratch("meshes", "silo");
    let scene = tiny_silo_as_meshes(&dir, "meshes", true);
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    let config = parsed.compile_checked(&text).unwrap();
    assert_eq!(config.walls.len(), 3);
    assert!(matches!(config.walls[0].shape, WallShape::Bottom(b) if b.plug_only && b.plugged));
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    // At the opening every sphere is inside the prism and above the floor: none went
    // through the meshes or the plug during the fill.
    let bed = std::fs::read_to_string(dir.join("whole/particles_opening.csv")).unwrap();
    let mut rows = bed.lines();
    let header: Vec<&str> = rows.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cx, cy, cz, cr) = (col("x"), col("y"), col("z"), col("radius"));
    let mut n = 0;
    for row in rows {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let rho = libm::hypot(v[cx], v[cy]);
        assert!(rho + v[cr] < 0.03 * 1.003, "outside the cylinder: {row}");
        assert!(v[cz] > 0.9 * v[cr], "through the floor or the plug: {row}");
        n += 1;
    }
    assert_eq!(n, 360);
    // Without the plug's removal nothing would leave; with the analytic silo the same
    // scene is another run (the walls differ).
    let analytic = tiny_silo_as_meshes(&dir.join("analytic"), "analytic", false);
    let a = advance(start(&analytic, &dir.join("analytic/out")), None);
    assert!(a.discharged_count > 20);
    assert_ne!(a.state_hash, whole.state_hash);
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_silo_of_meshes_without_a_mesh_is_refused_with_its_field_value_range_and_line() {
    let dir = common::scratch("meshes", "silo-none");
    let scene = tiny_silo_as_meshes(&dir, "meshes", false);
    let text = std::fs::read_to_string(&scene).unwrap();
    let line = text.lines().position(|l| l.starts_with("walls =")).unwrap() + 1;
    let (code, err) = common::run_refused(&scene, &dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("line {line}: "))
            && err.contains("silo.walls")
            && err.contains("no [[meshes]]")
            && err.contains("\"analytic\", or \"meshes\""),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_silo_of_meshes_under_the_rolling_spring_keeps_the_bits_on_domains_and_resumed() {
    // EPSD2's torque is contact history: on a mesh a sphere touches several triangles,
    // and a torque passes with its spring between adjacent ones; the decomposed and the
    // resumed runs must carry it as the serial one does.
    let dir = common::scratch("meshes", "epsd2");
    let scene = tiny_silo_as_meshes(&dir, "meshes", true);
    let text = std::fs::read_to_string(&scene).unwrap();
    assert!(text.contains("friction = 0.5\n"), "{text}");
    let text = text.replacen(
        "friction = 0.5\n",
        "friction = 0.5\nrolling = { model = \"epsd2\", friction = 0.3 }\n",
        1,
    );
    std::fs::write(&scene, text).unwrap();
    let (parsed, text) = Scene::load(scene.to_str().unwrap()).unwrap();
    let plan = silodem::run::plan_scene(&parsed, &text).unwrap();
    assert!(plan.models.rolling_history && plan.models.wall_features);
    let whole = advance(start(&scene, &dir.join("whole")), None);
    assert!(whole.finished && whole.discharged_count > 20, "{whole:?}");
    domains_and_resume_keep_the_bits(&scene, &dir, &whole, &[2], whole.steps - 2_000);
    let _ = std::fs::remove_dir_all(&dir);
}
