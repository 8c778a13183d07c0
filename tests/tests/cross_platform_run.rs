//! x86_64 vs aarch64, for whole runs: `silodem run` on the tiny preset (to its end), on
//! the tiny preset under the linear contact law with rolling resistance and cohesion
//! (`contact.normal = hooke`, `contact.rolling = cdt`, `contact.cohesion = sjkr`), on
//! the default scene (past the opening, into the discharge with the bottom turning) and
//! on a mesh hopper (the tiny preset in a 45° cone given as an STL mesh, hopper and
//! bottom turning at 1 Hz from the opening, to its end), on a paddle turning about a
//! horizontal shaft (the tiny preset with the stirred example's mesh, a wall in a frame
//! of its own, to its end), on the tiny preset under Hooke with Mindlin's tangential spring
//! (`contact.tangential = mindlin`) and on the periodic slot bin
//! (`examples/slot-bin.toml`, past the opening into the discharge) must give, on an
//! aarch64 Linux emulated by `qemu-aarch64`, the same `state_hash` and
//! `run_hash`, the same `summary.json` (every field but the wall-clock ones), and
//! byte-identical `discharge.csv` and checkpoint (the kernel's bytes and the runner
//! state, wall time masked) as on the host.
//!
//! This covers what the kernel's Cortex-M4F test (`cross_platform.rs`) does not: the
//! scene parser, the insertion and recycling draws, the fill's settle test, M(t), the
//! flow-rate analysis and the JSON and CSV writers. PNG figures are not compared (they are
//! pictures; `plot.rs` may use std's maths, `std-runner/clippy.toml`).
//!
//! The host side calls the `silodem run` command function in this process; the aarch64
//! side is the `silodem` binary built with
//! `cargo build --release -p silodem --target aarch64-unknown-linux-gnu` into
//! `target/aarch64` (linker `aarch64-linux-gnu-gcc`; the host's RUSTFLAGS and CARGO_*
//! settings removed) and run with `qemu-aarch64 -L /usr/aarch64-linux-gnu`.
//!
//! Without `qemu-aarch64`, the cross linker or the aarch64 standard library it prints a
//! line starting with `SKIPPED:` (past the test harness's capture) and returns; `.ci/run`
//! installs them (Debian `qemu-user`, `gcc-aarch64-linux-gnu`, `libc6-dev-arm64-cross`;
//! `rustup target add aarch64-unknown-linux-gnu`) so that in CI it really runs.
//!
//! It builds `silodem` for aarch64 and emulates seven runs, two at a time (each a process
//! of its own; this one makes the host's runs beside them),
//! so it is `#[ignore]`d in the README's quick `cargo test --workspace`; `.ci/run` runs it
//! with `-- --ignored` (by hand: `cargo test -p silodem-tests --test cross_platform_run --
//! --ignored`).

use silodem::commands::run::{run, RunArgs};
use silodem::run::plan_scene;
use silodem::scene::Scene;
use silodem_core::World;
use silodem_tests::build::{clean_command, loud, output_text, runs, std_installed};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const TARGET: &str = "aarch64-unknown-linux-gnu";
/// Where Debian's cross packages put the aarch64 C library and loader.
const SYSROOT: &str = "/usr/aarch64-linux-gnu";
/// The default scene's steps: its bed opens at 0.34 s (17 000 steps of 2e-5 s); 5 000
/// steps of discharge follow.
const DEFAULT_STEPS: u64 = 27_000;
/// The slot bin's steps: its bed opens at 0.31 s (15 500 steps of 2e-5 s); 9 500 steps
/// of discharge follow.
const BIN_STEPS: u64 = 25_000;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn missing_tools() -> Option<String> {
    if !runs("qemu-aarch64") {
        return Some("qemu-aarch64 is not installed (apt-get install qemu-user)".into());
    }
    if !runs("aarch64-linux-gnu-gcc") {
        return Some(
            "the aarch64 linker is not installed (apt-get install gcc-aarch64-linux-gnu)".into(),
        );
    }
    if !Path::new(SYSROOT).join("lib").is_dir() {
        return Some(format!(
            "no aarch64 C library in {SYSROOT} (apt-get install libc6-dev-arm64-cross)"
        ));
    }
    if !std_installed(TARGET, &workspace()) {
        return Some(format!(
            "the {TARGET} standard library is not installed (rustup target add {TARGET})"
        ));
    }
    None
}

