//! Particle-steps per second of the packed paper silo: `cargo run --release -p
//! silodem-benches --example silo_speed -- N STEPS`.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(30144, |s| s.parse().unwrap());
    let steps: u64 = args.get(2).map_or(2000, |s| s.parse().unwrap());
    let mut w = silodem_benches::packed_silo(n, 1.0, 0.02);
    w.run(200).unwrap();
    let t0 = Instant::now();
    let b0 = w.neighbour_builds();
    w.run(steps).unwrap();
    let s = t0.elapsed().as_secs_f64();
    println!(
        "N = {}  steps = {steps}  {:.3} s  {:.3e} particle-steps/s  contacts = {}  pairs = {}  builds = {}",
        w.len(),
        s,
        (w.len() as f64 * steps as f64) / s,
        w.contact_count(),
        w.candidate_pairs().len(),
        w.neighbour_builds() - b0
    );
}
