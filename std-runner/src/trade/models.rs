//! What each contact model costs (issue 29's "the trade study measures the models"): one
//! scene — 400 of the paper's spheres (d = 5.8 mm) poured into a 6 cm box under gravity,
//! Y = 3e7 Pa, e_n = 0.9, μ = 0.5 — stepped under each law: the seed's Hertz–Mindlin, the
//! linear spring, Hertz with CDT rolling resistance and Hertz with SJKR cohesion. The pour
//! settles once under Hertz; every law then runs the same steps from that pile at one dt (half the smallest of the
//! laws' bounds); the laws take turns in each round and the best round is kept, so that
//! the ratios to Hertz's come from one sitting. Wall-clock rates on a shared machine
//! are noisy; `benches/examples/law_steps.rs` counts the instructions of the same models
//! on the criterion `law` group's scene.

use crate::validate::{box_walls, glass_config, random_gas, PAPER_RADIUS};
use silodem_core::{
    CohesionModel, ConfigError, ContactLaw, NormalModel, ParticleInit, Plan, RollingModel,
    TangentialModel, World,
};
use std::time::Instant;

/// Spheres of the scene.
pub const SPHERES: usize = 400;
/// Simulated time the pour settles for, under Hertz, before the laws take it, s.
pub const SETTLE_TIME: f64 = 0.2;
/// Steps under each law before its timed ones.
pub const WARMUP_STEPS: u64 = 200;
/// Young's modulus of the scene, Pa.
pub const YOUNGS: f64 = 3e7;

/// One law's cost.
#[derive(Clone, Debug)]
pub struct ModelCost {
    /// Short name (`hertz`, `hooke`, `hertz_cdt`, `hertz_sjkr`, `hertz_epsd2`).
    pub name: &'static str,
    /// The law's parameters, for the table.
    pub law: String,
    /// Particle-steps per second over the timed steps, best round.
    pub rate: f64,
    /// Hertz's best rate over this one's (the time a step takes, relative to Hertz).
    pub time_ratio: f64,
    /// Contacts at the end of the timed steps of the best round.
    pub contacts: usize,
}

/// The laws measured, each with its description.
fn laws() -> Vec<(&'static str, String, ContactLaw)> {
    let base = ContactLaw::default();
    let hooke = ContactLaw {
        normal: NormalModel::Hooke {
            stiffness: 2e4,
            tangential_ratio: 2.0 / 7.0,
        },
        ..base
    };
    vec![
        ("hertz", "Hertz–Mindlin (the seed's)".into(), base),
        (
            "hooke",
            "linear spring, k_n = 2e4 N/m, k_t = 2/7 k_n".into(),
            hooke,
        ),
        (
            "hertz_cdt",
            "Hertz–Mindlin + CDT rolling resistance, μ_r = 0.1".into(),
            ContactLaw {
                rolling: RollingModel::Cdt { friction: 0.1 },
                ..base
            },
        ),
        (
            "hertz_sjkr",
            "Hertz–Mindlin + SJKR cohesion, k_c = 1e5 J/m³".into(),
            ContactLaw {
                cohesion: CohesionModel::Sjkr {
                    energy_density: 1e5,
                },
                ..base
            },
        ),
        (
            "hertz_epsd2",
            "Hertz–Mindlin + EPSD2 rolling spring, μ_r = 0.1".into(),
            ContactLaw {
                rolling: RollingModel::Epsd2 { friction: 0.1 },
                ..base
            },
        ),
        (
            "hertz_linear",
            "Hertz with a linear tangential spring, k_t = 2e3 N/m".into(),
            ContactLaw {
                tangential: TangentialModel::Linear { stiffness: 2e3 },
                ..base
            },
        ),
        (
            "hooke_mindlin",
            "linear spring, k_n = 2e4 N/m, with Mindlin's tangential spring".into(),
            ContactLaw {
                tangential: TangentialModel::Mindlin,
                ..hooke
            },
        ),
    ]
}

/// Every law's cost over `steps` timed steps after [`WARMUP_STEPS`] from the settled pile,
/// best of `rounds`.
pub fn model_costs(steps: u64, rounds: u32) -> Result<Vec<ModelCost>, ConfigError> {
    let r = PAPER_RADIUS;
    let parts = random_gas(SPHERES, r, r, 0.06, 0.5, 29);
    let config = |dt: f64, law: ContactLaw| silodem_core::Config {
        law,
        ..glass_config(YOUNGS, dt, 0.9, 0.5, box_walls(0.06), 9.81, 1.0)
    };
    let laws = laws();
    // One dt for all: half the smallest bound (read from plans at a step below them all).
    let mut dt = f64::INFINITY;
    for (_, _, law) in &laws {
        let bound = Plan::for_particles(config(1e-9, *law), &parts)?
            .times
            .dt_max;
        if bound < dt {
            dt = bound;
        }
    }
    let dt = 0.5 * dt;
    let stepped = |w: &mut World, n: u64, name: &str| {
        w.run(n)
            .map_err(|e| ConfigError::new(format!("the pile under {name}"), e, "stable steps"))
    };
    // The pour settles once, under Hertz; every law starts from that pile.
    let mut pour = World::new(Plan::for_particles(config(dt, laws[0].2), &parts)?, &parts)?;
    stepped(
        &mut pour,
        (SETTLE_TIME / dt).ceil() as u64,
        "hertz (the pour)",
    )?;
    let radius = &pour.particles().radius;
    let pile: Vec<ParticleInit> = (0..pour.len())
        .map(|k| ParticleInit {
            velocity: pour.velocity(k),
            angular_velocity: pour.angular_velocity(k),
            ..ParticleInit::at_rest(k as u32, radius[k], pour.position(k))
        })
        .collect();
    let mut best = vec![(0.0f64, 0usize); laws.len()];
    for _ in 0..rounds.max(1) {
        for (k, (name, _, law)) in laws.iter().enumerate() {
            let plan = Plan::for_particles(config(dt, *law), &pile)?;
            let mut w = World::new(plan, &pile)?;
            stepped(&mut w, WARMUP_STEPS, name)?;
            let t0 = Instant::now();
            stepped(&mut w, steps, name)?;
            let rate = (pile.len() as f64 * steps as f64) / t0.elapsed().as_secs_f64();
            if rate > best[k].0 {
                best[k] = (rate, w.contact_count());
            }
        }
    }
    let hertz = best[0].0;
    Ok(laws
        .into_iter()
        .zip(best)
        .map(|((name, law, _), (rate, contacts))| ModelCost {
            name,
            law,
            rate,
            time_ratio: hertz / rate,
            contacts,
        })
        .collect())
}
