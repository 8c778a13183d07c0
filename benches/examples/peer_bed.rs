//! Fill and settle a silo of the paper's spheres with silodem and write the bed as a
//! LAMMPS data file for the peer comparison (`benches/peer/compare.sh`):
//! `cargo run --release -p silodem-benches --example peer_bed -- N R_C OUT.data`.
//!
//! Settling uses the default scene's softness (E = 3e7 Pa, dt = 2e-5 s; orifice plugged,
//! bottom still), then 6000 steps (env PEER_STIFF_STEPS) at E = 3e9 Pa, dt = 1e-6 s with
//! the velocities zeroed at each maximum of the kinetic energy, so that the timed runs
//! start from overlaps near their own stiffness's.

use silodem_benches::peer;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 4 {
        eprintln!("usage: peer_bed N R_C OUT.data");
        std::process::exit(2);
    }
    let n: usize = args[1].parse().expect("N");
    let rc: f64 = args[2].parse().expect("R_C");
    let stiff: u64 =
        std::env::var("PEER_STIFF_STEPS").map_or(6000, |s| s.parse().expect("PEER_STIFF_STEPS"));
    let t0 = Instant::now();
    let (bed, report) = peer::settle(n, rc, 1.5, stiff, &mut |m| eprintln!("{m}"));
    let wall = t0.elapsed().as_secs_f64();
    let comment = format!(
        "silodem settled bed, {n} spheres d = 5.8 mm in R_c = {rc} m (soft settling {:.2} s simulated, \
         mean KE {:.1e} J; stiff relaxation max overlap/r {:.1e})",
        report.time, report.mean_ke, report.stiff_overlap
    );
    std::fs::write(&args[3], peer::lammps_data(&bed, rc, &comment)).expect("write bed");
    let top = bed.iter().map(|p| p.position.z).fold(0.0, f64::max);
    println!(
        "bed: N = {n}  R_c = {rc} m  top = {top:.4} m  settled {:.2} s simulated in {wall:.0} s wall  -> {}",
        report.time, args[3]
    );
}
