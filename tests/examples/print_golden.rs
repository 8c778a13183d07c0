//! Print the golden state hashes the current kernel gives, in the syntax of
//! `silodem_tests::golden::EXPECTED`, and whether each matches the committed table.
//!
//! `cargo run -p silodem-tests --example print_golden` (any profile gives the same bits;
//! `--release` is quicker). Re-blessing after a deliberate physics change means pasting
//! this output over `EXPECTED` in `tests/src/golden.rs`: see `docs/reproducibility.md`.

use silodem_tests::golden;
use std::time::Instant;

fn main() {
    let mut table = String::from("pub const EXPECTED: &[(&str, &[(u64, u64)])] = &[\n");
    let mut changed = 0;
    for (name, mut world) in golden::scenes() {
        let t0 = Instant::now();
        let (hashes, contact_steps) =
            golden::checkpoint_hashes(&mut world, golden::checkpoints(name));
        let committed = golden::EXPECTED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, h)| *h);
        let verdict = match committed {
            Some(h) if h == hashes.as_slice() => "matches the committed table",
            Some(_) => {
                changed += 1;
                "DIFFERS from the committed table"
            }
            None => {
                changed += 1;
                "not in the committed table"
            }
        };
        eprintln!(
            "{name}: {} particles, {} steps, {contact_steps} contact-steps, {:.2} s: {verdict}",
            world.len(),
            world.steps(),
            t0.elapsed().as_secs_f64()
        );
        table.push_str(&golden::format_row(name, &hashes));
    }
    table.push_str("];");
    println!("{table}");
    eprintln!("{changed} scene(s) differ from tests/src/golden.rs");
}
