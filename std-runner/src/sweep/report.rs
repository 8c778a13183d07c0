//! `silodem report SWEEP_DIR`: fits and figures of a finished (or partial) sweep, and a
//! Markdown report comparing the run with the seed paper's claims.
//!
//! Reads `SWEEP_DIR/runs/*/summary.json` and `scene.toml` (the orifice D, frequency f,
//! particle diameter d), fits Janda's law per frequency and Beverloo's law, and writes
//! `report.md` and `plots/*.png` into SWEEP_DIR.

use super::claims::{self, Claim};
use super::data::{mean_pk, mean_q, read_runs, SweepData};
use super::figures::{draw_all, Figures};
use super::fits::{beverloo, well_determined, JandaFits};
use super::SweepError;
use crate::fit::janda_d_min;
use std::fmt::Write as _;
use std::path::Path;

/// Write `report.md` and the figures for the sweep in `dir`: data → fits → figures →
/// claims → Markdown.
pub fn write_report(dir: &Path) -> Result<String, SweepError> {
    let runs = read_runs(dir)?;
    if runs.is_empty() {
        return Err(SweepError::NoFinishedRuns(dir.to_path_buf()));
    }
    let data = SweepData::new(&runs);
    let janda = JandaFits::of(&data);
    let plots = dir.join("plots");
    crate::io::create_dir_all(&plots)?;
    let figures = draw_all(&data, &janda, &plots)?;
    let pattern = figures.largest.as_ref().map_or(&[][..], |l| &l.pattern[..]);
    let claims = claims::all(&data, &janda, pattern);
    // The folder's own name only: a report must not carry the machine's paths.
    let title = dir
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_default();
    let md = markdown(&title, &data, &janda, &figures, &claims);
    crate::io::write_atomically(&dir.join("report.md"), md.as_bytes())?;
    Ok(md)
}

/// The report's Markdown.
fn markdown(
    title: &str,
    data: &SweepData,
    janda: &JandaFits,
    figures: &Figures,
    claims: &[Claim],
) -> String {
    let mut md = String::new();
    let _ = writeln!(md, "# Sweep report: {title}\n");
    let _ = writeln!(
        md,
        "{} finished runs; particle diameter d = {} mm.\n",
        data.runs.len(),
        data.d_p * 1e3
    );
    flow_rate_table(&mut md, data);
    let _ = writeln!(md, "\n![Q vs D](plots/q_vs_d.png)\n\n## Janda fits, Q = C (1 − α₁ e^(−D/α₂)) D^(5/2)\n\nA fit is marked ill-determined when a parameter's standard error exceeds the parameter (the data then fix D_min but not C, α₁ and α₂ separately: α₁ → 1 with α₂ → ∞ is nearly the same curve).\n\n| f (Hz) | C | α₁ | α₂ (mm) | D_min = α₂ ln α₁ (d) | χ²/dof | determined |\n|---|---|---|---|---|---|---|");
    janda_table(&mut md, data, janda);
    if figures.d_min {
        let _ = writeln!(md, "\n![D_min vs f](plots/d_min_vs_f.png)");
    }
    if let Some((f, rho_b, b)) = beverloo(data) {
        let _ = writeln!(md, "\nBeverloo at f = {} Hz (ρ_b = 0.6 ρ_p = {rho_b:.0} kg/m³): C = {:.3} ± {:.3}, k = {:.2} ± {:.2}.",
            f, b.params[0], b.std_error(0), b.params[1], b.std_error(1));
    }
    let _ = writeln!(md, "\n![Q ratio vs f](plots/q_ratio_vs_f.png)\n");
    let _ = writeln!(md, "## Discharged mass M(t)\n");
    for (f, name) in &figures.mass_curves {
        let _ = writeln!(md, "![M(t) at f = {f} Hz](plots/{name})\n");
    }
    for (dd, name) in &figures.mass_curves_by_d {
        let _ = writeln!(md, "![M(t) at D = {dd:.2} d per f](plots/{name})\n");
    }
    if figures.kinetic_pressure {
        let _ = writeln!(md, "## Kinetic pressure at the orifice\n\n![pk vs f](plots/pk_vs_f.png)\n\n![pk ratio vs f](plots/pk_ratio_vs_f.png)\n");
    }
    if let Some(l) = &figures.largest {
        if l.has_profiles {
            let _ = writeln!(
                md,
                "## Orifice profiles at D = {:.2} d (z = 0, means over seeds)\n",
                l.dd
            );
            for (title, name) in &l.profiles {
                let _ = writeln!(md, "![{title}](plots/{name})\n");
            }
        }
        if !l.map_rows.is_empty() {
            let _ = writeln!(md, "## Field maps at D = {:.2} d (first seed, flowing intervals)\n\n| f (Hz) | φ | \\|V\\| and streamlines | V_θ | p^k |\n|---|---|---|---|---|\n{}\n", l.dd, l.map_rows.join("\n"));
        }
        if !l.pattern.is_empty() {
            let _ = writeln!(md, "Flow-pattern index at D = {:.2} d (downward velocity near the wall, 0.6–0.9 R_c, over that near the axis, r < 0.3 R_c, at 0.5–1 R_c height; 1 = mass flow, 0 = funnel flow): {}.\n", l.dd,
                l.pattern.iter().map(|p| format!("f = {} Hz: {:.3}", p.0, p.1)).collect::<Vec<_>>().join("; "));
            if l.pattern_figure {
                let _ = writeln!(md, "![flow-pattern index against the bottom's speed at the wall](plots/pattern_vs_wall_speed.png)\n");
            }
        }
    }
    let _ = writeln!(md, "## The paper's claims against this sweep\n\n| claim (seed paper) | this sweep | verdict |\n|---|---|---|");
    for c in claims {
        let _ = writeln!(md, "| {} | {} | {} |", c.claim, c.here, c.verdict);
    }
    md
}