/// Build the aarch64 `silodem`; its path.
fn build_aarch64() -> PathBuf {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target_dir = workspace().join("target/aarch64");
    let t0 = Instant::now();
    let out = clean_command(&cargo)
        .args(["build", "--release", "-p", "silodem", "--target", TARGET])
        .arg("--target-dir")
        .arg(&target_dir)
        .env(
            "CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER",
            "aarch64-linux-gnu-gcc",
        )
        // The release profile's debug info serves profilers; the emulated runs need none
        // (the bits do not depend on it), and the build is shorter without.
        .env("CARGO_PROFILE_RELEASE_DEBUG", "0")
        .current_dir(workspace())
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "the aarch64 build failed\n{}",
        output_text(&out)
    );
    println!("aarch64 build: {:.0} s", t0.elapsed().as_secs_f64().round());
    let bin = target_dir.join(TARGET).join("release/silodem");
    assert!(bin.is_file(), "no binary at {}", bin.display());
    bin
}

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silodem-xrun-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `silodem run SCENE` on the host, in this process.
fn run_host(scene: &str, max_steps: Option<u64>, dir: &Path) {
    run(&RunArgs {
        scene: scene.into(),
        out: dir.to_path_buf(),
        quiet: true,
        max_steps,
        domains: Some(1),
        animate: false,
        frame_interval: 0.02,
        mpi: false,
        dump_interval: None,
        dump_formats: None,
    })
    .unwrap_or_else(|e| panic!("host run of {scene}: {e}"));
}

/// `silodem run SCENE` under qemu-aarch64.
fn run_aarch64(bin: &Path, scene: &str, max_steps: Option<u64>, dir: &Path) -> f64 {
    let t0 = Instant::now();
    let mut cmd = Command::new("timeout");
    cmd.arg("600")
        .args(["qemu-aarch64", "-L", SYSROOT])
        .arg(bin)
        .args(["run", scene, "--quiet", "--domains", "1", "--out"])
        .arg(dir);
    if let Some(m) = max_steps {
        cmd.args(["--max-steps", &m.to_string()]);
    }
    let out = cmd.output().expect("timeout and qemu-aarch64 run");
    assert!(
        out.status.success(),
        "the aarch64 run of {scene} failed (124: timed out after 600 s)\n{}",
        output_text(&out)
    );
    t0.elapsed().as_secs_f64()
}

/// summary.json without the fields that measure the machine, not the run.
fn results_of(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let o = v.as_object_mut().expect("summary.json is an object");
    for k in ["wall_time_s", "particle_steps_per_second"] {
        assert!(o.remove(k).is_some(), "summary.json lacks {k}");
    }
    v
}

/// A run folder's checkpoint as (the kernel's bytes, the runner state with its wall
/// time masked): the wall time is the one field that measures the machine.
fn checkpoint_parts(dir: &Path) -> (Vec<u8>, String) {
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    let scene = Scene::parse_in(&text, dir).unwrap();
    let plan = plan_scene(&scene, &text).unwrap();
    let bytes = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let (world, extra) = World::restore(plan, &bytes).unwrap();
    let mut state: serde_json::Value = serde_json::from_slice(&extra).unwrap();
    let wall = state
        .pointer_mut("/wall_time_s")
        .expect("the runner state has wall_time_s");
    *wall = serde_json::Value::Null;
    (world.checkpoint(&[]), state.to_string())
}

