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
            stop: None,
        },
    )
    .expect("study runs");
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
