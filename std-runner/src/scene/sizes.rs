//! `particles.distribution`: the sizes of a fill drawn from a distribution — discrete
//! diameters by number or by mass, a log-normal cut to a range, or a measured sieve
//! analysis — each as the inverse of its cumulative distribution **by number**, so one
//! uniform draw per particle (`rng::counter_uniform(seed, id, 0)`, as the uniform fill's)
//! gives its diameter. The arithmetic is +, −, ×, ÷, √ and the pinned `libm` (`log`,
//! `exp`, `erfc`), so the sizes have the same bits on every platform.

use crate::ranges::check;
use serde::{Deserialize, Serialize};
use silodem_core::ConfigError;

/// What the fractions of a distribution count.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Basis {
    /// The fraction of the particles.
    #[default]
    Number,
    /// The fraction of the mass (of the volume: one density).
    Mass,
}

/// The kind of a size distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SizeKind {
    /// `diameters` with `fractions`.
    Discrete,
    /// ln d normal about ln `median` with deviation `sigma`, cut to [`min`, `max`].
    Lognormal,
    /// Sieve sizes `diameters` (ascending) and the mass fraction `passing` each.
    Sieve,
}

/// `particles.distribution`; the fields a kind does not use must be absent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SizeDistribution {
    /// `"discrete"`, `"lognormal"` or `"sieve"`.
    pub kind: SizeKind,
    /// Discrete: the diameters, m; sieve: the sieve sizes, ascending, m.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub diameters: Vec<f64>,
    /// Discrete: the fraction of each diameter (normalised).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fractions: Vec<f64>,
    /// Discrete and log-normal: whether fractions (the median) count particles or mass.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<Basis>,
    /// Log-normal: the median diameter (by `by`), m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub median: Option<f64>,
    /// Log-normal: the standard deviation of ln d.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Log-normal: the smallest diameter drawn, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Log-normal: the largest diameter drawn, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// Sieve: the mass fraction passing each sieve (from 0 at the first to 1 at the last,
    /// never decreasing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub passing: Vec<f64>,
}

const FIELD: &str = "particles.distribution";

/// Standard normal cumulative distribution Φ(z).
fn phi(z: f64) -> f64 {
    0.5 * libm::erfc(-z * core::f64::consts::FRAC_1_SQRT_2)
}

