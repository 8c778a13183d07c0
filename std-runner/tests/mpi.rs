//! `silodem run --mpi` under `mpirun` gives the serial bits: the same state hash, run
//! hash and `discharge.csv` for 1, 2, 3 and 4 ranks, through a fill, the opening, a
//! discharge through the orifice (particles removed) with a rotating bottom and
//! particles migrating between the ranks' slabs; checkpoints cross between serial and
//! MPI both ways; a vibrating bottom, a turning mesh, a gate removed after the opening
//! and a periodic slot bin keep the serial bits; SIGTERM to
//! `mpirun` stops every rank cleanly; ranks that read different scenes are refused.
//!
//! MPI initialises once per process, so each case launches the binary under `mpirun`.
//! Built only with `--features mpi` (`cargo test -p silodem --features mpi --test mpi`;
//! `.ci/run` installs OpenMPI first); it needs `mpirun` on the PATH and fails without it.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_silodem");

mod common;

fn scratch(name: &str) -> PathBuf {
    common::scratch("mpi", name)
}

/// The tiny preset made to do everything in 5000 steps: the orifice opens at 0.1 s, the
/// bottom turns at 1 Hz, the discharge lasts 0.15 s, a checkpoint every 0.05 s; then
/// `more` edits.
fn scene_with(dir: &Path, more: &[(&str, &str)]) -> PathBuf {
    let mut edits = vec![
        ("name = \"tiny\"", "name = \"tiny-mpi\""),
        ("frequency = 0.0", "frequency = 1.0"),
        ("max_time = 0.6", "max_time = 0.6\nopening_time = 0.1"),
        ("duration = 2.0", "duration = 0.15"),
        ("checkpoint_interval = 0.5", "checkpoint_interval = 0.05"),
    ];
    edits.extend_from_slice(more);
    common::tiny_scene(dir, &edits)
}

fn scene(dir: &Path) -> PathBuf {
    scene_with(dir, &[])
}

/// The serial run of `scene` in DIR/serial: the reference every other engine must equal.
fn reference(scene: &str, dir: &Path) -> (PathBuf, (String, String, u64, bool)) {
    let out = dir.join("serial");
    serial(&["run", scene, "--quiet", "--out", out.to_str().unwrap()]);
    let want = summary(&out);
    (out, want)
}

/// `mpirun` with what running here needs: root allowed (CI runs as root), more ranks
/// than cores, no single-copy shared memory (fails in containers), and a time limit, so
/// that ranks waiting for each other forever fail the test instead of hanging it.
fn mpirun(n: usize) -> Command {
    let mut c = Command::new("mpirun");
    c.args(["--timeout", "300", "--oversubscribe", "--bind-to", "none"])
        .args(["-n", &n.to_string()])
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none");
    c
}

fn output(c: &mut Command) -> Output {
    let out = c.output().unwrap_or_else(|e| {
        panic!("cannot start {c:?}: {e} (install OpenMPI: libopenmpi-dev openmpi-bin)")
    });
    out
}

fn ok(c: &mut Command) -> Output {
    let out = output(c);
    assert!(
        out.status.success(),
        "{c:?} failed ({}):\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn serial(args: &[&str]) -> Output {
    ok(Command::new(BIN).args(args))
}

fn on_ranks(n: usize, args: &[&str]) -> Output {
    ok(mpirun(n).arg(BIN).args(args).arg("--mpi"))
}

/// (state hash, run hash, particles out, finished) of a run folder.
/// The serial run of `scene` (finished, more than 20 out) and its run on each of `ranks`
/// ranks end alike (folders in `dir`); the serial summary.
fn ranks_give_the_serial_bits(
    scene: &str,
    dir: &Path,
    ranks: &[usize],
    what: &str,
) -> (String, String, u64, bool) {
    let (_, want) = reference(scene, dir);
    assert!(want.3 && want.2 > 20, "{want:?}");
    for &n in ranks {
        let out_dir = dir.join(format!("ranks{n}"));
        on_ranks(
            n,
            &["run", scene, "--quiet", "--out", out_dir.to_str().unwrap()],
        );
        assert_eq!(summary(&out_dir), want, "{n} ranks vs serial, {what}");
    }
    want
}

fn summary(dir: &Path) -> (String, String, u64, bool) {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    (
        v["state_hash"].as_str().unwrap().to_string(),
        v["run_hash"].as_str().unwrap().to_string(),
        v["discharged_count"].as_u64().unwrap(),
        v["finished"].as_bool().unwrap(),
    )
}

/// The refreshes (migrations) and bytes per step rank `r` reports on stderr.
fn rank_line(out: &Output, r: usize) -> (u64, f64) {
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with(&format!("mpi rank {r} of")))
        .unwrap_or_else(|| panic!("no line of rank {r} in:\n{err}"));
    let word_before = |what: &str| -> f64 {
        let words: Vec<&str> = line.split_whitespace().collect();
        let k = words.iter().position(|w| w.starts_with(what)).unwrap();
        words[k - 1].parse().unwrap()
    };
    (word_before("refreshes") as u64, word_before("bytes"))
}

