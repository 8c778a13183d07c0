//! `silodem report SWEEP_DIR`: fits and figures of a finished (or partial) sweep, and a
//! Markdown report comparing the run with the seed paper's claims.
//!
//! Reads `SWEEP_DIR/runs/*/summary.json` and `scene.toml` (the orifice D, frequency f,
//! particle diameter d), fits Janda's law per frequency and Beverloo's law, and writes
//! `report.md` and `plots/*.png` into SWEEP_DIR.

use super::SweepError;
use crate::fit::{fit_beverloo, fit_janda, janda, janda_d_min, ratio_ci, Fit, Point};
use crate::plot::{line_plot, LinePlot, Series};
use crate::run::Summary;
use crate::scene::Scene;
use crate::sweep::CsvTable;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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
    /// Silo radius R_c, m.
    pub silo_radius: f64,
    /// Seed of the run.
    pub seed: u64,
    /// The run's folder.
    pub dir: PathBuf,
    /// The run's summary.
    pub summary: Summary,
}

/// Read every finished run of a sweep folder.
pub fn read_runs(dir: &Path) -> Result<Vec<RunPoint>, SweepError> {
    let runs = dir.join("runs");
    let mut out = Vec::new();
    let entries = std::fs::read_dir(&runs).map_err(crate::io::at(&runs))?;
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
        let scene = Scene::parse(&t)?;
        let (_, r_hi) = scene.radius_range().map_err(SweepError::Config)?;
        out.push(RunPoint {
            name: path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            d: scene.silo.orifice_diameter,
            f: scene.rotation.frequency,
            particle_d: 2.0 * r_hi,
            density: scene.materials[scene.particles.material as usize].density,
            silo_radius: scene.silo.radius,
            seed: scene.seed,
            dir: path.clone(),
            summary,
        });
    }
    Ok(out)
}

/// Mean Q (kg/s) and the half-width of its 95 % interval over the seeds of one (D, f):
/// from the runs' own intervals for one seed, from the spread of the seeds otherwise.
fn mean_q(points: &[&RunPoint]) -> Option<(f64, f64)> {
    mean_ci(points, |s| {
        s.flow_rate_kg_per_s
            .map(|q| (q, s.flow_rate_ci95_kg_per_s.unwrap_or(f64::NAN)))
    })
}

/// The long-time Q (kg/s) over the seeds of one (D, f): a run that ended permanently
/// clogged counts as Q = 0 (what an observer of the whole discharge would measure),
/// with its 95 % half-width as for [`mean_q`].
fn long_time_q(points: &[&RunPoint]) -> Option<(f64, f64)> {
    if !points.is_empty() && points.iter().all(|p| p.summary.clogged) {
        return Some((0.0, 0.0));
    }
    mean_ci(points, |s| {
        if s.clogged {
            Some((0.0, 0.0))
        } else {
            s.flow_rate_kg_per_s
                .map(|q| (q, s.flow_rate_ci95_kg_per_s.unwrap_or(f64::NAN)))
        }
    })
}

/// Mean ⟨p^k⟩ (Pa) over the seeds of one (D, f), with its 95 % half-width as for Q.
fn mean_pk(points: &[&RunPoint]) -> Option<(f64, f64)> {
    mean_ci(points, |s| {
        s.kinetic_pressure_orifice_pa
            .map(|p| (p, s.kinetic_pressure_orifice_ci95_pa.unwrap_or(f64::NAN)))
    })
}

/// The mean of a per-run value with its 95 % half-width: from the runs' own (batch-means)
/// intervals for one or two runs — √(Σ ci²)/n, as Student's t with one degree of freedom
/// (12.7) says next to nothing — and Student's t over the runs' spread from three on (and
/// for two when a run has no interval of its own).
fn mean_ci(
    points: &[&RunPoint],
    value: impl Fn(&Summary) -> Option<(f64, f64)>,
) -> Option<(f64, f64)> {
    let qs: Vec<(f64, f64)> = points.iter().filter_map(|p| value(&p.summary)).collect();
    match qs.len() {
        0 => None,
        1 => Some(qs[0]),
        2 if qs.iter().all(|q| q.1.is_finite()) => Some((
            0.5 * (qs[0].0 + qs[1].0),
            crate::stats::combined_ci95(&[qs[0].1, qs[1].1]),
        )),
        _ => {
            let values: Vec<f64> = qs.iter().map(|q| q.0).collect();
            Some(crate::stats::mean_ci95(&values))
        }
    }
}

