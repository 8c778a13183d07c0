//! The outputs of the trade study: `results.csv`, the Markdown tables (`trade.md`) and
//! the figure (`trade.png`).

use super::Trade;
use std::fmt::Write as _;
use std::path::Path;

impl Trade {
    /// `results.csv`: one row per point.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "youngs_modulus_pa,steps_per_hertz_time,dt_s,dt_max_s,refused,restitution,\
             restitution_error,collision_overlap_over_d,energy_drift,energy_wall_s,\
             flow_rate_kg_per_s,flow_rate_ci95_kg_per_s,q_deviation,q_deviation_ci95,\
             discharge_wall_s,particle_steps_per_s,silo_overlap_over_d,silo_mean_overlap_over_d,\
             state_hash,seeds,flow_rate_seed_scatter_ci95_kg_per_s\n",
        );
        let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
        for p in &self.points {
            let dev = self.q_deviation(p);
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
                num((!p.discharges.is_empty()).then(|| {
                    p.discharges
                        .iter()
                        .map(|s| s.particle_steps_per_second)
                        .sum::<f64>()
                        / p.discharges.len() as f64
                })),
                num(p.silo_overlap),
                num(p.silo_mean_overlap),
                // One hash per seed, seed order.
                p.discharges
                    .iter()
                    .map(|s| s.state_hash.as_str())
                    .collect::<Vec<_>>()
                    .join(" "),
                p.discharges.len(),
                num(p.q_seed_scatter()),
            );
        }
        s
    }

    /// `models.csv`: one row per contact model ([`super::models`]).
    pub fn models_csv(&self) -> String {
        let mut out = String::from("model,law,particle_steps_per_s,time_vs_hertz,contacts\n");
        for m in &self.models {
            let _ = writeln!(
                out,
                "{},\"{}\",{:.4e},{:.4},{}",
                m.name, m.law, m.rate, m.time_ratio, m.contacts
            );
        }
        out
    }

    /// The Markdown tables: every point, then the Pareto front, then what each contact
    /// model costs.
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
        if self.points.iter().any(|p| p.discharges.len() > 1) {
            let _ = writeln!(md, "\nQ of each point over its seeds: the mean, its 95 % half-width from the runs' own intervals (added in quadrature), and the seeds' scatter as a 95 % half-width of their mean (Student t), which checks the first:\n\n| Y (Pa) | t_H/dt | seeds | flowing time (s) | Q (kg/s) | ± runs' intervals | ± seeds' scatter |\n|---|---|---|---|---|---|---|");
            for p in self.points.iter().filter(|p| !p.discharges.is_empty()) {
                let Some((q, c)) = p.q() else { continue };
                let flowing: f64 = p
                    .discharges
                    .iter()
                    .flat_map(|s| &s.flowing_intervals)
                    .map(|w| w[1] - w[0])
                    .sum();
                let _ = writeln!(
                    md,
                    "| {:.0e} | {:.1} | {} | {flowing:.1} | {q:.5} | {:.5} ({:.1} %) | {} |",
                    p.youngs,
                    p.divisor,
                    p.discharges.len(),
                    c,
                    100.0 * c / q,
                    p.q_seed_scatter()
                        .map_or("–".into(), |h| format!("{h:.5} ({:.1} %)", 100.0 * h / q)),
                );
            }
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
        if !self.models.is_empty() {
            let _ = writeln!(
                md,
                "\nWhat each contact model costs: {} of the paper's spheres poured into a 6 cm box (Y = {:.0e} Pa, e_n = 0.9, μ = 0.5), the same steps under each law, best of three rounds taken in turn (wall clock: noisy on a shared machine):\n\n| model | law | particle-steps/s | time / Hertz's | contacts |\n|---|---|---|---|---|",
                super::models::SPHERES,
                super::models::YOUNGS
            );
            for m in &self.models {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.3e} | {:.2} | {} |",
                    m.name, m.law, m.rate, m.time_ratio, m.contacts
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
                        libm::log10(p.wall_s()?),
                        libm::log10(crate::maths::max(100.0 * self.worst_error(p)?, 1e-4)),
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