#[test]
fn one_to_four_ranks_give_the_serial_bits_and_write_once() {
    let dir = scratch("ranks");
    let scene = scene(&dir);
    let scene = scene.to_str().unwrap();
    let (reference, want) = reference(scene, &dir);
    assert!(want.3, "the serial run finished");
    assert!(
        want.2 > 20,
        "particles left through the orifice: {}",
        want.2
    );
    let csv = std::fs::read(reference.join("discharge.csv")).unwrap();
    for n in 1..=4 {
        let out_dir = dir.join(format!("ranks{n}"));
        let out = on_ranks(
            n,
            &["run", scene, "--quiet", "--out", out_dir.to_str().unwrap()],
        );
        assert_eq!(summary(&out_dir), want, "{n} ranks vs serial");
        assert_eq!(
            std::fs::read(out_dir.join("discharge.csv")).unwrap(),
            csv,
            "discharge.csv on {n} ranks"
        );
        // Rank 0 alone prints the summary line.
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(stdout.matches("state hash").count(), 1, "{stdout}");
        for r in 0..n {
            let (refreshes, bytes) = rank_line(&out, r);
            assert!(refreshes > 10, "rank {r} of {n}: {refreshes} refreshes");
            if n > 1 {
                assert!(bytes > 100.0, "rank {r} of {n} sent {bytes} bytes per step");
            }
        }
    }
}

#[test]
fn recycling_on_ranks_gives_the_serial_bits() {
    // Particles leaving through the orifice are put back at the top the same step: the
    // insertion is a collective, on a rank whose storage does not hold the id.
    let dir = scratch("recycle");
    let scene = scene_with(
        &dir,
        &[("duration = 0.15", "duration = 0.15\nrecycle = true")],
    );
    let scene = scene.to_str().unwrap();
    let (reference, want) = reference(scene, &dir);
    let recycled = |dir: &Path| -> u64 {
        let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v["recycled_count"].as_u64().unwrap()
    };
    assert!(recycled(&reference) > 20, "{}", recycled(&reference));
    for n in [2, 3] {
        let out_dir = dir.join(format!("ranks{n}"));
        on_ranks(
            n,
            &["run", scene, "--quiet", "--out", out_dir.to_str().unwrap()],
        );
        assert_eq!(summary(&out_dir), want, "{n} ranks vs serial, recycling");
        assert_eq!(recycled(&out_dir), recycled(&reference));
    }
}

#[test]
fn a_vibrated_bottom_on_ranks_gives_the_serial_bits_and_resumes_across() {
    // The bottom vibrates obliquely from the opening (1 mm at 20 Hz) as it turns: each
    // rank sets the translation, and the wall-driven list rebuilds stay collective.
    let dir = scratch("vibration");
    let scene = scene_with(
        &dir,
        &[(
            "[particles]",
            "[vibration]\namplitude = 0.001\nfrequency = 20.0\ndirection = [0.0, 0.6, 0.8]\n\n[particles]",
        )],
    );
    let scene = scene.to_str().unwrap();
    let want = ranks_give_the_serial_bits(scene, &dir, &[2, 4], "vibrated");
    // Interrupted on 3 ranks mid-discharge, resumed serially.
    let b = dir.join("mpi-then-serial");
    let b = b.to_str().unwrap();
    on_ranks(
        3,
        &["run", scene, "--quiet", "--max-steps", "3100", "--out", b],
    );
    assert!(!summary(Path::new(b)).3);
    serial(&["resume", b, "--quiet"]);
    assert_eq!(
        summary(Path::new(b)),
        want,
        "3 ranks, then serially, vibrated"
    );
}

