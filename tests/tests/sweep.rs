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
