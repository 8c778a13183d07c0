//! How a wall moves: a rotation about the silo axis (z) with a frequency schedule f(t),
//! and a translation ([`Translation`]: a constant velocity between two times, or a
//! sinusoidal vibration), each evaluated in closed form from t (no accumulated angle or
//! offset), so a run's wall pose at a step does not depend on how it got there. The
//! rotation turns the wall about the axis through its axis point, then the translation
//! moves it: a point p of the wall's own frame is at R(θ) p + T(t).

use crate::error::ConfigError;
use alloc::format;
use core::f64::consts::PI;
use glam::DVec3;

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
    /// Translation T(t) of the wall, m (zero without one).
    pub offset: DVec3,
    /// Translation velocity dT/dt, m/s (zero without one).
    pub velocity: DVec3,
}

impl Kinematics {
    /// At rest, angle 0.
    pub const REST: Kinematics = Kinematics {
        omega: 0.0,
        cos: 1.0,
        sin: 0.0,
        offset: DVec3::ZERO,
        velocity: DVec3::ZERO,
    };

    /// The state of a wall turning with `schedule` and moving with `translation` (each
    /// if any) at time t.
    pub fn at(
        schedule: Option<&FrequencySchedule>,
        translation: Option<&Translation>,
        t: f64,
    ) -> Kinematics {
        let mut k = Kinematics::turning(schedule, t);
        if let Some(m) = translation {
            k.offset = m.offset(t);
            k.velocity = m.velocity(t);
        }
        k
    }

    /// The rotation part alone: the state of `schedule` (if any) at time t.
    fn turning(schedule: Option<&FrequencySchedule>, t: f64) -> Kinematics {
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
                    ..Kinematics::REST
                }
            }
        }
    }
}

/// A wall's translation T(t) (docs/architecture.md, "Motion is state, not plan"),
/// starting from T = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Translation {
    /// Constant velocity `velocity` from `start` to `stop`: T = v (t − start) in
    /// between, 0 before, v (stop − start) after (the wall stays where it got to).
    Linear {
        /// Velocity, m/s.
        velocity: [f64; 3],
        /// Start time, s.
        start: f64,
        /// Stop time, s (> start; infinite: never stops).
        stop: f64,
    },
    /// Sinusoidal vibration along the unit vector `direction`: T = A d sin(2π f (t −
    /// start)) from `start` to `stop` and 0 outside (as LIGGGHTS' `move/mesh wiggle`:
    /// the wall starts at its place with its largest speed 2π f A; a stop at a whole
    /// number of periods after the start leaves it back at its place).
    Vibration {
        /// Amplitude A, m.
        amplitude: f64,
        /// Frequency f, Hz.
        frequency: f64,
        /// Unit direction d.
        direction: [f64; 3],
        /// Start time, s.
        start: f64,
        /// Stop time, s (> start; infinite: never stops).
        stop: f64,
    },
}

/// The fastest a wall may translate, m/s (a wall is a contact partner: its speed enters
/// the impact velocity the scene's step and units are chosen for).
pub const MAX_WALL_SPEED: f64 = 100.0;