#[test]
fn the_contact_law_slots_on_ranks_give_the_serial_bits() {
    // Hooke's spring, CDT rolling resistance and SJKR cohesion at once: each rank compiles
    // the same law into its pair pass and wall path, and the couples and attractions of
    // pairs across two ranks' slabs are summed on both sides alike.
    let dir = scratch("laws");
    let scene = scene_with(
        &dir,
        &[(
            "friction = 0.5\n",
            "friction = 0.5\nnormal = { model = \"hooke\", stiffness = 2000.0 }\n\
             rolling = { model = \"cdt\", friction = 0.1 }\n\
             cohesion = { model = \"sjkr\", energy_density = 2e4 }\n",
        )],
    );
    ranks_give_the_serial_bits(scene.to_str().unwrap(), &dir, &[2, 3], "Hooke + CDT + SJKR");
}

#[test]
fn the_crossed_tangential_springs_on_ranks_give_the_serial_bits() {
    // Hertz with a linear k_t, and Hooke with Mindlin's k_t under EPSD2 (whose rolling
    // stiffness k_t R_e² is then Mindlin's): each rank compiles the crossed instance. Two
    // ranks (the pairs across their slabs are what the law could get wrong; 3 ranks run
    // the same code for every other law above).
    for (name, folder, slots) in [
        (
            "Hertz + linear k_t",
            "hertz-linear",
            "tangential = { model = \"linear\", stiffness = 500.0 }\n",
        ),
        (
            "Hooke + Mindlin + EPSD2",
            "hooke-mindlin",
            "normal = { model = \"hooke\", stiffness = 2000.0 }\n\
             tangential = { model = \"mindlin\" }\n\
             rolling = { model = \"epsd2\", friction = 0.3 }\n",
        ),
    ] {
        let dir = scratch(folder);
        let scene = scene_with(
            &dir,
            &[("friction = 0.5\n", &format!("friction = 0.5\n{slots}"))],
        );
        ranks_give_the_serial_bits(scene.to_str().unwrap(), &dir, &[2], name);
    }
}

#[test]
fn a_rolling_spring_on_ranks_gives_the_serial_bits() {
    // EPSD2's torques are contact history: they travel with their particles' springs
    // between ranks (the wire carries them only where some is not zero).
    let dir = scratch("epsd2");
    let scene = scene_with(
        &dir,
        &[(
            "friction = 0.5\n",
            "friction = 0.5\nrolling = { model = \"epsd2\", friction = 0.3 }\n",
        )],
    );
    ranks_give_the_serial_bits(scene.to_str().unwrap(), &dir, &[2, 3], "EPSD2");
}

#[test]
fn a_turning_mesh_on_ranks_gives_the_serial_bits() {
    // The committed roof (144 triangles) over the orifice, turning with the bottom.
    let dir = scratch("mesh");
    let roof = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/meshes/roof.stl");
    std::fs::copy(&roof, dir.join("roof.stl")).unwrap();
    let scene = scene_with(
        &dir,
        &[(
            "[particles]",
            "[[meshes]]\nstl = \"roof.stl\"\nscale = 0.001\nturning = true\n\n[particles]",
        )],
    );
    let scene = scene.to_str().unwrap();
    ranks_give_the_serial_bits(scene, &dir, &[2, 3], "turning mesh");
}

