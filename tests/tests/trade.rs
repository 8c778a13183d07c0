//! The speed–accuracy study's measurements (without its discharges, which are a
//! `silodem trade` command): refusals at the planner's bound, and errors that fall as the
//! step shrinks.

use silodem::trade::{run_trade, TradeOptions, RESTITUTION};

#[test]
fn errors_fall_with_the_step_and_too_large_a_step_is_refused() {
    let out = std::env::temp_dir().join(format!("silodem-trade-{}", std::process::id()));
    let t = run_trade(
        &out,
        &TradeOptions {
            youngs: vec![3e7],
            divisors: vec![10.0, 25.0, 50.0, 200.0],
            discharges: false,
            parallel: Some(1),
            quiet: true,
            model_steps: 500,
            ..TradeOptions::default()
        },
    )
    .expect("study runs");
    // Each contact model's cost on one pile: Hertz's ratio to itself is 1, every rate
    // positive and finite, every pile has contacts, and the table names each model.
    let names: Vec<_> = t.models.iter().map(|m| m.name).collect();
    assert_eq!(
        names,
        [
            "hertz",
            "hooke",
            "hertz_cdt",
            "hertz_sjkr",
            "hertz_epsd2",
            "hertz_linear",
            "hooke_mindlin"
        ]
    );
    assert_eq!(t.models[0].time_ratio, 1.0);
    for m in &t.models {
        assert!(m.rate.is_finite() && m.rate > 0.0, "{m:?}");
        assert!(m.time_ratio.is_finite() && m.time_ratio > 0.0, "{m:?}");
        assert!(m.contacts > 100, "{m:?}");
    }
    let md = t.markdown();
    assert!(md.contains("What each contact model costs"), "{md}");
    assert!(
        md.contains("| hertz_sjkr | Hertz–Mindlin + SJKR cohesion"),
        "{md}"
    );
    assert_eq!(t.models_csv().lines().count(), 8);
    // k = 10 exceeds 0.2 t_Rayleigh at 3e7 Pa: refused, and dt_max measured instead.
    let refused: Vec<_> = t.points.iter().filter(|p| p.refused.is_some()).collect();
    assert_eq!(refused.len(), 1, "{:?}", t.points);
    assert!(refused[0].divisor == 10.0);
    assert!(refused[0].refused.as_ref().unwrap().contains("dt_max"));
    assert!(refused[0].restitution.is_none());
    let run: Vec<_> = t.points.iter().filter(|p| p.refused.is_none()).collect();
    assert_eq!(run.len(), 4);
    assert!(run[0].at_bound && (run[0].dt - run[0].dt_max).abs() == 0.0);
    // Largest step first: the errors shrink as dt does.
    for w in run.windows(2) {
        assert!(w[1].dt < w[0].dt);
        let (a, b) = (
            w[0].restitution_error().unwrap(),
            w[1].restitution_error().unwrap(),
        );
        assert!(b < a, "restitution error {a} -> {b}");
        let (a, b) = (w[0].energy_drift.unwrap(), w[1].energy_drift.unwrap());
        assert!(b < a, "energy drift {a} -> {b}");
    }
    // At the bound the collision is still within 1 % of e_n = 0.9, and 50 steps per
    // contact get it within 0.1 %.
    assert!(run[0].restitution_error().unwrap() < 0.01);
    let k50 = run.iter().find(|p| p.divisor == 50.0).unwrap();
    assert!(
        k50.restitution_error().unwrap() < 1e-3,
        "{:?}",
        k50.restitution
    );
    assert!((k50.restitution.unwrap() - RESTITUTION).abs() < 1e-3);
    // The largest overlap of a 1 m/s collision is below Hertz's elastic value (e_n < 1)
    // and does not depend on dt.
    let elastic = silodem::validate::pair_hertz_overlap(3e7, 1.0) / 0.0058;
    for p in &run {
        let o = p.collision_overlap.unwrap();
        assert!(o < elastic && o > 0.8 * elastic, "{o} vs {elastic}");
    }
    let md = t.markdown();
    assert!(md.contains("refused"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn seeds_and_a_longer_window_give_one_q_per_point_from_every_seed() {
    let out = std::env::temp_dir().join(format!("silodem-trade-seeds-{}", std::process::id()));
    let opts = TradeOptions {
        youngs: vec![3e6],
        divisors: vec![25.0],
        duration: 0.6,
        seeds: 3,
        parallel: Some(2),
        quiet: true,
        ..TradeOptions::default()
    };
    let t = run_trade(&out, &opts).expect("study runs");
    let p = &t.points[0];
    assert_eq!(p.discharges.len(), 3);
    // Each seed is its own discharge (its own fill and recycling draws) of the asked
    // length, in its own folder; seed 1 keeps the one-seed study's folder name.
    let hashes: Vec<&str> = p.discharges.iter().map(|s| s.state_hash.as_str()).collect();
    assert!(
        hashes[0] != hashes[1] && hashes[1] != hashes[2],
        "{hashes:?}"
    );
    for seed in 1..=3u32 {
        let scene = std::fs::read_to_string(out.join("runs").join(p.name(seed)).join("scene.toml"))
            .expect("scene of each seed");
        assert!(scene.contains(&format!("seed = {seed}\n")), "{scene}");
        assert!(scene.contains("duration = 0.6\n"), "{scene}");
    }
    assert_eq!(p.name(1), "Y=3e6_k=25");
    // Q is the seeds' mean; its interval adds theirs in quadrature.
    let qs: Vec<(f64, f64)> = p
        .discharges
        .iter()
        .map(|s| {
            (
                s.flow_rate_kg_per_s.unwrap(),
                s.flow_rate_ci95_kg_per_s.unwrap(),
            )
        })
        .collect();
    let (q, c) = p.q().expect("Q");
    assert_eq!(q, qs.iter().map(|x| x.0).sum::<f64>() / 3.0);
    let quadrature = qs.iter().map(|x| x.1 * x.1).sum::<f64>().sqrt() / 3.0;
    assert!((c - quadrature).abs() <= 1e-15 * quadrature);
    let scatter = p.q_seed_scatter().expect("three seeds have a scatter");
    assert!(scatter > 0.0);
    let md = t.markdown();
    assert!(md.contains("Q of each point over its seeds"), "{md}");
    assert!(t.csv().lines().nth(1).unwrap().contains(&hashes.join(" ")));
    // Resumable: a second call redoes no discharge.
    let again = run_trade(&out, &opts).expect("study runs again");
    assert_eq!(
        again.points[0].discharges[2].wall_time_s,
        p.discharges[2].wall_time_s
    );
    let _ = std::fs::remove_dir_all(&out);
}