impl Translation {
    /// Check the translation; `field` names it in the errors.
    pub fn validate(&self, field: &str) -> Result<(), ConfigError> {
        let (start, stop) = self.interval();
        if !(start.is_finite() && start >= 0.0) {
            return Err(ConfigError::new(
                format!("{field}.start"),
                start,
                "a finite time >= 0 s",
            ));
        }
        if !(stop > start) {
            return Err(ConfigError::new(
                format!("{field}.stop"),
                stop,
                format!("a time > start = {start} s (infinite: never)"),
            ));
        }
        match *self {
            Translation::Linear { velocity, .. } => {
                let v = DVec3::from_array(velocity);
                if !(v.is_finite() && v.length() <= MAX_WALL_SPEED) {
                    return Err(ConfigError::new(
                        format!("{field}.velocity"),
                        format!("{velocity:?}"),
                        format!("a finite velocity of at most {MAX_WALL_SPEED} m/s"),
                    ));
                }
            }
            Translation::Vibration {
                amplitude,
                frequency,
                direction,
                ..
            } => {
                if !(amplitude.is_finite() && amplitude > 0.0 && amplitude <= 1.0) {
                    return Err(ConfigError::new(
                        format!("{field}.amplitude"),
                        amplitude,
                        "0 < A <= 1 m",
                    ));
                }
                if !(frequency.is_finite() && frequency > 0.0 && frequency <= 10_000.0) {
                    return Err(ConfigError::new(
                        format!("{field}.frequency"),
                        frequency,
                        "0 < f <= 10000 Hz",
                    ));
                }
                let d = DVec3::from_array(direction);
                if !(d.is_finite() && (d.length() - 1.0).abs() <= 1e-9) {
                    return Err(ConfigError::new(
                        format!("{field}.direction"),
                        format!("{direction:?}"),
                        "a unit vector (|d| = 1 within 1e-9)",
                    ));
                }
                let speed = 2.0 * PI * frequency * amplitude;
                if !(speed <= MAX_WALL_SPEED) {
                    return Err(ConfigError::new(
                        format!("{field}.amplitude"),
                        amplitude,
                        format!(
                            "A <= {:.3e} m at f = {frequency} Hz (a peak speed 2 pi f A of at \
                             most {MAX_WALL_SPEED} m/s)",
                            MAX_WALL_SPEED / (2.0 * PI * frequency)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// (start, stop), s.
    pub fn interval(&self) -> (f64, f64) {
        match *self {
            Translation::Linear { start, stop, .. }
            | Translation::Vibration { start, stop, .. } => (start, stop),
        }
    }

    /// T(t), m.
    pub fn offset(&self, t: f64) -> DVec3 {
        let (start, stop) = self.interval();
        match *self {
            Translation::Linear { velocity, .. } => {
                if t <= start {
                    DVec3::ZERO
                } else {
                    let tau = if t < stop { t - start } else { stop - start };
                    DVec3::from_array(velocity) * tau
                }
            }
            Translation::Vibration {
                amplitude,
                direction,
                ..
            } => {
                if t <= start || t >= stop {
                    DVec3::ZERO
                } else {
                    let (sin, _) = self.phase(t);
                    DVec3::from_array(direction) * (amplitude * sin)
                }
            }
        }
    }

    /// dT/dt at t, m/s (the velocity after t where it jumps).
    pub fn velocity(&self, t: f64) -> DVec3 {
        let (start, stop) = self.interval();
        if t < start || t >= stop {
            return DVec3::ZERO;
        }
        match *self {
            Translation::Linear { velocity, .. } => DVec3::from_array(velocity),
            Translation::Vibration {
                amplitude,
                frequency,
                direction,
                ..
            } => {
                let (_, cos) = self.phase(t);
                DVec3::from_array(direction) * (2.0 * PI * frequency * amplitude * cos)
            }
        }
    }

    /// The largest distance the wall is ever from its place, m (infinite for a linear
    /// motion that never stops).
    pub fn reach(&self) -> f64 {
        match *self {
            Translation::Linear {
                velocity,
                start,
                stop,
            } => DVec3::from_array(velocity).length() * (stop - start),
            Translation::Vibration { amplitude, .. } => amplitude,
        }
    }

    /// The largest speed, m/s.
    pub fn peak_speed(&self) -> f64 {
        match *self {
            Translation::Linear { velocity, .. } => DVec3::from_array(velocity).length(),
            Translation::Vibration {
                amplitude,
                frequency,
                ..
            } => 2.0 * PI * frequency * amplitude,
        }
    }

    /// (sin, cos) of the vibration's phase 2π f (t − start), reduced to one period
    /// before the trigonometry (as the rotation's angle is).
    fn phase(&self, t: f64) -> (f64, f64) {
        match *self {
            Translation::Vibration {
                frequency, start, ..
            } => {
                let periods = frequency * (t - start);
                libm::sincos(2.0 * PI * (periods - libm::floor(periods)))
            }
            Translation::Linear { .. } => (0.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vib() -> Translation {
        Translation::Vibration {
            amplitude: 1e-3,
            frequency: 25.0,
            direction: [0.0, 0.0, 1.0],
            start: 0.1,
            stop: f64::INFINITY,
        }
    }

    #[test]
    fn vibration_is_a_sine_from_its_start() {
        let m = vib();
        assert_eq!(m.offset(0.05), DVec3::ZERO);
        assert_eq!(m.velocity(0.05), DVec3::ZERO);
        // A quarter period after the start: at the top, at rest.
        let top = m.offset(0.1 + 0.01);
        assert!((top.z - 1e-3).abs() < 1e-15, "{top}");
        assert!(m.velocity(0.11).z.abs() < 1e-12);
        // At the start: the peak speed upwards.
        let v0 = m.velocity(0.1).z;
        assert!((v0 - 2.0 * PI * 25.0 * 1e-3).abs() < 1e-15);
        assert!((m.peak_speed() - v0).abs() < 1e-15);
        // The velocity is the derivative of the offset (central difference).
        let (t, h) = (0.1234, 1e-7);
        let fd = (m.offset(t + h).z - m.offset(t - h).z) / (2.0 * h);
        assert!((fd - m.velocity(t).z).abs() < 1e-6 * v0, "{fd}");
        // Period after period, the same phase within rounding of the reduction.
        let a = m.offset(0.1 + 0.013).z;
        let b = m.offset(0.1 + 0.013 + 40.0 * 0.04).z;
        assert!((a - b).abs() < 1e-15, "{a} {b}");
    }

    #[test]
    fn linear_motion_stops_where_it_got_to() {
        let m = Translation::Linear {
            velocity: [0.1, 0.0, -0.2],
            start: 1.0,
            stop: 3.0,
        };
        assert_eq!(m.offset(0.5), DVec3::ZERO);
        assert_eq!(m.offset(2.0), DVec3::new(0.1, 0.0, -0.2));
        assert_eq!(m.offset(5.0), DVec3::new(0.2, 0.0, -0.4));
        assert_eq!(m.velocity(2.0), DVec3::new(0.1, 0.0, -0.2));
        assert_eq!(m.velocity(3.0), DVec3::ZERO);
        assert!((m.reach() - 0.2 * libm::sqrt(5.0)).abs() < 1e-15);
    }

    #[test]
    fn bad_translations_name_their_field() {
        let bad = |t: Translation| t.validate("walls[1].translation").unwrap_err().field;
        let with = |amplitude: f64, frequency: f64, direction: [f64; 3], start: f64| {
            Translation::Vibration {
                amplitude,
                frequency,
                direction,
                start,
                stop: f64::INFINITY,
            }
        };
        let up = [0.0, 0.0, 1.0];
        assert_eq!(
            bad(with(-1.0, 25.0, up, 0.0)),
            "walls[1].translation.amplitude"
        );
        assert_eq!(
            bad(with(1e-3, 0.0, up, 0.0)),
            "walls[1].translation.frequency"
        );
        assert_eq!(
            bad(with(1e-3, 25.0, [0.0, 0.0, 2.0], 0.0)),
            "walls[1].translation.direction"
        );
        assert_eq!(
            bad(with(1e-3, 25.0, up, f64::NAN)),
            "walls[1].translation.start"
        );
        // 2 pi f A = 6283 m/s: too fast.
        assert_eq!(
            bad(with(1.0, 1000.0, up, 0.0)),
            "walls[1].translation.amplitude"
        );
        let slow = Translation::Linear {
            velocity: [0.0, 0.0, 1e3],
            start: 0.0,
            stop: 1.0,
        };
        assert_eq!(bad(slow), "walls[1].translation.velocity");
        let backwards = Translation::Linear {
            velocity: [0.0; 3],
            start: 2.0,
            stop: 1.0,
        };
        assert_eq!(bad(backwards), "walls[1].translation.stop");
        assert!(vib().validate("w").is_ok());
    }
}