/// A run's M(t) since the opening, from its `discharge.csv`.
fn discharge_curve(dir: &Path) -> Option<Vec<(f64, f64)>> {
    let t = CsvTable::read(&dir.join("discharge.csv"))?;
    let times = t.column("time_since_opening_s")?;
    let mass = t.column("discharged_mass_kg")?;
    Some(
        times
            .into_iter()
            .zip(mass)
            .filter(|&(a, b)| a >= 0.0 && b.is_finite())
            .collect(),
    )
}

/// The flow-pattern index of a run from its coarse-grained `fields/fields.csv`: the mean
/// downward velocity ⟨P_z⟩/⟨ρ⟩ near the wall (0.6 R_c ≤ r ≤ 0.9 R_c) over that near the
/// axis (r ≤ 0.3 R_c), both in the band 0.5 R_c ≤ z ≤ R_c, ring-area weighted.
/// Mass flow: ≈ 1 (everything moves down together); funnel flow: ≈ 0 (a stagnant zone
/// at the wall).
pub fn flow_pattern_index(dir: &Path, silo_radius: f64) -> Option<f64> {
    let t = CsvTable::read(&dir.join("fields").join("fields.csv"))?;
    let col = |n: &str| t.columns.iter().position(|c| c == n);
    let (cr, cz, crho, cpz) = (
        col("r_m")?,
        col("z_m")?,
        col("density_kg_m3")?,
        col("momentum_z_kg_m2s")?,
    );
    let (mut outer, mut inner) = ([0.0f64; 2], [0.0f64; 2]);
    for v in &t.rows {
        if !(v[cpz].is_finite() && v[crho].is_finite()) {
            continue;
        }
        let (r, z) = (v[cr] / silo_radius, v[cz] / silo_radius);
        if !(0.5..=1.0).contains(&z) {
            continue;
        }
        let w = r.max(1e-3);
        let acc = if (0.6..=0.9).contains(&r) {
            &mut outer
        } else if r <= 0.3 {
            &mut inner
        } else {
            continue;
        };
        acc[0] += w * v[cpz];
        acc[1] += w * v[crho];
    }
    if outer[1] <= 0.0 || inner[1] <= 0.0 || inner[0] == 0.0 {
        return None;
    }
    Some((outer[0] / outer[1]) / (inner[0] / inner[1]))
}

fn key(x: f64) -> i64 {
    (x * 1e9).round() as i64
}

/// The value of a [`key`] (exact for the decimal values of a sweep file: 0.3 stays 0.3).
fn unkey(k: i64) -> f64 {
    k as f64 / 1e9
}

/// Whether every parameter of a fit is larger than its standard error.
fn well_determined(fit: &Fit) -> bool {
    (0..fit.params.len()).all(|k| fit.std_error(k) < fit.params[k].abs())
}

/// A mean over the seeds of one (D, f) with its 95 % half-width ([`mean_q`], [`mean_pk`]).
type SeedMean = dyn Fn(&[&RunPoint]) -> Option<(f64, f64)>;

/// How one D's ratios r(f) = value(f)/value(f_ref) bear out a claimed trend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trend {
    /// The trend is there beyond the 95 % intervals.
    Yes,
    /// A rise, but with a significant drop on the way.
    Partly,
    /// The intervals are wider than the 5 % effect looked for.
    Unresolved,
    /// The data contradict it.
    No,
}

/// `r`: (f, ratio, 95 % half-width) by increasing f, the last at f_ref (ratio 1).
/// `rising`: the claim is a rise from the lowest f, to below `rise_below` there beyond
/// its interval, with no significant drop between neighbouring f. Otherwise the claim is
/// a dip: some intermediate f lies below both ends beyond the intervals (below the f_ref
/// end only: partly).
pub fn trend_verdict(r: &[(f64, f64, f64)], rising: bool, rise_below: f64) -> Trend {
    if r.len() < 3 || r.iter().any(|x| !(x.1.is_finite() && x.2.is_finite())) {
        return Trend::Unresolved;
    }
    if rising {
        let rise = r[0].1 + r[0].2 < rise_below;
        let drops = r.windows(2).any(|w| w[1].1 + w[1].2 < w[0].1 - w[0].2);
        return match (rise, drops) {
            (true, false) => Trend::Yes,
            (true, true) => Trend::Partly,
            _ => Trend::No,
        };
    }
    let inner = &r[1..r.len() - 1];
    let min = *inner
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("three points");
    if min.1 + min.2 < 1.0 && min.1 + min.2 < r[0].1 - r[0].2 {
        Trend::Yes
    } else if min.1 + min.2 < 1.0 {
        // Below the f_ref end only.
        Trend::Partly
    } else if min.2 > 0.05 {
        Trend::Unresolved
    } else {
        Trend::No
    }
}

