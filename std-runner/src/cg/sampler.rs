//! The coarse-graining observer of a run: what the scene's `[cg]` table asks for,
//! resolved against the silo (grids, kernel, window), and the time-averaging state that
//! travels in checkpoints.
//!
//! Each sample evaluates three grids with the same kernel:
//! * `main`: the maps (axisymmetric (r, z) or Cartesian), written to `fields/`;
//! * `profile`: rings at z = 0 from the axis to R_c + c: the orifice profiles
//!   ⟨φ(r)⟩, ⟨P_z(r)⟩, ⟨V_z(r)⟩ and Q_cg = −∫ P_z dA over the whole section z = 0
//!   (the kernel spreads the flux a little beyond the orifice edge);
//! * `region`: rings covering the cylinder r < R, 0 < z < R above the orifice (R = D/2):
//!   ⟨p^k⟩, the volume mean of Tr σ^k there (seed paper, Fig. 11).
//!
//! The orifice is assumed centred on the silo axis.

use super::fields::{
    mean_with_ci95, plane_flow_rate, region_mean, sample, sample_kinetic, Accumulator, MeanFields,
    Snapshot,
};
use super::geometry::{Geometry, Grid};
use super::kernel::{AnyKernel, Kernel};
use super::{CgError, CgSpec};
use crate::flow::Exit;
use serde::{Deserialize, Serialize};

/// Batches of the 95 % intervals of Q_cg and ⟨p^k⟩ (batch means over samples).
pub const BATCHES: usize = 10;
/// Nodes per axis of the ⟨p^k⟩ region grid.
pub const REGION_NODES: usize = 11;

/// A resolved `[cg]` table: kernel, grids, window.
#[derive(Clone, Debug, PartialEq)]
pub struct Sampler {
    /// The scene's table as given.
    pub spec: CgSpec,
    /// The kernel.
    pub kernel: AnyKernel,
    /// Kernel width w, m.
    pub width: f64,
    /// The maps' grid.
    pub main: Grid,
    /// Rings at z = 0 (orifice profiles, Q_cg).
    pub profile: Grid,
    /// Rings over r < R, 0 < z < R (⟨p^k⟩).
    pub region: Grid,
    /// Particle density ρ_p (φ = ρ/ρ_p), kg/m³.
    pub particle_density: f64,
    /// Silo radius R_c, m.
    pub silo_radius: f64,
    /// Orifice radius R = D/2, m.
    pub orifice_radius: f64,
    /// First sample, s after the opening.
    pub start: f64,
    /// Last sample, s after the opening (`None`: to the end).
    pub end: Option<f64>,
    /// Whether σ^c is sampled (contact forces recorded).
    pub contact_stress: bool,
}

/// What a sampler needs to know of its scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Smallest and largest particle radius, m.
    pub radius_range: (f64, f64),
    /// Silo radius R_c, m.
    pub silo_radius: f64,
    /// Orifice diameter D, m.
    pub orifice_diameter: f64,
    /// Silo height, m (the default top of the grid).
    pub silo_height: f64,
    /// Density of the particles' material, kg/m³ (`None`: no such material).
    pub particle_density: Option<f64>,
    /// Time after the opening before the flow is measured, s (the default start).
    pub skip_initial: f64,
}

/// Nodes covering `span` at about `spacing` (at least 2).
fn nodes_for(span: f64, spacing: f64) -> usize {
    ((span / spacing).ceil() as usize + 1).max(2)
}

