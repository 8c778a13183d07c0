//! The contact description: which model fills each slot of the law (docs/architecture.md,
//! "Contact sub-models"). [`crate::ContactModel`] says where a pair's constants come from
//! (one effective set, or mixing per material); this says which equations use them. The
//! default is the seed paper's Hertz–Mindlin law, whose scenes keep their bits and their
//! fingerprints.

use crate::error::ConfigError;
use alloc::format;

/// The normal slot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum NormalModel {
    /// Hertz's spring k_n = 4/3 Y √(R_e δ), with Mindlin's k_t = 8 G √(R_e δ) (today's).
    #[default]
    Hertz,
    /// A linear spring–dashpot: one k_n for every pair and wall, k_t = ratio · k_n, damping
    /// from each pair's restitution (γ_n = −2β √(k_n m_r), γ_t = √ratio · γ_n).
    Hooke {
        /// k_n, N/m.
        stiffness: f64,
        /// k_t / k_n (2/7 makes the normal and tangential periods of a sphere equal).
        tangential_ratio: f64,
    },
}

/// The tangential slot: the spring with history that F_t = −k_t ξ − γ_t v_t is made
/// from, up to Coulomb's limit ([`super::tangential`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum TangentialModel {
    /// The normal law's own (today's): Mindlin's spring under Hertz, the linear spring
    /// k_t = ratio · k_n under Hooke.
    #[default]
    Native,
    /// Mindlin's spring k_t = 8 G* √(R_e δ), with γ_t = √(4 G*/Y*) · γ_n, under either
    /// normal law (under Hertz it is the native one).
    Mindlin,
    /// A linear spring: one k_t for every pair and wall. Under Hertz γ_t stays
    /// √(4 G*/Y*) · γ_n (Hertz–Mindlin's tangential damping, LAMMPS' `linear_history`
    /// with x_γt = √(4 G*/Y*)); under Hooke it is the native spring with
    /// ratio = k_t / k_n (γ_t = √ratio · γ_n).
    Linear {
        /// k_t, N/m.
        stiffness: f64,
    },
}

/// The rolling slot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum RollingModel {
    /// No resistance to rolling (today's).
    #[default]
    None,
    /// Constant directional torque (Zhou et al. 1999; LIGGGHTS `cdt`): a couple
    /// μ_r F_el R_e against the relative rolling ([`super::rolling`]), every pair and wall.
    Cdt {
        /// μ_r, the couple's lever arm as a fraction of R_e.
        friction: f64,
    },
    /// Elastic–plastic spring–dashpot without its dashpot (Ai et al. 2011; LIGGGHTS
    /// `epsd2`): a torque with history, k_r = k_t R_e² per unit of relative rolling,
    /// held at μ_r |F_n| R_e ([`super::rolling`]), every pair and wall. Its history is
    /// kept in the contact's slot beside ξ, so it is modelled with tangential history.
    Epsd2 {
        /// μ_r, the plastic limit's lever arm as a fraction of R_e.
        friction: f64,
    },
}

impl RollingModel {
    /// Whether the model carries a torque from step to step (EPSD2).
    pub fn has_history(&self) -> bool {
        matches!(self, RollingModel::Epsd2 { .. })
    }
}

/// The cohesion slot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum CohesionModel {
    /// No attraction (today's).
    #[default]
    None,
    /// Simplified JKR (LIGGGHTS `cohesion sjkr`): an attraction k_c A along the normal
    /// while the surfaces overlap, A the area of their intersection circle
    /// ([`super::cohesion`]), every pair and wall.
    Sjkr {
        /// k_c, the cohesion energy density, J/m³.
        energy_density: f64,
    },
}

/// μ_r in [0, 1], or an error naming `field` (the slot's one value or a table's entry).
pub(crate) fn rolling_friction_ok(field: &str, mu_r: f64) -> Result<(), ConfigError> {
    if mu_r.is_finite() && (0.0..=1.0).contains(&mu_r) {
        Ok(())
    } else {
        Err(ConfigError::new(field, mu_r, "0 <= μ_r <= 1"))
    }
}

/// k_c finite and ≥ 0 J/m³, or an error naming `field` (the slot's one value or a
/// table's entry).
pub(crate) fn energy_density_ok(field: &str, k_c: f64) -> Result<(), ConfigError> {
    if k_c.is_finite() && k_c >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            format!("{k_c:e} J/m³"),
            "a finite k_c >= 0 J/m³",
        ))
    }
}

