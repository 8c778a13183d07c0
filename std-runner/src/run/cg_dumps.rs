//! `silodem cg DIR`: time-averaged kinetic fields from the particle dumps of a run
//! folder, with the `[cg]` settings of its scene changed by command-line options.

// `!(x > y)` is the idiom that also rejects NaN (as in the kernel); rewriting it loses that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::RunError;
use crate::cg::fields::{sort_records, ContactSample};
use crate::cg::{write_all, Bins, CgError, CgSpec, Geometry, KernelKind, Snapshot};
use crate::dump::read_contacts_csv;
use crate::io::{at, read_to_string, write_atomically};
use crate::scene::Scene;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Options of `silodem cg DIR` that replace the scene's `[cg]` values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DumpOverrides {
    /// Kernel.
    pub kernel: Option<KernelKind>,
    /// Kernel width, m.
    pub width: Option<f64>,
    /// Coordinate system.
    pub geometry: Option<Geometry>,
    /// Grid nodes.
    pub grid: Option<Vec<usize>>,
    /// Window start, s after the opening.
    pub start: Option<f64>,
    /// Window end, s after the opening.
    pub end: Option<f64>,
    /// Flowing intervals only.
    pub flowing_only: Option<bool>,
}

impl DumpOverrides {
    /// `spec` with these options applied.
    pub fn apply(&self, mut spec: CgSpec) -> CgSpec {
        if let Some(k) = self.kernel {
            spec.kernel = k;
        }
        if let Some(w) = self.width {
            spec.width = Some(w);
        }
        if let Some(g) = self.geometry {
            if g != spec.geometry {
                spec.grid.clear();
            }
            spec.geometry = g;
        }
        if let Some(g) = &self.grid {
            spec.grid = g.clone();
        }
        if let Some(s) = self.start {
            spec.start = Some(s);
        }
        if let Some(e) = self.end {
            spec.end = Some(e);
        }
        if let Some(f) = self.flowing_only {
            spec.flowing_only = f;
        }
        spec
    }
}

/// What `silodem cg DIR` reports (also written to `OUT/cg_summary.json`).
#[derive(Clone, Debug, Serialize)]
pub struct CgDumpSummary {
    /// The run folder read.
    pub run: PathBuf,
    /// Where the outputs went.
    pub out: PathBuf,
    /// Particle dumps found.
    pub dumps: usize,
    /// Dumps inside the window (and flowing intervals) that were averaged.
    pub samples: u64,
    /// Time of each dump used: its index × `output.dump_interval`, s.
    pub sample_times_s: Vec<f64>,
    /// Kernel name.
    pub kernel: String,
    /// Kernel width w, m.
    pub width_m: f64,
    /// Averaged over the flowing intervals of `summary.json` only.
    pub flowing_only: bool,
    /// Q_cg = −∫ ⟨P_z⟩ dA over z = 0, kg/s.
    pub flow_rate_cg_kg_per_s: Option<f64>,
    /// Its 95 % half-width (batch means over the dumps), kg/s.
    pub flow_rate_cg_ci95_kg_per_s: Option<f64>,
    /// Q from the particle count of the run (`summary.json`), kg/s.
    pub flow_rate_kg_per_s: Option<f64>,
    /// ⟨p^k⟩ over r < R, 0 < z < R, Pa.
    pub kinetic_pressure_orifice_pa: Option<f64>,
    /// Its 95 % half-width, Pa.
    pub kinetic_pressure_orifice_ci95_pa: Option<f64>,
    /// Whether σ^c was computed (from the contacts dumped beside the particles), or why
    /// not.
    pub contact_stress: &'static str,
}

