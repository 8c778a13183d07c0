//! The figures of a sweep report (PNG under `SWEEP_DIR/plots/`), drawn from the data and
//! the fits; each returns what the Markdown needs to point at it.

use super::data::{discharge_curve, flow_pattern_index, key, mean_pk, mean_q, SweepData};
use super::fits::JandaFits;
use super::{CsvTable, SweepError};
use crate::fit::{janda, ratio_ci};
use crate::plot::{line_plot, line_plot_with_error_bars, LinePlot, Series};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The orifice profiles drawn: (column, title, y label).
const PROFILES: [(&str, &str, &str); 3] = [
    ("volume_fraction", "⟨φ(r)⟩", "φ"),
    ("momentum_z_kg_m2s", "⟨P_z(r)⟩", "P_z (kg m⁻² s⁻¹)"),
    ("velocity_z_m_s", "⟨V_z(r)⟩", "V_z (m/s)"),
];

/// What was drawn.
pub struct Figures {
    /// `m_t_fF.png` per frequency drawn: (f in Hz, file name).
    pub mass_curves: Vec<(f64, String)>,
    /// `m_t_dX.png` (one curve per f) per orifice drawn: (D/d, file name).
    pub mass_curves_by_d: Vec<(f64, String)>,
    /// Whether `d_min_vs_f.png` was drawn.
    pub d_min: bool,
    /// Whether `pk_vs_f.png` and `pk_ratio_vs_f.png` were drawn.
    pub kinetic_pressure: bool,
    /// The figures of the largest orifice.
    pub largest: Option<Largest>,
}

