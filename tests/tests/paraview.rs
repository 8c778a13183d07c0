//! The ParaView dumps of `silodem run` (`output.dump_formats = ["vtu"]`): the `.pvd`
//! series and their times, frames at t = 0 and at the opening, what a resumed run
//! writes, that dumping (and recording contacts for it) changes no bit of the run, and
//! the contact stress `silodem cg DIR` computes from dumped contacts. The files are read
//! back by a real VTK reader in `tests/paraview/` (pytest, Python `vtk`).

use silodem::cg::CgSpec;
use silodem::run::cg_dumps::{from_dumps, DumpOverrides};
use silodem::run::{Run, RunOptions, Summary};
use silodem::scene::{Scene, TINY_SCENE};
use silodem::vtk::read_pvd;
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-pv-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run_in(scene: &Scene, dir: &Path, max_steps: Option<u64>) -> Summary {
    let text = scene.to_toml();
    let mut run = Run::start(Scene::parse(&text).unwrap(), &text, dir).unwrap();
    run.advance(&RunOptions {
        quiet: true,
        stop: None,
        max_steps,
    })
    .unwrap()
}

fn resume(dir: &Path) -> Summary {
    Run::resume(dir)
        .unwrap()
        .advance(&RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap()
}

/// The tiny silo discharging for 0.3 s with binary dumps every 0.1 s.
fn dumping() -> Scene {
    let mut s = Scene::parse(TINY_SCENE).unwrap();
    s.discharge.duration = 0.3;
    s.output.plots = false;
    s.output.dump_interval = 0.1;
    s.output.dump_formats = vec!["csv".into(), "vtu".into()];
    s
}

/// The `TimeValue` of a VTK file written uncompressed: the first appended block (its
/// `UInt64` byte count 8, then the f64).
fn time_value(file: &[u8]) -> f64 {
    let start = file.windows(2).position(|w| w == b"\n_").unwrap() + 2;
    let xml = std::str::from_utf8(&file[..start]).unwrap();
    assert!(xml.contains("Name=\"TimeValue\"") && xml.contains("offset=\"0\""));
    assert_eq!(
        u64::from_le_bytes(file[start..start + 8].try_into().unwrap()),
        8
    );
    f64::from_le_bytes(file[start + 8..start + 16].try_into().unwrap())
}

#[test]
fn the_series_has_t_0_the_opening_and_each_dump_with_its_time() {
    let dir = out_dir("series");
    let s = run_in(&dumping(), &dir, None);
    let opened = s.fill.unwrap().opening_time_s;
    let frames = read_pvd(&dir.join("particles.pvd")).unwrap();
    let times: Vec<f64> = frames.iter().map(|f| f.time).collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]), "{times:?}");
    assert_eq!(frames[0].file, "particles_000000.vtu");
    assert_eq!(frames[0].time, 0.0);
    let opening = frames
        .iter()
        .find(|f| f.file == "particles_opening.vtu")
        .expect("a frame at the opening");
    assert_eq!(opening.time, opened);
    // Periodic dump k: the first step at or after k × 0.1 s.
    let periodic: Vec<_> = frames
        .iter()
        .filter(|f| f.file != "particles_opening.vtu")
        .collect();
    let dt = 5e-5;
    for (k, f) in periodic.iter().enumerate() {
        assert_eq!(f.file, format!("particles_{k:06}.vtu"));
        let due = k as f64 * 0.1;
        assert!(f.time >= due && f.time < due + dt + 1e-12, "{f:?}");
    }
    assert_eq!(
        periodic.len() as f64,
        (s.simulated_time_s / 0.1).floor() + 1.0
    );
    for f in &frames {
        let bytes = std::fs::read(dir.join(&f.file)).unwrap();
        assert_eq!(time_value(&bytes).to_bits(), f.time.to_bits(), "{}", f.file);
    }
    // Walls at every frame; contacts at every frame but t = 0 (no force evaluation yet).
    let walls = read_pvd(&dir.join("walls.pvd")).unwrap();
    assert_eq!(walls.len(), frames.len());
    let contacts = read_pvd(&dir.join("contacts.pvd")).unwrap();
    assert_eq!(contacts.len(), frames.len() - 1);
    assert!(contacts.iter().all(|f| f.time > 0.0));
    // The plug is in before the opening only: the bottom plate's polygons and one more.
    let polys = |file: &str| -> usize {
        let text = std::fs::read(dir.join(file)).unwrap();
        let head = String::from_utf8_lossy(&text[..600]).into_owned();
        let from = head.find("NumberOfPolys=\"").unwrap() + 15;
        head[from..].split('"').next().unwrap().parse().unwrap()
    };
    let n = silodem::dump::walls::SEGMENTS;
    assert_eq!(polys("walls_000000.vtp"), 2 * n + 1);
    assert_eq!(polys("walls_opening.vtp"), 2 * n);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dumps_and_their_contacts_change_no_bit_and_a_resumed_run_writes_the_same_series() {
    let plain = {
        let mut s = dumping();
        s.output.dump_interval = 0.0;
        let dir = out_dir("plain");
        let r = run_in(&s, &dir, None);
        let _ = std::fs::remove_dir_all(&dir);
        r
    };
    let mut scene = dumping();
    scene.output.vtk_compression = Some("zlib".into());
    let whole_dir = out_dir("whole");
    let whole = run_in(&scene, &whole_dir, None);
    // Rule 9: recording contacts at the dump steps steers nothing.
    assert_eq!(whole.state_hash, plain.state_hash);
    assert_eq!(whole.run_hash, plain.run_hash);
    // Interrupted after the opening and the dump at 0.3 s, then resumed.
    let part_dir = out_dir("part");
    let part = run_in(&scene, &part_dir, Some(7_000));
    assert!(!part.finished);
    let done = resume(&part_dir);
    assert_eq!(done.state_hash, whole.state_hash);
    assert_eq!(done.run_hash, whole.run_hash);
    for series in ["particles", "walls", "contacts"] {
        let pvd = format!("{series}.pvd");
        let a = read_pvd(&whole_dir.join(&pvd)).unwrap();
        let b = read_pvd(&part_dir.join(&pvd)).unwrap();
        assert_eq!(a, b, "{pvd}");
        for f in &a {
            let x = std::fs::read(whole_dir.join(&f.file)).unwrap();
            let y = std::fs::read(part_dir.join(&f.file)).unwrap();
            assert!(x == y, "{} differs after the resume", f.file);
        }
    }
    let _ = std::fs::remove_dir_all(&whole_dir);
    let _ = std::fs::remove_dir_all(&part_dir);
}