/// Time-averaged kinetic fields from the particle dumps `particles_NNNNNN.csv` of the
/// run folder `dir` (its `scene.toml` gives ρ_p, R_c, D and the dump interval; its
/// `summary.json` the opening time and flowing intervals), with the scene's `[cg]`
/// settings (else the defaults) changed by `overrides`. Dump k is taken at time k · dump_interval (its
/// real time is at most one step later). Writes `out/fields`, `out/plots` and
/// `out/cg_summary.json`. The contact stress σ^c is computed when every dump averaged
/// has its contacts beside it (`contacts_NNNNNN.csv`, written with
/// `output.dump_contacts`) and the `[cg]` table asks for it: the same records, in the
/// same order, as the on-the-fly sampler reads at that step.
pub fn from_dumps(
    dir: &Path,
    overrides: &DumpOverrides,
    out: &Path,
) -> Result<CgDumpSummary, RunError> {
    let scene_path = dir.join("scene.toml");
    let scene = Scene::parse_in(&read_to_string(&scene_path)?, dir).map_err(|source| {
        RunError::SceneFile {
            path: scene_path.clone(),
            source,
        }
    })?;
    let mut spec = overrides.apply(scene.cg.clone().unwrap_or_default());
    let asked = spec.contact_stress;
    spec.contact_stress = false;
    spec.check_ranges(scene.silo.half_width())
        .map_err(CgError::from)?;
    let mut sampler = scene.cg_sampler(&spec)?;
    let summary_path = dir.join("summary.json");
    let summary: serde_json::Value =
        serde_json::from_str(&read_to_string(&summary_path)?).map_err(at(&summary_path))?;
    let opened = summary["fill"]["opening_time_s"]
        .as_f64()
        .ok_or(RunError::NeverOpened)?;
    let flowing: Vec<(f64, f64)> = summary["flowing_intervals"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|i| Some((i[0].as_f64()?, i[1].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    let interval = scene.output.dump_interval;
    if !(interval > 0.0) {
        return Err(RunError::NoDumps {
            dir: dir.to_path_buf(),
        });
    }
    let mut dumps: Vec<(u64, PathBuf)> = std::fs::read_dir(dir)
        .map_err(at(dir))?
        .filter_map(|e| {
            let p = e.ok()?.path();
            let name = p.file_name()?.to_str()?;
            let k = name.strip_prefix("particles_")?.strip_suffix(".csv")?;
            if k.len() != 6 {
                return None;
            }
            Some((k.parse().ok()?, p.clone()))
        })
        .collect();
    dumps.sort();
    let contacts_of = |k: u64| dir.join(format!("contacts_{k:06}.csv"));
    let used: Vec<(u64, &PathBuf)> = dumps
        .iter()
        .filter(|(k, _)| {
            let t = *k as f64 * interval;
            let since = t - opened;
            let in_window = since >= sampler.start && sampler.end.is_none_or(|e| since <= e);
            let in_flow = !spec.flowing_only || flowing.iter().any(|&(a, b)| t >= a && t <= b);
            in_window && in_flow
        })
        .map(|(k, p)| (*k, p))
        .collect();
    let with_contacts =
        asked && !used.is_empty() && used.iter().all(|(k, _)| contacts_of(*k).exists());
    sampler.contact_stress = with_contacts;
    sampler.spec.contact_stress = with_contacts;
    let mut bins = Bins::new(&sampler);
    let mut times = Vec::new();
    for (k, path) in used {
        let t = k as f64 * interval;
        let dump_error = |path: &Path| {
            let path = path.to_path_buf();
            move |source| CgError::Dump { path, source }
        };
        let mut snap = Snapshot::from_dump_csv(&read_to_string(path)?, sampler.particle_density, t)
            .map_err(dump_error(path))?;
        if with_contacts {
            let path = contacts_of(k);
            let mut records =
                read_contacts_csv(&read_to_string(&path)?).map_err(dump_error(&path))?;
            sort_records(&mut records);
            snap.contacts = Some(records.iter().map(ContactSample::of).collect());
        }
        bins.add(&sampler.take(&snap));
        times.push(t);
    }
    let results = write_all(
        out,
        &sampler,
        &bins,
        true,
        &scene.cg_label(bins.samples(), spec.flowing_only),
    )?;
    let report = CgDumpSummary {
        run: dir.to_path_buf(),
        out: out.to_path_buf(),
        dumps: dumps.len(),
        samples: bins.samples(),
        sample_times_s: times,
        kernel: spec.kernel.name().to_string(),
        width_m: sampler.width,
        flowing_only: spec.flowing_only,
        flow_rate_cg_kg_per_s: results.flow_rate,
        flow_rate_cg_ci95_kg_per_s: results.flow_rate_ci95,
        flow_rate_kg_per_s: summary["flow_rate_kg_per_s"].as_f64(),
        kinetic_pressure_orifice_pa: results.kinetic_pressure,
        kinetic_pressure_orifice_ci95_pa: results.kinetic_pressure_ci95,
        contact_stress: if with_contacts {
            "computed from the contacts dumped with the particles"
        } else if !asked {
            "not computed: the [cg] table has contact_stress = false"
        } else {
            "not computed: a dump averaged has no contacts beside it (dump them with \
             output.dump_contacts and the \"csv\" format, or sample on the fly with a [cg] \
             table in the scene)"
        },
    };
    let path = out.join("cg_summary.json");
    write_atomically(
        &path,
        serde_json::to_string_pretty(&report)
            .expect("report serialises")
            .as_bytes(),
    )?;
    Ok(report)
}
