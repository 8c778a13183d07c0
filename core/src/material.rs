//! Materials and the per-pair contact constants derived from them.
//!
//! Two parameterisations (docs/architecture.md § Physics):
//! * [`ContactModel::Effective`]: the seed paper's — one effective Young's modulus Y and
//!   shear modulus G, restitution e_n and friction μ for every pair and every wall;
//! * [`ContactModel::Mixed`]: per-material (E, ν) combined as LIGGGHTS does
//!   (1/Y* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂, 1/G* = 2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂),
//!   with e_n and μ given per material pair.

use crate::contact::damping::{hertz_damping_factor, hooke_damping_factor};
use crate::contact::mixing::{effective_shear, effective_youngs};
use crate::contact::normal::{hertz_elastic_energy, hooke_elastic_energy};
use crate::contact::spec::{ContactLaw, NormalModel, TangentialModel};
use crate::contact::tangential::mindlin_damping_ratio;
use alloc::vec::Vec;

/// A particle or wall material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Density ρ_p, kg/m³ (unused for walls).
    pub density: f64,
    /// Young's modulus E, Pa (used by [`ContactModel::Mixed`] and the Rayleigh time).
    pub youngs_modulus: f64,
    /// Poisson's ratio ν (used by [`ContactModel::Mixed`] and the Rayleigh time).
    pub poisson_ratio: f64,
}

/// How pair constants are obtained.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactModel {
    /// The same effective constants for every particle–particle and particle–wall pair.
    Effective {
        /// Effective Young's modulus Y, Pa.
        youngs_modulus: f64,
        /// Effective shear modulus G, Pa.
        shear_modulus: f64,
        /// Normal restitution coefficient e_n, in (0, 1].
        restitution: f64,
        /// Coulomb friction coefficient μ ≥ 0.
        friction: f64,
    },
    /// Per-material (E, ν) mixed per pair; e_n and μ as symmetric n×n row-major tables
    /// over the material indices, and optionally the rolling slot's μ_r and the cohesion
    /// slot's k_c as such tables too.
    Mixed {
        /// e_n[a·n + b], each in (0, 1].
        restitution: Vec<f64>,
        /// μ[a·n + b], each ≥ 0.
        friction: Vec<f64>,
        /// μ_r[a·n + b] of the rolling slot, each in [0, 1]; empty: the slot's one value
        /// for every pair.
        rolling_friction: Vec<f64>,
        /// k_c[a·n + b] of the cohesion slot, J/m³, each finite ≥ 0; empty: the slot's one
        /// value for every pair.
        cohesion: Vec<f64>,
    },
}

/// Everything the contact law needs for one pair of materials, precomputed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairLaw {
    /// Effective Young's modulus Y*, Pa.
    pub youngs: f64,
    /// Effective shear modulus G*, Pa.
    pub shear: f64,
    /// k_n of the linear law, N/m (0 under Hertz, which does not read it).
    pub stiffness: f64,
    /// k_t of a linear tangential spring under Hertz, N/m (0 otherwise; read only by
    /// `contact::HertzLinear`).
    pub tangential_stiffness: f64,
    /// μ_r of the rolling couple (0 without rolling resistance).
    pub rolling_friction: f64,
    /// k_c of the cohesion, J/m³ (0 without cohesion).
    pub cohesion: f64,
    /// The damping factor ≥ 0 of the normal law, so that γ = damping_factor·√(S m_r):
    /// 2√(5/6)·(−β) for Hertz, −2β for Hooke.
    pub damping_factor: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Normal restitution e_n (kept for reports).
    pub restitution: f64,
    /// k_t/k_n: 6 G/Y under Hertz (the same √(R_e δ) in both), the scene's ratio under
    /// Hooke; so k_t is one multiply.
    pub stiffness_ratio: f64,
    /// γ_t/γ_n: √(S_t/S_n) = √(4 G/Y) under Hertz and for Mindlin's spring under Hooke
    /// ([`mindlin_damping_ratio`]), √(k_t/k_n) under Hooke's own; so γ_t needs no second
    /// square root.
    pub damping_ratio: f64,
}

impl PairLaw {
    /// The Hertz–Mindlin law from effective constants.
    pub fn new(youngs: f64, shear: f64, restitution: f64, friction: f64) -> Self {
        Self {
            youngs,
            shear,
            stiffness: 0.0,
            tangential_stiffness: 0.0,
            rolling_friction: 0.0,
            cohesion: 0.0,
            damping_factor: hertz_damping_factor(restitution),
            friction,
            restitution,
            stiffness_ratio: 6.0 * shear / youngs,
            damping_ratio: mindlin_damping_ratio(shear, youngs),
        }
    }

