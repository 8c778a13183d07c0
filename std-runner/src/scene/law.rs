//! `contact.normal`, `contact.tangential`, `contact.rolling` and `contact.cohesion`: which
//! equations the contact law uses (the slots of docs/architecture.md, "Contact
//! sub-models"), turned into the kernel's `ContactLaw`. A scene that leaves them out has the
//! seed paper's Hertz–Mindlin law and its bits.

use crate::ranges::check;
use serde::{Deserialize, Serialize};
use silodem_core::{
    CohesionModel, ConfigError, ContactLaw, NormalModel, RollingModel, TangentialModel,
};

/// The normal spring's kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalKind {
    /// k_n = 4/3 Y √(R_e δ), Mindlin's k_t = 8 G √(R_e δ).
    #[default]
    Hertz,
    /// A linear spring–dashpot: `stiffness`, k_t = `tangential_ratio` · k_n.
    Hooke,
}

/// The tangential stiffness ratio k_t/k_n a linear law has when none is given: 2/7, at
/// which a sphere's tangential and normal oscillations have one period.
pub const DEFAULT_TANGENTIAL_RATIO: f64 = 2.0 / 7.0;

/// `contact.normal`; a Hertz law takes no other field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalSpec {
    /// `"hertz"` (the default) or `"hooke"`.
    #[serde(default)]
    pub model: NormalKind,
    /// k_n of the linear law, N/m (one for every pair and wall).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// k_t/k_n of the linear law.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tangential_ratio: Option<f64>,
}

impl NormalSpec {
    /// Whether this is the default (Hertz, nothing else set): not written back.
    pub fn is_hertz(&self) -> bool {
        *self == Self::default()
    }

    /// The kernel's normal slot, or an error naming `contact.normal.…`.
    fn model(&self) -> Result<NormalModel, ConfigError> {
        let normal = match self.model {
            NormalKind::Hertz => {
                for (name, set) in [
                    ("stiffness", self.stiffness.is_some()),
                    ("tangential_ratio", self.tangential_ratio.is_some()),
                ] {
                    check(
                        !set,
                        &format!("contact.normal.{name}"),
                        "set",
                        "absent for model = \"hertz\" (its stiffness comes from youngs_modulus)",
                    )?;
                }
                NormalModel::Hertz
            }
            NormalKind::Hooke => {
                let Some(stiffness) = self.stiffness else {
                    return Err(ConfigError::new(
                        "contact.normal.stiffness",
                        "absent",
                        "a finite k_n > 0 N/m (required for model = \"hooke\")",
                    ));
                };
                NormalModel::Hooke {
                    stiffness,
                    tangential_ratio: self.tangential_ratio.unwrap_or(DEFAULT_TANGENTIAL_RATIO),
                }
            }
        };
        Ok(normal)
    }
}

/// The tangential spring's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TangentialKind {
    /// Mindlin's k_t = 8 G* √(R_e δ) (Hertz's own).
    Mindlin,
    /// A linear spring, one k_t for every pair and wall (Hooke's own).
    Linear,
}

/// `contact.tangential`; absent, the normal law's own spring (Mindlin's under Hertz, the
/// linear k_t = `tangential_ratio` · k_n under Hooke).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TangentialSpec {
    /// `"mindlin"` or `"linear"`.
    pub model: TangentialKind,
    /// k_t of the linear spring, N/m (required for linear, absent for mindlin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
}

/// The kernel's tangential slot (`Native` where the scene gives none), or an error naming
/// `contact.tangential.…` (or Hooke's `contact.normal.tangential_ratio`, which a
/// tangential slot replaces).
fn tangential_model(
    tangential: Option<&TangentialSpec>,
    normal: &NormalSpec,
) -> Result<TangentialModel, ConfigError> {
    let Some(t) = tangential else {
        return Ok(TangentialModel::Native);
    };
    check(
        normal.tangential_ratio.is_none(),
        "contact.normal.tangential_ratio",
        "set",
        "absent when contact.tangential is given (its spring replaces the ratio's)",
    )?;
    let kind = match t.model {
        TangentialKind::Mindlin => None,
        TangentialKind::Linear => Some("linear"),
    };
    let value = one_parameter_slot(
        "contact.tangential.stiffness",
        kind,
        "mindlin",
        t.stiffness,
        "a finite k_t > 0 N/m",
    )?;
    Ok(match value {
        Some(stiffness) => TangentialModel::Linear { stiffness },
        None => TangentialModel::Mindlin,
    })
}

/// A slot's parameter: one value for every pair and wall, or, under `contact.model =
/// "mixed"`, a symmetric table over the materials (walls taking their material's row).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PairValue {
    /// Every pair.
    One(f64),
    /// Row a, column b: the pair of materials a and b.
    Table(Vec<Vec<f64>>),
}