#[test]
fn a_gate_removed_after_the_opening_on_ranks_gives_the_serial_bits() {
    // A plane 3 mm under the plate holds the outflow for 30 ms after the opening.
    let dir = scratch("gate");
    let scene = scene_with(
        &dir,
        &[(
            "[particles]",
            "[[planes]]\npoint = [0.0, 0.0, -0.003]\nnormal = [0.0, 0.0, 1.0]\nremove_after = 0.03\n\n[particles]",
        )],
    );
    let scene = scene.to_str().unwrap();
    ranks_give_the_serial_bits(scene, &dir, &[2, 3], "gate");
}

#[test]
fn a_periodic_slot_bin_on_ranks_gives_the_serial_bits() {
    // Slabs along z, the box along y: pairs across the periodic faces on every rank.
    let dir = scratch("bin");
    let scene = common::short_slot_bin(&dir);
    let scene = scene.to_str().unwrap();
    ranks_give_the_serial_bits(scene, &dir, &[2, 4], "periodic slot bin");
}

#[test]
fn checkpoints_cross_between_serial_and_mpi_both_ways() {
    let dir = scratch("resume");
    let scene = scene(&dir);
    let scene = scene.to_str().unwrap();
    let (_, want) = reference(scene, &dir);
    // Started serially, interrupted in the fill, resumed on 3 ranks.
    let a = dir.join("serial-then-mpi");
    let a = a.to_str().unwrap();
    serial(&["run", scene, "--quiet", "--max-steps", "1700", "--out", a]);
    assert!(!summary(Path::new(a)).3);
    on_ranks(3, &["resume", a, "--quiet"]);
    assert_eq!(summary(Path::new(a)), want, "serial, then 3 ranks");
    // Started on 2 ranks, interrupted in the discharge, resumed serially.
    let b = dir.join("mpi-then-serial");
    let b = b.to_str().unwrap();
    on_ranks(
        2,
        &["run", scene, "--quiet", "--max-steps", "3100", "--out", b],
    );
    assert!(!summary(Path::new(b)).3);
    serial(&["resume", b, "--quiet"]);
    assert_eq!(summary(Path::new(b)), want, "2 ranks, then serially");
}

