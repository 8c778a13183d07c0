//! silodem's side of the peer comparison (`benches/peer/compare.sh`): read a bed written
//! by `peer_bed` (LAMMPS data file), open the D = 20 mm orifice, turn the bottom at 1 Hz,
//! E = 3e9 Pa, ν = 0.3, e_n = 0.9, μ = 0.5, dt = 1e-6 s; run WARMUP steps, then time
//! STEPS steps; one run per mode given (fixed: the deterministic accumulation, float:
//! plain f64 sums; `fixed:W` or `float:W` evaluate at most W pair contacts at once, 1, 2
//! or 4, instead of the widest the processor has); `law:NAME` first puts every run under
//! that contact law (`hertz`, `cdt`, `sjkr`, `epsd2`: `peer::law_named`); `domains:D` (after
//! it, if both) times the steps in D domains, one thread each (`silodem::parallel::Decomposed`,
//! whose state hash is checked against the serial run's after the timed steps). Nothing is
//! removed: particles below the orifice keep falling.
//! Prints wall time and this thread's CPU time (`/proc/thread-self/schedstat`; in domains,
//! the whole process's, `/proc/self/stat`, in clock ticks) of the timed steps, candidate
//! pairs, pair contacts and wall contacts at the end (in domains, the serial run's).
//! `cargo run --release -p silodem-benches --example peer_speed -- BED.data R_C STEPS WARMUP [law:NAME] [domains:D] [fixed[:W]] [float[:W]]`

use silodem_benches::peer;
use silodem_core::Accumulation;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 5 {
        eprintln!("usage: peer_speed BED.data R_C STEPS WARMUP [fixed[:W]] [float[:W]]");
        std::process::exit(2);
    }
    let text = std::fs::read_to_string(&args[1]).expect("read bed");
    let bed = peer::read_bed(&text).expect("parse bed");
    let rc: f64 = args[2].parse().expect("R_C");
    let steps: u64 = args[3].parse().expect("STEPS");
    let warmup: u64 = args[4].parse().expect("WARMUP");
    let mut rest: Vec<&str> = args[5..].iter().map(|s| s.as_str()).collect();
    let law = match rest.first().and_then(|s| s.strip_prefix("law:")) {
        Some(name) => {
            let law = peer::law_named(name).expect("law:NAME with NAME hertz, cdt, sjkr or epsd2");
            rest.remove(0);
            law
        }
        None => silodem_core::ContactLaw::default(),
    };
    let domains = match rest.first().and_then(|s| s.strip_prefix("domains:")) {
        Some(d) => {
            let d: usize = d.parse().expect("domains:D with D a count");
            rest.remove(0);
            d
        }
        None => 1,
    };
    let modes: Vec<&str> = if rest.is_empty() {
        vec!["fixed", "float"]
    } else {
        rest
    };
    for name in modes {
        let (mode_name, width) = match name.split_once(':') {
            Some((m, w)) => (m, Some(w.parse::<usize>().expect("lane width W in MODE:W"))),
            None => (name, None),
        };
        let mode = match mode_name {
            "fixed" => Accumulation::Fixed,
            "float" => Accumulation::Float,
            other => panic!("unknown mode {other} (fixed or float, optionally :W)"),
        };
        let setup = peer::Setup {
            law,
            ..peer::Setup::timed(rc, mode)
        };
        let mut w = setup.world(&bed, 2.8);
        let lanes = w.pair_law_lanes(width.unwrap_or(usize::MAX));
        w.run(warmup).expect("warm-up");
        let b0 = w.neighbour_builds();
        let (s, cpu) = if domains > 1 {
            let mut par = silodem::parallel::Decomposed::new(&w, domains);
            let c0 = process_cpu();
            let t0 = Instant::now();
            for _ in 0..steps {
                par.step().expect("timed steps");
            }
            let s = t0.elapsed().as_secs_f64();
            let cpu = process_cpu() - c0;
            let shares = silodem_benches::rank_shares(&par.times, s);
            let costs: Vec<(usize, u64)> = (0..par.domain_count())
                .map(|r| {
                    let d = par.domain_world(r);
                    (d.owned_count(), d.owned_cost())
                })
                .collect();
            eprintln!(
                "domains = {domains}: balance {:?}, (owned, cost) {costs:?}, refreshes {}, rebalances {}, {shares:?}",
                par.balance(),
                par.refreshes,
                par.rebalances
            );
            // The serial run of the same steps, untimed: its counts below, and its hash.
            w.run(steps).expect("serial steps");
            assert_eq!(
                par.state_hash(),
                w.state_hash(),
                "domains differ from serial"
            );
            (s, cpu)
        } else {
            let c0 = thread_cpu();
            let t0 = Instant::now();
            w.run(steps).expect("timed steps");
            (t0.elapsed().as_secs_f64(), thread_cpu() - c0)
        };
        let n = w.len();
        let pairs = w.candidate_pairs().len();
        let pc = peer::pair_contacts(&w);
        let per_step = s / steps as f64 * 1e9;
        println!(
            "silodem {name}: N = {n}  steps = {steps}  time = {s:.4} s  cpu = {cpu:.4} s  \
             psteps/s = {:.3e}  pairs = {pairs}  contacts = {pc}  wall_contacts = {}  builds = {}  \
             ns/pair = {:.1}  ns/contact = {:.1}  bytes/particle = {:.0}  lanes = {lanes}",
            n as f64 * steps as f64 / s,
            w.contact_count() - pc,
            w.neighbour_builds() - b0,
            per_step / pairs as f64,
            per_step / pc as f64,
            w.state_bytes_per_particle()
        );
    }
}

/// This process's user + system time, s, every thread (Linux `/proc/self/stat`, in clock
/// ticks of 1/100 s; NaN elsewhere).
fn process_cpu() -> f64 {
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            // The fields after the command's closing parenthesis: utime and stime are the
            // 12th and 13th of them.
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / 100.0)
        })
        .unwrap_or(f64::NAN)
}

/// This thread's time on a CPU, s (Linux `/proc/thread-self/schedstat`; NaN elsewhere).
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}
