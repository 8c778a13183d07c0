//! Steps of the criterion `law` group's scene (the 3 000-sphere packed silo, R_c = 95 mm,
//! bottom at 1 Hz) under one contact law, for counting instructions: the difference
//! between two step counts under `valgrind --tool=callgrind` is what those steps cost, free
//! of the set-up, and its ratio to Hertz's is what a model costs on this machine or any:
//! `cargo run --release -p silodem-benches --example law_steps -- LAW STEPS`, LAW one of
//! `hertz`, `hooke`, `hertz_cdt`, `hertz_sjkr` (the group's k_n, μ_r and k_c).

use silodem_core::{Accumulation, CohesionModel, ContactLaw, NormalModel, RollingModel};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("hertz", String::as_str);
    let steps: u64 = args.get(2).map_or(100, |s| s.parse().unwrap());
    let default = ContactLaw::default();
    let law = match name {
        "hertz" => default,
        "hooke" => ContactLaw {
            normal: NormalModel::Hooke {
                stiffness: 5e4,
                tangential_ratio: 2.0 / 7.0,
            },
            ..default
        },
        "hertz_cdt" => ContactLaw {
            rolling: RollingModel::Cdt { friction: 0.1 },
            ..default
        },
        "hertz_sjkr" => ContactLaw {
            cohesion: CohesionModel::Sjkr {
                energy_density: 1e5,
            },
            ..default
        },
        other => panic!("no law {other}: hertz, hooke, hertz_cdt or hertz_sjkr"),
    };
    let mut w =
        silodem_benches::packed_cylinder_under(3_000, 0.095, 1.0, 0.0, Accumulation::Fixed, law);
    w.run(50 + steps).unwrap();
    println!(
        "{name}: {steps} steps after 50, contacts = {}, state {:016x}",
        w.contact_count(),
        w.state_hash()
    );
}
