//! Steps of the criterion `walls` group's layers (spheres that each touch one wall and
//! nothing else, `silodem_benches::wall_layer`), for counting instructions: the difference
//! between two step counts under `valgrind --tool=callgrind` is what those steps cost,
//! free of the set-up; less the same spheres' steps with no wall, over the contacts, it is
//! what a wall contact costs:
//! `cargo run --release -p silodem-benches --example wall_steps -- LAYER STEPS`, LAYER one
//! of `plane`, `plane_mesh`, `plane_none`, `cone`, `cone_mesh`, `cone_none`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("plane", String::as_str);
    let steps: u64 = args.get(2).map_or(100, |s| s.parse().unwrap());
    let layers = silodem_benches::wall_layers();
    let Some(&(_, layer)) = layers.iter().find(|(n, _)| *n == name) else {
        let names: Vec<_> = layers.iter().map(|(n, _)| *n).collect();
        panic!("no layer {name}: one of {}", names.join(", "));
    };
    let mut w = silodem_benches::wall_layer(layer);
    w.run(steps).unwrap();
    println!(
        "{name}: {steps} steps, {} spheres, contacts = {}, state {:016x}",
        w.len(),
        w.contact_count(),
        w.state_hash()
    );
}
