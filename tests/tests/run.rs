//! `silodem run` end to end on tiny silos: scene format, errors, fill/settle/discharge,
//! clogging with and without rotation, resume, run-to-run identity.

use silodem::run::{Run, RunOptions, Summary};
use silodem::scene::{Scene, DEFAULT_SCENE, PAPER_SCENE, TINY_SCENE};
use std::path::PathBuf;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_scene(scene: &Scene, name: &str, max_steps: Option<u64>) -> (Summary, PathBuf) {
    let text = scene.to_toml();
    let dir = out_dir(name);
    let mut run = Run::start(Scene::parse(&text).unwrap(), &text, &dir).unwrap();
    let s = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps,
        })
        .unwrap();
    (s, dir)
}

fn tiny() -> Scene {
    Scene::parse(TINY_SCENE).unwrap()
}

#[test]
fn presets_round_trip_through_toml() {
    for text in [TINY_SCENE, DEFAULT_SCENE, PAPER_SCENE] {
        let scene = Scene::parse(text).unwrap();
        let again = Scene::parse(&scene.to_toml()).unwrap();
        assert_eq!(scene, again);
    }
    let paper = Scene::parse(PAPER_SCENE).unwrap();
    assert_eq!(paper.particles.count, 30144);
    assert_eq!(paper.time.dt, 1e-6);
}

