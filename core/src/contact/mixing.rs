//! Mixing rules: the effective moduli of two materials in contact (as LIGGGHTS mixes
//! them).

use crate::material::Material;

/// 1/Y* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂ (Hertz's effective modulus), Pa.
pub fn effective_youngs(a: &Material, b: &Material) -> f64 {
    1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus
        + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus)
}

/// 1/G* = 2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂ (Mindlin's effective shear modulus), Pa.
pub fn effective_shear(a: &Material, b: &Material) -> f64 {
    1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus
        + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus)
}
