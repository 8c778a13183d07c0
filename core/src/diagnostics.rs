//! Diagnostics computed on demand from the state (never in the step): energies and
//! momentum, with compensated sums.

use crate::fixed::sqrt;
use crate::sum::NeumaierSum;
use crate::world::{pair_overlap, World};
use glam::DVec3;

/// Energies of the current state, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Σ ½ m v² at the current time.
    pub translational: f64,
    /// Σ ½ I ω² (ω at the half step).
    pub rotational: f64,
    /// Hertz elastic energy (8/15) Y √R_e δ^{5/2} of all contacts.
    pub elastic: f64,
    /// Gravitational potential −Σ m g·x.
    pub gravitational: f64,
}

impl Energies {
    /// The sum of all terms.
    pub fn total(&self) -> f64 {
        self.translational + self.rotational + self.elastic + self.gravitational
    }
}

/// The unit of [`World::kinetic_energy_fixed`]: 2^-100 J (≈ 7.9e-31 J).
pub const KINETIC_ENERGY_UNIT: f64 = 1.0 / KINETIC_ENERGY_PER_UNIT;
/// Units of [`World::kinetic_energy_fixed`] per joule: 2^100.
const KINETIC_ENERGY_PER_UNIT: f64 = 1_267_650_600_228_229_401_496_703_205_376.0;

impl World {
    /// Energies of the current state.
    pub fn energies(&self) -> Energies {
        let p = self.particles();
        let plan = self.plan();
        let g = plan.config.gravity;
        let nm = plan.material_count();
        let (mut kt, mut kr, mut el, mut pg) = (
            NeumaierSum::default(),
            NeumaierSum::default(),
            NeumaierSum::default(),
            NeumaierSum::default(),
        );
        for k in 0..self.len() {
            if self.is_ghost(k) {
                continue;
            }
            let m = p.mass[k];
            let v = self.velocity(k);
            kt.add(0.5 * m * v.dot(v));
            let w = self.angular_velocity(k);
            kr.add(0.5 * 0.4 * m * p.radius[k] * p.radius[k] * w.dot(w));
            pg.add(-m * g.dot(self.position(k)));
            let rel = self.relative_position(k);
            for (wi, wall) in self.walls().iter().enumerate() {
                wall.contacts(rel, p.radius[k], &self.wall_frames()[wi], |_, c| {
                    let law = &plan.wall_laws[wi * nm + p.material[k] as usize];
                    el.add(law.elastic_energy(p.radius[k], c.overlap));
                });
            }
        }
        for &[a, b] in self.candidate_pairs() {
            let (a, b) = (a as usize, b as usize);
            let (ra, rb) = (p.radius[a], p.radius[b]);
            if let Some((_, overlap)) = pair_overlap(&p.pos[a], &p.pos[b], ra, rb) {
                let law = &plan.laws[p.material[a] as usize * nm + p.material[b] as usize];
                el.add(law.elastic_energy(ra * rb / (ra + rb), overlap));
            }
        }
        Energies {
            translational: kt.value(),
            rotational: kr.value(),
            elastic: el.value(),
            gravitational: pg.value(),
        }
    }

    /// Total momentum Σ m v, kg·m/s (from the exact integer sum).
    pub fn momentum(&self) -> DVec3 {
        let s = self.momentum_fixed();
        let unit = self.plan().units.force_unit() * 0.5 * self.plan().config.dt;
        DVec3::new(s[0] as f64 * unit, s[1] as f64 * unit, s[2] as f64 * unit)
    }

    /// Mean kinetic energy per particle (translational + rotational), J, from the
    /// exact integer sum [`World::kinetic_energy_fixed`]: the same bits whatever the
    /// storage order or decomposition (a run's fill decides its opening time from it).
    pub fn mean_kinetic_energy(&self) -> f64 {
        let n = self.owned_count();
        if n == 0 {
            return 0.0;
        }
        self.kinetic_energy_fixed() as f64 * KINETIC_ENERGY_UNIT / n as f64
    }

    /// Kinetic energy (translational + rotational) of the owned particles in units of
    /// [`KINETIC_ENERGY_UNIT`]: each particle's energy is rounded to the unit on its own
    /// and the integers are added, so the sum is exact in any order and the sums of
    /// several domains add up to the serial world's. Exact up to 2^126 units (≈ 6e7 J
    /// in all), far above any granular bed; past that the sum wraps.
    pub fn kinetic_energy_fixed(&self) -> i128 {
        let p = self.particles();
        let mut sum = 0i128;
        for k in 0..self.len() {
            if self.is_ghost(k) {
                continue;
            }
            let m = p.mass[k];
            let v = self.velocity(k);
            let w = self.angular_velocity(k);
            let e = 0.5 * m * v.dot(v) + 0.5 * 0.4 * m * p.radius[k] * p.radius[k] * w.dot(w);
            sum = sum.wrapping_add((e * KINETIC_ENERGY_PER_UNIT) as i128);
        }
        sum
    }

    /// Largest pair or wall overlap relative to the smaller radius involved.
    pub fn max_relative_overlap(&self) -> f64 {
        let p = self.particles();
        let mut worst = 0.0f64;
        for &[a, b] in self.candidate_pairs() {
            let (a, b) = (a as usize, b as usize);
            let (ra, rb) = (p.radius[a], p.radius[b]);
            if let Some((_, overlap)) = pair_overlap(&p.pos[a], &p.pos[b], ra, rb) {
                let r = if ra < rb { ra } else { rb };
                if overlap / r > worst {
                    worst = overlap / r;
                }
            }
        }
        for k in 0..self.len() {
            let rel = self.relative_position(k);
            for (wi, wall) in self.walls().iter().enumerate() {
                wall.contacts(rel, p.radius[k], &self.wall_frames()[wi], |_, c| {
                    if c.overlap / p.radius[k] > worst {
                        worst = c.overlap / p.radius[k];
                    }
                });
            }
        }
        worst
    }

    /// Speed of particle k, m/s.
    pub fn speed(&self, k: usize) -> f64 {
        let v: DVec3 = self.velocity(k);
        sqrt(v.dot(v))
    }
}