/// Mean Q and ⟨p^k⟩ per (D, f).
fn flow_rate_table(md: &mut String, data: &SweepData) {
    let _ = writeln!(md, "## Flow rate and kinetic pressure per (D, f)\n\nMeans over the seeds; ± are 95 % intervals (from the runs' own batch-means intervals for one or two seeds, from the spread of the seeds for three or more). Q counts the particles out over the flowing intervals (a run that clogged: before its clog; the trend claims below count a permanent clog as Q = 0); ⟨p^k⟩ = Tr⟨σ^k⟩ over the cylinder r < D/2, 0 < z < D/2 during the flowing intervals.\n\n| D (mm) | D/d | f (Hz) | runs | clogged | Q (kg/s) | 95 % CI | ⟨p^k⟩ (Pa) | 95 % CI |\n|---|---|---|---|---|---|---|---|---|");
    for ((f, d), pts) in &data.by_fd {
        let clogged = pts.iter().filter(|p| p.summary.clogged).count();
        let q = mean_q(pts);
        let pk = mean_pk(pts);
        let _ = writeln!(
            md,
            "| {:.2} | {:.2} | {} | {} | {} | {} | {} | {} | {} |",
            *d as f64 / 1e6,
            data.dd(*d),
            data.hz(*f),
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
}

/// One row per Janda fit.
fn janda_table(md: &mut String, data: &SweepData, janda: &JandaFits) {
    let d_p = data.d_p;
    for (f, fit) in &janda.fits {
        let (dm, dm_e) = janda_d_min(fit);
        let _ = writeln!(
            md,
            "| {} | {:.1} ± {:.1} | {:.3} ± {:.3} | {:.2} ± {:.2} | {:.2} ± {:.2} | {} | {} |",
            data.hz(*f),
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
    if janda.fits.is_empty() {
        let _ = writeln!(
            md,
            "| – | no frequency has flowing runs at 4 or more orifices | | | | | |"
        );
    }
}
