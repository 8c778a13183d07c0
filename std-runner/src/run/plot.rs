//! Plots of a run (PNG, under `plots/`), drawn from the run's data, not from the run.

use super::{MassSample, RunError, Summary};
use crate::flow::Exit;
use crate::plot::{line_plot, LinePlot, Series};
use crate::scene::Scene;
use std::path::Path;

/// What the discharge plot shows.
pub struct DischargePlot<'a> {
    /// The scene (name, D and f for the title).
    pub scene: &'a Scene,
    /// Opening time, s (the plot's time origin).
    pub opened: f64,
    /// M(t).
    pub samples: &'a [MassSample],
    /// Exit events (the mass out at a given time).
    pub exits: &'a [Exit],
    /// The run's summary (Q, flowing intervals, clogs).
    pub summary: &'a Summary,
}

/// `DIR/discharge.png`: M(t) since the opening, the fitted Q over the flowing
/// intervals (shaded), and the clogs.
pub fn discharge_plot(dir: &Path, data: &DischargePlot) -> Result<(), RunError> {
    let (opened, summary) = (data.opened, data.summary);
    let m = Series {
        label: "M(t)".into(),
        points: data
            .samples
            .iter()
            .map(|s| (s.time - opened, s.mass))
            .collect(),
    };
    let mut series = vec![m];
    if let (Some(q), Some(first)) = (
        summary.flow_rate_kg_per_s,
        summary.flowing_intervals.first(),
    ) {
        // The fitted line through the mass out at the start of the first flowing interval.
        let t0 = first[0];
        let m0: f64 = data
            .exits
            .iter()
            .filter(|e| e.time <= t0)
            .fold(0.0, |m, e| m + e.mass);
        let t1 = summary.flowing_intervals.last().map_or(t0, |i| i[1]);
        let label = match summary.flow_rate_ci95_kg_per_s {
            Some(ci) => format!("Q = {q:.4} ± {ci:.4} kg/s"),
            None => format!("Q = {q:.4} kg/s"),
        };
        series.push(Series {
            label,
            points: vec![(t0 - opened, m0), (t1 - opened, m0 + q * (t1 - t0))],
        });
    }
    let clogs = Series {
        label: "clog starts".into(),
        points: summary
            .clogs
            .iter()
            .map(|c| {
                let m: f64 = data
                    .exits
                    .iter()
                    .filter(|e| e.time <= c.start)
                    .fold(0.0, |m, e| m + e.mass);
                (c.start - opened, m)
            })
            .collect(),
    };
    let shaded: Vec<(f64, f64)> = summary
        .flowing_intervals
        .iter()
        .map(|i| (i[0] - opened, i[1] - opened))
        .collect();
    let title = format!(
        "{}: D = {} mm, f = {} Hz, N = {}",
        data.scene.name,
        crate::maths::millimetres(data.scene.silo.orifice_diameter),
        data.scene.rotation.frequency,
        summary.particles
    );
    let markers = if clogs.points.is_empty() {
        vec![]
    } else {
        vec![clogs]
    };
    line_plot(
        &dir.join("discharge.png"),
        &LinePlot {
            title: &title,
            x_label: "time since opening (s)",
            y_label: "discharged mass M (kg)",
            series: &series,
            markers: &markers,
            shaded_x: &shaded,
        },
    )?;
    Ok(())
}
