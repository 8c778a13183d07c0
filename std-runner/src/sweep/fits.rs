//! The fits of a sweep report: Janda's law per frequency over the flowing runs, D_min
//! from each, and Beverloo's law at the highest frequency.

use super::data::{mean_q, unkey, RunPoint, SweepData};
use crate::fit::{fit_beverloo, fit_janda, janda_d_min, Fit, Point};
use std::collections::BTreeMap;

/// Whether every parameter of a fit is larger than its standard error.
pub fn well_determined(fit: &Fit) -> bool {
    (0..fit.params.len()).all(|k| fit.std_error(k) < fit.params[k].abs())
}

/// The Janda data and fits of a sweep.
pub struct JandaFits {
    /// Per frequency (ascending): the mean Q of the flowing runs at each D, weighted by
    /// their intervals (σ = half-width / 1.96).
    pub points: Vec<(i64, Vec<Point>)>,
    /// The fits, for the frequencies with flowing runs at four or more orifices.
    pub fits: BTreeMap<i64, Fit>,
}

impl JandaFits {
    /// Fit every frequency of `data`.
    pub fn of(data: &SweepData) -> JandaFits {
        let mut points = Vec::new();
        let mut fits = BTreeMap::new();
        for &f in &data.freqs {
            let pts = janda_points(data, f);
            if pts.len() >= 4 {
                if let Some(fit) = fit_janda(&pts, data.d_p) {
                    fits.insert(f, fit);
                }
            }
            points.push((f, pts));
        }
        JandaFits { points, fits }
    }

    /// (f in Hz, D_min / d) of every fit.
    pub fn d_min_points(&self, d_p: f64) -> Vec<(f64, f64)> {
        self.fits
            .iter()
            .map(|(f, fit)| (unkey(*f), janda_d_min(fit).0 / d_p))
            .collect()
    }
}

/// The Janda data at frequency `f`: mean Q over the unclogged runs per D; a point without
/// an interval gets the widest of the others (rather than turning the whole fit
/// unweighted).
fn janda_points(data: &SweepData, f: i64) -> Vec<Point> {
    let pts: Vec<Point> = data
        .by_fd
        .iter()
        .filter(|((ff, _), _)| *ff == f)
        .filter_map(|((_, d), pts)| {
            let flowing: Vec<&RunPoint> =
                pts.iter().copied().filter(|p| !p.summary.clogged).collect();
            mean_q(&flowing).map(|(q, ci)| Point {
                x: unkey(*d),
                y: q,
                sigma: ci.is_finite().then_some(ci / 1.96),
            })
        })
        .collect();
    let widest = pts
        .iter()
        .filter_map(|p| p.sigma)
        .fold(f64::NAN, crate::maths::max);
    pts.into_iter()
        .map(|p| Point {
            sigma: p.sigma.or(widest.is_finite().then_some(widest)),
            ..p
        })
        .collect()
}

/// Beverloo's law at the highest frequency over the mean Q of every D (at least three),
/// with the bulk density ρ_b = 0.6 ρ_p: (f in Hz, ρ_b, the fit).
pub fn beverloo(data: &SweepData) -> Option<(f64, f64, Fit)> {
    let f = *data.freqs.last()?;
    let pts: Vec<Point> = data
        .by_fd
        .iter()
        .filter(|((ff, _), _)| *ff == f)
        .filter_map(|((_, d), pts)| {
            mean_q(pts).map(|(q, _)| Point {
                x: unkey(*d),
                y: q,
                sigma: None,
            })
        })
        .collect();
    let rho_b = 0.6 * data.runs[0].density;
    if pts.len() < 3 {
        return None;
    }
    fit_beverloo(&pts, rho_b, 9.81, data.d_p).map(|b| (unkey(f), rho_b, b))
}