impl PairValue {
    /// The slot's one value (0 for a table, whose entries `ContactModel::Mixed` gives the
    /// kernel pair by pair).
    fn one(&self) -> f64 {
        match self {
            PairValue::One(v) => *v,
            PairValue::Table(_) => 0.0,
        }
    }

    /// The table, if this is one.
    pub fn table(&self) -> Option<&Vec<Vec<f64>>> {
        match self {
            PairValue::One(_) => None,
            PairValue::Table(t) => Some(t),
        }
    }
}

/// The rolling resistance's kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RollingKind {
    /// None.
    #[default]
    None,
    /// Constant directional torque μ_r F_el R_e against the relative rolling.
    Cdt,
    /// An elastic–plastic rolling spring (k_r = k_t R_e², held at μ_r |F_n| R_e) with a
    /// torque per contact.
    Epsd2,
}

/// `contact.rolling`; `none` takes no other field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollingSpec {
    /// `"none"` (the default), `"cdt"` or `"epsd2"`.
    #[serde(default)]
    pub model: RollingKind,
    /// μ_r of the couple (required for cdt and epsd2): one value, or a table per material
    /// pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<PairValue>,
}

impl RollingSpec {
    /// Whether this is the default (no rolling resistance): not written back.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// The kernel's rolling slot, or an error naming `contact.rolling.…`.
    fn model(&self) -> Result<RollingModel, ConfigError> {
        let kind = match self.model {
            RollingKind::None => None,
            RollingKind::Cdt => Some("cdt"),
            RollingKind::Epsd2 => Some("epsd2"),
        };
        let value = one_parameter_slot(
            "contact.rolling.friction",
            kind,
            "none",
            self.friction.as_ref().map(PairValue::one),
            "0 <= μ_r <= 1",
        )?;
        Ok(match (self.model, value) {
            (RollingKind::Cdt, Some(friction)) => RollingModel::Cdt { friction },
            (RollingKind::Epsd2, Some(friction)) => RollingModel::Epsd2 { friction },
            _ => RollingModel::None,
        })
    }
}

/// The cohesion's kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CohesionKind {
    /// None.
    #[default]
    None,
    /// Simplified JKR: an attraction k_c A while the surfaces overlap.
    Sjkr,
}

/// `contact.cohesion`; `none` takes no other field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CohesionSpec {
    /// `"none"` (the default) or `"sjkr"`.
    #[serde(default)]
    pub model: CohesionKind,
    /// k_c, the cohesion energy density, J/m³ (required for sjkr): one value, or a table
    /// per material pair.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_density: Option<PairValue>,
}

impl CohesionSpec {
    /// Whether this is the default (no cohesion): not written back.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// The kernel's cohesion slot, or an error naming `contact.cohesion.…`.
    fn model(&self) -> Result<CohesionModel, ConfigError> {
        let kind = match self.model {
            CohesionKind::None => None,
            CohesionKind::Sjkr => Some("sjkr"),
        };
        let value = one_parameter_slot(
            "contact.cohesion.energy_density",
            kind,
            "none",
            self.energy_density.as_ref().map(PairValue::one),
            "a finite k_c >= 0 J/m³",
        )?;
        Ok(match value {
            Some(energy_density) => CohesionModel::Sjkr { energy_density },
            None => CohesionModel::None,
        })
    }
}

/// The one parameter of a slot whose models take one or none (`field`, its range in
/// `range`): the model's name `kind` (None for the slot's model without a parameter, named
/// `bare`: `"none"`, or the tangential slot's `"mindlin"`) with the `value` given (a table's
/// one value: its entries go to `ContactModel::Mixed`). The bare model takes no value,
/// every other model requires it.
fn one_parameter_slot(
    field: &str,
    kind: Option<&str>,
    bare: &str,
    value: Option<f64>,
    range: &str,
) -> Result<Option<f64>, ConfigError> {
    match (kind, value) {
        (None, None) => Ok(None),
        (None, Some(_)) => Err(ConfigError::new(
            field,
            "set",
            format!("absent for model = \"{bare}\""),
        )),
        (Some(_), Some(value)) => Ok(Some(value)),
        (Some(kind), None) => Err(ConfigError::new(
            field,
            "absent",
            format!("{range} (required for model = \"{kind}\")"),
        )),
    }
}

/// The kernel's contact description from the scene's slot tables, validated (errors name
/// the field under `contact.`). A slot given as a table has the one value 0 here; its
/// entries go to `ContactModel::Mixed` (`Scene::to_config`), which the plan checks.
pub fn contact_law(
    normal: &NormalSpec,
    tangential: Option<&TangentialSpec>,
    rolling: &RollingSpec,
    cohesion: &CohesionSpec,
) -> Result<ContactLaw, ConfigError> {
    let law = ContactLaw {
        normal: normal.model()?,
        tangential: tangential_model(tangential, normal)?,
        rolling: rolling.model()?,
        cohesion: cohesion.model()?,
    };
    law.validate()?;
    Ok(law)
}
