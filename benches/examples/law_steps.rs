//! Steps of the criterion `law` group's scene (the 3 000-sphere packed silo, R_c = 95 mm,
//! bottom at 1 Hz) under one contact law, for counting instructions: the difference
//! between two step counts under `valgrind --tool=callgrind` is what those steps cost, free
//! of the set-up, and its ratio to Hertz's is what a model costs on this machine or any:
//! `cargo run --release -p silodem-benches --example law_steps -- LAW STEPS`, LAW one of
//! `hertz`, `hooke`, `hertz_cdt`, `hertz_sjkr`, `hertz_epsd2`, `hertz_linear`, `hooke_mindlin`
//! (`silodem_benches::contact_laws`).

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("hertz", String::as_str);
    let steps: u64 = args.get(2).map_or(100, |s| s.parse().unwrap());
    let laws = silodem_benches::contact_laws();
    let Some(&(_, law)) = laws.iter().find(|(n, _)| *n == name) else {
        let names: Vec<_> = laws.iter().map(|(n, _)| *n).collect();
        panic!("no law {name}: one of {}", names.join(", "));
    };
    let mut w = silodem_benches::law_silo(law);
    w.run(steps).unwrap();
    println!(
        "{name}: {steps} steps after 50, contacts = {}, state {:016x}",
        w.contact_count(),
        w.state_hash()
    );
}
