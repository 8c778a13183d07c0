//! Particle-steps per second of the packed paper silo, with the deterministic fixed-point
//! accumulation and with plain float sums, measured in one run (alternating, best of
//! three), to give the cost of determinism:
//! `cargo run --release -p silodem-benches --example silo_speed -- N STEPS`.

use silodem_core::Accumulation;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(30144, |s| s.parse().unwrap());
    let steps: u64 = args.get(2).map_or(1000, |s| s.parse().unwrap());
    let mut best = [f64::INFINITY; 2];
    let mut info = String::new();
    for _round in 0..3 {
        for (k, mode) in [Accumulation::Fixed, Accumulation::Float]
            .into_iter()
            .enumerate()
        {
            let mut w = silodem_benches::packed_silo_mode(n, 1.0, 0.0, mode);
            w.run(100).unwrap();
            let b0 = w.neighbour_builds();
            let t0 = Instant::now();
            w.run(steps).unwrap();
            let s = t0.elapsed().as_secs_f64();
            best[k] = best[k].min(s);
            info = format!(
                "contacts = {}  candidate pairs = {}  builds = {}",
                w.contact_count(),
                w.candidate_pairs().len(),
                w.neighbour_builds() - b0
            );
        }
    }
    let rate = |s: f64| n as f64 * steps as f64 / s;
    println!(
        "N = {n}  steps = {steps}  fixed: {:.3e} particle-steps/s  float: {:.3e}  fixed/float time = {:.3}  ({info})",
        rate(best[0]),
        rate(best[1]),
        best[0] / best[1]
    );
}
