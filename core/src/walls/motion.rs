//! Rotation of a wall about the silo axis (z) with a frequency schedule f(t).

use crate::error::ConfigError;
use alloc::format;
use core::f64::consts::PI;

/// Rotation frequency as a function of time, Hz.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FrequencySchedule {
    /// f(t) = f for all t ≥ 0.
    Constant(f64),
    /// f(t) = 0 before `start`, `frequency` from then on.
    Step {
        /// Switch-on time, s.
        start: f64,
        /// Frequency after the switch, Hz.
        frequency: f64,
    },
    /// f(t) = 0 before `start`, rising linearly to `frequency` at `end`, constant after.
    Ramp {
        /// Ramp start, s.
        start: f64,
        /// Ramp end, s (> start).
        end: f64,
        /// Final frequency, Hz.
        frequency: f64,
    },
}

impl FrequencySchedule {
    /// Check the schedule (|f| ≤ 1000 Hz, finite start and end, end after start);
    /// `field` names it in the error.
    pub fn validate(&self, field: &str) -> Result<(), ConfigError> {
        let f = self.peak_frequency();
        if !(f.abs() <= 1000.0) {
            return Err(ConfigError::new(
                format!("{field}.frequency"),
                f,
                "|f| <= 1000 Hz",
            ));
        }
        match *self {
            FrequencySchedule::Constant(_) => Ok(()),
            FrequencySchedule::Step { start, .. } => {
                if start.is_finite() && start >= 0.0 {
                    Ok(())
                } else {
                    Err(ConfigError::new(
                        format!("{field}.start"),
                        start,
                        "a finite time >= 0 s",
                    ))
                }
            }
            FrequencySchedule::Ramp { start, end, .. } => {
                if !(start.is_finite() && start >= 0.0) {
                    Err(ConfigError::new(
                        format!("{field}.start"),
                        start,
                        "a finite time >= 0 s",
                    ))
                } else if !(end.is_finite() && end > start) {
                    Err(ConfigError::new(
                        format!("{field}.end"),
                        end,
                        format!("a finite time > start = {start} s"),
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// f(t), Hz.
    pub fn frequency(&self, t: f64) -> f64 {
        match *self {
            FrequencySchedule::Constant(f) => f,
            FrequencySchedule::Step { start, frequency } => {
                if t >= start {
                    frequency
                } else {
                    0.0
                }
            }
            FrequencySchedule::Ramp {
                start,
                end,
                frequency,
            } => {
                if t <= start {
                    0.0
                } else if t >= end {
                    frequency
                } else {
                    frequency * (t - start) / (end - start)
                }
            }
        }
    }

    /// Turns completed by time t, ∫₀ᵗ f dt' (closed form, no accumulation).
    pub fn turns(&self, t: f64) -> f64 {
        match *self {
            FrequencySchedule::Constant(f) => f * t,
            FrequencySchedule::Step { start, frequency } => {
                if t > start {
                    frequency * (t - start)
                } else {
                    0.0
                }
            }
            FrequencySchedule::Ramp {
                start,
                end,
                frequency,
            } => {
                if t <= start {
                    0.0
                } else if t <= end {
                    0.5 * frequency * (t - start) * (t - start) / (end - start)
                } else {
                    0.5 * frequency * (end - start) + frequency * (t - end)
                }
            }
        }
    }

    /// Angular velocity Ω(t) = 2π f(t), rad/s.
    pub fn angular_velocity(&self, t: f64) -> f64 {
        2.0 * PI * self.frequency(t)
    }

    /// The largest frequency the schedule reaches, Hz.
    pub fn peak_frequency(&self) -> f64 {
        match *self {
            FrequencySchedule::Constant(f) => f,
            FrequencySchedule::Step { frequency, .. } => frequency,
            FrequencySchedule::Ramp { frequency, .. } => frequency,
        }
    }
}

/// The kinematic state of a rotating wall at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// Angular velocity about +z, rad/s.
    pub omega: f64,
    /// cos θ and sin θ of the rotation angle θ(t) = 2π ∫f.
    pub cos: f64,
    /// sin θ.
    pub sin: f64,
}

impl Kinematics {
    /// At rest, angle 0.
    pub const REST: Kinematics = Kinematics {
        omega: 0.0,
        cos: 1.0,
        sin: 0.0,
    };

    /// The state of `schedule` (if any) at time t.
    pub fn at(schedule: Option<&FrequencySchedule>, t: f64) -> Kinematics {
        match schedule {
            None => Kinematics::REST,
            Some(s) => {
                // Reduce to one turn before the trigonometry: exact for the fractional part.
                let turns = s.turns(t);
                let frac = turns - libm::floor(turns);
                let (sin, cos) = libm::sincos(2.0 * PI * frac);
                Kinematics {
                    omega: s.angular_velocity(t),
                    cos,
                    sin,
                }
            }
        }
    }
}
