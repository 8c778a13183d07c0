//! `silodem trade`: the speed–accuracy trade of the two choices a user makes for every
//! scene, Young's modulus Y (softer: longer contacts, larger steps) and the time step
//! dt = t_H / k, measured on the paper's spheres (d = 5.8 mm, ρ = 2655 kg/m³, G = Y/30,
//! e_n = 0.9, μ = 0.5).
//!
//! For every (Y, k) it measures, through the real kernel:
//! - the restitution error of a head-on collision at 1 m/s (e_n = 0.9) and the largest
//!   overlap of that collision over d;
//! - the energy drift of an elastic, frictionless gas of 200 spheres in a box under
//!   gravity over 0.05 s (the same simulated time for every point);
//! - a discharge: 500 spheres in a silo of R_c = 3 cm with a 4 d orifice and the bottom at
//!   1 Hz, removed particles put back on top (steady state), Q over 1.7 s after a fixed
//!   opening time; its wall time (one core), Q's deviation from the reference point
//!   (stiffest Y, smallest dt) with a 95 % interval, and the largest overlap in the silo
//!   at the end over d.
//!
//! One 1.7 s window resolves Q to ±10–19 % only. `--duration` lengthens the window and
//! `--seeds` repeats each discharge with other seeds (its own fill and recycling draws);
//! a point's Q is then the mean over its seeds, with the seeds' half-widths added in
//! quadrature, and the seeds' own scatter is reported beside it as a check of that
//! interval.
//!
//! A step the planner refuses (dt > min(0.1 t_H, 0.2 t_R)) is recorded as refused, and
//! the largest allowed step, dt_max, is measured in its place. The discharges are the
//! sweep machinery's jobs (`OUT/runs/…`), so the study is resumable and a finished run is
//! never redone.

pub mod analysis;
pub mod models;
pub mod output;

use crate::run::{Run, Summary};
use crate::sweep::SweepError;
use crate::sweep::{run_jobs, Job, SweepOptions};
use crate::validate::{
    energy_drift, glass_config, head_on_at, pair_hertz_time, PAPER_DENSITY, PAPER_RADIUS,
};
use silodem_core::{ParticleInit, Plan};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Young's moduli studied, Pa (the paper's 3 GPa down to 3 MPa).
pub const YOUNGS: [f64; 4] = [3e9, 3e8, 3e7, 3e6];
/// Steps per Hertz time studied, k in dt = t_H / k.
pub const DIVISORS: [f64; 5] = [10.0, 25.0, 50.0, 100.0, 200.0];
/// Impact speed that defines t_H, m/s (the collision test's speed and the discharge's
/// `time.impact_velocity`).
pub const IMPACT: f64 = 1.0;
/// Restitution of the collision test and of the discharge.
pub const RESTITUTION: f64 = 0.9;
/// Simulated time of the energy test, s.
pub const ENERGY_TIME: f64 = 0.05;
/// Default discharge after the opening, s (Q is measured after the first 0.3 s of it).
pub const DURATION: f64 = 2.0;
/// The start of the discharge that Q leaves out, s.
pub const SKIP_INITIAL: f64 = 0.3;
/// Timed steps of each contact model's cost ([`models`]), best of three rounds.
pub const MODEL_STEPS: u64 = 2_000;

/// What to measure.
#[derive(Clone, Debug)]
pub struct TradeOptions<'a> {
    /// Young's moduli, Pa.
    pub youngs: Vec<f64>,
    /// k values (dt = t_H / k).
    pub divisors: Vec<f64>,
    /// Run the discharges (the expensive part).
    pub discharges: bool,
    /// Measure what each contact model costs ([`models`]), over this many timed steps
    /// (0: not measured).
    pub model_steps: u64,
    /// Discharge after the opening, s (> [`SKIP_INITIAL`]).
    pub duration: f64,
    /// Discharges per point, seeds 1..=seeds.
    pub seeds: u32,
    /// Discharges at once (default: the cores).
    pub parallel: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
    /// Stop cleanly when set: discharges in progress checkpoint and resume next time.
    pub stop: Option<&'a AtomicBool>,
}

impl Default for TradeOptions<'_> {
    fn default() -> Self {
        Self {
            youngs: YOUNGS.to_vec(),
            divisors: DIVISORS.to_vec(),
            discharges: true,
            model_steps: MODEL_STEPS,
            duration: DURATION,
            seeds: 1,
            parallel: None,
            quiet: false,
            stop: None,
        }
    }
}

