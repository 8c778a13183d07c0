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
//! A step the planner refuses (dt > min(0.1 t_H, 0.2 t_R)) is recorded as refused, and
//! the largest allowed step, dt_max, is measured in its place. The discharges are the
//! sweep machinery's jobs (`OUT/runs/…`), so the study is resumable and a finished run is
//! never redone.

use crate::fit::ratio_ci;
use crate::run::{Run, Summary};
use crate::sweep::SweepError;
use crate::sweep::{run_jobs, Job, SweepOptions};
use crate::validate::{
    energy_drift, glass_config, head_on_at, pair_hertz_time, PAPER_DENSITY, PAPER_RADIUS,
};
use silodem_core::{ParticleInit, Plan};
use std::fmt::Write as _;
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

/// What to measure.
#[derive(Clone, Debug)]
pub struct TradeOptions<'a> {
    /// Young's moduli, Pa.
    pub youngs: Vec<f64>,
    /// k values (dt = t_H / k).
    pub divisors: Vec<f64>,
    /// Run the discharges (the expensive part).
    pub discharges: bool,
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
            parallel: None,
            quiet: false,
            stop: None,
        }
    }
}

/// One (Y, dt) point.
#[derive(Clone, Debug, Default)]
pub struct Point {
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
    /// The discharge's summary.
    pub discharge: Option<Summary>,
    /// Largest overlap in the silo at the end of the discharge, over d.
    pub silo_overlap: Option<f64>,
    /// Mean overlap of the pairs in contact in the silo at the end, over d.
    pub silo_mean_overlap: Option<f64>,
}

impl Point {
    /// |e − e_n| / e_n.
    pub fn restitution_error(&self) -> Option<f64> {
        self.restitution
            .map(|e| (e - RESTITUTION).abs() / RESTITUTION)
    }
    /// Q (kg/s) and its 95 % half-width.
    pub fn q(&self) -> Option<(f64, f64)> {
        let s = self.discharge.as_ref()?;
        Some((s.flow_rate_kg_per_s?, s.flow_rate_ci95_kg_per_s?))
    }
    /// Wall time of the discharge, s.
    pub fn wall_s(&self) -> Option<f64> {
        self.discharge.as_ref().map(|s| s.wall_time_s)
    }
    /// Folder name of the discharge.
    pub fn name(&self) -> String {
        if self.at_bound {
            format!("Y={:e}_dtmax", self.youngs)
        } else {
            format!("Y={:e}_k={}", self.youngs, self.divisor)
        }
    }
}

/// The whole study.
#[derive(Clone, Debug, Default)]
pub struct Trade {
    /// Every point, by Y (stiffest first) then dt (largest first).
    pub points: Vec<Point>,
}

/// The discharge scene of a point.
pub fn discharge_scene(youngs: f64, dt: f64) -> String {
    format!(
        "# silodem trade: the discharge of one (Y, dt) point.\n\
         name = \"trade\"\nseed = 1\ngravity = 9.81\n\n\
         [time]\ndt = {dt:e}\nimpact_velocity = {IMPACT}\n\n\
         [[materials]]\nname = \"glass\"\ndensity = {PAPER_DENSITY}\nyoungs_modulus = {youngs:e}\npoisson_ratio = 0.25\n\n\
         [contact]\nmodel = \"effective\"\nyoungs_modulus = {youngs:e}\nshear_modulus = {:e}\nrestitution = {RESTITUTION}\nfriction = 0.5\n\n\
         [silo]\nradius = 0.03\nheight = 0.07\norifice_diameter = 0.0232\n\n\
         [rotation]\nfrequency = 1.0\n\n\
         [particles]\ncount = 500\ndiameter = {}\n\n\
         [fill]\nsettle_kinetic_energy = 1e-8\nopening_time = 0.4\nmax_time = 0.4\n\n\
         [discharge]\nduration = 2.0\nskip_initial = 0.3\nrecycle = true\nremoval_depth = 0.01\nclog_time = 0.5\n\n\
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
                worst = worst.max(overlap);
                sum += overlap;
                n += 1;
            }
        }
    }
    (worst, if n > 0 { sum / n as f64 } else { 0.0 })
}