fn error_of(text: &str) -> String {
    let scene = match Scene::parse(text) {
        Ok(s) => s,
        Err(e) => return e.to_string(),
    };
    match silodem::run::plan_scene(&scene, text) {
        Ok(_) => panic!("accepted an invalid scene"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn each_class_of_invalid_field_gives_its_error() {
    // (text to replace, replacement, whether the message names its line, what it must say)
    let cases: &[(&str, &str, bool, &[&str])] = &[
        (
            "restitution = 0.9",
            "restitution = 1.5",
            true,
            &["contact.restitution = 1.5", "0 < e_n <= 1"],
        ),
        (
            "friction = 0.5",
            "friction = -1",
            true,
            &["contact.friction = -1", "μ >= 0"],
        ),
        (
            "dt = 5e-5",
            "dt = 1e-3",
            true,
            &["invalid dt = 1e-3 s", "a safe choice is dt"],
        ),
        (
            "orifice_diameter = 0.0348",
            "orifice_diameter = 0.07",
            true,
            &["silo.orifice_diameter = 0.07", "D < 2 R_c"],
        ),
        (
            "count = 360",
            "count = 0",
            true,
            &["particles.count = 0", "1 to 10000000"],
        ),
        (
            "density = 2655.0",
            "density = -3",
            true,
            &["materials[0].density = -3", "> 0"],
        ),
        (
            "clog_time = 0.5",
            "clog_time = 0",
            true,
            &["discharge.clog_time = 0", "> 0 s"],
        ),
        (
            "sample_interval = 0.01",
            "dump_formats = [\"xyz\"]",
            true,
            &["output.dump_formats[0] = \"xyz\"", "\"csv\" or \"vtu\""],
        ),
        (
            "diameter = 0.0058",
            "diameter_min = 0.004",
            false,
            &["particles", "diameter_max"],
        ),
        (
            "frequency = 0.0",
            "speed = 3",
            true,
            &["unknown field `speed`"],
        ),
        ("count = 360", "count = \"many\"", true, &["invalid type"]),
    ];
    for (from, to, has_line, needles) in cases {
        let line = TINY_SCENE
            .lines()
            .position(|l| l.starts_with(from))
            .expect("case text in the tiny scene")
            + 1;
        let text = TINY_SCENE.replacen(from, to, 1);
        let msg = error_of(&text);
        if *has_line {
            assert!(
                msg.starts_with(&format!("line {line}: ")),
                "{to:?}: {msg:?} does not name line {line}"
            );
        }
        for n in *needles {
            assert!(msg.contains(n), "{to:?}: {msg:?} lacks {n:?}");
        }
    }
}

#[test]
fn tiny_silo_fills_settles_and_discharges() {
    let mut scene = tiny();
    scene.output.dump_interval = 1.0;
    scene.output.dump_formats = vec!["csv".into(), "vtu".into()];
    let (s, dir) = run_scene(&scene, "tiny", None);
    let fill = s.fill.unwrap();
    assert!(fill.settled, "{fill:?}");
    assert!(fill.mean_kinetic_energy_j < fill.threshold_j);
    let q = s.flow_rate_kg_per_s.unwrap();
    assert!(q > 0.0);
    assert!(s.flow_rate_ci95_kg_per_s.unwrap() > 0.0);
    assert!(!s.clogged);
    assert!(s.discharged_count > 100);
    assert!(s.particle_steps_per_second > 0.0);
    for f in [
        "summary.json",
        "discharge.csv",
        "checkpoint.bin",
        "scene.toml",
        "plots/discharge.png",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "flow_rate_kg_per_s",
        "flow_rate_ci95_kg_per_s",
        "clogged",
        "particle_steps_per_second",
        "state_hash",
        "run_hash",
    ] {
        assert!(json.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(json["state_hash"].as_str().unwrap(), s.state_hash);
    assert_eq!(json["run_hash"].as_str().unwrap(), s.run_hash);
    assert_eq!(s.run_hash.len(), 16);
    // Dumps at t = 0, 1, 2 s: CSV rows and VTU points match the particles then present,
    // and the CSV reads back as a scene's particle list.
    let first = std::fs::read_to_string(dir.join("particles_000000.csv")).unwrap();
    assert_eq!(first.lines().count(), 1 + s.particles);
    let vtu = std::fs::read(dir.join("particles_000000.vtu")).unwrap();
    let vtu = String::from_utf8_lossy(&vtu);
    assert!(vtu.contains(&format!("NumberOfPoints=\"{}\"", s.particles)));
    let last = std::fs::read_to_string(dir.join("particles_000002.csv")).unwrap();
    assert!(last.lines().count() < first.lines().count());
    let back =
        silodem::scene::read_particle_csv(dir.join("particles_000000.csv").to_str().unwrap(), 0)
            .unwrap();
    assert_eq!(back.len(), s.particles);
    let csv = std::fs::read_to_string(dir.join("discharge.csv")).unwrap();
    let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
    assert_eq!(last.len(), 4);
    assert!(
        (last[2].parse::<f64>().unwrap() - s.discharged_mass_kg).abs()
            <= 0.01 * s.discharged_mass_kg + 1e-3
    );
}

fn narrow(f: f64) -> Scene {
    let mut s = tiny();
    s.silo.orifice_diameter = 2.2 * 0.0058;
    s.rotation.frequency = f;
    s.discharge.duration = 14.0;
    s.discharge.clog_time = 1.0;
    s.discharge.stop_at_clog = f == 0.0;
    s.output.checkpoint_interval = 0.0;
    s.output.plots = false;
    s
}

#[test]
fn narrow_orifice_clogs_without_rotation() {
    let (s, _) = run_scene(&narrow(0.0), "narrow-static", None);
    assert!(s.clogged, "{s:?}");
    assert_eq!(s.end_reason.as_deref(), Some("clogged"));
    assert!(s.discharged_count < 36, "{} out", s.discharged_count);
}

#[test]
fn narrow_orifice_keeps_flowing_under_rotation() {
    let (s, _) = run_scene(&narrow(1.0), "narrow-rotating", None);
    assert!(!s.clogged, "{s:?}");
    assert!(
        s.discharged_count as usize * 2 >= s.particles,
        "only {} of {} out",
        s.discharged_count,
        s.particles
    );
}

#[test]
fn resume_after_an_interruption_reproduces_the_uninterrupted_hash() {
    let mut scene = tiny();
    scene.rotation.frequency = 1.0;
    scene.discharge.duration = 0.5;
    scene.output.plots = false;
    let (whole, _) = run_scene(&scene, "whole", None);
    assert!(whole.finished);
    for (k, stop) in [2_000u64, 9_000, 13_000].into_iter().enumerate() {
        let (part, dir) = run_scene(&scene, &format!("part{k}"), Some(stop));
        assert!(!part.finished);
        let mut run = Run::resume(&dir).unwrap();
        let done = run
            .advance(&RunOptions {
                quiet: true,
                stop: None,
                max_steps: None,
            })
            .unwrap();
        assert!(done.finished);
        assert_eq!(done.state_hash, whole.state_hash, "stopped at step {stop}");
        assert_eq!(done.run_hash, whole.run_hash, "stopped at step {stop}");
        assert_eq!(done.discharged_count, whole.discharged_count);
        assert_eq!(done.flow_rate_kg_per_s, whole.flow_rate_kg_per_s);
    }
}

#[test]
fn the_same_scene_twice_gives_the_same_hash() {
    let mut scene = tiny();
    scene.discharge.duration = 0.3;
    scene.output.plots = false;
    let (a, _) = run_scene(&scene, "twice-a", None);
    let (b, _) = run_scene(&scene, "twice-b", None);
    assert_eq!(a.state_hash, b.state_hash);
    assert_eq!(a.run_hash, b.run_hash);
    assert_eq!(a.discharged_count, b.discharged_count);
}

#[test]
fn explicit_particles_from_a_list_and_a_csv_with_a_fixed_opening_time() {
    // Two spheres given explicitly (inline), two more from a CSV next to the scene.
    let dir = out_dir("explicit-src");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("more.csv"),
        "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n10,0.0029,0.0,0.0,0.05,0,0,0,0,0,0\n11,0.0029,0.01,0.0,0.02,0,0,-0.5,0,0,0\n",
    )
    .unwrap();
    let mut text = TINY_SCENE.replacen(
        "count = 360",
        "list = [ { id = 1, radius = 0.0029, position = [0.0, 0.0, 0.0029] },\n         { id = 2, radius = 0.0029, position = [0.0, 0.008, 0.03], velocity = [0.0, 0.0, -1.0] } ]\ncsv = \"more.csv\"",
        1,
    );
    text = text.replacen("max_time = 0.6", "max_time = 0.6\nopening_time = 0.1", 1);
    let path = dir.join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let (scene, source) = Scene::load(path.to_str().unwrap()).unwrap();
    let out = out_dir("explicit-out");
    let mut run = Run::start(scene, &source, &out).unwrap();
    assert_eq!(run.engine.len(), 4);
    let s = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    let fill = s.fill.unwrap();
    assert!((fill.opening_time_s - 0.1).abs() < 1e-4, "{fill:?}");
    // The run folder is self-contained: it resumes (here: nothing left to do).
    let again = Run::resume(&out).unwrap();
    assert_eq!(format!("{:016x}", again.engine.state_hash()), s.state_hash);
    // Four spheres over a 6 d orifice at the centre: they all fall out.
    assert_eq!(s.discharged_count, 4, "{s:?}");
    assert_eq!(s.end_reason.as_deref(), Some("empty"));
}

#[test]
fn recycling_keeps_the_bed_full_at_a_steady_rate() {
    // Recycled spheres go back just above the bed's top at the opening: the bed stays
    // in the silo and Q stays steady (before the fix they were stacked above the highest
    // falling sphere, a column that grew to metres and drained the bed).
    let mut scene = tiny();
    scene.discharge.recycle = true;
    scene.discharge.duration = 2.0;
    scene.discharge.min_remaining_fraction = 0.0;
    let (s, dir) = run_scene(&scene, "recycle", None);
    assert!(s.finished);
    assert!(s.recycled_count > 300, "{}", s.recycled_count);
    let top = s.fill.unwrap().bed_top_m;
    assert!(top > 0.01 && top < scene.silo.height, "{top}");
    let run = Run::resume(&dir).unwrap();
    let w = run.engine.snapshot();
    let r = 0.5 * scene.particles.diameter.unwrap();
    let above = (0..w.len())
        .filter(|&k| w.position(k).z > top + 6.0 * r)
        .count();
    assert_eq!(above, 0, "{above} spheres above the insertion band");
    // Steady: the first and second halves of the discharge give the same rate within 25 %.
    let exits: Vec<f64> = std::fs::read_to_string(dir.join("discharge.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse::<f64>().unwrap())
        .collect();
    let n = exits.len();
    let (a, b) = (exits[n / 2] - exits[0], exits[n - 1] - exits[n / 2]);
    assert!(
        a > 50.0 && (b / a - 1.0).abs() < 0.25,
        "first half {a}, second half {b}"
    );
}

/// Recycling on domains: a removed particle is retired in place until the next refresh
/// and its id goes back in at once; the run must end as the serial one does.
#[test]
fn recycling_on_domains_gives_the_serial_run() {
    let mut scene = tiny();
    scene.discharge.recycle = true;
    scene.discharge.duration = 0.4;
    scene.rotation.frequency = 1.0;
    scene.output.plots = false;
    let (serial, _) = run_scene(&scene, "recycle-serial", None);
    assert!(serial.recycled_count > 30, "{}", serial.recycled_count);
    for domains in [2, 3] {
        let text = scene.to_toml();
        let dir = std::env::temp_dir().join(format!(
            "silodem-run-{}-recycle-{domains}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let mut run = Run::start(Scene::parse(&text).unwrap(), &text, &dir).unwrap();
        run.set_domains(domains);
        let s = run
            .advance(&RunOptions {
                quiet: true,
                stop: None,
                max_steps: None,
            })
            .unwrap_or_else(|e| panic!("{domains} domains: {e}"));
        assert_eq!(s.recycled_count, serial.recycled_count, "{domains} domains");
        assert_eq!(
            (s.state_hash, s.run_hash),
            (serial.state_hash.clone(), serial.run_hash.clone()),
            "{domains} domains"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// The run hash covers what the state hash leaves out: two runs of one scene that differ
/// only in how often M(t) is sampled end with the same particles (state hash) but a
/// different runner state (run hash).
#[test]
fn the_run_hash_sees_the_runner_state() {
    let mut scene = tiny();
    scene.discharge.duration = 0.3;
    scene.output.plots = false;
    let (a, _) = run_scene(&scene, "runhash-a", None);
    scene.output.sample_interval *= 2.0;
    let (b, _) = run_scene(&scene, "runhash-b", None);
    assert_eq!(
        a.state_hash, b.state_hash,
        "sampling must not steer the run"
    );
    assert_ne!(a.run_hash, b.run_hash);
}

#[test]
fn run_to_the_end_ends_only_in_a_permanent_clog_and_says_so() {
    let mut scene = narrow(0.0);
    scene.discharge.clog_time = 0.3;
    scene.discharge.until_end = true;
    scene.discharge.permanent_clog_time = Some(1.0);
    let text = scene.to_toml();
    let plan = silodem::run::plan_scene(&scene, &text).unwrap();
    assert!(silodem::run::describe_plan(&scene, &plan).contains(
        "discharge: to the end — until empty, drained or permanently clogged (no exit for 1 s), at most 14 s"
    ));
    let (s, _) = run_scene(&scene, "to-end-clog", None);
    assert_eq!(s.end_reason.as_deref(), Some("clogged"), "{s:?}");
    assert!(s.clogged);
    assert_eq!(s.permanent_clog_time_s, Some(1.0));
    let clog = s.clog_time_s.expect("the clog's start");
    assert!(s.simulated_time_s - clog >= 1.0, "{s:?}");
    let json = serde_json::to_string(&s).unwrap();
    assert!(json.contains("\"permanent_clog_time_s\":1.0"), "{json}");
    // A run in a window leaves the field out of summary.json.
    let (w, _) = run_scene(&narrow(0.0), "window-clog", None);
    assert!(!serde_json::to_string(&w)
        .unwrap()
        .contains("permanent_clog_time_s"));
}

#[test]
fn run_to_the_end_goes_on_until_nothing_comes_out() {
    let mut scene = tiny();
    scene.discharge.duration = 20.0;
    scene.discharge.until_end = true;
    scene.discharge.permanent_clog_time = Some(0.5);
    scene.output.checkpoint_interval = 0.0;
    scene.output.plots = false;
    let (s, _) = run_scene(&scene, "to-end-drain", None);
    // Not the cap: the run ended when nothing had come out for 0.5 s (a flat bottom
    // keeps a dead zone, so the silo drains rather than empties).
    let reason = s.end_reason.as_deref();
    assert!(
        matches!(reason, Some("drained" | "empty" | "clogged")),
        "{s:?}"
    );
    assert!(s.simulated_time_s < 20.0);
    assert!(s.simulated_time_s - s.clog_time_s.unwrap() >= 0.5, "{s:?}");
    assert_eq!(s.clogged, reason == Some("clogged"));
    assert!(s.discharged_count as usize * 2 > s.particles, "{s:?}");
}

#[test]
fn run_to_the_end_needs_a_permanent_clog_time_in_range() {
    let with = |extra: &str| error_of(&TINY_SCENE.replacen("clog_time = 0.5", extra, 1));
    let msg = with("clog_time = 0.5\nuntil_end = true");
    assert!(
        msg.contains("discharge.permanent_clog_time = missing")
            && msg.contains("required with discharge.until_end = true"),
        "{msg}"
    );
    let msg = with("clog_time = 0.5\nuntil_end = true\npermanent_clog_time = 0.2");
    assert!(
        msg.contains("discharge.permanent_clog_time = 0.2")
            && msg.contains(">= discharge.clog_time (0.5 s) and < discharge.duration (2 s"),
        "{msg}"
    );
    assert!(msg.starts_with("line 44: "), "{msg}");
    let msg = with("clog_time = 0.5\npermanent_clog_time = 1");
    assert!(
        msg.contains("discharge.permanent_clog_time = 1")
            && msg.contains("only with discharge.until_end = true"),
        "{msg}"
    );
}

#[test]
fn slice_pictures_and_the_animation_change_no_bit() {
    let mut scene = tiny();
    scene.discharge.duration = 0.4;
    scene.output.checkpoint_interval = 0.0;
    let text = scene.to_toml();
    let dir = out_dir("slices");
    let mut run = Run::start(Scene::parse(&text).unwrap(), &text, &dir).unwrap();
    run.animate(0.1).unwrap();
    let s = run
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    for f in [
        "slice_opening.png",
        "slice_mid.png",
        "slice_end.png",
        "slice.gif",
    ] {
        let bytes = std::fs::read(dir.join("plots").join(f)).unwrap();
        assert!(bytes.len() > 4096, "{f}: {} bytes", bytes.len());
    }
    // Observers never steer: the same run without pictures ends with the same hashes.
    scene.output.plots = false;
    let (plain, plain_dir) = run_scene(&scene, "slices-none", None);
    assert_eq!(plain.state_hash, s.state_hash);
    assert_eq!(plain.run_hash, s.run_hash);
    assert!(!plain_dir.join("plots").join("slice_opening.png").exists());
}

/// A recycled sphere goes back in as itself: here every sphere of an explicit list is
/// material 1 while `particles.material` is 0 (before the fix, the first recycle put a
/// material-0 sphere into a plan made for material 1 only, and the run stopped).
#[test]
fn a_recycled_sphere_keeps_its_material() {
    let mut text = TINY_SCENE.replacen(
        "[contact]",
        "[[materials]]\nname = \"glass (denser)\"\ndensity = 2900.0\nyoungs_modulus = 3e6\npoisson_ratio = 0.25\n\n[contact]",
        1,
    );
    let list: Vec<String> = (0..12)
        .map(|k| {
            let (x, z) = (
                0.007 * ((k % 3) as f64 - 1.0),
                0.004 + 0.007 * (k / 3) as f64,
            );
            format!("{{ id = {k}, radius = 0.0029, position = [{x}, 0.0, {z}], material = 1 }}")
        })
        .collect();
    text = text.replacen("count = 360", &format!("list = [ {} ]", list.join(", ")), 1);
    text = text.replacen("max_time = 0.6", "max_time = 0.6\nopening_time = 0.05", 1);
    text = text.replacen("duration = 2.0", "duration = 0.4\nrecycle = true", 1);
    text = text.replacen(
        "min_remaining_fraction = 0.4",
        "min_remaining_fraction = 0.0",
        1,
    );
    let (s, out) = run_scene(&Scene::parse(&text).unwrap(), "recycle-material", None);
    assert!(s.recycled_count > 0, "{s:?}");
    let run = Run::resume(&out).unwrap();
    let w = run.engine.snapshot();
    assert_eq!(w.len(), 12);
    assert!(w.particles().material.iter().all(|&m| m == 1));
    let _ = std::fs::remove_dir_all(&out);
}