/// One (Y, dt) point.
#[derive(Clone, Debug, Default)]
pub struct TradePoint {
    /// Young's modulus, Pa.
    pub youngs: f64,
    /// t_H / dt.
    pub divisor: f64,
    /// Time step, s.
    pub dt: f64,
    /// The planner's largest step for this Y, s.
    pub dt_max: f64,
    /// Whether this is the dt_max point added for a refused k.
    pub at_bound: bool,
    /// The planner's refusal, when dt > dt_max.
    pub refused: Option<String>,
    /// Measured restitution at e_n = 0.9.
    pub restitution: Option<f64>,
    /// Largest overlap of the collision, over d.
    pub collision_overlap: Option<f64>,
    /// Energy drift of the elastic gas (relative).
    pub energy_drift: Option<f64>,
    /// Wall time of the energy test, s.
    pub energy_wall_s: Option<f64>,
    /// The discharges' summaries, seed 1 first (empty until they have run).
    pub discharges: Vec<Summary>,
    /// Largest overlap in the silo at the end of seed 1's discharge, over d.
    pub silo_overlap: Option<f64>,
    /// Mean overlap of the pairs in contact in the silo at the end of seed 1's discharge,
    /// over d.
    pub silo_mean_overlap: Option<f64>,
}

impl TradePoint {
    /// |e − e_n| / e_n.
    pub fn restitution_error(&self) -> Option<f64> {
        self.restitution
            .map(|e| (e - RESTITUTION).abs() / RESTITUTION)
    }
    /// Each seed's (Q in kg/s, its 95 % half-width), seed order; `None` unless every
    /// seed's discharge has a Q.
    fn seed_qs(&self) -> Option<Vec<(f64, f64)>> {
        if self.discharges.is_empty() {
            return None;
        }
        self.discharges
            .iter()
            .map(|s| Some((s.flow_rate_kg_per_s?, s.flow_rate_ci95_kg_per_s?)))
            .collect()
    }
    /// Q (kg/s) and its 95 % half-width: the mean over the seeds, their half-widths
    /// added in quadrature (independent runs).
    pub fn q(&self) -> Option<(f64, f64)> {
        let qs = self.seed_qs()?;
        let mean = qs.iter().map(|q| q.0).sum::<f64>() / qs.len() as f64;
        let halves: Vec<f64> = qs.iter().map(|q| q.1).collect();
        Some((mean, crate::stats::combined_ci95(&halves)))
    }
    /// The seeds' own scatter as a 95 % half-width of their mean Q (Student t), kg/s:
    /// the check of [`TradePoint::q`]'s interval. `None` with fewer than 3 seeds.
    pub fn q_seed_scatter(&self) -> Option<f64> {
        let qs = self.seed_qs()?;
        if qs.len() < 3 {
            return None;
        }
        let values: Vec<f64> = qs.iter().map(|q| q.0).collect();
        Some(crate::stats::mean_ci95(&values).1)
    }
    /// Wall time of the point's discharges, all seeds, s.
    pub fn wall_s(&self) -> Option<f64> {
        (!self.discharges.is_empty()).then(|| self.discharges.iter().map(|s| s.wall_time_s).sum())
    }
    /// Folder name of the discharge with `seed` (seed 1 has the name the study always
    /// used, so a one-seed study's folders stay valid).
    pub fn name(&self, seed: u32) -> String {
        let base = if self.at_bound {
            format!("Y={:e}_dtmax", self.youngs)
        } else {
            format!("Y={:e}_k={}", self.youngs, self.divisor)
        };
        if seed == 1 {
            base
        } else {
            format!("{base}_seed={seed}")
        }
    }
}

/// The whole study.
#[derive(Clone, Debug, Default)]
pub struct Trade {
    /// Every point, by Y (stiffest first) then dt (largest first).
    pub points: Vec<TradePoint>,
    /// What each contact model costs (empty when not measured).
    pub models: Vec<models::ModelCost>,
}

/// The discharge scene of a point: `seed` and `duration` (s after the opening).
pub fn discharge_scene(youngs: f64, dt: f64, seed: u32, duration: f64) -> String {
    format!(
        "# silodem trade: the discharge of one (Y, dt) point.\n\
         name = \"trade\"\nseed = {seed}\ngravity = 9.81\n\n\
         [time]\ndt = {dt:e}\nimpact_velocity = {IMPACT}\n\n\
         [[materials]]\nname = \"glass\"\ndensity = {PAPER_DENSITY}\nyoungs_modulus = {youngs:e}\npoisson_ratio = 0.25\n\n\
         [contact]\nmodel = \"effective\"\nyoungs_modulus = {youngs:e}\nshear_modulus = {:e}\nrestitution = {RESTITUTION}\nfriction = 0.5\n\n\
         [silo]\nradius = 0.03\nheight = 0.07\norifice_diameter = 0.0232\n\n\
         [rotation]\nfrequency = 1.0\n\n\
         [particles]\ncount = 500\ndiameter = {}\n\n\
         [fill]\nsettle_kinetic_energy = 1e-8\nopening_time = 0.4\nmax_time = 0.4\n\n\
         [discharge]\nduration = {duration:?}\nskip_initial = {SKIP_INITIAL:?}\nrecycle = true\nremoval_depth = 0.01\nclog_time = 0.5\n\n\
         [output]\nsample_interval = 0.01\ncheckpoint_interval = 0.5\n",
        youngs / 30.0,
        2.0 * PAPER_RADIUS
    )
}