    /// The linear spring–dashpot: k_n `stiffness`, k_t = `tangential_ratio` · k_n. Y* and
    /// G* are 0 (the linear law does not read them; [`PairLaw::under`] keeps a pair's).
    pub fn hooke(stiffness: f64, tangential_ratio: f64, restitution: f64, friction: f64) -> Self {
        Self {
            youngs: 0.0,
            shear: 0.0,
            stiffness,
            tangential_stiffness: 0.0,
            rolling_friction: 0.0,
            cohesion: 0.0,
            damping_factor: hooke_damping_factor(restitution),
            friction,
            restitution,
            stiffness_ratio: tangential_ratio,
            damping_ratio: libm::sqrt(tangential_ratio),
        }
    }

    /// Elastic energy stored at overlap δ with equivalent radius R_e, J: Hooke's ½ k δ²
    /// for a linear law (the one with a stiffness), else Hertz's.
    pub fn elastic_energy(&self, r_eff: f64, delta: f64) -> f64 {
        if self.stiffness > 0.0 {
            hooke_elastic_energy(self.stiffness, delta)
        } else {
            hertz_elastic_energy(self.youngs, r_eff, delta)
        }
    }

    /// This pair's law under `law`'s slots: Hertz keeps it, Hooke replaces the moduli by
    /// the scene's linear springs (the restitution and friction stay); the tangential
    /// slot sets k_t (a linear spring) or Mindlin's damping ratio (under Hooke); the
    /// rolling slot sets μ_r and the cohesion slot k_c.
    pub fn under(self, law: &ContactLaw) -> Self {
        let normal = match (law.normal, law.tangential) {
            (NormalModel::Hertz, TangentialModel::Linear { stiffness }) => Self {
                tangential_stiffness: stiffness,
                ..self
            },
            (NormalModel::Hertz, _) => self,
            (
                NormalModel::Hooke {
                    stiffness,
                    tangential_ratio,
                },
                tangential,
            ) => {
                let ratio = match tangential {
                    TangentialModel::Linear { stiffness: kt } => kt / stiffness,
                    _ => tangential_ratio,
                };
                let hooke = Self {
                    youngs: self.youngs,
                    shear: self.shear,
                    ..Self::hooke(stiffness, ratio, self.restitution, self.friction)
                };
                match tangential {
                    TangentialModel::Mindlin => Self {
                        damping_ratio: mindlin_damping_ratio(self.shear, self.youngs),
                        ..hooke
                    },
                    _ => hooke,
                }
            }
        };
        Self {
            rolling_friction: law.rolling_friction(),
            cohesion: law.cohesion_energy_density(),
            ..normal
        }
    }
}

impl ContactModel {
    /// The law between materials `a` and `b` (indices into `materials`, already checked)
    /// under the contact description `law`.
    pub fn law(&self, law: &ContactLaw, materials: &[Material], a: usize, b: usize) -> PairLaw {
        let n = materials.len();
        let (pair, rolling_table, cohesion_table) = match self {
            ContactModel::Effective {
                youngs_modulus,
                shear_modulus,
                restitution,
                friction,
            } => (
                PairLaw::new(*youngs_modulus, *shear_modulus, *restitution, *friction),
                &[][..],
                &[][..],
            ),
            ContactModel::Mixed {
                restitution,
                friction,
                rolling_friction,
                cohesion,
            } => {
                let (ma, mb) = (&materials[a], &materials[b]);
                let pair = PairLaw::new(
                    effective_youngs(ma, mb),
                    effective_shear(ma, mb),
                    restitution[a * n + b],
                    friction[a * n + b],
                );
                (pair, &rolling_friction[..], &cohesion[..])
            }
        };
        let pair = pair.under(law);
        // The slots' tables, where given, replace their one value pair by pair.
        let at = |table: &[f64], one: f64| table.get(a * n + b).copied().unwrap_or(one);
        PairLaw {
            rolling_friction: at(rolling_table, pair.rolling_friction),
            cohesion: at(cohesion_table, pair.cohesion),
            ..pair
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn beta_limits() {
        use crate::contact::damping_beta;
        assert_eq!(damping_beta(1.0), 0.0);
        assert!(damping_beta(0.5) < 0.0);
    }
    #[test]
    fn mixing_same_material() {
        let m = Material {
            density: 2500.0,
            youngs_modulus: 1e9,
            poisson_ratio: 0.25,
        };
        let y = effective_youngs(&m, &m);
        assert!((y - 1e9 / (2.0 * (1.0 - 0.0625))).abs() < 1e-3);
    }
}
