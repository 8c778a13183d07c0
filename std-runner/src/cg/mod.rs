//! Coarse-graining: continuum fields from the particles (Goldhirsch 2010; Weinhart,
//! Thornton, Luding & Bokhove 2012), as in the seed paper §II.A and §III.B.
//!
//! Three independent axes, as in MercuryCG:
//! * the **kernel** φ ([`kernel`]): truncated Gaussian (width w, cut-off 3w, normalised
//!   over its support; the paper's choice, default w = the particle radius), Lucy,
//!   Heaviside;
//! * the **coordinate system** ([`geometry`]): Cartesian grids, or axisymmetric (r, z)
//!   rings averaged over the azimuth with cylindrical components (r, θ, z);
//! * the **fields** ([`fields`]): ρ, φ = ρ/ρ_p, P, V = P/ρ, the kinetic stress σ^k
//!   (fluctuations about the local V) and the contact stress σ^c (the exact line
//!   integral ∫₀¹ φ(r − r_i + s r_ij) ds, with the boundary term from a particle to its
//!   wall contact point).
//!
//! **Sign convention: compressive stress is positive** — σ^k = +Σ m v′⊗v′ φ,
//! σ^c = +Σ_pairs f_ij ⊗ r_ij ∫φ ds + Σ_walls f_ik ⊗ b_ik ∫φ ds — the opposite of the
//! paper's printed minus signs (tension positive); the kinetic pressure
//! p^k = Tr σ^k ≥ 0 is the paper's (also given: Tr σ^k / 3).
//!
//! Time averages ([`sampler`]) run over a window of the discharge, optionally over
//! the flowing intervals only; they are sampled on the fly by `silodem run` (a `[cg]`
//! table in the scene) or computed from particle dumps by `silodem cg DIR`
//! ([`from_dumps`]; dumps hold no forces, so no contact stress there). Outputs
//! ([`output`]): CSV and VTK fields, the orifice profiles, Q_cg = −∫ P_z dA over z = 0
//! and ⟨p^k⟩ over the cylinder r < R, 0 < z < R with 95 % intervals, colour maps.

// `!(x > y)` is the idiom that also rejects NaN (as in the kernel); rewriting it loses that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod fields;
pub mod geometry;
pub mod kernel;
pub mod output;
pub mod sampler;

pub use fields::{probe, sample, Accumulator, Fields, MeanFields, Snapshot};
pub use geometry::{Geometry, Grid};
pub use kernel::{AnyKernel, Kernel, KernelKind};
pub use output::{write_all, MAPS};
pub use sampler::{Bins, CgResults, CgState, Sample, Sampler};

use crate::scene::{CgSpec, Scene};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A short description of an average for plot titles: f, D/d, samples, window.
pub fn label(scene: &Scene, samples: u64, flowing_only: bool) -> String {
    let d = scene.radius_range().map_or(f64::NAN, |(lo, hi)| lo + hi);
    format!(
        "f = {} Hz, D = {:.1} d, {samples} samples{}",
        scene.rotation.frequency,
        scene.silo.orifice_diameter / d,
        if flowing_only { ", flowing" } else { "" }
    )
}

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
pub struct DumpReport {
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
    /// Why σ^c is missing.
    pub contact_stress: &'static str,
}

/// Time-averaged kinetic fields from the particle dumps `particles_NNNNNN.csv` of the
/// run folder `dir` (its `scene.toml` gives ρ_p, R_c, D and the dump interval; its
/// `summary.json` the opening time and flowing intervals), with the scene's `[cg]`
/// settings (else the defaults) changed by `overrides`. Dump k is taken at time k · dump_interval (its
/// real time is at most one step later). Writes `out/fields`, `out/plots` and
/// `out/cg_summary.json`. Dumps hold positions and velocities but no forces, so the
/// contact stress is not computed.
pub fn from_dumps(dir: &Path, overrides: &DumpOverrides, out: &Path) -> Result<DumpReport, String> {
    let read =
        |p: PathBuf| std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()));
    let scene = Scene::parse(&read(dir.join("scene.toml"))?)
        .map_err(|e| format!("{}: {e}", dir.join("scene.toml").display()))?;
    let mut spec = overrides.apply(scene.cg.clone().unwrap_or_default());
    spec.contact_stress = false;
    spec.validate(&scene.silo).map_err(|e| e.to_string())?;
    let sampler = Sampler::new(&scene, &spec)?;
    let summary: serde_json::Value = serde_json::from_str(&read(dir.join("summary.json"))?)
        .map_err(|e| format!("{}: {e}", dir.join("summary.json").display()))?;
    let opened = summary["fill"]["opening_time_s"]
        .as_f64()
        .ok_or("summary.json has no fill.opening_time_s: the run never opened the orifice")?;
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
        return Err(format!(
            "{}: output.dump_interval = 0: the run wrote no particle dumps",
            dir.display()
        ));
    }
    let mut dumps: Vec<(u64, PathBuf)> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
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
    let mut bins = Bins::new(&sampler);
    let mut times = Vec::new();
    for (k, path) in &dumps {
        let t = *k as f64 * interval;
        let since = t - opened;
        let in_window = since >= sampler.start && sampler.end.is_none_or(|e| since <= e);
        let in_flow = !spec.flowing_only || flowing.iter().any(|&(a, b)| t >= a && t <= b);
        if !(in_window && in_flow) {
            continue;
        }
        let snap = Snapshot::from_dump_csv(&read(path.clone())?, sampler.particle_density, t)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        bins.add(&sampler.take(&snap));
        times.push(t);
    }
    let results = write_all(
        out,
        &sampler,
        &bins,
        true,
        &label(&scene, bins.samples(), spec.flowing_only),
    )?;
    let report = DumpReport {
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
        contact_stress: "not computed: particle dumps hold no contact forces (sample on the fly with a [cg] table in the scene for σ^c)",
    };
    let path = out.join("cg_summary.json");
    crate::dump::write_atomically(
        &path,
        serde_json::to_string_pretty(&report)
            .expect("report serialises")
            .as_bytes(),
    )
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(report)
}