#[test]
fn sigterm_to_mpirun_stops_every_rank_at_one_step_with_a_checkpoint() {
    // What Slurm does at a job's time limit: SIGTERM to mpirun, which forwards it to the
    // ranks; they agree on the step to stop after, rank 0 writes the checkpoint and the
    // summary, and the run resumes (here serially) to the uninterrupted bits. The
    // signal is sent at the first checkpoint (0.05 s). The spheres are recycled, so that
    // all 360 stay in the silo and every step after the signal costs what a full step
    // costs: 3 s of discharge are ≈ 4 s of one core after it. Without recycling the silo
    // drained to its dead zone in 0.4 s, a clog ended the run at 2 s, and ≈ 1 s of wall
    // time was left for the signal: on a loaded CI machine (other tests' ranks polling on
    // both cores) the run once finished first and read `finished: true`.
    let dir = scratch("sigterm");
    let scene = scene_with(
        &dir,
        &[("duration = 0.15", "duration = 3.0\nrecycle = true")],
    );
    let scene = scene.to_str().unwrap();
    let (_, want) = reference(scene, &dir);
    let out = dir.join("ranks");
    // The ranks' output is kept for a failure's message.
    let log = dir.join("ranks.log");
    let mut child = mpirun(2)
        .arg(BIN)
        .args(["run", scene, "--quiet", "--mpi", "--out"])
        .arg(&out)
        .stdout(std::fs::File::create(dir.join("ranks.out")).unwrap())
        .stderr(std::fs::File::create(&log).unwrap())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while !out.join("checkpoint.bin").exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "ended before a checkpoint"
        );
        assert!(start.elapsed().as_secs() < 300, "no checkpoint");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // The shell's own `kill` (a builtin: no procps needed).
    ok(Command::new("sh")
        .arg("-c")
        .arg(format!("kill -TERM {}", child.id())));
    let status = child.wait().unwrap();
    let stopped = summary(&out);
    assert!(
        !stopped.3,
        "the stopped run says it is finished: mpirun {status}, {:.2} s after the start; \
         stdout:\n{}\nstderr:\n{}",
        start.elapsed().as_secs_f64(),
        std::fs::read_to_string(dir.join("ranks.out")).unwrap_or_default(),
        std::fs::read_to_string(&log).unwrap_or_default()
    );
    assert_ne!(stopped.0, want.0, "stopped before the end");
    serial(&["resume", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(summary(&out), want, "SIGTERM on 2 ranks, then resumed");
}

#[test]
fn ranks_that_read_different_scenes_are_refused() {
    let dir = scratch("refused");
    let scene = scene(&dir);
    let other = dir.join("other.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&other, text.replacen("seed = 1", "seed = 2", 1)).unwrap();
    let out = dir.join("out");
    let mut c = mpirun(1);
    c.arg(BIN)
        .args(["run", scene.to_str().unwrap(), "--mpi", "--quiet", "--out"]);
    c.arg(&out).args([":", "-n", "1", BIN, "run"]).arg(&other);
    c.args(["--mpi", "--quiet", "--out"]).arg(&out);
    let o = output(&mut c);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "different scenes ran:\n{err}");
    assert!(
        err.contains("rank(s) [1] of 2 read another scene or state than rank 0"),
        "{err}"
    );
    assert!(!out.join("summary.json").exists());
    // --domains is for threads; with --mpi the ranks are the domains.
    let o = output(
        mpirun(2)
            .arg(BIN)
            .args(["run", "tiny", "--mpi", "--domains", "2", "--out"])
            .arg(&out),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("--domains 2: not with --mpi"), "{err}");
    // The coarse-graining samples every domain of one process: refused before anything
    // is written.
    let cg = dir.join("cg.toml");
    std::fs::write(&cg, format!("{text}\n[cg]\n")).unwrap();
    let cg_out = dir.join("cg-out");
    let o = output(
        mpirun(2)
            .arg(BIN)
            .args(["run", cg.to_str().unwrap(), "--mpi", "--quiet", "--out"])
            .arg(&cg_out),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("cg: a [cg] table is not supported on MPI ranks"),
        "{err}"
    );
    assert!(!cg_out.exists(), "a refused run left {}", cg_out.display());
}

#[test]
fn a_sweep_over_ranks_writes_the_results_of_one_machine() {
    let dir = scratch("sweep");
    let base = silodem::scene::TINY_SCENE
        .replacen("max_time = 0.6", "max_time = 0.6\nopening_time = 0.1", 1)
        .replacen("duration = 2.0", "duration = 0.1", 1)
        .replacen("plots = true", "plots = false", 1);
    std::fs::write(dir.join("base.toml"), base).unwrap();
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "name = \"ranks\"\nbase = \"base.toml\"\nparallel = 2\n[grid]\nseed = [1, 2, 3]\n\"rotation.frequency\" = [0.0, 1.0]\n",
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let one = dir.join("one");
    serial(&["sweep", file, "--quiet", "--out", one.to_str().unwrap()]);
    let want = std::fs::read_to_string(one.join("results.csv")).unwrap();
    assert_eq!(want.lines().count(), 7, "{want}");
    for n in [1, 3] {
        let out = dir.join(format!("ranks{n}"));
        let out = out.to_str().unwrap();
        let o = on_ranks(n, &["sweep", file, "--quiet", "--out", out]);
        let line = String::from_utf8_lossy(&o.stdout);
        assert!(
            line.contains("6 runs finished now, 0 already done"),
            "{line}"
        );
        let got = std::fs::read_to_string(Path::new(out).join("results.csv")).unwrap();
        assert_eq!(got, want, "{n} ranks");
        // Again: every run is found finished, none is redone.
        let o = on_ranks(n, &["sweep", file, "--quiet", "--out", out]);
        let line = String::from_utf8_lossy(&o.stdout);
        assert!(
            line.contains("0 runs finished now, 6 already done"),
            "{line}"
        );
    }
    // Share 2 of 2 over the ranks: the odd grid indices only.
    let out = dir.join("share");
    let out = out.to_str().unwrap();
    let o = on_ranks(
        2,
        &["sweep", file, "--quiet", "--shard", "2/2", "--out", out],
    );
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(
        line.contains("(share 2/2) on 2 ranks: 3 runs finished now"),
        "{line}"
    );
}
