//! `silodem report SWEEP_DIR`: fits and figures of a finished (or partial) sweep, and a
//! Markdown report comparing the run with the seed paper's claims.
//!
//! Reads `SWEEP_DIR/runs/*/summary.json` and `scene.toml` (the orifice D, frequency f,
//! particle diameter d), fits Janda's law per frequency and Beverloo's law, and writes
//! `report.md` and `plots/*.png` into SWEEP_DIR.

use crate::fit::{fit_beverloo, fit_janda, janda, janda_d_min, ratio_ci, Fit, Point};
use crate::plot::{line_plot, LinePlot, Series};
use crate::run::{RunError, Summary};
use crate::scene::Scene;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One finished run of the sweep.
#[derive(Clone, Debug)]
pub struct RunPoint {
    /// Folder name.
    pub name: String,
    /// Orifice diameter, m.
    pub d: f64,
    /// Rotation frequency, Hz.
    pub f: f64,
    /// Particle diameter (largest), m.
    pub particle_d: f64,
    /// Particle density, kg/m³.
    pub density: f64,
    /// The run's summary.
    pub summary: Summary,
}

/// Read every finished run of a sweep folder.
pub fn read_runs(dir: &Path) -> Result<Vec<RunPoint>, RunError> {
    let runs = dir.join("runs");
    let mut out = Vec::new();
    let entries =
        std::fs::read_dir(&runs).map_err(|e| RunError::Io(format!("{}: {e}", runs.display())))?;
    let mut names: Vec<_> = entries.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    names.sort();
    for path in names {
        let (Ok(s), Ok(t)) = (
            std::fs::read_to_string(path.join("summary.json")),
            std::fs::read_to_string(path.join("scene.toml")),
        ) else {
            continue;
        };
        let Ok(summary) = serde_json::from_str::<Summary>(&s) else {
            continue;
        };
        if !summary.finished {
            continue;
        }
        let scene = Scene::parse(&t).map_err(RunError::Scene)?;
        let (_, r_hi) = scene
            .radius_range()
            .map_err(|e| RunError::Io(e.to_string()))?;
        out.push(RunPoint {
            name: path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            d: scene.silo.orifice_diameter,
            f: scene.rotation.frequency,
            particle_d: 2.0 * r_hi,
            density: scene.materials[scene.particles.material as usize].density,
            summary,
        });
    }
    Ok(out)
}

