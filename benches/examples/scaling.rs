//! Particle-step cost at 3 000 and 300 000 spheres with the same local structure: the
//! packed lattice of `packed_cylinder` (cubic, 0.1 µm overlap) in geometrically similar
//! silos (R_c = 4 cm and 4 cm × 100^(1/3) = 18.57 cm, bed height ≈ 3.4 R_c and 3.0 R_c),
//! bottom closed and turning at 1 Hz, deterministic accumulation.
//!
//! Both worlds are built once and run 100 warm-up steps; every timing then runs STEPS
//! steps on a copy of that state, 100 copies for 3 000 spheres and one for 300 000, so
//! both sizes time the same steps of the same history and the same particle-step count.
//! Alternating, best of ROUNDS; wall time and this thread's CPU time.
//! `cargo run --release -p silodem-benches --example scaling -- [STEPS] [ROUNDS]`

use silodem_core::{Accumulation, World};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).map_or(200, |s| s.parse().unwrap());
    let rounds: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let sizes = [(3_000usize, 0.04), (300_000, 0.04 * 100f64.powf(1.0 / 3.0))];
    let worlds: Vec<World> = sizes
        .iter()
        .map(|&(n, rc)| {
            let mut w = silodem_benches::packed_cylinder(n, rc, 1.0, 0.0, Accumulation::Fixed);
            w.run(100).unwrap();
            w
        })
        .collect();
    let mut best = [[f64::INFINITY; 2]; 2];
    let mut info = [String::new(), String::new()];
    for _ in 0..rounds {
        for (k, &(n, rc)) in sizes.iter().enumerate() {
            let copies = 300_000 / n;
            let (mut wall, mut cpu) = (0.0, 0.0);
            for _ in 0..copies {
                let mut w = worlds[k].clone();
                let b0 = w.neighbour_builds();
                let c0 = thread_cpu();
                let t0 = Instant::now();
                w.run(steps).unwrap();
                wall += t0.elapsed().as_secs_f64();
                cpu += thread_cpu() - c0;
                info[k] = format!(
                    "R_c = {rc:.4} m  {copies} × {steps} steps  contacts = {}  candidate pairs = {}  builds = {}  {} bytes/particle",
                    w.contact_count(),
                    w.candidate_pairs().len(),
                    w.neighbour_builds() - b0,
                    w.plan().bytes_per_particle()
                );
            }
            let per = 1e9 / (n as f64 * steps as f64 * copies as f64);
            best[k][0] = best[k][0].min(wall * per);
            best[k][1] = best[k][1].min(cpu * per);
        }
    }
    for (k, &(n, _)) in sizes.iter().enumerate() {
        println!(
            "N = {n:>7}: {:.1} ns per particle-step wall, {:.1} CPU  ({})",
            best[k][0], best[k][1], info[k]
        );
    }
    println!(
        "cost ratio 300 000 / 3 000 = {:.3} wall, {:.3} CPU (best of {rounds})",
        best[1][0] / best[0][0],
        best[1][1] / best[0][1]
    );
}

/// This thread's time on a CPU, s (Linux `/proc/thread-self/schedstat`; NaN elsewhere).
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}