/// The planner's largest step for Y (the collision test's two spheres).
pub fn dt_max(youngs: f64) -> f64 {
    let r = PAPER_RADIUS;
    let p = [
        ParticleInit::at_rest(0, r, glam::DVec3::new(-1.1 * r, 0.0, 0.0)),
        ParticleInit::at_rest(1, r, glam::DVec3::new(1.1 * r, 0.0, 0.0)),
    ];
    let c = glass_config(youngs, 1e-12, RESTITUTION, 0.5, vec![], 0.0, IMPACT);
    Plan::for_particles(c, &p)
        .map(|p| p.times.dt_max)
        .unwrap_or(f64::NAN)
}

/// The largest overlap between any two particles of a world and the mean overlap of the
/// pairs in contact, m (O(N²): for small silos).
fn pair_overlaps(world: &silodem_core::World) -> (f64, f64) {
    use silodem_core::fixed::lattice_to_metres;
    let live: Vec<(glam::DVec3, f64)> = world
        .states()
        .iter()
        .map(|p| {
            let x = p.pos.map(lattice_to_metres);
            (glam::DVec3::from_array(x), p.radius)
        })
        .collect();
    let (mut worst, mut sum, mut n) = (0.0f64, 0.0f64, 0u64);
    for (k, a) in live.iter().enumerate() {
        for b in &live[k + 1..] {
            let overlap = a.1 + b.1 - (a.0 - b.0).length();
            if overlap > 0.0 {
                worst = crate::maths::max(worst, overlap);
                sum += overlap;
                n += 1;
            }
        }
    }
    (worst, if n > 0 { sum / n as f64 } else { 0.0 })
}

/// The (Y, dt) points of the options, each with its refusal or measurement slots.
fn points(opts: &TradeOptions) -> Vec<TradePoint> {
    let mut out = Vec::new();
    for &y in &opts.youngs {
        let th = pair_hertz_time(y, IMPACT);
        let bound = dt_max(y);
        let mut added_bound = false;
        for &k in &opts.divisors {
            let dt = th / k;
            let mut p = TradePoint {
                youngs: y,
                divisor: k,
                dt,
                dt_max: bound,
                ..TradePoint::default()
            };
            if dt > bound {
                p.refused = Some(format!(
                    "dt = t_H/{k} = {dt:.3e} s > dt_max = {bound:.3e} s (t_H/{:.1})",
                    th / bound
                ));
                out.push(p);
                if !added_bound {
                    added_bound = true;
                    out.push(TradePoint {
                        youngs: y,
                        divisor: th / bound,
                        dt: bound,
                        dt_max: bound,
                        at_bound: true,
                        ..TradePoint::default()
                    });
                }
            } else {
                out.push(p);
            }
        }
    }
    out
}

