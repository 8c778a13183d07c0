//! Sweeps: a grid over scene fields, resumable — a sweep killed mid-way and restarted
//! completes without redoing or losing finished runs.

use silodem::scene::TINY_SCENE;
use silodem::sweep::{jobs, load, run_sweep, Shard, SweepOptions};
use std::sync::atomic::{AtomicBool, Ordering};

#[test]
fn a_stopped_sweep_restarts_without_redoing_finished_runs() {
    let dir = std::env::temp_dir().join(format!("silodem-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let base = TINY_SCENE
        .replacen("duration = 2.0", "duration = 0.3", 1)
        .replacen("plots = true", "plots = false", 1);
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"test\"\nbase = \"base.toml\"\nparallel = 2\n[grid]\n\"silo.orifice_diameter\" = [0.0348, 0.029]\nseed = [1, 2]\n",
    )
    .unwrap();
    let spec = load(&dir.join("sweep.toml")).unwrap();
    let all = jobs(&spec, &dir).unwrap();
    assert_eq!(all.len(), 4);
    assert!(
        all.iter().any(|j| j.name == "seed=2_D=0.029"),
        "{:?}",
        all.iter().map(|j| &j.name).collect::<Vec<_>>()
    );
    let out = dir.join("out");

    // First session: stop as soon as one run has finished (the others are cut short).
    let stop = AtomicBool::new(false);
    let on_finished = |_: &str| stop.store(true, Ordering::SeqCst);
    let first = run_sweep(
        &spec,
        &dir,
        &out,
        &SweepOptions {
            stop: Some(&stop),
            on_finished: Some(&on_finished),
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!first.ran.is_empty(), "{first:?}");
    assert!(!first.unfinished.is_empty(), "{first:?}");
    let stamp = |name: &str| {
        std::fs::metadata(out.join("runs").join(name).join("summary.json"))
            .unwrap()
            .modified()
            .unwrap()
    };
    let before: Vec<_> = first.ran.iter().map(|n| stamp(n)).collect();

    // Second session: finishes the rest, skips what was done.
    let second = run_sweep(
        &spec,
        &dir,
        &out,
        &SweepOptions {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    for n in &first.ran {
        assert!(second.skipped.contains(n), "{n} was redone: {second:?}");
    }
    assert_eq!(second.skipped.len() + second.ran.len(), 4, "{second:?}");
    assert!(second.unfinished.is_empty());
    let after: Vec<_> = first.ran.iter().map(|n| stamp(n)).collect();
    assert_eq!(before, after, "a finished run's outputs were rewritten");
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    let head = csv.lines().next().unwrap();
    for col in [
        "flow_rate_ci95_kg_per_s",
        "clogs",
        "kinetic_pressure_orifice_pa",
        "volume_fraction_orifice_centre",
        "permanent_clog_time_s",
    ] {
        assert!(head.split(',').any(|c| c == col), "{col} missing: {head}");
    }

    // The report reads the runs back: a row per (D, f), the figures, the claims table.
    let md = silodem::sweep::report::write_report(&out).unwrap();
    assert!(md.contains("| 34.80 | 6.00 | 0 | 2 |"), "{md}");
    assert!(md.contains("The paper's claims against this sweep"), "{md}");
    for f in ["q_vs_d.png", "q_ratio_vs_f.png", "m_t_f0.png"] {
        assert!(out.join("plots").join(f).exists(), "{f}");
    }

    // An interrupted run continued from its checkpoint ends as if never interrupted.
    let cut = &first.unfinished[0];
    let resumed: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs").join(cut).join("summary.json")).unwrap(),
    )
    .unwrap();
    let job = all.iter().find(|j| &j.name == cut).unwrap();
    let fresh_dir = dir.join("fresh");
    let mut fresh = silodem::run::Run::start(
        silodem::scene::Scene::parse(&job.scene_toml).unwrap(),
        &job.scene_toml,
        &fresh_dir,
    )
    .unwrap();
    let s = fresh
        .advance(&silodem::run::RunOptions {
            quiet: true,
            stop: None,
            max_steps: None,
        })
        .unwrap();
    assert_eq!(resumed["state_hash"].as_str().unwrap(), s.state_hash);
}

/// The tiny scene cut short for sweeps (0.3 s of discharge, no plots).
fn short_tiny() -> String {
    TINY_SCENE
        .replacen("duration = 2.0", "duration = 0.3", 1)
        .replacen("plots = true", "plots = false", 1)
}

#[test]
fn runs_sharing_a_fill_branch_from_one_bed_and_end_as_if_done_alone() {
    let dir = std::env::temp_dir().join(format!("silodem-branch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), short_tiny()).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"branch\"\nbase = \"base.toml\"\nparallel = 2\n[grid]\n\"silo.orifice_diameter\" = [0.0348, 0.029]\n\"rotation.frequency\" = [0.0, 1.0]\n",
    )
    .unwrap();
    let spec = load(&dir.join("sweep.toml")).unwrap();
    let all = jobs(&spec, &dir).unwrap();
    let out = dir.join("out");
    let r = run_sweep(
        &spec,
        &dir,
        &out,
        &SweepOptions {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.ran.len(), 4, "{r:?}");
    // One fill for the four runs (orifice and rotation from the opening are not seen
    // by the fill), settled once: three fills saved.
    assert_eq!((r.fill.beds, r.fill.branched), (1, 4), "{r:?}");
    assert!(r.fill.saved_wall_s > 0.0 && r.fill.saved_particle_steps > 0.0);
    let beds: Vec<_> = std::fs::read_dir(out.join("beds")).unwrap().collect();
    assert_eq!(beds.len(), 1);
    let bed = beds[0].as_ref().unwrap().path();
    assert!(bed.join("bed.json").exists() && bed.join("checkpoint.bin").exists());

    // A branched run ends with the state hash and run hash of the same run done alone
    // (the smaller orifice with rotation, and the larger one without).
    for name in ["f=1.0_D=0.029", "f=0.0_D=0.0348"] {
        let job = all.iter().find(|j| j.name == name).unwrap();
        let branched: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("runs").join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        let mut alone = silodem::run::Run::start(
            silodem::scene::Scene::parse(&job.scene_toml).unwrap(),
            &job.scene_toml,
            &dir.join("alone").join(name),
        )
        .unwrap();
        let s = alone
            .advance(&silodem::run::RunOptions {
                quiet: true,
                stop: None,
                max_steps: None,
            })
            .unwrap();
        assert_eq!(
            branched["state_hash"].as_str().unwrap(),
            s.state_hash,
            "{name}"
        );
        assert_eq!(branched["run_hash"].as_str().unwrap(), s.run_hash, "{name}");
        assert!(s.discharged_count > 0, "{name}: nothing came out");
    }

    // A second session redoes nothing and reports the same sharing.
    let again = run_sweep(
        &spec,
        &dir,
        &out,
        &SweepOptions {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(again.skipped.len(), 4);
    assert_eq!(again.fill, r.fill);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_fill_key_follows_what_the_fill_reads() {
    use silodem::run::fill::fill_key;
    use silodem::scene::Scene;
    let key = |edit: &dyn Fn(&mut Scene)| {
        let mut s = Scene::parse(TINY_SCENE).unwrap();
        edit(&mut s);
        fill_key(&s).unwrap()
    };
    let base = key(&|_| {});
    // Not read by the fill: the orifice (plugged), the rotation from the opening, the
    // discharge, the M(t) interval, the name.
    assert_eq!(base, key(&|s| s.silo.orifice_diameter = 0.029));
    assert_eq!(base, key(&|s| s.rotation.frequency = 1.0));
    assert_eq!(base, key(&|s| s.discharge.duration = 9.0));
    assert_eq!(base, key(&|s| s.output.sample_interval = 0.02));
    assert_eq!(base, key(&|s| s.name = "other".into()));
    // Read by it.
    assert_ne!(base, key(&|s| s.seed = 2));
    assert_ne!(base, key(&|s| s.particles.count = 300));
    assert_ne!(base, key(&|s| s.silo.radius = 0.031));
    assert_ne!(base, key(&|s| s.materials[0].density = 2500.0));
    assert_ne!(base, key(&|s| s.fill.max_time = 0.5));
    assert_ne!(base, key(&|s| s.time.dt = 4e-5));
    assert_ne!(
        base,
        key(&|s| {
            s.rotation.frequency = 1.0;
            s.rotation.during_fill = true;
        })
    );
}

#[test]
fn a_bed_stopped_mid_fill_resumes_and_branches_to_the_runs_hash() {
    use silodem::run::{Run, RunOptions};
    use silodem::scene::Scene;
    let dir = std::env::temp_dir().join(format!("silodem-bed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut scene = Scene::parse(&short_tiny()).unwrap();
    scene.output.checkpoint_interval = 0.1;
    scene.silo.orifice_diameter = 0.029;
    scene.rotation.frequency = 0.5;
    let text = scene.to_toml();
    let opts = |max_steps| RunOptions {
        quiet: true,
        stop: None,
        max_steps,
    };
    // Settle the bed in two sessions: stopped mid-fill, then resumed from its checkpoint.
    let fill = scene.fill_scene();
    let bed = dir.join("bed");
    let mut first = Run::start(fill.clone(), &fill.to_toml(), &bed).unwrap();
    assert_eq!(first.settle_bed(&opts(Some(2000))).unwrap(), None);
    let mut again = Run::resume(&bed).unwrap();
    let (wall, particle_steps) = again.settle_bed(&opts(None)).unwrap().expect("ready");
    assert!(wall > 0.0 && particle_steps > 2000.0 * 360.0);
    // Settling a ready bed again does nothing.
    let mut ready = Run::resume(&bed).unwrap();
    assert!(ready.settle_bed(&opts(None)).unwrap().is_some());
    assert_eq!(ready.engine.steps(), again.engine.steps());

    let mut branched = Run::branch(&bed, scene.clone(), &text, &dir.join("branched")).unwrap();
    let b = branched.advance(&opts(None)).unwrap();
    let mut alone = Run::start(scene.clone(), &text, &dir.join("alone")).unwrap();
    let a = alone.advance(&opts(None)).unwrap();
    assert_eq!((b.state_hash, b.run_hash), (a.state_hash, a.run_hash));

    // A bed of another fill is refused, naming the bed.
    let mut other = scene.clone();
    other.seed = 2;
    let err = Run::branch(&bed, other.clone(), &other.to_toml(), &dir.join("other"))
        .err()
        .expect("refused")
        .to_string();
    assert!(err.contains("settled for another fill"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_with_a_fill_of_their_own_run_beside_the_beds() {
    let dir = std::env::temp_dir().join(format!("silodem-mixed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), short_tiny()).unwrap();
    // Rotating during the fill makes the fill depend on f: (during_fill, f) = (false, 0)
    // and (false, 1) share a bed, (true, 0) and (true, 1) fill on their own.
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"mixed\"\nbase = \"base.toml\"\nparallel = 2\n[grid]\n\"rotation.during_fill\" = [false, true]\n\"rotation.frequency\" = [0.0, 1.0]\n",
    )
    .unwrap();
    let spec = load(&dir.join("sweep.toml")).unwrap();
    let out = dir.join("out");
    let r = run_sweep(
        &spec,
        &dir,
        &out,
        &SweepOptions {
            quiet: true,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.ran.len(), 4, "{r:?}");
    assert_eq!((r.fill.beds, r.fill.branched), (1, 2), "{r:?}");
    let hash = |name: &str| {
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("runs").join(name).join("summary.json")).unwrap(),
        )
        .unwrap();
        s["state_hash"].as_str().unwrap().to_string()
    };
    // f = 0 with and without `during_fill` is the same run (nothing rotates).
    assert_eq!(
        hash("during_fill=false_f=0.0"),
        hash("during_fill=true_f=0.0")
    );
    assert_ne!(
        hash("during_fill=false_f=1.0"),
        hash("during_fill=true_f=1.0")
    );
}

#[test]
fn the_shards_of_a_grid_together_write_the_unsharded_results() {
    let dir = std::env::temp_dir().join(format!("silodem-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // Short runs: the orifice opens at 0.1 s, the discharge lasts 0.1 s.
    let base = TINY_SCENE
        .replacen("max_time = 0.6", "max_time = 0.6\nopening_time = 0.1", 1)
        .replacen("duration = 2.0", "duration = 0.1", 1)
        .replacen("plots = true", "plots = false", 1);
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(
        dir.join("sweep.toml"),
        "name = \"shards\"\nbase = \"base.toml\"\nparallel = 2\n[grid]\nseed = [1, 2, 3]\n\"rotation.frequency\" = [0.0, 1.0]\n",
    )
    .unwrap();
    let spec = load(&dir.join("sweep.toml")).unwrap();
    let names: Vec<String> = jobs(&spec, &dir)
        .unwrap()
        .into_iter()
        .map(|j| j.name)
        .collect();
    assert_eq!(names.len(), 6);
    let opts = |shard: Option<&str>| SweepOptions {
        quiet: true,
        shard: shard.map(|s| Shard::parse(s).unwrap()),
        ..Default::default()
    };
    let whole = dir.join("whole");
    run_sweep(&spec, &dir, &whole, &opts(None)).unwrap();
    let want = std::fs::read_to_string(whole.join("results.csv")).unwrap();
    assert_eq!(want.lines().count(), 7, "{want}");

    // Three shards into one folder, as the tasks of a job array would.
    let sharded = dir.join("sharded");
    // Runs finish in any order: compare the sets.
    let sorted = |mut v: Vec<String>| {
        v.sort();
        v
    };
    let share = |a: usize, b: usize| sorted(vec![names[a].clone(), names[b].clone()]);
    let first = run_sweep(&spec, &dir, &sharded, &opts(Some("1/3"))).unwrap();
    assert_eq!(sorted(first.ran), share(0, 3));
    let partial = std::fs::read_to_string(sharded.join("results.csv")).unwrap();
    assert_eq!(partial.lines().count(), 3, "{partial}");
    let third = run_sweep(&spec, &dir, &sharded, &opts(Some("3/3"))).unwrap();
    assert_eq!(sorted(third.ran), share(2, 5));
    let second = run_sweep(&spec, &dir, &sharded, &opts(Some("2/3"))).unwrap();
    assert_eq!(sorted(second.ran), share(1, 4));
    assert_eq!(
        std::fs::read_to_string(sharded.join("results.csv")).unwrap(),
        want
    );
    // A shard whose runs are done redoes nothing.
    let again = run_sweep(&spec, &dir, &sharded, &opts(Some("2/3"))).unwrap();
    assert!(
        again.ran.is_empty() && again.skipped.len() == 2,
        "{again:?}"
    );

    // A bad share is bad input naming the value and the range.
    let e = silodem::commands::sweep::sweep(&silodem::commands::sweep::SweepArgs {
        file: dir.join("sweep.toml"),
        out: Some(dir.join("never")),
        parallel: None,
        quiet: true,
        shard: Some("4/3".into()),
        mpi: false,
    })
    .unwrap_err();
    assert_eq!(e.exit_code(), 2);
    assert_eq!(
        e.to_string(),
        "error: --shard 4/3: K = 4 is outside 1..=3 (K/N: 1 ≤ K ≤ N)"
    );
    assert!(!dir.join("never").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
