//! Serial vs decomposed speed, measured in one run, on the packed paper silo
//! (`par_speed N STEPS DOMAINS...`) or on the state saved in a run folder
//! (`par_speed DIR STEPS DOMAINS...`, e.g. a default-scene run stopped mid-discharge):
//! `cargo run --release -p silodem-benches --example par_speed -- ARGS`.
//! Prints particle-steps/s per configuration, the speedup over serial, the load balance
//! and the share of time each rank spent computing and communicating, and how many of the domains'
//! candidate pairs hold a ghost (the pairs both sides of a cut compute, against the
//! serial run's list).

use silodem::parallel::Decomposed;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let source = args.get(1).cloned().unwrap_or_else(|| "30144".into());
    let steps: u64 = args.get(2).map_or(1000, |s| s.parse().unwrap());
    let domains: Vec<usize> = if args.len() > 3 {
        args[3..].iter().map(|s| s.parse().unwrap()).collect()
    } else {
        vec![2]
    };
    let mut base = match source.parse::<usize>() {
        Ok(n) => silodem_benches::packed_silo(n, 1.0, 0.0),
        Err(_) => silodem::run::Run::resume(std::path::Path::new(&source))
            .expect("a run folder with a checkpoint")
            .engine
            .snapshot()
            .into_owned(),
    };
    base.run(100).unwrap();
    let mut serial = base.clone();
    let t0 = Instant::now();
    serial.run(steps).unwrap();
    let ts = t0.elapsed().as_secs_f64();
    let rate_s = serial.len() as f64 * steps as f64 / ts;
    println!(
        "N = {}  steps = {steps}  serial: {ts:.3} s  {rate_s:.3e} particle-steps/s",
        serial.len()
    );
    for d in domains {
        let mut par = Decomposed::new(&base, d);
        let t0 = Instant::now();
        for _ in 0..steps {
            par.step().unwrap();
        }
        let tp = t0.elapsed().as_secs_f64();
        assert_eq!(
            par.state_hash(),
            serial.state_hash(),
            "decomposed run differs from serial"
        );
        let exch = silodem_benches::rank_shares(&par.times, tp);
        println!(
            "domains = {d}: {tp:.3} s  {:.3e} particle-steps/s  speedup {:.2}x  balance {:?}  refreshes {} (rebalances {})  share of the time per rank {exch:?}  (hash equal to serial)",
            serial.len() as f64 * steps as f64 / tp,
            ts / tp,
            par.balance(),
            par.refreshes,
            par.rebalances
        );
        let mut with_ghost = 0;
        let mut total = 0;
        for r in 0..par.domain_count() {
            let w = par.domain_world(r);
            let pairs = w.candidate_pairs();
            total += pairs.len();
            with_ghost += pairs
                .iter()
                .filter(|[i, j]| w.is_ghost(*i as usize) || w.is_ghost(*j as usize))
                .count();
        }
        let serial_pairs = serial.candidate_pairs().len();
        println!(
            "  candidate pairs: serial {serial_pairs}, domains {total} ({:+.1} %), of which \
             {with_ghost} hold a ghost ({:.1} % of the domains' pairs)",
            100.0 * (total as f64 / serial_pairs as f64 - 1.0),
            100.0 * with_ghost as f64 / total as f64
        );
    }
}
