//! Least-squares fits of the flow rate: Janda et al. (2012),
//! Q = C (1 − α₁ e^{−D/α₂}) D^{5/2}, and Beverloo, Q = C ρ_b √g (D − k d)^{5/2}; with
//! parameter standard errors from the covariance matrix, and D_min = α₂ ln α₁.

// Small dense linear algebra indexes rows and columns together.
#![allow(clippy::needless_range_loop)]

/// One data point: x (orifice diameter, m), y (flow rate, kg/s) and its standard
/// deviation (None: unweighted).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Standard deviation of y.
    pub sigma: Option<f64>,
}

/// A fitted model.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Best parameters.
    pub params: Vec<f64>,
    /// Their covariance (scaled by the reduced χ² when the data carry no σ).
    pub covariance: Vec<Vec<f64>>,
    /// Residual sum of squares (weighted when σ are given).
    pub chi2: f64,
    /// Degrees of freedom (points − parameters).
    pub dof: usize,
    /// Iterations used.
    pub iterations: usize,
    /// Whether every point carried a σ (χ² is then in units of σ²; otherwise it is the
    /// plain residual sum of squares, in the data's units squared).
    pub weighted: bool,
}

impl Fit {
    /// Standard error of parameter k.
    pub fn std_error(&self, k: usize) -> f64 {
        crate::maths::max(self.covariance[k][k], 0.0).sqrt()
    }
}

/// Solve the symmetric positive system A x = b (Gauss–Jordan with partial pivoting);
/// also returns A⁻¹. `None` if singular.
pub fn solve(a: &[Vec<f64>], b: &[f64]) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
    let n = b.len();
    let mut m: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            let mut row = a[i].clone();
            row.extend((0..n).map(|j| if i == j { 1.0 } else { 0.0 }));
            row.push(b[i]);
            row
        })
        .collect();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[pivot][col].abs() < 1e-300 {
            return None;
        }
        m.swap(col, pivot);
        let p = m[col][col];
        for v in m[col].iter_mut() {
            *v /= p;
        }
        for i in 0..n {
            if i != col {
                let f = m[i][col];
                if f != 0.0 {
                    for j in 0..=2 * n {
                        m[i][j] -= f * m[col][j];
                    }
                }
            }
        }
    }
    let x = m.iter().map(|row| row[2 * n]).collect();
    let inv = m.iter().map(|row| row[n..2 * n].to_vec()).collect();
    Some((x, inv))
}

/// Levenberg–Marquardt: minimise Σ ((y − f(x; p))/σ)². `model(x, p)` returns the value
/// and the gradient with respect to p.
pub fn levenberg_marquardt(
    data: &[Point],
    p0: &[f64],
    model: impl Fn(f64, &[f64]) -> (f64, Vec<f64>),
) -> Option<Fit> {
    let np = p0.len();
    if data.len() <= np {
        return None;
    }
    let weighted = data.iter().all(|d| d.sigma.is_some_and(|s| s > 0.0));
    let w = |d: &Point| {
        if weighted {
            1.0 / (d.sigma.unwrap() * d.sigma.unwrap())
        } else {
            1.0
        }
    };
    let chi2 = |p: &[f64]| -> f64 {
        data.iter()
            .map(|d| {
                let r = d.y - model(d.x, p).0;
                w(d) * r * r
            })
            .sum()
    };
    let normal = |p: &[f64]| {
        let mut a = vec![vec![0.0; np]; np];
        let mut g = vec![0.0; np];
        for d in data {
            let (f, grad) = model(d.x, p);
            let r = d.y - f;
            for i in 0..np {
                g[i] += w(d) * grad[i] * r;
                for j in 0..np {
                    a[i][j] += w(d) * grad[i] * grad[j];
                }
            }
        }
        (a, g)
    };
    let mut p = p0.to_vec();
    let mut current = chi2(&p);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    for it in 0..500 {
        iterations = it + 1;
        let (a, g) = normal(&p);
        let mut damped = a.clone();
        for i in 0..np {
            damped[i][i] *= 1.0 + lambda;
            if damped[i][i] == 0.0 {
                damped[i][i] = lambda;
            }
        }
        let Some((step, _)) = solve(&damped, &g) else {
            lambda *= 10.0;
            continue;
        };
        let trial: Vec<f64> = p.iter().zip(&step).map(|(a, b)| a + b).collect();
        let t = chi2(&trial);
        if t.is_finite() && t <= current {
            let converged = (current - t) <= 1e-14 * crate::maths::max(current, 1e-300);
            p = trial;
            current = t;
            lambda = crate::maths::max(lambda * 0.3, 1e-12);
            if converged {
                break;
            }
        } else {
            lambda *= 10.0;
            if lambda > 1e12 {
                break;
            }
        }
    }
    let (a, _) = normal(&p);
    let (_, inv) = solve(&a, &vec![0.0; np])?;
    let dof = data.len() - np;
    let scale = if weighted { 1.0 } else { current / dof as f64 };
    let covariance = inv
        .iter()
        .map(|row| row.iter().map(|v| v * scale).collect())
        .collect();
    Some(Fit {
        params: p,
        covariance,
        chi2: current,
        dof,
        iterations,
        weighted,
    })
}