/// The figures at the largest orifice.
pub struct Largest {
    /// D/d.
    pub dd: f64,
    /// Profiles drawn: (title, file name); none when no run has profiles.
    pub profiles: Vec<(&'static str, String)>,
    /// Whether any profile column was read (the section is written even if a column
    /// was missing everywhere).
    pub has_profiles: bool,
    /// Rows of the field-map table (`| f | maps |`).
    pub map_rows: Vec<String>,
    /// (f in Hz, mean flow-pattern index), for the frequencies with profiles.
    pub pattern: Vec<(f64, f64)>,
    /// Whether `pattern_vs_wall_speed.png` was drawn (two frequencies or more).
    pub pattern_figure: bool,
}

/// Draw every figure into `plots`.
pub fn draw_all(data: &SweepData, janda: &JandaFits, plots: &Path) -> Result<Figures, SweepError> {
    q_vs_d(data, janda, plots)?;
    let d_min = d_min_vs_f(&janda.d_min_points(data.d_p), plots)?;
    q_ratio_vs_f(data, plots)?;
    Ok(Figures {
        mass_curves: mass_curves(data, plots)?,
        mass_curves_by_d: mass_curves_by_d(data, plots)?,
        d_min,
        kinetic_pressure: kinetic_pressure(data, plots)?,
        largest: match data.largest_orifice() {
            Some(d) => Some(largest_orifice(data, d, plots)?),
            None => None,
        },
    })
}

fn plot(
    path: &Path,
    title: &str,
    x: &str,
    y: &str,
    series: &[Series],
    markers: &[Series],
) -> Result<(), SweepError> {
    line_plot(
        path,
        &LinePlot {
            title,
            x_label: x,
            y_label: y,
            series,
            markers,
            shaded_x: &[],
        },
    )?;
    Ok(())
}

/// `q_vs_d.png`: mean Q per D and f with its 95 % interval as an error bar, and the
/// Janda curves.
fn q_vs_d(data: &SweepData, fits: &JandaFits, plots: &Path) -> Result<(), SweepError> {
    let d_p = data.d_p;
    let mut series = Vec::new();
    let mut markers = Vec::new();
    let mut errors = Vec::new();
    let n = fits.points.len();
    for (i, (f, pts)) in fits.points.iter().enumerate() {
        // Each f's points a little to the side, so that the bars at one D stay apart.
        let dx = 0.03 * (i as f64 - 0.5 * (n as f64 - 1.0));
        markers.push(Series {
            label: format!("f = {} Hz (95 % intervals)", data.hz(*f)),
            points: pts.iter().map(|p| (p.x / d_p + dx, p.y)).collect(),
        });
        // The points' own intervals (not the fit's weights: a point without one is
        // weighted like the widest there, but drawn without a bar).
        errors.push(
            pts.iter()
                .map(|p| {
                    let runs = data.by_fd.get(&(*f, key(p.x)));
                    let flowing: Vec<_> = runs
                        .into_iter()
                        .flatten()
                        .copied()
                        .filter(|r| !r.summary.clogged)
                        .collect();
                    mean_q(&flowing).map_or(f64::NAN, |(_, ci)| ci)
                })
                .collect(),
        );
        // One line per marker set (empty without a fit), so each f keeps one colour.
        series.push(Series::default());
        if let Some(fit) = fits.fits.get(f) {
            let lo = pts
                .iter()
                .map(|p| p.x)
                .fold(f64::INFINITY, crate::maths::min);
            let hi = pts.iter().map(|p| p.x).fold(0.0, crate::maths::max);
            *series.last_mut().expect("pushed") = Series {
                label: format!("Janda fit, f = {} Hz", data.hz(*f)),
                points: (0..=50)
                    .map(|k| {
                        let x = lo + (hi - lo) * k as f64 / 50.0;
                        (x / d_p, janda(x, &fit.params).0)
                    })
                    .collect(),
            };
        }
    }
    line_plot_with_error_bars(
        &plots.join("q_vs_d.png"),
        &LinePlot {
            title: "Q vs D with Janda fits",
            x_label: "D / d",
            y_label: "Q (kg/s)",
            series: &series,
            markers: &markers,
            shaded_x: &[],
        },
        &errors,
        true,
    )?;
    Ok(())
}

/// `d_min_vs_f.png` (when there is a fit).
fn d_min_vs_f(points: &[(f64, f64)], plots: &Path) -> Result<bool, SweepError> {
    if points.is_empty() {
        return Ok(false);
    }
    let markers = [Series {
        label: "D_min".into(),
        points: points.to_vec(),
    }];
    plot(
        &plots.join("d_min_vs_f.png"),
        "D_min vs f",
        "f (Hz)",
        "D_min / d",
        &[],
        &markers,
    )?;
    Ok(true)
}

/// `q_ratio_vs_f.png`: Q / Q(f_ref) per D.
fn q_ratio_vs_f(data: &SweepData, plots: &Path) -> Result<(), SweepError> {
    let mut series = Vec::new();
    for &d in &data.ds {
        let Some((q1, c1)) = data.mean(data.f_ref, d, &|p| mean_q(p)) else {
            continue;
        };
        let pts: Vec<(f64, f64)> = data
            .freqs
            .iter()
            .filter_map(|&f| {
                data.mean(f, d, &|p| mean_q(p))
                    .map(|(q, c)| (data.hz(f), ratio_ci(q, c, q1, c1).0))
            })
            .collect();
        series.push(Series {
            label: format!("D = {:.2} d", data.dd(d)),
            points: pts,
        });
    }
    plot(
        &plots.join("q_ratio_vs_f.png"),
        &format!("Q / Q(f = {} Hz)", data.hz(data.f_ref)),
        "f (Hz)",
        "Q / Q_ref",
        &series,
        &[],
    )
}

/// `m_t_fF.png`: M(t) for every D (first seed) at the lowest and the highest frequency.
fn mass_curves(data: &SweepData, plots: &Path) -> Result<Vec<(f64, String)>, SweepError> {
    let mut out = Vec::new();
    for &f in [data.freqs[0], data.f_ref].iter().collect::<BTreeSet<_>>() {
        let series: Vec<Series> = data
            .ds
            .iter()
            .filter_map(|&d| {
                let r = data.first_run(f, d)?;
                Some(Series {
                    label: format!(
                        "D = {:.2} d{}",
                        data.dd(d),
                        if r.summary.clogged { " (clogged)" } else { "" }
                    ),
                    points: discharge_curve(&r.dir)?,
                })
            })
            .collect();
        if series.is_empty() {
            continue;
        }
        let name = format!("m_t_f{}.png", data.hz(f));
        plot(
            &plots.join(&name),
            &format!("M(t) at f = {} Hz (first seed)", data.hz(f)),
            "t − t_open (s)",
            "M (kg)",
            &series,
            &[],
        )?;
        out.push((data.hz(f), name));
    }
    Ok(out)
}

/// `m_t_dX.png`: M(t) at the smallest, a middle and the largest orifice, one curve per
/// frequency (first seed), each labelled with its f (colours in the order of f, the same
/// in every such figure).
fn mass_curves_by_d(data: &SweepData, plots: &Path) -> Result<Vec<(f64, String)>, SweepError> {
    let ds = &data.ds;
    let mut picks = vec![ds[0], ds[ds.len() / 2], ds[ds.len() - 1]];
    picks.dedup();
    let mut out = Vec::new();
    for d in picks {
        let series: Vec<Series> = data
            .freqs
            .iter()
            .filter_map(|&f| {
                let r = data.first_run(f, d)?;
                Some(Series {
                    label: format!(
                        "f = {} Hz{}",
                        data.hz(f),
                        if r.summary.clogged { " (clogged)" } else { "" }
                    ),
                    points: discharge_curve(&r.dir)?,
                })
            })
            .collect();
        if series.len() < 2 {
            continue;
        }
        let name = format!("m_t_d{:.2}.png", data.dd(d));
        plot(
            &plots.join(&name),
            &format!(
                "M(t) at D = {:.2} d, one curve per f (first seed)",
                data.dd(d)
            ),
            "t − t_open (s)",
            "M (kg)",
            &series,
            &[],
        )?;
        out.push((data.dd(d), name));
    }
    Ok(out)
}

/// `pk_vs_f.png` and `pk_ratio_vs_f.png`: ⟨p^k⟩ vs f per D, and normalised by its value
/// at f_ref (when any run has ⟨p^k⟩).
fn kinetic_pressure(data: &SweepData, plots: &Path) -> Result<bool, SweepError> {
    let mut pk_series = Vec::new();
    let mut pk_ratio = Vec::new();
    for &d in &data.ds {
        let pts: Vec<(f64, f64, f64)> = data
            .freqs
            .iter()
            .filter_map(|&f| {
                data.mean(f, d, &|p| mean_pk(p))
                    .map(|(v, c)| (data.hz(f), v, c))
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        pk_series.push(Series {
            label: format!("D = {:.2} d", data.dd(d)),
            points: pts.iter().map(|p| (p.0, p.1)).collect(),
        });
        if let Some((v1, _)) = data.mean(data.f_ref, d, &|p| mean_pk(p)) {
            pk_ratio.push(Series {
                label: format!("D = {:.2} d", data.dd(d)),
                points: pts.iter().map(|p| (p.0, p.1 / v1)).collect(),
            });
        }
    }
    if pk_series.is_empty() {
        return Ok(false);
    }
    let ratio_title = format!("⟨p^k⟩ / ⟨p^k⟩(f = {} Hz)", data.hz(data.f_ref));
    for (name, title, y, series) in [
        (
            "pk_vs_f.png",
            "⟨p^k⟩ at the orifice vs f",
            "⟨p^k⟩ (Pa)",
            &pk_series,
        ),
        (
            "pk_ratio_vs_f.png",
            ratio_title.as_str(),
            "ratio",
            &pk_ratio,
        ),
    ] {
        plot(&plots.join(name), title, "f (Hz)", y, series, series)?;
    }
    Ok(true)
}

/// The orifice profiles (means over seeds), the runs' own field maps (first seed, at the
/// lowest, a middle and the highest f) and the flow-pattern index at orifice `d`.
fn largest_orifice(data: &SweepData, d: i64, plots: &Path) -> Result<Largest, SweepError> {
    let mut cols: BTreeMap<&str, Vec<Series>> = BTreeMap::new();
    let mut pattern = Vec::new();
    // The index against the bottom's speed at the wall, 2π f R_c: the seeds' mean and
    // each run, and the silo radius for the title.
    let (mut pattern_mean, mut pattern_runs, mut rc) = (Vec::new(), Vec::new(), 0.0);
    for &f in &data.freqs {
        let Some(pts) = data.by_fd.get(&(f, d)) else {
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
        for (col, _, _) in PROFILES {
            let cs: Vec<Vec<f64>> = profiles.iter().filter_map(|p| p.column(col)).collect();
            if cs.is_empty() || cs.iter().any(|c| c.len() != x.len()) {
                continue;
            }
            let mean: Vec<f64> = (0..x.len())
                .map(|k| cs.iter().map(|c| c[k]).sum::<f64>() / cs.len() as f64)
                .collect();
            cols.entry(col).or_default().push(Series {
                label: format!("f = {} Hz ({} runs)", data.hz(f), cs.len()),
                points: x.iter().copied().zip(mean).filter(|p| p.0 <= 1.0).collect(),
            });
        }
        let idx: Vec<f64> = pts
            .iter()
            .filter_map(|r| flow_pattern_index(&r.dir, r.silo_radius))
            .collect();
        if !idx.is_empty() {
            let mean = idx.iter().sum::<f64>() / idx.len() as f64;
            pattern.push((data.hz(f), mean));
            rc = pts[0].silo_radius;
            let wall_speed = 2.0 * std::f64::consts::PI * data.hz(f) * rc;
            pattern_mean.push((wall_speed, mean));
            pattern_runs.extend(idx.iter().map(|&i| (wall_speed, i)));
        }
    }
    // What the flow pattern would follow if the shear at the wall, not f, set it.
    let pattern_figure = pattern.len() >= 2;
    if pattern_figure {
        let mean = Series {
            label: "mean over seeds".into(),
            points: pattern_mean,
        };
        let runs = Series {
            label: "runs".into(),
            points: pattern_runs,
        };
        plot(
            &plots.join("pattern_vs_wall_speed.png"),
            &format!(
                "flow-pattern index at D = {:.2} d, R_c = {:.1} cm",
                data.dd(d),
                rc * 100.0
            ),
            "bottom speed at the wall 2π f R_c (m/s)",
            "flow-pattern index (1 = mass flow)",
            &[mean],
            &[runs],
        )?;
    }
    let mut profiles = Vec::new();
    for (col, title, y) in PROFILES {
        let Some(series) = cols.get(col) else {
            continue;
        };
        let name = format!("profile_{col}.png");
        plot(
            &plots.join(&name),
            &format!("{title} at z = 0, D = {:.2} d", data.dd(d)),
            "r / R_c",
            y,
            series,
            &[],
        )?;
        profiles.push((title, name));
    }
    Ok(Largest {
        dd: data.dd(d),
        profiles,
        has_profiles: !cols.is_empty(),
        map_rows: field_map_rows(data, d, plots),
        pattern,
        pattern_figure,
    })
}

/// Copy the runs' own maps (first seed) at the lowest, a middle and the highest f into
/// `plots`, and the table rows pointing at them.
fn field_map_rows(data: &SweepData, d: i64, plots: &Path) -> Vec<String> {
    let freqs = &data.freqs;
    let mut picks = vec![freqs[0], freqs[freqs.len() / 2], data.f_ref];
    picks.dedup();
    let mut rows = Vec::new();
    for &f in &picks {
        let Some(r) = data.first_run(f, d) else {
            continue;
        };
        let mut cells = Vec::new();
        for m in ["phi", "speed", "vtheta", "pk"] {
            let src = r.dir.join("plots").join(format!("cg_{m}.png"));
            let name = format!("map_f{}_{m}.png", data.hz(f));
            // A folder without the runs' plots (a committed excerpt) keeps its copies.
            if std::fs::copy(&src, plots.join(&name)).is_ok() || plots.join(&name).exists() {
                cells.push(format!("![{m}](plots/{name})"));
            } else {
                cells.push("–".into());
            }
        }
        rows.push(format!("| {} | {} |", data.hz(f), cells.join(" | ")));
    }
    rows
}