/// The z in [lo, hi] with Φ(z) = p, by bisection (Φ is monotonic; 200 halvings end at
/// adjacent doubles).
fn phi_inverse(p: f64, mut lo: f64, mut hi: f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if phi(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A checked distribution, ready to draw from.
#[derive(Clone, Debug, PartialEq)]
pub enum Sizes {
    /// Diameters and their cumulative number fractions (the last 1).
    Discrete {
        /// The diameters, m.
        diameters: Vec<f64>,
        /// Cumulative number fraction up to each.
        cumulative: Vec<f64>,
    },
    /// ln d ~ N(mu, sigma) by number, cut to [min, max]: z from alpha to beta.
    Lognormal {
        /// Mean of ln d by number.
        mu: f64,
        /// Deviation of ln d.
        sigma: f64,
        /// (ln min − mu) / sigma.
        alpha: f64,
        /// (ln max − mu) / sigma.
        beta: f64,
        /// Smallest diameter, m.
        min: f64,
        /// Largest diameter, m.
        max: f64,
    },
    /// Sieve intervals [edges[k], edges[k + 1]] with cumulative number fractions; within
    /// one the number density goes as d⁻³ (its mass spread evenly over the interval).
    Sieve {
        /// The sieve sizes, m.
        edges: Vec<f64>,
        /// Cumulative number fraction up to the end of each interval.
        cumulative: Vec<f64>,
    },
}

impl SizeDistribution {
    /// Check the fields for the kind and compile the number distribution.
    pub fn sizes(&self) -> Result<Sizes, ConfigError> {
        let unused = |name: &str, given: bool| {
            check(
                !given,
                &format!("{FIELD}.{name}"),
                "given",
                &format!("absent for kind = \"{}\"", self.kind_name()),
            )
        };
        let positive = |name: &str, x: f64| {
            check(
                x.is_finite() && x > 0.0,
                &format!("{FIELD}.{name}"),
                x,
                "a finite diameter > 0 m",
            )
        };
        match self.kind {
            SizeKind::Discrete => {
                unused("median", self.median.is_some())?;
                unused("sigma", self.sigma.is_some())?;
                unused("min", self.min.is_some())?;
                unused("max", self.max.is_some())?;
                unused("passing", !self.passing.is_empty())?;
                let n = self.diameters.len();
                check(
                    n >= 1,
                    &format!("{FIELD}.diameters"),
                    "[]",
                    "at least one diameter",
                )?;
                for (k, &d) in self.diameters.iter().enumerate() {
                    positive(&format!("diameters[{k}]"), d)?;
                }
                one_each(&self.fractions, n, "fractions", "diameter")?;
                for (k, &f) in self.fractions.iter().enumerate() {
                    check(
                        f.is_finite() && f >= 0.0,
                        &format!("{FIELD}.fractions[{k}]"),
                        f,
                        "a finite fraction >= 0",
                    )?;
                }
                let mass = self.by == Some(Basis::Mass);
                let weights: Vec<f64> = (self.diameters.iter().zip(&self.fractions))
                    .map(|(&d, &f)| if mass { f / (d * d * d) } else { f })
                    .collect();
                Ok(Sizes::Discrete {
                    diameters: self.diameters.clone(),
                    cumulative: cumulative(&weights, "fractions")?,
                })
            }
            SizeKind::Lognormal => {
                unused("diameters", !self.diameters.is_empty())?;
                unused("fractions", !self.fractions.is_empty())?;
                unused("passing", !self.passing.is_empty())?;
                let need = |name: &str, x: Option<f64>| {
                    x.ok_or_else(|| {
                        ConfigError::new(
                            format!("{FIELD}.{name}"),
                            "missing",
                            "required for kind = \"lognormal\"",
                        )
                    })
                };
                let (median, sigma) = (need("median", self.median)?, need("sigma", self.sigma)?);
                let (min, max) = (need("min", self.min)?, need("max", self.max)?);
                positive("median", median)?;
                check(
                    sigma.is_finite() && sigma > 0.0 && sigma <= 3.0,
                    &format!("{FIELD}.sigma"),
                    sigma,
                    "0 < sigma <= 3 (the deviation of ln d)",
                )?;
                positive("min", min)?;
                check(
                    max.is_finite() && max > min,
                    &format!("{FIELD}.max"),
                    max,
                    &format!("a finite diameter > min = {min} m"),
                )?;
                // By mass, ln d is normal with the same σ about ln median_mass, the number
                // median lying 3σ² lower.
                let mu = libm::log(median)
                    - if self.by == Some(Basis::Mass) {
                        3.0 * sigma * sigma
                    } else {
                        0.0
                    };
                let alpha = (libm::log(min) - mu) / sigma;
                let beta = (libm::log(max) - mu) / sigma;
                check(
                    phi(beta) - phi(alpha) > 1e-9,
                    &format!("{FIELD}.max"),
                    max,
                    "a range [min, max] that holds some of the distribution (more than 1e-9 of it)",
                )?;
                Ok(Sizes::Lognormal {
                    mu,
                    sigma,
                    alpha,
                    beta,
                    min,
                    max,
                })
            }
            SizeKind::Sieve => {
                unused("fractions", !self.fractions.is_empty())?;
                unused("median", self.median.is_some())?;
                unused("sigma", self.sigma.is_some())?;
                unused("min", self.min.is_some())?;
                unused("max", self.max.is_some())?;
                check(
                    self.by != Some(Basis::Number),
                    &format!("{FIELD}.by"),
                    "\"number\"",
                    "\"mass\" or absent (a sieve passes mass)",
                )?;
                let n = self.diameters.len();
                check(
                    n >= 2,
                    &format!("{FIELD}.diameters"),
                    format!("{n} sieves"),
                    "at least two sieve sizes",
                )?;
                for (k, &d) in self.diameters.iter().enumerate() {
                    positive(&format!("diameters[{k}]"), d)?;
                    if k > 0 {
                        check(
                            d > self.diameters[k - 1],
                            &format!("{FIELD}.diameters[{k}]"),
                            d,
                            &format!(
                                "> the sieve before it, {} m (ascending)",
                                self.diameters[k - 1]
                            ),
                        )?;
                    }
                }
                one_each(&self.passing, n, "passing", "sieve")?;
                for (k, &p) in self.passing.iter().enumerate() {
                    let (lo, allowed) = match k {
                        0 => (
                            0.0,
                            "0 at the first sieve (nothing passes the smallest)".to_string(),
                        ),
                        _ if k == n - 1 => (
                            1.0,
                            "1 at the last sieve (everything passes it)".to_string(),
                        ),
                        _ => (
                            self.passing[k - 1],
                            format!(
                                "from {} (the sieve before it: never decreasing) to 1",
                                self.passing[k - 1]
                            ),
                        ),
                    };
                    let ok = match k {
                        0 => p == 0.0,
                        _ if k == n - 1 => p == 1.0 && p >= self.passing[k - 1],
                        _ => p.is_finite() && p >= lo && p <= 1.0,
                    };
                    check(ok, &format!("{FIELD}.passing[{k}]"), p, &allowed)?;
                }
                // Number in an interval [a, b] of mass fraction w, spread evenly in d:
                // ∝ w ∫ d⁻³ dd / (b − a) = w (a⁻² − b⁻²) / (2 (b − a)).
                let d = &self.diameters;
                let weights: Vec<f64> = (0..n - 1)
                    .map(|k| {
                        let (a, b) = (d[k], d[k + 1]);
                        let w = self.passing[k + 1] - self.passing[k];
                        w * (1.0 / (a * a) - 1.0 / (b * b)) / (2.0 * (b - a))
                    })
                    .collect();
                Ok(Sizes::Sieve {
                    edges: d.clone(),
                    cumulative: cumulative(&weights, "passing")?,
                })
            }
        }
    }

    fn kind_name(&self) -> &'static str {
        match self.kind {
            SizeKind::Discrete => "discrete",
            SizeKind::Lognormal => "lognormal",
            SizeKind::Sieve => "sieve",
        }
    }
}

/// That the list `field` has `n` values, one per `what`.
fn one_each(values: &[f64], n: usize, field: &str, what: &str) -> Result<(), ConfigError> {
    check(
        values.len() == n,
        &format!("{FIELD}.{field}"),
        format!("{} values", values.len()),
        &format!("{n} values, one per {what}"),
    )
}

/// Normalised running sums of `weights` (the last exactly 1).
fn cumulative(weights: &[f64], field: &str) -> Result<Vec<f64>, ConfigError> {
    let total: f64 = weights.iter().sum();
    check(
        total > 0.0 && total.is_finite(),
        &format!("{FIELD}.{field}"),
        format!("{weights:?}"),
        "fractions that add up to more than 0",
    )?;
    let mut sum = 0.0;
    let mut out: Vec<f64> = weights
        .iter()
        .map(|w| {
            sum += w;
            sum / total
        })
        .collect();
    if let Some(last) = out.last_mut() {
        *last = 1.0;
    }
    Ok(out)
}

/// The cumulative fraction before entry `k` (0 before the first).
fn before(cumulative: &[f64], k: usize) -> f64 {
    if k == 0 {
        0.0
    } else {
        cumulative[k - 1]
    }
}

/// Whether entry `k` has a share of its own (a diameter or interval that is drawn).
fn has_share(cumulative: &[f64], k: usize) -> bool {
    cumulative[k] > before(cumulative, k)
}

/// The index of the first cumulative fraction above `u`, and where `u` lies inside it
/// (0 to 1).
fn pick(cumulative: &[f64], u: f64) -> (usize, f64) {
    let k = cumulative
        .iter()
        .position(|&c| u < c)
        .unwrap_or(cumulative.len() - 1);
    let lo = before(cumulative, k);
    let width = cumulative[k] - lo;
    let v = if width > 0.0 { (u - lo) / width } else { 0.0 };
    (k, crate::maths::min(crate::maths::max(v, 0.0), 1.0))
}

impl Sizes {
    /// The diameter of the particle whose uniform draw is `u` in [0, 1), m.
    pub fn diameter(&self, u: f64) -> f64 {
        match self {
            Sizes::Discrete {
                diameters,
                cumulative,
            } => diameters[pick(cumulative, u).0],
            Sizes::Lognormal {
                mu,
                sigma,
                alpha,
                beta,
                min,
                max,
            } => {
                let (pa, pb) = (phi(*alpha), phi(*beta));
                let z = phi_inverse(pa + u * (pb - pa), *alpha, *beta);
                let d = libm::exp(mu + sigma * z);
                crate::maths::min(crate::maths::max(d, *min), *max)
            }
            Sizes::Sieve { edges, cumulative } => {
                let (k, v) = pick(cumulative, u);
                let (a, b) = (edges[k], edges[k + 1]);
                // d⁻³ between a and b: 1/d² runs linearly from 1/a² to 1/b².
                let inv = 1.0 / (a * a) - v * (1.0 / (a * a) - 1.0 / (b * b));
                crate::maths::min(crate::maths::max(1.0 / inv.sqrt(), a), b)
            }
        }
    }

    /// The smallest and largest diameters drawn, m.
    pub fn range(&self) -> (f64, f64) {
        match self {
            Sizes::Discrete {
                diameters,
                cumulative,
            } => {
                // Only the diameters with a share of their own.
                let drawn = (0..diameters.len()).filter(|&k| has_share(cumulative, k));
                drawn.fold((f64::INFINITY, 0.0), |(lo, hi), k| {
                    (
                        crate::maths::min(lo, diameters[k]),
                        crate::maths::max(hi, diameters[k]),
                    )
                })
            }
            Sizes::Lognormal { min, max, .. } => (*min, *max),
            Sizes::Sieve { edges, cumulative } => {
                let share = |&k: &usize| has_share(cumulative, k);
                let first = (0..cumulative.len()).find(share).unwrap_or(0);
                let last = (0..cumulative.len()).rev().find(share).unwrap_or(0);
                (edges[first], edges[last + 1])
            }
        }
    }

    /// The mean d³ by number, m³ (the fill's volume per particle, π/6 of it), from 4096
    /// evenly spaced draws.
    pub fn mean_cube(&self) -> f64 {
        const N: usize = 4096;
        let sum: f64 = (0..N)
            .map(|k| {
                let d = self.diameter((k as f64 + 0.5) / N as f64);
                d * d * d
            })
            .sum();
        sum / N as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn discrete(by: Basis) -> SizeDistribution {
        SizeDistribution {
            kind: SizeKind::Discrete,
            diameters: vec![0.004, 0.006],
            fractions: vec![0.5, 0.5],
            by: Some(by),
            median: None,
            sigma: None,
            min: None,
            max: None,
            passing: Vec::new(),
        }
    }

    #[test]
    fn phi_and_its_inverse_agree() {
        assert!((phi(0.0) - 0.5).abs() < 1e-16);
        assert!((phi(1.959963984540054) - 0.975).abs() < 1e-12);
        for p in [1e-6, 0.025, 0.3, 0.5, 0.9, 0.999] {
            let z = phi_inverse(p, -10.0, 10.0);
            assert!((phi(z) - p).abs() < 1e-15, "{p}: {z}");
        }
    }

    #[test]
    fn mass_fractions_become_number_fractions() {
        let Sizes::Discrete { cumulative, .. } = discrete(Basis::Mass).sizes().unwrap() else {
            panic!()
        };
        // 0.5 / 4³ against 0.5 / 6³: 216 / (216 + 64) of the particles are the small ones.
        assert!((cumulative[0] - 216.0 / 280.0).abs() < 1e-15);
        let s = discrete(Basis::Number).sizes().unwrap();
        assert_eq!(s.diameter(0.49), 0.004);
        assert_eq!(s.diameter(0.51), 0.006);
        assert_eq!(s.range(), (0.004, 0.006));
    }

    #[test]
    fn a_sieve_interval_draws_inside_itself() {
        let s = SizeDistribution {
            kind: SizeKind::Sieve,
            diameters: vec![0.002, 0.003, 0.005],
            passing: vec![0.0, 0.0, 1.0],
            fractions: Vec::new(),
            ..discrete(Basis::Mass)
        }
        .sizes()
        .unwrap();
        assert_eq!(s.range(), (0.003, 0.005));
        for u in [0.0, 0.3, 0.999_999] {
            let d = s.diameter(u);
            assert!((0.003..=0.005).contains(&d), "{u}: {d}");
        }
    }
}