/// Janda's Q(D) = C (1 − α₁ e^{−D/α₂}) D^{5/2} and its gradient in (C, α₁, α₂).
pub fn janda(d: f64, p: &[f64]) -> (f64, Vec<f64>) {
    let (c, a1, a2) = (p[0], p[1], p[2]);
    let d52 = d * d * d.sqrt();
    let e = libm::exp(-d / a2);
    let q = c * (1.0 - a1 * e) * d52;
    (
        q,
        vec![
            (1.0 - a1 * e) * d52,
            -c * e * d52,
            -c * a1 * e * d / (a2 * a2) * d52,
        ],
    )
}

/// Fit Janda's law; starting values from the largest orifices (C) and one particle
/// diameter scale (α₂).
pub fn fit_janda(data: &[Point], particle_diameter: f64) -> Option<Fit> {
    let big = data.iter().max_by(|a, b| a.x.total_cmp(&b.x))?;
    let c0 = big.y / (big.x * big.x * big.x.sqrt());
    levenberg_marquardt(data, &[c0, 0.5, particle_diameter], janda)
}

/// D_min = α₂ ln α₁ (zero flow) and its standard error from the fit's covariance.
pub fn janda_d_min(fit: &Fit) -> (f64, f64) {
    let (a1, a2) = (fit.params[1], fit.params[2]);
    let d = a2 * libm::log(a1);
    let g = [a2 / a1, libm::log(a1)];
    let c = &fit.covariance;
    let var = g[0] * g[0] * c[1][1] + 2.0 * g[0] * g[1] * c[1][2] + g[1] * g[1] * c[2][2];
    (d, crate::maths::max(var, 0.0).sqrt())
}

/// Beverloo's Q(D) = C ρ_b √g (D − k d)^{5/2}, gradient in (C, k).
pub fn beverloo(
    rho_b: f64,
    g: f64,
    particle_diameter: f64,
) -> impl Fn(f64, &[f64]) -> (f64, Vec<f64>) {
    move |d: f64, p: &[f64]| {
        let (c, k) = (p[0], p[1]);
        let e = crate::maths::max(d - k * particle_diameter, 0.0);
        let base = rho_b * g.sqrt();
        let q = c * base * e * e * e.sqrt();
        (
            q,
            vec![
                base * e * e * e.sqrt(),
                -c * base * 2.5 * e * e.sqrt() * particle_diameter,
            ],
        )
    }
}

/// Fit Beverloo's law (C, k) for bulk density ρ_b and particle diameter d.
pub fn fit_beverloo(data: &[Point], rho_b: f64, g: f64, particle_diameter: f64) -> Option<Fit> {
    levenberg_marquardt(data, &[0.58, 1.5], beverloo(rho_b, g, particle_diameter))
}

