//! x86_64 vs Cortex-M4F: the cross-platform reference scene (`embedded/src/scene.rs`, the
//! same file on both sides) must give the same state hash at every checkpoint on the host
//! and on a Cortex-M4F emulated by QEMU (board `mps2-an386`, `-cpu cortex-m4`), where f64
//! is soft-float and libm takes its software paths.
//!
//! The test (i) computes the hashes here, (ii) builds `embedded/` with
//! `cargo build --release` (its own workspace and `.cargo/config.toml`, target
//! thumbv7em-none-eabihf; the host's RUSTFLAGS and CARGO_* build settings are removed so
//! they cannot leak into the ARM build), (iii) runs the ELF under
//! `timeout 120 qemu-system-arm … -semihosting-config enable=on,target=native`, parses the
//! hashes it prints over semihosting and compares.
//!
//! Without `qemu-system-arm` or the thumbv7em-none-eabihf standard library it prints a line
//! starting with `SKIPPED:` (to the process's stderr, past the test harness's capture)
//! and returns; `.ci/run` installs both so that in CI it really runs.
//!
//! The emulated comparison builds a second workspace for ARM and starts QEMU, so it is
//! `#[ignore]`d in the README's quick `cargo test --workspace`; `.ci/run` runs it with
//! `-- --ignored` (by hand: `cargo test -p silodem-tests --test cross_platform -- --ignored`).

use silodem_tests::build::{clean_command, loud, output_text, runs, std_installed};
use silodem_tests::{embedded_scene, golden};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const TARGET: &str = "thumbv7em-none-eabihf";

fn embedded_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../embedded")
}

/// Why the check cannot run here, if it cannot.
fn missing_tools() -> Option<String> {
    if !runs("qemu-system-arm") {
        return Some("qemu-system-arm is not installed (apt-get install qemu-system-arm)".into());
    }
    if !std_installed(TARGET, &embedded_dir()) {
        return Some(format!(
            "the {TARGET} standard library is not installed (rustup target add {TARGET})"
        ));
    }
    None
}

/// The `(steps, hash)` of each checkpoint of a scene.
type Hashes = Vec<(u64, u64)>;

/// The scenes the program prints, by the word of their lines.
const KINDS: [&str; 3] = ["hash", "mesh-hash", "posed-hash"];

/// Parse `silodem-embedded <kind> <steps> <hex>` lines, kind one of [`KINDS`] (the
/// reference scene, the scene with a mesh, the mesh posed and turning): the hashes of each
/// kind in [`KINDS`]' order; require the final `done` line.
fn parse_hashes(stdout: &str) -> Result<Vec<Hashes>, String> {
    let mut out = vec![Vec::new(); KINDS.len()];
    let mut done = false;
    for line in stdout.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["silodem-embedded", kind, steps, hex] if KINDS.contains(kind) => {
                let steps = steps.parse().map_err(|e| format!("{line:?}: {e}"))?;
                let hash = u64::from_str_radix(hex, 16).map_err(|e| format!("{line:?}: {e}"))?;
                let k = KINDS.iter().position(|w| w == kind).expect("a kind");
                out[k].push((steps, hash));
            }
            ["silodem-embedded", "done"] => done = true,
            _ => {}
        }
    }
    if done {
        Ok(out)
    } else {
        Err("no `silodem-embedded done` line".into())
    }
}

#[test]
fn parse_accepts_only_complete_output() {
    let good = "silodem-embedded hash 0 00000000000000ff\nsilodem-embedded mesh-hash 0 01\nsilodem-embedded posed-hash 5 02\nsilodem-embedded done\n";
    assert_eq!(
        parse_hashes(good),
        Ok(vec![vec![(0, 255)], vec![(0, 1)], vec![(5, 2)]])
    );
    assert!(parse_hashes("silodem-embedded hash 0 00000000000000ff\n").is_err());
    assert!(parse_hashes("silodem-embedded hash x 00\nsilodem-embedded done\n").is_err());
}