/// The contact-stress columns of a `fields.csv`.
fn contact_columns(path: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<usize> = (0..header.len())
        .filter(|&k| header[k].starts_with("contact_"))
        .collect();
    assert_eq!(cols.len(), 10, "{header:?}");
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            cols.iter().map(|&k| cells[k].to_string()).collect()
        })
        .collect()
}

#[test]
fn the_contact_stress_from_dumped_contacts_is_the_on_the_fly_samplers_to_the_bit() {
    // Times in binary fractions of a power-of-two step, so that the samples on the fly
    // (every 2^-6 s from 2^-6 s after the opening at 0.25 s) and the dumps (every 2^-6 s)
    // fall on the same steps.
    let mut scene = Scene::parse(TINY_SCENE).unwrap();
    scene.time.dt = 1.0 / 32768.0;
    scene.fill.opening_time = Some(0.25);
    scene.discharge.duration = 0.2;
    scene.output.plots = false;
    scene.output.dump_interval = 1.0 / 64.0;
    scene.cg = Some(CgSpec {
        interval: 1.0 / 64.0,
        start: Some(1.0 / 64.0),
        grid: vec![6, 8],
        contact_stress: true,
        flowing_only: false,
        ..CgSpec::default()
    });
    let dir = out_dir("cg");
    let s = run_in(&scene, &dir, None);
    let out = dir.join("from-dumps");
    let report = from_dumps(&dir, &DumpOverrides::default(), &out).unwrap();
    assert_eq!(
        report.contact_stress,
        "computed from the contacts dumped with the particles"
    );
    assert_eq!(Some(report.samples), s.cg_samples);
    assert!(report.samples >= 10, "{} samples", report.samples);
    let on_the_fly = contact_columns(&dir.join("fields/fields.csv"));
    let offline = contact_columns(&out.join("fields/fields.csv"));
    assert!(on_the_fly
        .iter()
        .flatten()
        .any(|c| c.parse::<f64>().unwrap() != 0.0));
    assert_eq!(offline, on_the_fly);
    // Without the contacts beside the dumps, σ^c is not computed and says why.
    for k in 0..report.dumps {
        let _ = std::fs::remove_file(dir.join(format!("contacts_{k:06}.csv")));
    }
    let out = dir.join("without");
    let report = from_dumps(&dir, &DumpOverrides::default(), &out).unwrap();
    assert!(report
        .contact_stress
        .starts_with("not computed: a dump averaged has no contacts"));
    let header = std::fs::read_to_string(out.join("fields/fields.csv")).unwrap();
    assert!(!header.lines().next().unwrap().contains("contact"));
    let _ = std::fs::remove_dir_all(&dir);
}