/// The (Y, dt) points of the options, each with its refusal or measurement slots.
fn points(opts: &TradeOptions) -> Vec<Point> {
    let mut out = Vec::new();
    for &y in &opts.youngs {
        let th = pair_hertz_time(y, IMPACT);
        let bound = dt_max(y);
        let mut added_bound = false;
        for &k in &opts.divisors {
            let dt = th / k;
            let mut p = Point {
                youngs: y,
                divisor: k,
                dt,
                dt_max: bound,
                ..Point::default()
            };
            if dt > bound {
                p.refused = Some(format!(
                    "dt = t_H/{k} = {dt:.3e} s > dt_max = {bound:.3e} s (t_H/{:.1})",
                    th / bound
                ));
                out.push(p);
                if !added_bound {
                    added_bound = true;
                    out.push(Point {
                        youngs: y,
                        divisor: th / bound,
                        dt: bound,
                        dt_max: bound,
                        at_bound: true,
                        ..Point::default()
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
            .map(|p| Job {
                name: p.name(),
                values: vec![
                    (
                        "contact.youngs_modulus".into(),
                        toml::Value::Float(p.youngs),
                    ),
                    ("time.dt".into(), toml::Value::Float(p.dt)),
                ],
                scene_toml: discharge_scene(p.youngs, p.dt),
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
            let dir = out.join("runs").join(p.name());
            let text =
                std::fs::read_to_string(dir.join("summary.json")).map_err(crate::io::at(&dir))?;
            let s: Summary = serde_json::from_str(&text).map_err(crate::io::json_at(&dir))?;
            let run = Run::resume(&dir)?;
            let (max, mean) = pair_overlaps(&run.engine.snapshot());
            p.silo_overlap = Some(max / (2.0 * PAPER_RADIUS));
            p.silo_mean_overlap = Some(mean / (2.0 * PAPER_RADIUS));
            p.discharge = Some(s);
        }
    }
    Ok(Trade { points: pts })
}

impl Trade {
    /// The reference: the stiffest Y at its smallest dt that has a Q.
    pub fn reference(&self) -> Option<&Point> {
        let y = self
            .points
            .iter()
            .filter(|p| p.q().is_some())
            .map(|p| p.youngs)
            .fold(f64::NAN, f64::max);
        self.points
            .iter()
            .filter(|p| p.youngs == y && p.q().is_some())
            .min_by(|a, b| a.dt.total_cmp(&b.dt))
    }

    /// (Q − Q_ref)/Q_ref and its 95 % half-width.
    pub fn q_deviation(&self, p: &Point) -> Option<(f64, f64)> {
        let (q, c) = p.q()?;
        let (q0, c0) = self.reference()?.q()?;
        let (r, e) = ratio_ci(q, c, q0, c0);
        Some((r - 1.0, e))
    }

    /// Q's deviation when it is significant (|deviation| above its 95 % half-width), else 0.
    fn significant_q_deviation(&self, p: &Point) -> Option<f64> {
        let (d, e) = self.q_deviation(p)?;
        Some(if d.abs() > e { d.abs() } else { 0.0 })
    }

    /// The worst of a point's errors: restitution error, energy drift, the mean contact
    /// overlap in the silo over d (the departure from the paper's nearly rigid spheres;
    /// the mean, as the largest overlap of one snapshot is one transient impact), and Q's
    /// deviation where significant — the point's own, or that of its Y pooled over the
    /// time steps (one run resolves ≈ ±13 %, the pool ≈ ±6 %).
    pub fn worst_error(&self, p: &Point) -> Option<f64> {
        let pooled = self
            .pooled_q_deviation()
            .into_iter()
            .find(|x| x.0 == p.youngs)
            .map_or(0.0, |(_, d, e)| if d.abs() > e { d.abs() } else { 0.0 });
        Some(
            p.restitution_error()?
                .max(p.energy_drift?)
                .max(p.silo_mean_overlap?)
                .max(self.significant_q_deviation(p)?)
                .max(pooled),
        )
    }

    /// Per Y: (Y, deviation of the pooled Q from the stiffest Y's, its 95 % half-width).
    pub fn pooled_q_deviation(&self) -> Vec<(f64, f64, f64)> {
        let pooled = self.pooled_q();
        let Some(&(_, q0, c0, _)) = pooled.first() else {
            return Vec::new();
        };
        pooled
            .iter()
            .map(|&(y, q, c, _)| {
                let (r, e) = ratio_ci(q, c, q0, c0);
                (y, r - 1.0, e)
            })
            .collect()
    }

    /// Q pooled over every dt of one Y (dt barely matters once the restitution error is
    /// small, so pooling resolves the Y dependence better): (Y, mean, 95 % half-width, runs).
    pub fn pooled_q(&self) -> Vec<(f64, f64, f64, usize)> {
        let mut ys: Vec<f64> = self.points.iter().map(|p| p.youngs).collect();
        ys.dedup();
        ys.into_iter()
            .filter_map(|y| {
                let qs: Vec<(f64, f64)> = self
                    .points
                    .iter()
                    .filter(|p| p.youngs == y)
                    .filter_map(Point::q)
                    .collect();
                let n = qs.len();
                if n == 0 {
                    return None;
                }
                let mean = qs.iter().map(|q| q.0).sum::<f64>() / n as f64;
                // Independent runs: the half-widths add in quadrature.
                let halves: Vec<f64> = qs.iter().map(|q| q.1).collect();
                let ci = crate::stats::combined_ci95(&halves);
                Some((y, mean, ci, n))
            })
            .collect()
    }

    /// The points that no other point beats on both wall time and worst error (the Pareto
    /// front of cost against accuracy), cheapest first.
    pub fn pareto(&self) -> Vec<&Point> {
        let scored: Vec<(&Point, (f64, f64))> = self
            .points
            .iter()
            .filter_map(|p| Some((p, (p.wall_s()?, self.worst_error(p)?))))
            .collect();
        let costs: Vec<(f64, f64)> = scored.iter().map(|s| s.1).collect();
        pareto_front(&costs)
            .into_iter()
            .map(|k| scored[k].0)
            .collect()
    }

    /// `results.csv`: one row per point.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "youngs_modulus_pa,steps_per_hertz_time,dt_s,dt_max_s,refused,restitution,\
             restitution_error,collision_overlap_over_d,energy_drift,energy_wall_s,\
             flow_rate_kg_per_s,flow_rate_ci95_kg_per_s,q_deviation,q_deviation_ci95,\
             discharge_wall_s,particle_steps_per_s,silo_overlap_over_d,silo_mean_overlap_over_d,\
             state_hash\n",
        );
        let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
        for p in &self.points {
            let dev = self.q_deviation(p);
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                p.youngs,
                p.divisor,
                p.dt,
                p.dt_max,
                p.refused.is_some(),
                num(p.restitution),
                num(p.restitution_error()),
                num(p.collision_overlap),
                num(p.energy_drift),
                num(p.energy_wall_s),
                num(p.q().map(|q| q.0)),
                num(p.q().map(|q| q.1)),
                num(dev.map(|d| d.0)),
                num(dev.map(|d| d.1)),
                num(p.wall_s()),
                num(p.discharge.as_ref().map(|s| s.particle_steps_per_second)),
                num(p.silo_overlap),
                num(p.silo_mean_overlap),
                p.discharge
                    .as_ref()
                    .map_or(String::new(), |s| s.state_hash.clone()),
            );
        }
        s
    }

    /// The Markdown tables: every point, then the Pareto front.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let pct = |x: Option<f64>| x.map_or("–".into(), |v| format!("{:.2} %", 100.0 * v));
        let sci = |x: Option<f64>| x.map_or("–".into(), |v| format!("{v:.1e}"));
        if let Some(r) = self.reference() {
            let _ = writeln!(
                md,
                "Reference for Q: Y = {:.0e} Pa, dt = t_H/{:.0} = {:.2e} s, Q = {:.5} ± {:.5} kg/s.\n",
                r.youngs,
                r.divisor,
                r.dt,
                r.q().map_or(f64::NAN, |q| q.0),
                r.q().map_or(f64::NAN, |q| q.1)
            );
        }
        let _ = writeln!(
            md,
            "| Y (Pa) | t_H/dt | dt (s) | restitution error | overlap / d: collision max, silo max, silo mean | energy drift | Q deviation (95 %) | discharge wall time (s) |\n|---|---|---|---|---|---|---|---|"
        );
        for p in &self.points {
            if let Some(why) = &p.refused {
                let _ = writeln!(
                    md,
                    "| {:.0e} | {:.0} | {:.2e} | refused: {why} | | | | |",
                    p.youngs, p.divisor, p.dt
                );
                continue;
            }
            let dev = self.q_deviation(p);
            let _ = writeln!(
                md,
                "| {:.0e} | {}{:.1} | {:.2e} | {} | {}, {}, {} | {} | {} | {} |",
                p.youngs,
                if p.at_bound { "dt_max = " } else { "" },
                p.divisor,
                p.dt,
                pct(p.restitution_error()),
                sci(p.collision_overlap),
                sci(p.silo_overlap),
                sci(p.silo_mean_overlap),
                sci(p.energy_drift),
                dev.map_or("–".into(), |(d, e)| format!(
                    "{:+.1} ± {:.1} %",
                    100.0 * d,
                    100.0 * e
                )),
                p.wall_s().map_or("–".into(), |w| format!("{w:.1}")),
            );
        }
        let pooled = self.pooled_q();
        if !pooled.is_empty() {
            let _ = writeln!(md, "\nQ pooled over the time steps of each Y (deviation from the stiffest Y):\n\n| Y (Pa) | runs | Q (kg/s) | deviation (95 %) |\n|---|---|---|---|");
            for (&(y, q, c, n), &(_, d, e)) in pooled.iter().zip(&self.pooled_q_deviation()) {
                let _ = writeln!(
                    md,
                    "| {y:.0e} | {n} | {q:.5} ± {c:.5} | {:+.1} ± {:.1} % |",
                    100.0 * d,
                    100.0 * e
                );
            }
        }
        let front = self.pareto();
        if !front.is_empty() {
            let _ = writeln!(md, "\nPareto front (no other point is both faster and more accurate), cheapest first. Worst error = the largest of the restitution error, the energy drift, the mean contact overlap in the silo over d, and Q's deviation (the point's own or its Y's pooled one) where it exceeds its 95 % interval:\n\n| Y (Pa) | t_H/dt | dt (s) | wall time (s) | worst error |\n|---|---|---|---|---|");
            for p in front {
                let _ = writeln!(
                    md,
                    "| {:.0e} | {:.1} | {:.2e} | {:.1} | {:.2} % |",
                    p.youngs,
                    p.divisor,
                    p.dt,
                    p.wall_s().unwrap_or(f64::NAN),
                    100.0 * self.worst_error(p).unwrap_or(f64::NAN)
                );
            }
        }
        md
    }

    /// The figure: accuracy against wall time, one line per Y (both axes log₁₀).
    pub fn plot(&self, path: &Path) -> Result<(), crate::plot::PlotError> {
        use crate::plot::{line_plot, LinePlot, Series};
        let mut ys: Vec<f64> = self.points.iter().map(|p| p.youngs).collect();
        ys.dedup();
        let mut series = Vec::new();
        let mut markers = Vec::new();
        for y in ys {
            let mut pts: Vec<(f64, f64)> = self
                .points
                .iter()
                .filter(|p| p.youngs == y)
                .filter_map(|p| {
                    Some((
                        p.wall_s()?.log10(),
                        (100.0 * self.worst_error(p)?).max(1e-4).log10(),
                    ))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            series.push(Series {
                label: format!("Y = {y:.0e} Pa, dt = t_H/k (k = 200 at the right)"),
                points: pts.clone(),
            });
            markers.push(Series {
                label: String::new(),
                points: pts,
            });
        }
        line_plot(
            path,
            &LinePlot {
                title: "Accuracy against cost (500-sphere discharge, one core)",
                x_label: "log₁₀ wall time of the discharge (s)",
                y_label: "log₁₀ worst error (%)",
                series: &series,
                markers: &markers,
                shaded_x: &[],
            },
        )
    }
}

/// The indices of the (cost, error) pairs that no other pair beats on both (at least as
/// good on both and better on one), by increasing cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut front: Vec<usize> = (0..points.len())
        .filter(|&k| {
            let a = points[k];
            !points
                .iter()
                .any(|b| b.0 <= a.0 && b.1 <= a.1 && (b.0 < a.0 || b.1 < a.1))
        })
        .collect();
    front.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0));
    front
}

/// Run the study and write `results.csv`, `trade.md` and `trade.png` into `out`.
pub fn write_trade(out: &Path, opts: &TradeOptions) -> Result<Trade, SweepError> {
    crate::io::create_dir_all(out)?;
    let t = run_trade(out, opts)?;
    // Named by the folder, as the study's outputs always were.
    let named = |e: crate::io::IoError| crate::io::at(out)(e.source);
    crate::io::write_atomically(&out.join("results.csv"), t.csv().as_bytes()).map_err(named)?;
    crate::io::write_atomically(&out.join("trade.md"), t.markdown().as_bytes()).map_err(named)?;
    if opts.discharges {
        t.plot(&out.join("trade.png"))?;
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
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
        let text = discharge_scene(3e8, 1e-6);
        let scene = crate::scene::Scene::parse(&text).expect("valid scene");
        assert_eq!(scene.time.dt, 1e-6);
        assert_eq!(scene.materials[0].youngs_modulus, 3e8);
        crate::run::plan_scene(&scene, &text).expect("dt 1e-6 is allowed at Y = 3e8");
        // The planner's bound used by the study is the scene's bound.
        let bound = dt_max(3e8);
        let over = discharge_scene(3e8, 1.01 * bound);
        let s = crate::scene::Scene::parse(&over).unwrap();
        assert!(crate::run::plan_scene(&s, &over).is_err());
        let under = discharge_scene(3e8, 0.99 * bound);
        let s = crate::scene::Scene::parse(&under).unwrap();
        assert!(crate::run::plan_scene(&s, &under).is_ok());
    }
}