/// Compare the two runs' outputs; the hashes for the log.
fn assert_same(scene: &str, host: &Path, arm: &Path) -> (String, String) {
    let (h, a) = (results_of(host), results_of(arm));
    for key in ["state_hash", "run_hash"] {
        assert!(h[key].is_string(), "{scene}: summary.json lacks {key}");
        assert_eq!(h[key], a[key], "{scene}: {key} differs (x86_64 vs aarch64)");
    }
    assert_eq!(
        h, a,
        "{scene}: summary.json differs between x86_64 and aarch64"
    );
    assert!(
        checkpoint_parts(host) == checkpoint_parts(arm),
        "{scene}: checkpoint.bin differs between x86_64 and aarch64"
    );
    for f in ["discharge.csv", "scene.toml"] {
        let (x, y) = (
            std::fs::read(host.join(f)).unwrap(),
            std::fs::read(arm.join(f)).unwrap(),
        );
        assert!(x == y, "{scene}: {f} differs between x86_64 and aarch64");
    }
    (
        h["state_hash"].as_str().unwrap().to_string(),
        h["run_hash"].as_str().unwrap().to_string(),
    )
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn x86_64_and_aarch64_runs_give_the_same_bytes() {
    if let Some(why) = missing_tools() {
        loud(&format!(
            "SKIPPED: x86_64 vs aarch64 whole-run reproducibility not checked: {why}"
        ));
        return;
    }
    let bin = build_aarch64();
    let hopper_dir = out_dir("mesh-hopper-scene");
    let hopper = mesh_hopper_scene(&hopper_dir);
    let hopper = hopper.to_str().expect("a UTF-8 temporary path");
    let paddle_dir = out_dir("paddle-scene");
    let paddle = paddle_scene(&paddle_dir);
    let paddle = paddle.to_str().expect("a UTF-8 temporary path");
    let slot_bin = workspace().join("examples/slot-bin.toml");
    let slot_bin = slot_bin.to_str().expect("a UTF-8 path");
    let hooke_dir = out_dir("hooke-scene");
    let hooke = hooke_scene(&hooke_dir);
    let hooke = hooke.to_str().expect("a UTF-8 temporary path");
    let crossed_dir = out_dir("crossed-scene");
    let crossed = crossed_scene(&crossed_dir);
    let crossed = crossed.to_str().expect("a UTF-8 temporary path");
    // The longest emulations first.
    let scenes = [
        ("default", "default", Some(DEFAULT_STEPS)),
        ("slot-bin", slot_bin, Some(BIN_STEPS)),
        ("mesh-hopper", hopper, None),
        ("paddle", paddle, None),
        ("hooke", hooke, None),
        ("crossed", crossed, None),
        ("tiny", "tiny", None),
    ];
    let dirs: Vec<(PathBuf, PathBuf)> = scenes
        .iter()
        .map(|(label, _, _)| {
            (
                out_dir(&format!("{label}-x86_64")),
                out_dir(&format!("{label}-aarch64")),
            )
        })
        .collect();
    // The emulated runs are processes of their own: two at a time, one a core, while this
    // process makes the host's runs beside them.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let secs: Vec<std::sync::Mutex<f64>> =
        scenes.iter().map(|_| std::sync::Mutex::new(0.0)).collect();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(&(_, scene, steps)) = scenes.get(k) else {
                    break;
                };
                *secs[k].lock().unwrap() = run_aarch64(&bin, scene, steps, &dirs[k].1);
            });
        }
        for (&(_, scene, steps), (host, _)) in scenes.iter().zip(&dirs) {
            run_host(scene, steps, host);
        }
    });
    for (k, &(label, _, _)) in scenes.iter().enumerate() {
        let (host, arm) = &dirs[k];
        let secs = *secs[k].lock().unwrap();
        let (state, run) = assert_same(label, host, arm);
        let csv = std::fs::read_to_string(host.join("discharge.csv")).unwrap();
        assert!(
            csv.lines().count() > 10,
            "{label}: discharge.csv has no curve"
        );
        println!(
            "{label}: state_hash {state}, run_hash {run} on x86_64 and aarch64 \
             ({secs:.0} s under qemu-aarch64)"
        );
        let _ = std::fs::remove_dir_all(host);
        let _ = std::fs::remove_dir_all(arm);
    }
    let _ = std::fs::remove_dir_all(&hopper_dir);
    let _ = std::fs::remove_dir_all(&paddle_dir);
    let _ = std::fs::remove_dir_all(&hooke_dir);
    let _ = std::fs::remove_dir_all(&crossed_dir);
}