/// r = a/b and the half-width of its 95 % interval from those of a and b (first order).
pub fn ratio_ci(a: f64, a_ci: f64, b: f64, b_ci: f64) -> (f64, f64) {
    // |r| √((δa/a)² + (δb/b)²), written without dividing by a so that a = 0 works.
    let (da, db) = (a_ci / b, a * b_ci / (b * b));
    (a / b, (da * da + db * db).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic normal deviate (Box–Muller on splitmix64).
    fn normals(seed: u64, n: usize) -> Vec<f64> {
        let mut rng = crate::rng::Rng(seed);
        let mut next = || rng.next_unit();
        (0..n)
            .map(|_| {
                let (u, v) = (crate::maths::max(next(), 1e-300), next());
                (-2.0 * libm::log(u)).sqrt() * libm::cos(2.0 * std::f64::consts::PI * v)
            })
            .collect()
    }

    #[test]
    fn janda_fit_recovers_known_parameters_with_honest_errors() {
        // The paper's scale: d = 5.8 mm, D from 2 d to 9 d, Q ~ 0.01–0.5 kg/s.
        let truth = [600.0, 0.8, 0.008];
        let d = 0.0058;
        let xs: Vec<f64> = (0..15).map(|k| d * (2.0 + 0.5 * k as f64)).collect();
        let rel = 0.02;
        // Many noisy replicas: the spread of the estimates must match the claimed errors.
        let mut estimates = Vec::new();
        let mut claimed = Vec::new();
        for rep in 0..200 {
            let noise = normals(100 + rep, xs.len());
            let data: Vec<Point> = xs
                .iter()
                .zip(&noise)
                .map(|(&x, z)| {
                    let q = janda(x, &truth).0;
                    Point {
                        x,
                        y: q * (1.0 + rel * z),
                        sigma: Some(rel * q),
                    }
                })
                .collect();
            let fit = fit_janda(&data, d).unwrap();
            estimates.push(fit.params.clone());
            claimed.push([fit.std_error(0), fit.std_error(1), fit.std_error(2)]);
        }
        for k in 0..3 {
            let mean = estimates.iter().map(|e| e[k]).sum::<f64>() / estimates.len() as f64;
            let sd = (estimates
                .iter()
                .map(|e| (e[k] - mean) * (e[k] - mean))
                .sum::<f64>()
                / (estimates.len() - 1) as f64)
                .sqrt();
            let claim = claimed.iter().map(|c| c[k]).sum::<f64>() / claimed.len() as f64;
            assert!(
                (mean - truth[k]).abs()
                    < 3.0 * sd / (estimates.len() as f64).sqrt() + 0.02 * truth[k].abs(),
                "param {k}: mean {mean} vs {}",
                truth[k]
            );
            assert!(
                (claim / sd - 1.0).abs() < 0.25,
                "param {k}: claimed error {claim} vs spread {sd}"
            );
        }
    }

    #[test]
    fn d_min_and_ratio() {
        let fit = Fit {
            params: vec![600.0, libm::exp(0.8), 0.01],
            covariance: vec![vec![0.0; 3]; 3],
            chi2: 0.0,
            dof: 1,
            iterations: 1,
            weighted: true,
        };
        let (d, e) = janda_d_min(&fit);
        assert!((d - 0.008).abs() < 1e-12);
        assert_eq!(e, 0.0);
        let (r, ci) = ratio_ci(2.0, 0.2, 4.0, 0.0);
        assert_eq!(r, 0.5);
        assert!((ci - 0.05).abs() < 1e-12);
        // Both intervals: |r| √((δa/a)² + (δb/b)²); a zero numerator keeps δa/b.
        let (_, ci) = ratio_ci(2.0, 0.2, 4.0, 0.4);
        assert!((ci - 0.5 * (0.01f64 + 0.01).sqrt()).abs() < 1e-12);
        assert_eq!(ratio_ci(0.0, 0.2, 4.0, 0.4), (0.0, 0.05));
    }

    #[test]
    fn beverloo_fit_recovers_c_and_k() {
        let (rho, g, d) = (1600.0, 9.81, 0.0058);
        let model = beverloo(rho, g, d);
        let noise = normals(7, 12);
        let data: Vec<Point> = (0..12)
            .map(|k| {
                let x = d * (4.0 + k as f64);
                let q = model(x, &[0.58, 1.4]).0;
                Point {
                    x,
                    y: q * (1.0 + 0.01 * noise[k]),
                    sigma: None,
                }
            })
            .collect();
        let fit = fit_beverloo(&data, rho, g, d).unwrap();
        assert!(
            (fit.params[0] - 0.58).abs() < 3.0 * fit.std_error(0) + 0.01,
            "{fit:?}"
        );
        assert!(
            (fit.params[1] - 1.4).abs() < 3.0 * fit.std_error(1) + 0.05,
            "{fit:?}"
        );
    }
}
