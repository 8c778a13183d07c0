//! The data of a sweep report: the finished runs of a sweep folder, grouped by (f, D),
//! and the means over seeds (with 95 % intervals) that the fits, figures and claims use.
//! Reading only: nothing here writes a file.

use super::{CsvTable, SweepError};
use crate::fit::ratio_ci;
use crate::run::Summary;
use crate::scene::Scene;
use std::collections::{BTreeMap, BTreeSet};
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
        let scene = Scene::parse_in(&t, &path)?;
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
            silo_radius: scene.silo.half_width(),
            seed: scene.seed,
            dir: path.clone(),
            summary,
        });
    }
    Ok(out)
}

/// Mean Q (kg/s) and the half-width of its 95 % interval over the seeds of one (D, f):
/// from the runs' own intervals for one seed, from the spread of the seeds otherwise.
pub fn mean_q(points: &[&RunPoint]) -> Option<(f64, f64)> {
    mean_ci(points, |s| {
        s.flow_rate_kg_per_s
            .map(|q| (q, s.flow_rate_ci95_kg_per_s.unwrap_or(f64::NAN)))
    })
}

/// The long-time Q (kg/s) over the seeds of one (D, f): a run that ended permanently
/// clogged counts as Q = 0 (what an observer of the whole discharge would measure),
/// with its 95 % half-width as for [`mean_q`].
pub fn long_time_q(points: &[&RunPoint]) -> Option<(f64, f64)> {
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
pub fn mean_pk(points: &[&RunPoint]) -> Option<(f64, f64)> {
    mean_ci(points, |s| {
        s.kinetic_pressure_orifice_pa
            .map(|p| (p, s.kinetic_pressure_orifice_ci95_pa.unwrap_or(f64::NAN)))
    })
}

/// The mean of a per-run value with its 95 % half-width: from the runs' own (batch-means)
/// intervals for one or two runs — √(Σ ci²)/n, as Student's t with one degree of freedom
/// (12.7) says next to nothing — and Student's t over the runs' spread from three on (and
/// for two when a run has no interval of its own).
pub fn mean_ci(
    points: &[&RunPoint],
    value: impl Fn(&Summary) -> Option<(f64, f64)>,
) -> Option<(f64, f64)> {
    combine(points.iter().filter_map(|p| value(&p.summary)).collect())
}

/// The orifice-centre value (first row: r = 0) of a column of the runs'
/// `fields/orifice_profile.csv` (`volume_fraction`, `momentum_z_kg_m2s`,
/// `velocity_z_m_s`) over the seeds of one (D, f), with its 95 % half-width as in
/// [`mean_ci`] (a run has no interval of its own for it: the seeds' spread gives it).
/// Runs that ended clogged are left out: their averages hold no steady flow.
pub fn mean_orifice_centre(points: &[&RunPoint], column: &str) -> Option<(f64, f64)> {
    combine(
        points
            .iter()
            .filter(|p| !p.summary.clogged)
            .filter_map(|p| {
                let fields = p.dir.join("fields");
                let profile = CsvTable::read(&fields.join("orifice_profile.csv"))?;
                let v = profile.first(column)?;
                v.is_finite()
                    .then(|| (v, centre_ci95(&fields.join("cg_samples.csv"), column)))
            })
            .collect(),
    )
}

/// A run's own 95 % half-width of an orifice-centre value (`column` of
/// `orifice_profile.csv`): batch means of the per-sample values in `cg_samples.csv`, as
/// for the run's ⟨p^k⟩. NaN when the file has no such column (runs made before it was
/// written) or too few samples.
fn centre_ci95(samples: &Path, column: &str) -> f64 {
    let Some(&(_, name)) = crate::cg::output::CENTRE_SAMPLE_COLUMNS
        .iter()
        .find(|c| c.0 == column)
    else {
        return f64::NAN;
    };
    let values: Vec<f64> = CsvTable::read(samples)
        .and_then(|t| t.column(name))
        .unwrap_or_default()
        .into_iter()
        .filter(|v| v.is_finite())
        .collect();
    crate::cg::fields::mean_with_ci95(&values, crate::cg::sampler::BATCHES)
        .and_then(|x| x.1)
        .unwrap_or(f64::NAN)
}

/// The mean of per-run (value, own 95 % half-width) pairs, as [`mean_ci`] describes.
fn combine(qs: Vec<(f64, f64)>) -> Option<(f64, f64)> {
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
pub fn discharge_curve(dir: &Path) -> Option<Vec<(f64, f64)>> {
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
        let w = crate::maths::max(r, 1e-3);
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

/// The exact key of a grid value (D in m, f in Hz), for grouping and ordering.
pub fn key(x: f64) -> i64 {
    (x * 1e9).round() as i64
}

/// The value of a [`key`] (exact for the decimal values of a sweep file: 0.3 stays 0.3).
pub fn unkey(k: i64) -> f64 {
    k as f64 / 1e9
}

/// (f in Hz, value(f)/value(f_ref), 95 % half-width) by increasing f.
pub type Ratios = Vec<(f64, f64, f64)>;

/// A mean over the seeds of one (D, f) with its 95 % half-width ([`mean_q`], [`mean_pk`]).
pub type SeedMean = dyn Fn(&[&RunPoint]) -> Option<(f64, f64)>;

/// The finished runs of a sweep grouped by (f, D), with the grid's frequencies and
/// orifices (as [`key`]s, ascending).
pub struct SweepData<'a> {
    /// Every finished run.
    pub runs: &'a [RunPoint],
    /// Particle diameter d (of the first run), m.
    pub d_p: f64,
    /// (f, D) → its runs.
    pub by_fd: BTreeMap<(i64, i64), Vec<&'a RunPoint>>,
    /// The frequencies.
    pub freqs: Vec<i64>,
    /// The orifice diameters.
    pub ds: Vec<i64>,
    /// The reference (highest) frequency of the ratios.
    pub f_ref: i64,
}

impl<'a> SweepData<'a> {
    /// Group `runs` (at least one).
    pub fn new(runs: &'a [RunPoint]) -> SweepData<'a> {
        let mut by_fd: BTreeMap<(i64, i64), Vec<&RunPoint>> = BTreeMap::new();
        for r in runs {
            by_fd.entry((key(r.f), key(r.d))).or_default().push(r);
        }
        let freqs: Vec<i64> = by_fd
            .keys()
            .map(|k| k.0)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let ds: Vec<i64> = by_fd
            .keys()
            .map(|k| k.1)
            .collect::<BTreeSet<_>>()
            .into_iter()
            .collect();
        let f_ref = *freqs.last().expect("runs");
        SweepData {
            runs,
            d_p: runs[0].particle_d,
            by_fd,
            freqs,
            ds,
            f_ref,
        }
    }

    /// A frequency key in Hz.
    pub fn hz(&self, f: i64) -> f64 {
        unkey(f)
    }

    /// An orifice key in particle diameters, D/d.
    pub fn dd(&self, d: i64) -> f64 {
        unkey(d) / self.d_p
    }

    /// The first seed's run of (f, D), for per-run figures.
    pub fn first_run(&self, f: i64, d: i64) -> Option<&'a RunPoint> {
        self.by_fd
            .get(&(f, d))
            .and_then(|p| p.iter().min_by_key(|r| r.seed).copied())
    }

    /// `value` over the seeds of (f, D).
    pub fn mean(&self, f: i64, d: i64, value: &SeedMean) -> Option<(f64, f64)> {
        self.by_fd.get(&(f, d)).and_then(|p| value(p))
    }

    /// (f, value(f)/value(f_ref), 95 % half-width) at orifice `d` for every f with a
    /// value, when there are at least three.
    pub fn ratios(&self, d: i64, value: &SeedMean) -> Option<Ratios> {
        let (v1, c1) = self.mean(self.f_ref, d, value)?;
        let r: Vec<(f64, f64, f64)> = self
            .freqs
            .iter()
            .filter_map(|&f| {
                self.mean(f, d, value).map(|(v, c)| {
                    if f == self.f_ref {
                        return (self.hz(f), 1.0, 0.0);
                    }
                    let (q, e) = ratio_ci(v, c, v1, c1);
                    (self.hz(f), q, e)
                })
            })
            .collect();
        (r.len() >= 3).then_some(r)
    }

    /// The largest orifice with a run at some frequency.
    pub fn largest_orifice(&self) -> Option<i64> {
        self.ds
            .iter()
            .rev()
            .copied()
            .find(|&d| self.freqs.iter().any(|&f| self.first_run(f, d).is_some()))
    }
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

    #[test]
    fn an_orifice_centre_interval_comes_from_the_runs_own_samples() {
        let dir = std::env::temp_dir().join(format!("silodem-centre-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("cg_samples.csv");
        // 40 samples alternating around φ = 0.4 (±0.01): batch means of 4 samples each
        // are all 0.4, so the interval is (rounding apart) zero; a drift widens it.
        let mut s = String::from(
            "time_s,flow_rate_z0_kg_per_s,kinetic_pressure_orifice_pa,\
             volume_fraction_centre,momentum_z_centre_kg_m2s,velocity_z_centre_m_s\n",
        );
        for k in 0..40 {
            let phi = 0.4 + if k % 2 == 0 { 0.01 } else { -0.01 };
            let drift = 0.001 * k as f64;
            s.push_str(&format!("{k},0.3,20,{phi},{},\n", -500.0 - drift));
        }
        std::fs::write(&file, &s).unwrap();
        let phi = centre_ci95(&file, "volume_fraction");
        assert!(phi.is_finite() && phi < 1e-12, "{phi}");
        let pz = centre_ci95(&file, "momentum_z_kg_m2s");
        assert!(pz > 1e-4 && pz < 0.1, "{pz}");
        // V_z's cells are empty (no particle at the centre): no interval.
        assert!(centre_ci95(&file, "velocity_z_m_s").is_nan());
        // A file from before the per-sample columns: no interval.
        std::fs::write(
            &file,
            "time_s,flow_rate_z0_kg_per_s,kinetic_pressure_orifice_pa\n0,0.3,20\n",
        )
        .unwrap();
        assert!(centre_ci95(&file, "volume_fraction").is_nan());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
