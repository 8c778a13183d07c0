//! Particle-step cost at 3 000 and 300 000 spheres with the same local structure: the
//! packed lattice of `packed_box` (cubic, 0.1 µm overlap, held by four planes and the
//! closed, still bottom, so every interior sphere keeps its six contacts) in similar boxes,
//! 14 × 14 × 15 = 2 940 and 65 × 65 × 71 = 299 975 spheres, deterministic accumulation.
//!
//! Both worlds are built once and run 100 warm-up steps; every timing then runs STEPS
//! steps on a copy of that state, 102 copies for the small box and one for the large, so
//! both sizes time the same steps of the same history and about the same particle-steps.
//! Alternating, best of ROUNDS; wall time and this thread's CPU time.
//! `cargo run --release -p silodem-benches --example scaling -- [STEPS] [ROUNDS]`

use silodem_core::{Accumulation, World};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let steps: u64 = args.get(1).map_or(200, |s| s.parse().unwrap());
    let rounds: usize = args.get(2).map_or(3, |s| s.parse().unwrap());
    let boxes = [[14usize, 14, 15], [65, 65, 71]];
    let sizes: Vec<usize> = boxes.iter().map(|b| b[0] * b[1] * b[2]).collect();
    let worlds: Vec<World> = boxes
        .iter()
        .map(|b| {
            let mut w = silodem_benches::packed_box(b[0], b[1], b[2], Accumulation::Fixed);
            w.run(100).unwrap();
            w
        })
        .collect();
    let mut best = [[f64::INFINITY; 2]; 2];
    let mut info = [String::new(), String::new()];
    let mut counts = [[0usize; 2]; 2];
    for _ in 0..rounds {
        for (k, &n) in sizes.iter().enumerate() {
            let copies = (sizes[1] as f64 / n as f64).round() as usize;
            let (mut wall, mut cpu) = (0.0, 0.0);
            for _ in 0..copies {
                let mut w = worlds[k].clone();
                let b0 = w.neighbour_builds();
                let c0 = thread_cpu();
                let t0 = Instant::now();
                w.run(steps).unwrap();
                wall += t0.elapsed().as_secs_f64();
                cpu += thread_cpu() - c0;
                let b = boxes[k];
                counts[k] = [w.contact_count(), w.candidate_pairs().len()];
                info[k] = format!(
                    "{} × {} × {}  {copies} × {steps} steps  contacts = {}  candidate pairs = {}  builds = {}  {} bytes/particle",
                    b[0],
                    b[1],
                    b[2],
                    counts[k][0],
                    counts[k][1],
                    w.neighbour_builds() - b0,
                    w.plan().bytes_per_particle()
                );
            }
            let per = 1e9 / (n as f64 * steps as f64 * copies as f64);
            best[k][0] = best[k][0].min(wall * per);
            best[k][1] = best[k][1].min(cpu * per);
        }
    }
    for (k, &n) in sizes.iter().enumerate() {
        let per = |c: usize| best[k][1] * n as f64 / c as f64;
        println!(
            "N = {n:>7}: {:.1} ns per particle-step wall, {:.1} CPU ({:.1} per contact, {:.1} per candidate pair)  ({})",
            best[k][0],
            best[k][1],
            per(counts[k][0]),
            per(counts[k][1]),
            info[k]
        );
    }
    println!(
        "cost ratio {} / {} per particle-step = {:.3} wall, {:.3} CPU (best of {rounds})",
        sizes[1],
        sizes[0],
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