/// The mesh scene reaches its pyramid (the mesh path is part of what the two platforms
/// compare), and starts with no sphere on it.
#[test]
fn the_mesh_scene_touches_its_mesh() {
    let mut world = embedded_scene::mesh_world().expect("mesh scene is valid");
    let n = world.len();
    assert_eq!(n, 96, "four of the 100 would start on the pyramid");
    let mesh = world.walls()[2].clone();
    let frame = world.wall_frames()[2];
    let touching = |w: &silodem_core::World| {
        (0..w.len())
            .filter(|&k| {
                let mut hit = false;
                mesh.contacts(
                    w.relative_position(k),
                    w.particles().radius[k],
                    &frame,
                    |_, _| hit = true,
                );
                hit
            })
            .count()
    };
    assert_eq!(touching(&world), 0);
    let mut most = 0;
    for _ in 0..30 {
        world.run(100).unwrap();
        most = most.max(touching(&world));
    }
    assert!(most > 0, "no sphere reached the pyramid in 3000 steps");
}

#[test]
#[ignore = "slow: run by .ci/run"]
fn x86_64_and_cortex_m4f_give_the_same_state_hashes() {
    // (i) the host.
    let mut world = embedded_scene::world().expect("reference scene is valid");
    let (host, _) = golden::checkpoint_hashes(&mut world, &embedded_scene::CHECKPOINTS);
    let mut world = embedded_scene::mesh_world().expect("mesh scene is valid");
    let (host_mesh, _) = golden::checkpoint_hashes(&mut world, &embedded_scene::CHECKPOINTS);
    let mut world = embedded_scene::posed_mesh_world().expect("posed mesh scene is valid");
    let (host_posed, _) = golden::checkpoint_hashes(&mut world, &embedded_scene::CHECKPOINTS);
    assert_ne!(
        host_posed, host_mesh,
        "the pyramid's own line changes nothing"
    );

    if let Some(why) = missing_tools() {
        loud(&format!(
            "SKIPPED: x86_64 vs Cortex-M4F reproducibility not checked: {why}"
        ));
        return;
    }

    // (ii) the ARM build.
    let dir = embedded_dir();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let t0 = Instant::now();
    let build = clean_command(&cargo)
        .args(["build", "--release"])
        .current_dir(&dir)
        .output()
        .expect("cargo runs");
    assert!(
        build.status.success(),
        "cargo build --release in embedded/ failed\n{}",
        output_text(&build)
    );
    let build_s = t0.elapsed().as_secs_f64();
    let elf = dir
        .join("target")
        .join(TARGET)
        .join("release/silodem-embedded");
    assert!(elf.is_file(), "no ELF at {}", elf.display());

    // (iii) QEMU.
    let t1 = Instant::now();
    let run = Command::new("timeout")
        .arg("120")
        .args([
            "qemu-system-arm",
            "-machine",
            "mps2-an386",
            "-cpu",
            "cortex-m4",
        ])
        .args([
            "-nographic",
            "-semihosting-config",
            "enable=on,target=native",
        ])
        .arg("-kernel")
        .arg(&elf)
        .output()
        .expect("timeout and qemu-system-arm run");
    let qemu_s = t1.elapsed().as_secs_f64();
    assert!(
        run.status.success(),
        "QEMU run failed (124: timed out after 120 s)\n{}",
        output_text(&run)
    );
    let target = parse_hashes(&String::from_utf8_lossy(&run.stdout))
        .unwrap_or_else(|e| panic!("unreadable QEMU output: {e}\n{}", output_text(&run)));
    let [target, target_mesh, target_posed] = [&target[0], &target[1], &target[2]];
    assert_eq!(
        target, &host,
        "Cortex-M4F (QEMU) hashes differ from x86_64 (left: QEMU, right: host)"
    );
    assert_eq!(
        target_mesh, &host_mesh,
        "Cortex-M4F (QEMU) hashes of the mesh scene differ from x86_64 (left: QEMU, right: host)"
    );
    assert_eq!(
        target_posed, &host_posed,
        "Cortex-M4F (QEMU) hashes of the posed mesh scene differ from x86_64 (left: QEMU, right: host)"
    );
    loud(&format!(
        "cross-platform: x86_64 and Cortex-M4F (QEMU mps2-an386) agree at steps {:?}, \
         last hashes {:016x}, {:016x} with a mesh and {:016x} with it posed and turning \
         (ARM build {build_s:.1} s, QEMU run {qemu_s:.1} s)",
        embedded_scene::CHECKPOINTS,
        host.last().unwrap().1,
        host_mesh.last().unwrap().1,
        host_posed.last().unwrap().1
    ));
}