/// Run the study into `out` (discharges under `out/runs`), returning every point.
pub fn run_trade(out: &Path, opts: &TradeOptions) -> Result<Trade, SweepError> {
    let mut pts = points(opts);
    // The cheap measurements, point by point.
    for p in pts.iter_mut().filter(|p| p.refused.is_none()) {
        let c = head_on_at(p.youngs, IMPACT, RESTITUTION, p.dt).map_err(|source| {
            SweepError::Check {
                check: "collision",
                youngs: p.youngs,
                source,
            }
        })?;
        p.restitution = Some(c.restitution);
        p.collision_overlap = Some(c.max_overlap / (2.0 * PAPER_RADIUS));
        let t0 = Instant::now();
        let steps = (ENERGY_TIME / p.dt).round() as u64;
        p.energy_drift = Some(
            energy_drift(p.youngs, p.dt, IMPACT, steps).map_err(|source| SweepError::Check {
                check: "energy test",
                youngs: p.youngs,
                source,
            })?,
        );
        p.energy_wall_s = Some(t0.elapsed().as_secs_f64());
    }
    if opts.discharges {
        let jobs: Vec<Job> = pts
            .iter()
            .filter(|p| p.refused.is_none())
            .flat_map(|p| {
                (1..=opts.seeds).map(move |seed| Job {
                    name: p.name(seed),
                    values: vec![
                        (
                            "contact.youngs_modulus".into(),
                            toml::Value::Float(p.youngs),
                        ),
                        ("time.dt".into(), toml::Value::Float(p.dt)),
                        ("seed".into(), toml::Value::Integer(seed.into())),
                    ],
                    scene_toml: discharge_scene(p.youngs, p.dt, seed, opts.duration),
                })
            })
            .collect();
        run_jobs(
            &jobs,
            out,
            opts.parallel,
            &SweepOptions {
                quiet: opts.quiet,
                stop: opts.stop,
                ..SweepOptions::default()
            },
        )?;
        if opts.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Err(SweepError::Stopped);
        }
        for p in pts.iter_mut().filter(|p| p.refused.is_none()) {
            for seed in 1..=opts.seeds {
                let dir = out.join("runs").join(p.name(seed));
                let text = std::fs::read_to_string(dir.join("summary.json"))
                    .map_err(crate::io::at(&dir))?;
                let s: Summary = serde_json::from_str(&text).map_err(crate::io::at(&dir))?;
                if seed == 1 {
                    let run = Run::resume(&dir)?;
                    let (max, mean) = pair_overlaps(&run.engine.snapshot());
                    p.silo_overlap = Some(max / (2.0 * PAPER_RADIUS));
                    p.silo_mean_overlap = Some(mean / (2.0 * PAPER_RADIUS));
                }
                p.discharges.push(s);
            }
        }
    }
    let models = if opts.model_steps > 0 {
        models::model_costs(opts.model_steps, 3).map_err(|source| SweepError::Check {
            check: "model costs",
            youngs: models::YOUNGS,
            source,
        })?
    } else {
        Vec::new()
    };
    Ok(Trade {
        points: pts,
        models,
    })
}

/// Run the study and write `results.csv`, `trade.md`, `trade.png` and `models.csv` into
/// `out`.
pub fn write_trade(out: &Path, opts: &TradeOptions) -> Result<Trade, SweepError> {
    crate::io::create_dir_all(out)?;
    let t = run_trade(out, opts)?;
    // Named by the folder, as the study's outputs always were.
    let named = |e: crate::io::IoError| crate::io::at(out)(e.source);
    crate::io::write_atomically(&out.join("results.csv"), t.csv().as_bytes()).map_err(named)?;
    crate::io::write_atomically(&out.join("trade.md"), t.markdown().as_bytes()).map_err(named)?;
    if !t.models.is_empty() {
        crate::io::write_atomically(&out.join("models.csv"), t.models_csv().as_bytes())
            .map_err(named)?;
    }
    if opts.discharges {
        t.plot(&out.join("trade.png"))?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::analysis::pareto_front;
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        // (cost, error): 1 is beaten by 0 (cheaper, same error); 3 by 2; 4 ties nothing.
        let pts = [
            (1.0, 0.10),
            (2.0, 0.10),
            (3.0, 0.02),
            (4.0, 0.05),
            (9.0, 0.001),
        ];
        assert_eq!(pareto_front(&pts), vec![0, 2, 4]);
        assert_eq!(pareto_front(&[]), Vec::<usize>::new());
        // Equal points do not remove each other.
        assert_eq!(pareto_front(&[(1.0, 1.0), (1.0, 1.0)]), vec![0, 1]);
    }

    #[test]
    fn the_discharge_scene_is_valid_and_follows_y_and_dt() {
        let text = discharge_scene(3e8, 1e-6, 3, 20.0);
        let scene = crate::scene::Scene::parse(&text).expect("valid scene");
        assert_eq!(scene.time.dt, 1e-6);
        assert_eq!(scene.materials[0].youngs_modulus, 3e8);
        assert_eq!(scene.seed, 3);
        assert_eq!(scene.discharge.duration, 20.0);
        assert_eq!(scene.discharge.skip_initial, SKIP_INITIAL);
        crate::run::plan_scene(&scene, &text).expect("dt 1e-6 is allowed at Y = 3e8");
        // The planner's bound used by the study is the scene's bound.
        let bound = dt_max(3e8);
        let over = discharge_scene(3e8, 1.01 * bound, 1, DURATION);
        let s = crate::scene::Scene::parse(&over).unwrap();
        assert!(crate::run::plan_scene(&s, &over).is_err());
        let under = discharge_scene(3e8, 0.99 * bound, 1, DURATION);
        let s = crate::scene::Scene::parse(&under).unwrap();
        assert!(crate::run::plan_scene(&s, &under).is_ok());
    }
}