impl Sampler {
    /// Resolve `spec` at `site` (the table was validated with the scene).
    pub fn new(spec: &CgSpec, site: &Site) -> Result<Sampler, CgError> {
        let (lo, hi) = site.radius_range;
        let width = spec.width.unwrap_or(0.5 * (lo + hi));
        let kernel = AnyKernel::new(spec.kernel, width);
        let c = kernel.cutoff();
        let rc = site.silo_radius;
        let ro = 0.5 * site.orifice_diameter;
        let z_min = spec.z_min.unwrap_or(-ro);
        let z_max = spec.z_max.unwrap_or(site.silo_height);
        if !(z_max > z_min) {
            return Err(CgError::ZRange { z_min, z_max });
        }
        let main = match spec.geometry {
            Geometry::Axisymmetric => {
                let (nr, nz) = match spec.grid.as_slice() {
                    [nr, nz] => (*nr, *nz),
                    _ => (
                        nodes_for(rc, 0.5 * width),
                        nodes_for(z_max - z_min, 0.5 * width),
                    ),
                };
                Grid::axisymmetric((0.0, rc), (z_min, z_max), nr, nz)
            }
            Geometry::Cartesian => {
                let n = match spec.grid.as_slice() {
                    [nx, ny, nz] => [*nx, *ny, *nz],
                    _ => {
                        let n = nodes_for(2.0 * rc, width);
                        [n, n, nodes_for(z_max - z_min, width)]
                    }
                };
                Grid::cartesian([-rc, -rc, z_min], [rc, rc, z_max], n)
            }
        };
        let density = site.particle_density.ok_or(CgError::NoMaterial)?;
        Ok(Sampler {
            spec: spec.clone(),
            kernel,
            width,
            main,
            profile: Grid::axisymmetric((0.0, rc + c), (0.0, 0.0), spec.profile_points, 1),
            region: Grid::axisymmetric((0.0, ro), (0.0, ro), REGION_NODES, REGION_NODES),
            particle_density: density,
            silo_radius: rc,
            orifice_radius: ro,
            start: spec.start.unwrap_or(site.skip_initial),
            end: spec.end,
            contact_stress: spec.contact_stress,
        })
    }

    /// The fields of one snapshot on the three grids.
    pub fn take(&self, snap: &Snapshot) -> Sample {
        let main = sample(&self.main, &self.kernel, snap).instant();
        let profile = sample_kinetic(&self.profile, &self.kernel, snap).instant();
        let region = sample_kinetic(&self.region, &self.kernel, snap).instant();
        let pk: Vec<f64> = (0..region.len())
            .map(|k| region.kinetic_pressure(k))
            .collect();
        Sample {
            time: snap.time,
            kinetic_pressure: region_mean(&self.region, &pk),
            flow_rate: plane_flow_rate(&self.profile, &profile),
            // The profile's first node is on the axis at z = 0.
            centre: [profile.rho[0], profile.momentum[0][2]],
            main,
            profile,
        }
    }

    /// Empty time-averaging state.
    pub fn new_state(&self) -> CgState {
        CgState {
            next_sample: 0,
            exits_seen: 0,
            kept: Bins::new(self),
            pending: Bins::new(self),
        }
    }
}

/// One snapshot's fields and scalars.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Simulated time, s.
    pub time: f64,
    /// The maps' grid.
    pub main: MeanFields,
    /// The orifice rings.
    pub profile: MeanFields,
    /// Mean Tr σ^k over the region above the orifice, Pa.
    pub kinetic_pressure: f64,
    /// −∫ P_z dA over z = 0, kg/s.
    pub flow_rate: f64,
    /// ρ (kg/m³) and P_z (kg/(m² s)) at the orifice centre (r = 0, z = 0).
    pub centre: [f64; 2],
}

/// Accumulated samples: field sums and the per-sample scalars (for batch means).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bins {
    /// Sums on the maps' grid.
    pub main: Accumulator,
    /// Sums on the orifice rings.
    pub profile: Accumulator,
    /// Sample times, s.
    pub times: Vec<f64>,
    /// Per-sample region means of Tr σ^k, Pa.
    pub kinetic_pressure: Vec<f64>,
    /// Per-sample flow rates through z = 0, kg/s.
    pub flow_rate: Vec<f64>,
    /// Per-sample ρ and P_z at the orifice centre ([`Sample::centre`]), for the batch-means
    /// intervals of the centre's φ, P_z and V_z. Empty in states saved before it existed;
    /// such a run, resumed, has them for its last samples only (`centre` is then shorter
    /// than `times` and aligned with its end).
    #[serde(default)]
    pub centre: Vec<[f64; 2]>,
}

impl Bins {
    /// Empty bins for `sampler`'s grids.
    pub fn new(sampler: &Sampler) -> Bins {
        Bins {
            main: Accumulator::new(sampler.main.len(), sampler.contact_stress),
            profile: Accumulator::new(sampler.profile.len(), false),
            times: Vec::new(),
            kinetic_pressure: Vec::new(),
            flow_rate: Vec::new(),
            centre: Vec::new(),
        }
    }

    /// Add a sample.
    pub fn add(&mut self, s: &Sample) {
        self.main.add(&s.main);
        self.profile.add(&s.profile);
        self.times.push(s.time);
        self.kinetic_pressure.push(s.kinetic_pressure);
        self.flow_rate.push(s.flow_rate);
        self.centre.push(s.centre);
    }