/// The tiny preset under the linear spring–dashpot (`contact.normal`, k_n = 2000 N/m) with
/// CDT rolling resistance (`contact.rolling`, μ_r = 0.1) and SJKR cohesion
/// (`contact.cohesion`, k_c = 2e4 J/m³), 0.4 s of discharge: the scene file in `dir`.
fn hooke_scene(dir: &Path) -> PathBuf {
    tiny_under(
        dir,
        "normal = { model = \"hooke\", stiffness = 2000.0 }\n\
         rolling = { model = \"cdt\", friction = 0.1 }\n\
         cohesion = { model = \"sjkr\", energy_density = 2e4 }\n",
    )
}

/// The tiny preset under the crossed tangential springs' other half: Hooke (k_n =
/// 2000 N/m) with Mindlin's k_t, which takes its own square root per contact, 0.4 s of
/// discharge: the scene file in `dir`.
fn crossed_scene(dir: &Path) -> PathBuf {
    tiny_under(
        dir,
        "normal = { model = \"hooke\", stiffness = 2000.0 }\n\
         tangential = { model = \"mindlin\" }\n",
    )
}

/// The tiny preset with the `[contact]` lines `slots` added and 0.4 s of discharge: the
/// scene file in `dir`.
fn tiny_under(dir: &Path, slots: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let mut text = silodem::scene::TINY_SCENE.to_string();
    let contact = format!("friction = 0.5\n{slots}");
    for (from, to) in [
        ("duration = 2.0", "duration = 0.4"),
        ("friction = 0.5\n", contact.as_str()),
    ] {
        assert!(text.contains(from), "the tiny scene has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// The tiny preset with the stirred example's paddle (`examples/meshes/paddle.stl`) at
/// half size over its orifice, turning at 2 Hz from the opening about a horizontal shaft
/// (x through z = 20 mm: a wall in a frame of its own), 0.3 s of discharge.
fn paddle_scene(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::copy(
        workspace().join("examples/meshes/paddle.stl"),
        dir.join("paddle.stl"),
    )
    .unwrap();
    let mut text = silodem::scene::TINY_SCENE.to_string();
    for (from, to) in [
        ("duration = 2.0", "duration = 0.3"),
        (
            "[particles]",
            "[[meshes]]\nstl = \"paddle.stl\"\nscale = 0.0005\nrotation = { frequency = 2.0, axis = [1.0, 0.0, 0.0], point = [0.0, 0.0, 0.02] }\n\n[particles]",
        ),
    ] {
        assert!(text.contains(from), "the tiny scene has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// A 45° hopper as triangles: a band of 2 × 48 triangles between the tiny preset's
/// orifice rim (r = 17.4 mm at the plate) and its cylinder (r = 30 mm, 12.6 mm up).
fn hopper_triangles() -> Vec<silodem::scene::stl::Triangle> {
    const SEGMENTS: usize = 48;
    let ring = |r: f64, z: f64, k: usize| {
        let a = std::f64::consts::TAU * (k % SEGMENTS) as f64 / SEGMENTS as f64;
        [r * a.cos(), r * a.sin(), z]
    };
    let (low, high) = ((0.0174, 0.0), (0.03, 0.0126));
    (0..SEGMENTS)
        .flat_map(|k| {
            let (a, b) = (ring(low.0, low.1, k), ring(low.0, low.1, k + 1));
            let (c, d) = (ring(high.0, high.1, k), ring(high.0, high.1, k + 1));
            [[a, b, d], [a, d, c]]
        })
        .collect()
}

/// The tiny preset in [`hopper_triangles`] (binary STL `hopper.stl` beside the scene),
/// the hopper turning with the bottom at 1 Hz from the opening, 0.3 s of discharge: the
/// scene file in `dir`.
fn mesh_hopper_scene(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        dir.join("hopper.stl"),
        silodem::scene::stl::write_binary(&hopper_triangles()),
    )
    .unwrap();
    let mut text = silodem::scene::TINY_SCENE.to_string();
    for (from, to) in [
        ("frequency = 0.0", "frequency = 1.0"),
        ("duration = 2.0", "duration = 0.3"),
        (
            "[particles]",
            "[[meshes]]\nstl = \"hopper.stl\"\nturning = true\n\n[particles]",
        ),
    ] {
        assert!(text.contains(from), "the tiny scene has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}