/// Mean Q (kg/s) and the half-width of its 95 % interval over the seeds of one (D, f):
/// from the runs' own intervals for one seed, from the spread of the seeds otherwise.
fn mean_q(points: &[&RunPoint]) -> Option<(f64, f64)> {
    let qs: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|p| {
            p.summary
                .flow_rate_kg_per_s
                .map(|q| (q, p.summary.flow_rate_ci95_kg_per_s.unwrap_or(f64::NAN)))
        })
        .collect();
    match qs.len() {
        0 => None,
        1 => Some(qs[0]),
        n => {
            let mean = qs.iter().map(|q| q.0).sum::<f64>() / n as f64;
            let var = qs.iter().map(|q| (q.0 - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            Some((
                mean,
                crate::flow::student_t95(n - 1) * (var / n as f64).sqrt(),
            ))
        }
    }
}

fn key(x: f64) -> i64 {
    (x * 1e9).round() as i64
}

/// Write `report.md` and the figures for the sweep in `dir`.
pub fn report(dir: &Path) -> Result<String, RunError> {
    let runs = read_runs(dir)?;
    if runs.is_empty() {
        return Err(RunError::Io(format!("{}: no finished runs", dir.display())));
    }
    let d_p = runs[0].particle_d;
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots)
        .map_err(|e| RunError::Io(format!("{}: {e}", plots.display())))?;
    // (f, D) → runs
    let mut by_fd: BTreeMap<(i64, i64), Vec<&RunPoint>> = BTreeMap::new();
    for r in &runs {
        by_fd.entry((key(r.f), key(r.d))).or_default().push(r);
    }
    let freqs: Vec<i64> = by_fd
        .keys()
        .map(|k| k.0)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let mut md = String::new();
    let _ = writeln!(md, "# Sweep report: {}\n", dir.display());
    let _ = writeln!(
        md,
        "{} finished runs; particle diameter d = {} mm.\n",
        runs.len(),
        d_p * 1e3
    );
    let _ = writeln!(md, "## Flow rate per (D, f)\n\n| D (mm) | D/d | f (Hz) | runs | clogged | Q (kg/s) | 95 % CI |\n|---|---|---|---|---|---|---|");
    for ((f, d), pts) in &by_fd {
        let clogged = pts.iter().filter(|p| p.summary.clogged).count();
        let q = mean_q(pts);
        let _ = writeln!(
            md,
            "| {:.2} | {:.2} | {} | {} | {} | {} | {} |",
            *d as f64 * 1e-6,
            *d as f64 * 1e-9 / d_p,
            *f as f64 * 1e-9,
            pts.len(),
            clogged,
            q.map_or("–".into(), |q| format!("{:.5}", q.0)),
            q.map_or("–".into(), |q| format!("± {:.5}", q.1)),
        );
    }
    // Janda fits per f.
    let mut fits: BTreeMap<i64, Fit> = BTreeMap::new();
    let mut series = Vec::new();
    let mut markers = Vec::new();
    for &f in &freqs {
        let data: Vec<Point> = by_fd
            .iter()
            .filter(|((ff, _), _)| *ff == f)
            .filter_map(|((_, d), pts)| {
                let flowing: Vec<&RunPoint> =
                    pts.iter().copied().filter(|p| !p.summary.clogged).collect();
                mean_q(&flowing).map(|(q, ci)| Point {
                    x: *d as f64 * 1e-9,
                    y: q,
                    sigma: ci.is_finite().then_some(ci / 1.96),
                })
            })
            .collect();
        markers.push(Series {
            label: format!("f = {} Hz", f as f64 * 1e-9),
            points: data.iter().map(|p| (p.x / d_p, p.y)).collect(),
        });
        if data.len() >= 4 {
            if let Some(fit) = fit_janda(&data, d_p) {
                let lo = data.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
                let hi = data.iter().map(|p| p.x).fold(0.0, f64::max);
                series.push(Series {
                    label: format!("Janda fit, f = {} Hz", f as f64 * 1e-9),
                    points: (0..=50)
                        .map(|k| {
                            let x = lo + (hi - lo) * k as f64 / 50.0;
                            (x / d_p, janda(x, &fit.params).0)
                        })
                        .collect(),
                });
                fits.insert(f, fit);
            }
        }
    }
    line_plot(
        &plots.join("q_vs_d.png"),
        &LinePlot {
            title: "Q vs D with Janda fits",
            x_label: "D / d",
            y_label: "Q (kg/s)",
            series: &series,
            markers: &markers,
            shaded_x: &[],
        },
    )
    .map_err(RunError::Io)?;
    let _ = writeln!(md, "\n![Q vs D](plots/q_vs_d.png)\n\n## Janda fits, Q = C (1 − α₁ e^(−D/α₂)) D^(5/2)\n\n| f (Hz) | C | α₁ | α₂ (mm) | D_min = α₂ ln α₁ (d) | χ²/dof |\n|---|---|---|---|---|---|");
    let mut dmin_pts = Vec::new();
    for (f, fit) in &fits {
        let (dm, dm_e) = janda_d_min(fit);
        dmin_pts.push((*f as f64 * 1e-9, dm / d_p));
        let _ = writeln!(
            md,
            "| {} | {:.1} ± {:.1} | {:.3} ± {:.3} | {:.2} ± {:.2} | {:.2} ± {:.2} | {:.2} |",
            *f as f64 * 1e-9,
            fit.params[0],
            fit.std_error(0),
            fit.params[1],
            fit.std_error(1),
            fit.params[2] * 1e3,
            fit.std_error(2) * 1e3,
            dm / d_p,
            dm_e / d_p,
            fit.chi2 / fit.dof.max(1) as f64
        );
    }
    if fits.is_empty() {
        let _ = writeln!(
            md,
            "| – | no frequency has flowing runs at 4 or more orifices | | | | |"
        );
    }
    if !dmin_pts.is_empty() {
        line_plot(
            &plots.join("d_min_vs_f.png"),
            &LinePlot {
                title: "D_min vs f",
                x_label: "f (Hz)",
                y_label: "D_min / d",
                series: &[],
                markers: &[Series {
                    label: "D_min".into(),
                    points: dmin_pts,
                }],
                shaded_x: &[],
            },
        )
        .map_err(RunError::Io)?;
        let _ = writeln!(md, "\n![D_min vs f](plots/d_min_vs_f.png)");
    }
    // Beverloo over the largest frequency's flowing points.
    if let Some(&f) = freqs.last() {
        let data: Vec<Point> = by_fd
            .iter()
            .filter(|((ff, _), _)| *ff == f)
            .filter_map(|((_, d), pts)| {
                mean_q(pts).map(|(q, _)| Point {
                    x: *d as f64 * 1e-9,
                    y: q,
                    sigma: None,
                })
            })
            .collect();
        let rho_b = 0.6 * runs[0].density;
        if data.len() >= 3 {
            if let Some(b) = fit_beverloo(&data, rho_b, 9.81, d_p) {
                let _ = writeln!(md, "\nBeverloo at f = {} Hz (ρ_b = 0.6 ρ_p = {rho_b:.0} kg/m³): C = {:.3} ± {:.3}, k = {:.2} ± {:.2}.",
                    f as f64 * 1e-9, b.params[0], b.std_error(0), b.params[1], b.std_error(1));
            }
        }
    }
    // Q / Q(f max) vs f per D.
    let f_ref = *freqs.last().expect("runs");
    let mut ratio_series = Vec::new();
    let ds: Vec<i64> = by_fd
        .keys()
        .map(|k| k.1)
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    for &d in &ds {
        let Some((q1, c1)) = by_fd.get(&(f_ref, d)).and_then(|p| mean_q(p)) else {
            continue;
        };
        let pts: Vec<(f64, f64)> = freqs
            .iter()
            .filter_map(|&f| {
                by_fd
                    .get(&(f, d))
                    .and_then(|p| mean_q(p))
                    .map(|(q, c)| (f as f64 * 1e-9, ratio_ci(q, c, q1, c1).0))
            })
            .collect();
        ratio_series.push(Series {
            label: format!("D = {:.2} d", d as f64 * 1e-9 / d_p),
            points: pts,
        });
    }
    line_plot(
        &plots.join("q_ratio_vs_f.png"),
        &LinePlot {
            title: &format!("Q / Q(f = {} Hz)", f_ref as f64 * 1e-9),
            x_label: "f (Hz)",
            y_label: "Q / Q_ref",
            series: &ratio_series,
            markers: &[],
            shaded_x: &[],
        },
    )
    .map_err(RunError::Io)?;
    let _ = writeln!(md, "\n![Q ratio vs f](plots/q_ratio_vs_f.png)\n");
    // The seed paper's claims, judged from this sweep's data.
    let _ = writeln!(md, "## The paper's claims against this sweep\n\n| claim (seed paper) | this sweep | verdict |\n|---|---|---|");
    let dd = |d: i64| d as f64 * 1e-9 / d_p;
    let f0 = key(0.0);
    let static_runs: Vec<(f64, bool)> = by_fd
        .iter()
        .filter(|((f, _), _)| *f == f0)
        .map(|((_, d), p)| (dd(*d), p.iter().all(|r| r.summary.clogged)))
        .collect();
    let claim = |md: &mut String, c: &str, here: String, verdict: &str| {
        let _ = writeln!(md, "| {c} | {here} | {verdict} |");
    };
    if static_runs.is_empty() {
        claim(
            &mut md,
            "f = 0: permanent clogs below ≈ 4.5–4.8 d",
            "no f = 0 runs".into(),
            "not evaluated",
        );
    } else {
        let clog_max = static_runs
            .iter()
            .filter(|r| r.1)
            .map(|r| r.0)
            .fold(f64::NAN, f64::max);
        let flow_min = static_runs
            .iter()
            .filter(|r| !r.1)
            .map(|r| r.0)
            .fold(f64::NAN, f64::min);
        let verdict = if clog_max.is_finite()
            && flow_min.is_finite()
            && clog_max < flow_min
            && (3.5..=6.0).contains(&(0.5 * (clog_max + flow_min)))
        {
            "reproduced"
        } else if clog_max.is_finite() || flow_min.is_finite() {
            "partly (threshold not bracketed near 4.5–4.8 d)"
        } else {
            "not evaluated"
        };
        claim(
            &mut md,
            "f = 0: permanent clogs below ≈ 4.5–4.8 d",
            format!("clogged up to {clog_max:.2} d, flowing from {flow_min:.2} d"),
            verdict,
        );
    }
    let small_rot: Vec<&RunPoint> = runs
        .iter()
        .filter(|r| r.f > 0.0 && r.d / d_p < 2.5)
        .collect();
    if small_rot.is_empty() {
        claim(
            &mut md,
            "rotation keeps D ≈ 2 d flowing",
            "no rotating runs below 2.5 d".into(),
            "not evaluated",
        );
    } else {
        let flowing = small_rot.iter().filter(|r| !r.summary.clogged).count();
        claim(
            &mut md,
            "rotation keeps D ≈ 2 d flowing",
            format!(
                "{flowing} of {} rotating runs below 2.5 d end unclogged",
                small_rot.len()
            ),
            if flowing == small_rot.len() {
                "reproduced"
            } else if flowing > 0 {
                "partly"
            } else {
                "not reproduced"
            },
        );
    }
    for (label, small) in [
        ("D ≤ 3.3 d: Q rises strongly with f", true),
        (
            "D > 3.3 d: Q(f) weakly non-monotonic, minimum ≈ 95 % of Q(f = 1 Hz)",
            false,
        ),
    ] {
        let mut lines = Vec::new();
        for &d in ds.iter().filter(|&&d| (dd(d) <= 3.3) == small) {
            let qs: Vec<(f64, f64)> = freqs
                .iter()
                .filter_map(|&f| {
                    by_fd
                        .get(&(f, d))
                        .and_then(|p| mean_q(p))
                        .map(|q| (f as f64 * 1e-9, q.0))
                })
                .collect();
            if qs.len() >= 2 {
                let last = qs.last().expect("two").1;
                let min = qs.iter().map(|q| q.1 / last).fold(f64::INFINITY, f64::min);
                lines.push(format!(
                    "{:.2} d: Q(f)/Q(f_max) from {:.3} (min {:.3})",
                    dd(d),
                    qs[0].1 / last,
                    min
                ));
            }
        }
        if lines.is_empty() {
            claim(
                &mut md,
                label,
                "fewer than two frequencies with flow".into(),
                "not evaluated",
            );
        } else {
            claim(
                &mut md,
                label,
                lines.join("; "),
                "see the ratios (judged by eye: single seeds)",
            );
        }
    }
    if fits.len() >= 2 {
        let cs: Vec<String> = fits
            .iter()
            .map(|(f, fit)| {
                format!(
                    "f = {}: C = {:.0} ± {:.0}",
                    *f as f64 * 1e-9,
                    fit.params[0],
                    fit.std_error(0)
                )
            })
            .collect();
        claim(
            &mut md,
            "C constant across f; α₁, α₂ change monotonically",
            cs.join("; "),
            "see the fit table",
        );
    } else {
        claim(
            &mut md,
            "C constant across f; α₁, α₂ change monotonically",
            "fewer than two frequencies with a Janda fit".into(),
            "not evaluated",
        );
    }
    match fits.get(&f0) {
        Some(fit) => {
            let (dm, e) = janda_d_min(fit);
            claim(
                &mut md,
                "D_min(f = 0) ≈ 1.5 d",
                format!("{:.2} ± {:.2} d", dm / d_p, e / d_p),
                if (dm / d_p - 1.52).abs() < 2.0 * e / d_p + 0.3 {
                    "reproduced"
                } else {
                    "not reproduced"
                },
            );
        }
        None => claim(
            &mut md,
            "D_min(f = 0) ≈ 1.5 d",
            "no Janda fit at f = 0 (needs ≥ 4 flowing orifices)".into(),
            "not evaluated",
        ),
    }
    claim(
        &mut md,
        "⟨p^k⟩ trends; funnel flow at f = 0 turning to mass flow",
        "needs the coarse-grained fields of each run".into(),
        "not evaluated by this report",
    );
    let path = dir.join("report.md");
    crate::dump::write_atomically(&path, md.as_bytes())
        .map_err(|e| RunError::Io(format!("{}: {e}", path.display())))?;
    Ok(md)
}