/// Write `report.md` and the figures for the sweep in `dir`.
pub fn write_report(dir: &Path) -> Result<String, SweepError> {
    let runs = read_runs(dir)?;
    if runs.is_empty() {
        return Err(SweepError::NoFinishedRuns(dir.to_path_buf()));
    }
    let d_p = runs[0].particle_d;
    let hz = unkey;
    let dd = |d: i64| unkey(d) / d_p;
    let plots = dir.join("plots");
    crate::io::create_dir_all(&plots)?;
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
    // The folder's own name only: a report must not carry the machine's paths.
    let title = dir
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_default();
    let _ = writeln!(md, "# Sweep report: {title}\n");
    let _ = writeln!(
        md,
        "{} finished runs; particle diameter d = {} mm.\n",
        runs.len(),
        d_p * 1e3
    );
    let _ = writeln!(md, "## Flow rate and kinetic pressure per (D, f)\n\nMeans over the seeds; ± are 95 % intervals (from the runs' own batch-means intervals for one or two seeds, from the spread of the seeds for three or more). Q counts the particles out over the flowing intervals (a run that clogged: before its clog; the trend claims below count a permanent clog as Q = 0); ⟨p^k⟩ = Tr⟨σ^k⟩ over the cylinder r < D/2, 0 < z < D/2 during the flowing intervals.\n\n| D (mm) | D/d | f (Hz) | runs | clogged | Q (kg/s) | 95 % CI | ⟨p^k⟩ (Pa) | 95 % CI |\n|---|---|---|---|---|---|---|---|---|");
    for ((f, d), pts) in &by_fd {
        let clogged = pts.iter().filter(|p| p.summary.clogged).count();
        let q = mean_q(pts);
        let pk = mean_pk(pts);
        let _ = writeln!(
            md,
            "| {:.2} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            *d as f64 / 1e6,
            dd(*d),
            hz(*f),
            pts.len(),
            clogged,
            q.map_or("–".into(), |q| format!("{:.5}", q.0)),
            q.filter(|q| q.1.is_finite())
                .map_or("–".into(), |q| format!("± {:.5}", q.1)),
            pk.map_or("–".into(), |q| format!("{:.2}", q.0)),
            pk.filter(|q| q.1.is_finite())
                .map_or("–".into(), |q| format!("± {:.2}", q.1)),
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
                    x: unkey(*d),
                    y: q,
                    sigma: ci.is_finite().then_some(ci / 1.96),
                })
            })
            .collect();
        // A point without an interval gets the widest of the others (rather than turning
        // the whole fit unweighted).
        let widest = data.iter().filter_map(|p| p.sigma).fold(f64::NAN, f64::max);
        let data: Vec<Point> = data
            .into_iter()
            .map(|p| Point {
                sigma: p.sigma.or(widest.is_finite().then_some(widest)),
                ..p
            })
            .collect();
        markers.push(Series {
            label: format!("f = {} Hz", hz(f)),
            points: data.iter().map(|p| (p.x / d_p, p.y)).collect(),
        });
        if data.len() >= 4 {
            if let Some(fit) = fit_janda(&data, d_p) {
                let lo = data.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
                let hi = data.iter().map(|p| p.x).fold(0.0, f64::max);
                series.push(Series {
                    label: format!("Janda fit, f = {} Hz", hz(f)),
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
    )?;
    let _ = writeln!(md, "\n![Q vs D](plots/q_vs_d.png)\n\n## Janda fits, Q = C (1 − α₁ e^(−D/α₂)) D^(5/2)\n\nA fit is marked ill-determined when a parameter's standard error exceeds the parameter (the data then fix D_min but not C, α₁ and α₂ separately: α₁ → 1 with α₂ → ∞ is nearly the same curve).\n\n| f (Hz) | C | α₁ | α₂ (mm) | D_min = α₂ ln α₁ (d) | χ²/dof | determined |\n|---|---|---|---|---|---|---|");
    let mut dmin_pts = Vec::new();
    for (f, fit) in &fits {
        let (dm, dm_e) = janda_d_min(fit);
        dmin_pts.push((hz(*f), dm / d_p));
        let _ = writeln!(
            md,
            "| {} | {:.1} ± {:.1} | {:.3} ± {:.3} | {:.2} ± {:.2} | {:.2} ± {:.2} | {} | {} |",
            hz(*f),
            fit.params[0],
            fit.std_error(0),
            fit.params[1],
            fit.std_error(1),
            fit.params[2] * 1e3,
            fit.std_error(2) * 1e3,
            dm / d_p,
            dm_e / d_p,
            if fit.weighted {
                format!("{:.2}", fit.chi2 / fit.dof.max(1) as f64)
            } else {
                format!(
                    "unweighted (a point has no interval); rms residual {:.1e} kg/s",
                    (fit.chi2 / (fit.dof + fit.params.len()) as f64).sqrt()
                )
            },
            if well_determined(fit) {
                "yes"
            } else {
                "ill-determined"
            }
        );
    }
    if fits.is_empty() {
        let _ = writeln!(
            md,
            "| – | no frequency has flowing runs at 4 or more orifices | | | | | |"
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
        )?;
        let _ = writeln!(md, "\n![D_min vs f](plots/d_min_vs_f.png)");
    }
    // Beverloo over the largest frequency's flowing points.
    if let Some(&f) = freqs.last() {
        let data: Vec<Point> = by_fd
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
        let rho_b = 0.6 * runs[0].density;
        if data.len() >= 3 {
            if let Some(b) = fit_beverloo(&data, rho_b, 9.81, d_p) {
                let _ = writeln!(md, "\nBeverloo at f = {} Hz (ρ_b = 0.6 ρ_p = {rho_b:.0} kg/m³): C = {:.3} ± {:.3}, k = {:.2} ± {:.2}.",
                    hz(f), b.params[0], b.std_error(0), b.params[1], b.std_error(1));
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
                    .map(|(q, c)| (hz(f), ratio_ci(q, c, q1, c1).0))
            })
            .collect();
        ratio_series.push(Series {
            label: format!("D = {:.2} d", dd(d)),
            points: pts,
        });
    }
    line_plot(
        &plots.join("q_ratio_vs_f.png"),
        &LinePlot {
            title: &format!("Q / Q(f = {} Hz)", hz(f_ref)),
            x_label: "f (Hz)",
            y_label: "Q / Q_ref",
            series: &ratio_series,
            markers: &[],
            shaded_x: &[],
        },
    )?;
    let _ = writeln!(md, "\n![Q ratio vs f](plots/q_ratio_vs_f.png)\n");
    // The first seed of a (f, D), for per-run figures.
    let first_run = |f: i64, d: i64| -> Option<&RunPoint> {
        by_fd
            .get(&(f, d))
            .and_then(|p| p.iter().min_by_key(|r| r.seed).copied())
    };
    // M(t) for every D at the lowest and at the highest frequency (first seed).
    let _ = writeln!(md, "## Discharged mass M(t)\n");
    for &f in [freqs[0], f_ref]
        .iter()
        .collect::<std::collections::BTreeSet<_>>()
    {
        let series: Vec<Series> = ds
            .iter()
            .filter_map(|&d| {
                let r = first_run(f, d)?;
                Some(Series {
                    label: format!(
                        "D = {:.2} d{}",
                        dd(d),
                        if r.summary.clogged { " (clogged)" } else { "" }
                    ),
                    points: discharge_curve(&r.dir)?,
                })
            })
            .collect();
        if series.is_empty() {
            continue;
        }
        let name = format!("m_t_f{}.png", hz(f));
        line_plot(
            &plots.join(&name),
            &LinePlot {
                title: &format!("M(t) at f = {} Hz (first seed)", hz(f)),
                x_label: "t − t_open (s)",
                y_label: "M (kg)",
                series: &series,
                markers: &[],
                shaded_x: &[],
            },
        )?;
        let _ = writeln!(md, "![M(t) at f = {} Hz](plots/{name})\n", hz(f));
    }
    // ⟨p^k⟩ vs f per D, and normalised by its value at the highest frequency.
    let mut pk_series = Vec::new();
    let mut pk_ratio = Vec::new();
    for &d in &ds {
        let pts: Vec<(f64, f64, f64)> = freqs
            .iter()
            .filter_map(|&f| {
                by_fd
                    .get(&(f, d))
                    .and_then(|p| mean_pk(p))
                    .map(|(v, c)| (hz(f), v, c))
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        pk_series.push(Series {
            label: format!("D = {:.2} d", dd(d)),
            points: pts.iter().map(|p| (p.0, p.1)).collect(),
        });
        if let Some((v1, _)) = by_fd.get(&(f_ref, d)).and_then(|p| mean_pk(p)) {
            pk_ratio.push(Series {
                label: format!("D = {:.2} d", dd(d)),
                points: pts.iter().map(|p| (p.0, p.1 / v1)).collect(),
            });
        }
    }
    if !pk_series.is_empty() {
        for (name, title, y, series) in [
            (
                "pk_vs_f.png",
                "⟨p^k⟩ at the orifice vs f".to_string(),
                "⟨p^k⟩ (Pa)",
                &pk_series,
            ),
            (
                "pk_ratio_vs_f.png",
                format!("⟨p^k⟩ / ⟨p^k⟩(f = {} Hz)", hz(f_ref)),
                "ratio",
                &pk_ratio,
            ),
        ] {
            line_plot(
                &plots.join(name),
                &LinePlot {
                    title: &title,
                    x_label: "f (Hz)",
                    y_label: y,
                    series,
                    markers: series,
                    shaded_x: &[],
                },
            )?;
        }
        let _ = writeln!(md, "## Kinetic pressure at the orifice\n\n![pk vs f](plots/pk_vs_f.png)\n\n![pk ratio vs f](plots/pk_ratio_vs_f.png)\n");
    }
    // Orifice profiles and field maps at the largest orifice.
    let d_big = ds
        .iter()
        .rev()
        .copied()
        .find(|&d| freqs.iter().any(|&f| first_run(f, d).is_some()));
    let mut pattern: Vec<(f64, f64)> = Vec::new();
    if let Some(d) = d_big {
        let mut cols: BTreeMap<&str, Vec<Series>> = BTreeMap::new();
        for &f in &freqs {
            let Some(pts) = by_fd.get(&(f, d)) else {
                continue;
            };
            let profiles: Vec<CsvTable> = pts
                .iter()
                .filter_map(|r| CsvTable::read(&r.dir.join("fields").join("orifice_profile.csv")))
                .collect();
            let Some(first) = profiles.first() else {
                continue;
            };
            let Some(x) = first.column("r_over_Rc") else {
                continue;
            };
            for col in ["volume_fraction", "momentum_z_kg_m2s", "velocity_z_m_s"] {
                let cs: Vec<Vec<f64>> = profiles.iter().filter_map(|p| p.column(col)).collect();
                if cs.is_empty() || cs.iter().any(|c| c.len() != x.len()) {
                    continue;
                }
                let mean: Vec<f64> = (0..x.len())
                    .map(|k| cs.iter().map(|c| c[k]).sum::<f64>() / cs.len() as f64)
                    .collect();
                cols.entry(col).or_default().push(Series {
                    label: format!("f = {} Hz ({} runs)", hz(f), cs.len()),
                    points: x.iter().copied().zip(mean).filter(|p| p.0 <= 1.0).collect(),
                });
            }
            let idx: Vec<f64> = pts
                .iter()
                .filter_map(|r| flow_pattern_index(&r.dir, r.silo_radius))
                .collect();
            if !idx.is_empty() {
                pattern.push((hz(f), idx.iter().sum::<f64>() / idx.len() as f64));
            }
        }
        if !cols.is_empty() {
            let _ = writeln!(
                md,
                "## Orifice profiles at D = {:.2} d (z = 0, means over seeds)\n",
                dd(d)
            );
            for (col, title, y) in [
                ("volume_fraction", "⟨φ(r)⟩", "φ"),
                ("momentum_z_kg_m2s", "⟨P_z(r)⟩", "P_z (kg m⁻² s⁻¹)"),
                ("velocity_z_m_s", "⟨V_z(r)⟩", "V_z (m/s)"),
            ] {
                let Some(series) = cols.get(col) else {
                    continue;
                };
                let name = format!("profile_{col}.png");
                line_plot(
                    &plots.join(&name),
                    &LinePlot {
                        title: &format!("{title} at z = 0, D = {:.2} d", dd(d)),
                        x_label: "r / R_c",
                        y_label: y,
                        series,
                        markers: &[],
                        shaded_x: &[],
                    },
                )?;
                let _ = writeln!(md, "![{title}](plots/{name})\n");
            }
        }
        // The runs' own maps (first seed) at the lowest, a middle and the highest f.
        let mut picks = vec![freqs[0], freqs[freqs.len() / 2], f_ref];
        picks.dedup();
        let mut rows = Vec::new();
        for &f in &picks {
            let Some(r) = first_run(f, d) else { continue };
            let mut cells = Vec::new();
            for m in ["phi", "speed", "vtheta", "pk"] {
                let src = r.dir.join("plots").join(format!("cg_{m}.png"));
                let name = format!("map_f{}_{m}.png", hz(f));
                // A folder without the runs' plots (a committed excerpt) keeps its copies.
                if std::fs::copy(&src, plots.join(&name)).is_ok() || plots.join(&name).exists() {
                    cells.push(format!("![{m}](plots/{name})"));
                } else {
                    cells.push("–".into());
                }
            }
            rows.push(format!("| {} | {} |", hz(f), cells.join(" | ")));
        }
        if !rows.is_empty() {
            let _ = writeln!(md, "## Field maps at D = {:.2} d (first seed, flowing intervals)\n\n| f (Hz) | φ | \\|V\\| and streamlines | V_θ | p^k |\n|---|---|---|---|---|\n{}\n", dd(d), rows.join("\n"));
        }
        if !pattern.is_empty() {
            let _ = writeln!(md, "Flow-pattern index at D = {:.2} d (downward velocity near the wall, 0.6–0.9 R_c, over that near the axis, r < 0.3 R_c, at 0.5–1 R_c height; 1 = mass flow, 0 = funnel flow): {}.\n", dd(d),
                pattern.iter().map(|p| format!("f = {} Hz: {:.3}", p.0, p.1)).collect::<Vec<_>>().join("; "));
        }
    }
    // The seed paper's claims, judged from this sweep's data.
    let _ = writeln!(md, "## The paper's claims against this sweep\n\n| claim (seed paper) | this sweep | verdict |\n|---|---|---|");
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
        let verdict = if clog_max.is_finite() && flow_min.is_finite() && clog_max < flow_min {
            // The threshold lies in [clog_max, flow_min]: does that meet the paper's?
            if clog_max <= 4.8 && flow_min >= 4.5 {
                "reproduced".to_string()
            } else {
                format!(
                    "partly: a sharp threshold, at {clog_max:.2}–{flow_min:.2} d instead of 4.5–4.8 d"
                )
            }
        } else if clog_max.is_finite() && flow_min.is_finite() {
            "not reproduced (clogs and flow interleave in D)".to_string()
        } else if clog_max.is_finite() || flow_min.is_finite() {
            "not evaluated (the grid does not bracket the threshold)".to_string()
        } else {
            "not evaluated".to_string()
        };
        let verdict = verdict.as_str();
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
    // Q(f) and ⟨p^k⟩(f) per D as ratios to f_ref, with 95 % intervals.
    let ratios = |d: i64, value: &SeedMean| {
        let (v1, c1) = by_fd.get(&(f_ref, d)).and_then(|p| value(p))?;
        let r: Vec<(f64, f64, f64)> = freqs
            .iter()
            .filter_map(|&f| {
                by_fd.get(&(f, d)).and_then(|p| value(p)).map(|(v, c)| {
                    if f == f_ref {
                        return (hz(f), 1.0, 0.0);
                    }
                    let (q, e) = ratio_ci(v, c, v1, c1);
                    (hz(f), q, e)
                })
            })
            .collect();
        (r.len() >= 3).then_some(r)
    };
    let trend_claims = |md: &mut String,
                        what: &str,
                        value: &SeedMean,
                        small_limit: f64,
                        rise_below: f64,
                        labels: [&str; 2]| {
        for (label, small) in [(labels[0], true), (labels[1], false)] {
            let mut lines = Vec::new();
            let mut verdicts = Vec::new();
            for &d in ds.iter().filter(|&&d| (dd(d) <= small_limit) == small) {
                let Some(r) = ratios(d, value) else { continue };
                lines.push(format!(
                    "{:.2} d: {}",
                    dd(d),
                    r.iter()
                        .map(|x| format!("{:.2}±{:.2}", x.1, x.2))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
                verdicts.push(trend_verdict(&r, small, rise_below));
            }
            let verdict = if verdicts.is_empty() {
                format!("not evaluated (needs {what} at 3 or more f)")
            } else if verdicts.iter().all(|&v| v == Trend::Yes) {
                "reproduced".into()
            } else if verdicts.contains(&Trend::Yes) || verdicts.contains(&Trend::Partly) {
                "partly".into()
            } else if verdicts.iter().all(|&v| v == Trend::Unresolved) {
                "not resolved (95 % intervals too wide for the effect)".into()
            } else {
                "not reproduced".into()
            };
            claim(
                md,
                label,
                if lines.is_empty() {
                    "–".into()
                } else {
                    format!(
                        "{what} / {what}(f = {} Hz) at f = {}: {}",
                        hz(f_ref),
                        freqs
                            .iter()
                            .map(|&f| hz(f).to_string())
                            .collect::<Vec<_>>()
                            .join(", "),
                        lines.join("; ")
                    )
                },
                &verdict,
            );
        }
    };
    trend_claims(
        &mut md,
        "Q",
        &|p| long_time_q(p),
        3.3,
        0.8,
        [
            "D ≤ 3.3 d: Q rises strongly with f",
            "D > 3.3 d: Q(f) weakly non-monotonic, minimum ≈ 95 % of Q(f = 1 Hz)",
        ],
    );
    if fits.len() >= 2 {
        let cs: Vec<String> = fits
            .iter()
            .map(|(f, fit)| {
                format!(
                    "f = {}: C = {:.0} ± {:.0}",
                    hz(*f),
                    fit.params[0],
                    fit.std_error(0)
                )
            })
            .collect();
        // C: consistent with one value (χ² of the weighted mean per degree of freedom
        // below 3); α₁ and α₂: monotonic in f (nothing said about significance).
        let c: Vec<(f64, f64)> = fits
            .values()
            .filter(|fit| well_determined(fit))
            .map(|fit| (fit.params[0], fit.std_error(0)))
            .collect();
        let w: f64 = c.iter().map(|x| 1.0 / (x.1 * x.1)).sum();
        let mean = c.iter().map(|x| x.0 / (x.1 * x.1)).sum::<f64>() / w;
        let chi2 =
            c.iter().map(|x| ((x.0 - mean) / x.1).powi(2)).sum::<f64>() / (c.len() - 1) as f64;
        let monotonic = |k: usize| {
            let v: Vec<f64> = fits.values().map(|fit| fit.params[k]).collect();
            v.windows(2).all(|w| w[1] >= w[0]) || v.windows(2).all(|w| w[1] <= w[0])
        };
        // Needs two well-determined fits to say anything about C.
        let constant = c.len() >= 2 && chi2.is_finite() && chi2 < 3.0;
        let mono = [monotonic(1), monotonic(2)];
        let verdict = match (constant, mono.iter().filter(|&&m| m).count()) {
            _ if c.len() < 2 => "not evaluated (fewer than two well-determined fits)",
            (true, 2) => "reproduced",
            (false, 0) => "not reproduced",
            _ => "partly",
        };
        claim(
            &mut md,
            "C constant across f; α₁, α₂ change monotonically",
            format!(
                "{}; {} well-determined fits, χ²/dof of one C over them = {chi2:.2}; α₁ monotonic: {}, α₂ monotonic: {}",
                cs.join("; "),
                c.len(),
                mono[0],
                mono[1]
            ),
            verdict,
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
    // ⟨p^k⟩: rising with f for small orifices; a shallow minimum (≈ 95 %) for large ones.
    trend_claims(
        &mut md,
        "⟨p^k⟩",
        &|p| mean_pk(p),
        3.45,
        1.0,
        [
            "D ≤ 3.45 d: ⟨p^k⟩ rises monotonically with f",
            "large D: ⟨p^k⟩(f) non-monotonic, minimum ≈ 95 % of its f = 1 Hz value",
        ],
    );
    let funnel = match (pattern.first(), pattern.last()) {
        (Some(a), Some(b)) if pattern.len() >= 2 => {
            let here = format!(
                "flow-pattern index {}",
                pattern
                    .iter()
                    .map(|p| format!("{:.2} at {} Hz", p.1, p.0))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let rising = pattern.windows(2).all(|w| w[1].1 >= w[0].1);
            let verdict = if a.1 < 0.5 && b.1 >= 0.5 {
                "reproduced"
            } else if rising && b.1 > 1.2 * a.1 {
                "partly: the wall region speeds up steadily with f, but the flow stays funnel-like"
            } else {
                "not reproduced"
            };
            (here, verdict)
        }
        _ => (
            "needs fields/fields.csv of two or more f at the largest D".into(),
            "not evaluated",
        ),
    };
    claim(
        &mut md,
        "funnel flow at f = 0 turning to mass flow under rotation",
        funnel.0,
        funnel.1,
    );
    let path = dir.join("report.md");
    crate::io::write_atomically(&path, md.as_bytes())?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fields.csv of a uniform density with V_z(r) given.
    fn write_fields(dir: &Path, rc: f64, vz: impl Fn(f64) -> f64) {
        let fields = dir.join("fields");
        std::fs::create_dir_all(&fields).unwrap();
        let mut s = String::from("r_m,z_m,density_kg_m3,momentum_z_kg_m2s,velocity_z_m_s\n");
        for i in 0..=20 {
            for j in 0..=40 {
                let (r, z) = (i as f64 * 0.05 * rc, j as f64 * 0.05 * rc);
                let rho = 1500.0;
                let v = vz(r / rc);
                s.push_str(&format!("{r},{z},{rho},{},{v}\n", rho * v));
            }
        }
        std::fs::write(fields.join("fields.csv"), s).unwrap();
    }

    #[test]
    fn trend_verdicts_need_the_effect_beyond_the_intervals() {
        let rise = [(0.0, 0.5, 0.05), (0.3, 0.8, 0.05), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&rise, true, 0.8), Trend::Yes);
        // The same ratios with intervals as wide as the rise: not shown.
        let wide = [(0.0, 0.5, 0.4), (0.3, 0.8, 0.4), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&wide, true, 0.8), Trend::No);
        // A rise with a significant drop on the way.
        let bumpy = [
            (0.0, 0.5, 0.02),
            (0.3, 1.3, 0.02),
            (0.6, 0.9, 0.02),
            (1.0, 1.0, 0.0),
        ];
        assert_eq!(trend_verdict(&bumpy, true, 0.8), Trend::Partly);
        // A 5 % dip resolved by 1 % intervals; unresolved by 8 % ones; absent.
        let dip = [(0.0, 1.0, 0.01), (0.3, 0.95, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&dip, false, 1.0), Trend::Yes);
        let one_sided = [(0.0, 0.95, 0.01), (0.3, 0.95, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&one_sided, false, 1.0), Trend::Partly);
        let noisy = [(0.0, 1.0, 0.08), (0.3, 0.95, 0.08), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&noisy, false, 1.0), Trend::Unresolved);
        let flat = [(0.0, 1.0, 0.01), (0.3, 1.02, 0.01), (1.0, 1.0, 0.0)];
        assert_eq!(trend_verdict(&flat, false, 1.0), Trend::No);
    }

    #[test]
    fn flow_pattern_index_tells_mass_flow_from_funnel_flow() {
        let rc = 0.045;
        let base = std::env::temp_dir().join(format!("silodem-pattern-{}", std::process::id()));
        let plug = base.join("plug");
        write_fields(&plug, rc, |_| -0.02);
        let i = flow_pattern_index(&plug, rc).unwrap();
        assert!((i - 1.0).abs() < 1e-12, "plug flow index {i}");
        let funnel = base.join("funnel");
        write_fields(&funnel, rc, |r| if r < 0.4 { -0.05 } else { 0.0 });
        let i = flow_pattern_index(&funnel, rc).unwrap();
        assert!(i.abs() < 1e-12, "funnel flow index {i}");
        let between = base.join("between");
        write_fields(&between, rc, |r| -0.05 * (1.0 - 0.8 * r));
        let i = flow_pattern_index(&between, rc).unwrap();
        assert!(i > 0.3 && i < 0.6, "graded flow index {i}");
        assert!(flow_pattern_index(&base.join("missing"), rc).is_none());
        std::fs::remove_dir_all(&base).unwrap();
    }
}