    /// Move everything of `other` in (and empty it).
    pub fn take_from(&mut self, other: &mut Bins) {
        self.main.merge(&other.main);
        self.profile.merge(&other.profile);
        self.times.append(&mut other.times);
        self.kinetic_pressure.append(&mut other.kinetic_pressure);
        self.flow_rate.append(&mut other.flow_rate);
        self.centre.append(&mut other.centre);
        other.clear();
    }

    /// Forget everything.
    pub fn clear(&mut self) {
        self.main.clear();
        self.profile.clear();
        self.times.clear();
        self.kinetic_pressure.clear();
        self.flow_rate.clear();
        self.centre.clear();
    }

    /// Samples held.
    pub fn samples(&self) -> u64 {
        self.main.samples
    }

    /// Q_cg and ⟨p^k⟩ with their 95 % intervals.
    pub fn results(&self) -> CgResults {
        let q = mean_with_ci95(&self.flow_rate, BATCHES);
        let p = mean_with_ci95(&self.kinetic_pressure, BATCHES);
        CgResults {
            samples: self.samples(),
            flow_rate: q.map(|x| x.0),
            flow_rate_ci95: q.and_then(|x| x.1),
            kinetic_pressure: p.map(|x| x.0),
            kinetic_pressure_ci95: p.and_then(|x| x.1),
        }
    }
}

/// The scalar results of a coarse-graining.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CgResults {
    /// Samples averaged.
    pub samples: u64,
    /// Q_cg = −∫ ⟨P_z⟩ dA over z = 0, kg/s.
    pub flow_rate: Option<f64>,
    /// Half-width of its 95 % interval (batch means), kg/s.
    pub flow_rate_ci95: Option<f64>,
    /// ⟨p^k⟩ over r < R, 0 < z < R, Pa.
    pub kinetic_pressure: Option<f64>,
    /// Half-width of its 95 % interval (batch means), Pa.
    pub kinetic_pressure_ci95: Option<f64>,
}

/// The runner's coarse-graining state (part of `RunState`, so it survives checkpoints).
///
/// With `flowing_only`, samples wait in `pending` until the next exit tells whether
/// they lie in a flowing interval (the exits before and after them less than
/// `clog_time` apart, as `flow::measure` defines the intervals): then they move to
/// `kept`, else they are dropped.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CgState {
    /// Index k of the next sample time t_open + start + k·interval.
    pub next_sample: u64,
    /// Exits already examined.
    pub exits_seen: usize,
    /// Samples that count.
    pub kept: Bins,
    /// Samples since the last exit (flowing-only averaging).
    pub pending: Bins,
}

impl CgState {
    /// Whether a sample is due at time `t` (s) of a discharge opened at `opened`;
    /// `until` ends the window early (Q measurement stopped), s.
    pub fn due(&self, sampler: &Sampler, t: f64, opened: f64, until: Option<f64>) -> bool {
        let next = opened + sampler.start + self.next_sample as f64 * sampler.spec.interval;
        let end = sampler.end.map_or(f64::INFINITY, |e| opened + e);
        let end = until.map_or(end, |u| crate::maths::min(end, u));
        t >= next && t <= end
    }

    /// Store a sample taken at `t` and schedule the next one.
    pub fn record(&mut self, sampler: &Sampler, s: &Sample, opened: f64) {
        if sampler.spec.flowing_only {
            self.pending.add(s);
        } else {
            self.kept.add(s);
        }
        let k = ((s.time - opened - sampler.start) / sampler.spec.interval).floor();
        self.next_sample = (crate::maths::max(k, 0.0) as u64 + 1).max(self.next_sample + 1);
    }

    /// Examine new exits (time order): pending samples between two exits less than
    /// `clog_time` apart, both in the window [t_open + start, `until`], are kept; others
    /// are dropped.
    pub fn exits(
        &mut self,
        sampler: &Sampler,
        exits: &[Exit],
        opened: f64,
        clog_time: f64,
        until: Option<f64>,
    ) {
        if !sampler.spec.flowing_only {
            self.exits_seen = exits.len();
            return;
        }
        let from = opened + sampler.start;
        while self.exits_seen < exits.len() {
            let e = exits[self.exits_seen];
            let flowing = self.exits_seen > 0 && {
                let prev = exits[self.exits_seen - 1].time;
                e.time - prev < clog_time && prev >= from && until.is_none_or(|u| e.time <= u)
            };
            if flowing {
                self.kept.take_from(&mut self.pending);
            } else {
                self.pending.clear();
            }
            self.exits_seen += 1;
        }
    }
}