/// The sub-models of the contact law, one per slot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactLaw {
    /// The normal spring (and with it the damping's form, and the tangential spring's
    /// where `tangential` is native).
    pub normal: NormalModel,
    /// The tangential spring.
    pub tangential: TangentialModel,
    /// Resistance to rolling.
    pub rolling: RollingModel,
    /// Attraction between touching surfaces.
    pub cohesion: CohesionModel,
}

impl ContactLaw {
    /// Every value in range, or an error naming the field (`contact.normal.…`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if let RollingModel::Cdt { friction } | RollingModel::Epsd2 { friction } = self.rolling {
            rolling_friction_ok("contact.rolling.friction", friction)?;
        }
        if let CohesionModel::Sjkr { energy_density } = self.cohesion {
            energy_density_ok("contact.cohesion.energy_density", energy_density)?;
        }
        if let TangentialModel::Linear { stiffness } = self.tangential {
            if !(stiffness.is_finite() && stiffness > 0.0) {
                return Err(ConfigError::new(
                    "contact.tangential.stiffness",
                    format!("{stiffness:e} N/m"),
                    "a finite k_t > 0 N/m",
                ));
            }
        }
        match self.normal {
            NormalModel::Hertz => Ok(()),
            NormalModel::Hooke {
                stiffness,
                tangential_ratio,
            } => {
                if !(stiffness.is_finite() && stiffness > 0.0) {
                    return Err(ConfigError::new(
                        "contact.normal.stiffness",
                        format!("{stiffness:e} N/m"),
                        "a finite k_n > 0 N/m",
                    ));
                }
                if !(tangential_ratio.is_finite()
                    && tangential_ratio > 0.0
                    && tangential_ratio <= 1.0)
                {
                    return Err(ConfigError::new(
                        "contact.normal.tangential_ratio",
                        tangential_ratio,
                        "0 < k_t/k_n <= 1",
                    ));
                }
                Ok(())
            }
        }
    }

    /// The rolling slot's μ_r (0 without one).
    pub fn rolling_friction(&self) -> f64 {
        match self.rolling {
            RollingModel::None => 0.0,
            RollingModel::Cdt { friction } | RollingModel::Epsd2 { friction } => friction,
        }
    }

    /// The cohesion energy density k_c, J/m³ (0 without cohesion).
    pub fn cohesion_energy_density(&self) -> f64 {
        match self.cohesion {
            CohesionModel::None => 0.0,
            CohesionModel::Sjkr { energy_density } => energy_density,
        }
    }

    /// Whether the normal spring is the linear one.
    pub fn linear(&self) -> bool {
        matches!(self.normal, NormalModel::Hooke { .. })
    }

    /// Whether the tangential spring is not the normal law's own: Hertz with a linear
    /// k_t, or Hooke with Mindlin's (the force passes are then compiled for
    /// [`super::HertzLinear`] or [`super::HookeMindlin`]).
    pub fn tangential_crossed(&self) -> bool {
        matches!(
            (self.normal, self.tangential),
            (NormalModel::Hertz, TangentialModel::Linear { .. })
                | (NormalModel::Hooke { .. }, TangentialModel::Mindlin)
        )
    }

    /// The words the checkpoint fingerprint adds (none for the default law, so that the
    /// seed's checkpoints keep their bytes).
    pub fn fingerprint(&self, h: &mut crate::hash::StateHasher) {
        if let NormalModel::Hooke {
            stiffness,
            tangential_ratio,
        } = self.normal
        {
            h.word(0x686f_6f6b_6500_0000);
            h.f64(stiffness);
            h.f64(tangential_ratio);
        }
        // Mindlin's spring under Hertz is the native one: the same words as without it.
        match self.tangential {
            TangentialModel::Native => {}
            TangentialModel::Mindlin if !self.linear() => {}
            TangentialModel::Mindlin => h.word(0x7461_6e6d_696e_646c),
            TangentialModel::Linear { stiffness } => {
                h.word(0x7461_6e6c_696e_6561);
                h.f64(stiffness);
            }
        }
        if let RollingModel::Cdt { friction } = self.rolling {
            h.word(0x726f_6c6c_6364_7400);
            h.f64(friction);
        }
        if let RollingModel::Epsd2 { friction } = self.rolling {
            h.word(0x726f_6c6c_6570_7332);
            h.f64(friction);
        }
        if let CohesionModel::Sjkr { energy_density } = self.cohesion {
            h.word(0x636f_6873_6a6b_7200);
            h.f64(energy_density);
        }
    }
}
