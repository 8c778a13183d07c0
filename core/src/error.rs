//! Errors as values, with messages a user can act on.

use alloc::string::String;
use core::fmt;

/// An invalid scene parameter: which field, what value, what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The field, e.g. `materials[0].density` or `particles[id=17].radius`.
    pub field: String,
    /// The value given, as text.
    pub value: String,
    /// The allowed range or a safe value.
    pub allowed: String,
}

impl ConfigError {
    /// Build one from anything printable.
    pub fn new(
        field: impl fmt::Display,
        value: impl fmt::Display,
        allowed: impl fmt::Display,
    ) -> Self {
        use alloc::format;
        Self {
            field: format!("{field}"),
            value: format!("{value}"),
            allowed: format!("{allowed}"),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid {} = {}: allowed {}",
            self.field, self.value, self.allowed
        )
    }
}

/// Why a step could not be completed. The world must not be stepped further.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepError {
    /// A contact produced a non-finite or out-of-range force or torque (a blow-up:
    /// dt too large for the stiffness, or particles created deeply overlapping).
    ForceOutOfRange {
        /// The particle.
        id: u32,
        /// The partner particle id, or `history::WALL_KEY + wall index`.
        partner: u32,
    },
    /// A particle tried to move more than 0.25 m in one step, or its velocity is not finite.
    RunawayParticle {
        /// The particle.
        id: u32,
    },
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::ForceOutOfRange { id, partner } => write!(
                f,
                "contact force between particle {id} and {} is not finite or beyond the \
                 scene's fixed-point range (the force and torque one contact may contribute, \
                 which `silodem plan` prints; a particle's sum must stay within i64): the time \
                 step is too large for the stiffness, or particles start deeply overlapping",
                partner_name(*partner),
            ),
            StepError::RunawayParticle { id } => write!(
                f,
                "particle {id} moved more than 0.25 m in one step, its velocity is not finite, or \
                 its momentum left the scene's range (64 x impact_velocity for the heaviest \
                 particle, `silodem plan`)"
            ),
        }
    }
}

fn partner_name(key: u32) -> String {
    use alloc::format;
    if key >= crate::history::WALL_KEY {
        format!("wall {}", key - crate::history::WALL_KEY)
    } else {
        format!("particle {key}")
    }
}
