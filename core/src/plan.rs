//! The Plan: a validated setup compiled into exactly what must be computed
//! (docs/architecture.md § Data flow). It decides what is modelled, derives the contact constants
//! and the time-step bounds, and refuses what cannot run correctly.

use crate::config::{Config, ParticleInit};
use crate::contact::{hooke_contact_time, sjkr_hertz_rest_overlap, ContactLaw, TangentialModel};
use crate::error::ConfigError;
use crate::fixed::{Units, POS_LIMIT_M, VELOCITY_HEADROOM, WEIGHT_RESOLUTION_BITS};
use crate::material::{ContactModel, PairLaw};
use crate::walls::{Wall, WallContext};
use alloc::format;
use alloc::vec::Vec;
use core::f64::consts::PI;

/// Fraction of the contact time the step may not exceed (≥ 10 steps a collision).
pub const CONTACT_FRACTION: f64 = 0.1;
/// Fraction of the Rayleigh time the step may not exceed (as LIGGGHTS warns at 20 %).
pub const RAYLEIGH_FRACTION: f64 = 0.2;
/// Candidate pairs per particle assumed by [`Plan::bytes_per_particle`]: a settled
/// random bed of equal spheres with the default skin (0.4 r) has about 4.5.
pub const PAIRS_PER_PARTICLE: f64 = 4.5;
/// Poisson's ratio assumed for the Rayleigh time when only effective moduli are given.
pub const EFFECTIVE_POISSON: f64 = 0.25;

/// What the step computes. Everything off is skipped entirely.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Models {
    /// Tangential springs and friction (some μ > 0).
    pub tangential: bool,
    /// Rotational integration (torques exist only with friction).
    pub rotation: bool,
    /// Wall surface velocities (some wall rotates or translates).
    pub wall_velocity: bool,
    /// Wall translations (some wall translates): the sphere is taken into the wall's
    /// place before the contact, and a wall's displacement since the last neighbour
    /// build counts like a particle's.
    pub wall_translation: bool,
    /// Whether a turning wall's candidates depend on its angle (a turning mesh): the
    /// world then rebuilds them once it has turned half a skin at its farthest point.
    pub wall_pose: bool,
    /// Some wall has a pose of its own (`Wall::pose`: it turns about a line other than
    /// the silo axis): a sphere is taken into the wall's frame before the contact, and
    /// the contact's normal back.
    pub wall_frames: bool,
    /// Orientation quaternions.
    pub orientation: bool,
    /// Feature numbers on wall candidates and springs (some wall can touch a sphere at
    /// several features at once: `walls::Shape::multi_feature`).
    pub wall_features: bool,
    /// Some wall has a removal time (`Wall::removal`): the force loop then asks whether
    /// a candidate's wall is gone.
    pub wall_removal: bool,
    /// The normal spring is linear (`NormalModel::Hooke`): the force passes are compiled
    /// for `contact::Hooke` instead of `contact::Hertz`.
    pub linear: bool,
    /// The tangential spring is not the normal law's own (`ContactLaw::tangential_crossed`,
    /// with `tangential`): the passes are compiled for `contact::HertzLinear` or
    /// `contact::HookeMindlin`.
    pub crossed: bool,
    /// Rolling resistance (`RollingModel::Cdt` with μ_r > 0): a couple per contact,
    /// computed in the law's pass and added after its forces.
    pub rolling: bool,
    /// The rolling slot's model carries a torque per contact (`RollingModel::Epsd2`,
    /// with `rolling`): a second history vector in each contact's slot, which needs the
    /// slots of tangential history (`tangential` is then set, whatever μ is).
    pub rolling_history: bool,
    /// Cohesion (`CohesionModel::Sjkr` with k_c > 0): an attraction k_c A per contact,
    /// added to the normal force in the law's pass.
    pub cohesion: bool,
}

/// Time scales of the contact law, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeScales {
    /// Contact duration of the normal law for the smallest, lightest, stiffest pair
    /// (particle–particle or particle–wall): Hertz's 2.87 (m_r²/(R_e Y² v))^{1/5} at the
    /// impact velocity (under SJKR cohesion, the half period π √(m_r/(2 Y √(R_e δ₀))) about
    /// the cohesive rest overlap δ₀ where that is shorter), or the linear spring's
    /// π √(m_r/k)/√(1 − β²) at any velocity.
    pub contact: f64,
    /// Rayleigh time π r √(ρ/G_s)/(0.1631 ν + 0.8766) of the smallest particle.
    pub rayleigh: f64,
    /// The largest step allowed, min(0.1 t_contact, 0.2 t_Rayleigh).
    pub dt_max: f64,
}

/// A validated, compiled setup.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The setup as given.
    pub config: Config,
    /// Pair laws between particle materials, `laws[a * n + b]`.
    pub laws: Vec<PairLaw>,
    /// Laws between wall w and particle material m, `wall_laws[w * n + m]`.
    pub wall_laws: Vec<PairLaw>,
    /// What is modelled.
    pub models: Models,
    /// Derived time scales.
    pub times: TimeScales,
    /// Smallest and largest particle radius, m.
    pub radius_range: (f64, f64),
    /// Verlet skin in use, m.
    pub skin: f64,
    /// How forces are summed (the deterministic default, or the fast mode that exists
    /// to measure what determinism costs).
    pub accumulation: Accumulation,
    /// The integer units of force and torque (and so of the momenta) for this scene.
    pub units: Units,
    /// The particle materials the plan was made for (sorted; its step, time scales and
    /// units hold for these only, so a particle of another material is refused).
    pub materials_present: Vec<u16>,
}

/// The finest force and torque units whose `i64` momenta hold the heaviest particle at
/// [`VELOCITY_HEADROOM`] × `impact_velocity` (spinning at 4× that speed over the smallest
/// radius), refused when they would be coarser than 2^-16 of the lightest weight.
fn fixed_units(
    c: &Config,
    present: &[usize],
    (r_min, r_max): (f64, f64),
) -> Result<Units, ConfigError> {
    let (mut m_max, mut m_min) = (0.0f64, f64::INFINITY);
    for &a in present {
        let rho = c.materials[a].density;
        let (heavy, light) = (sphere_mass(r_max, rho), sphere_mass(r_min, rho));
        if heavy > m_max {
            m_max = heavy;
        }
        if light < m_min {
            m_min = light;
        }
    }
    let v = VELOCITY_HEADROOM * c.impact_velocity;
    let momentum = m_max * v;
    // Spin up to 4 v / r_min: a contact's torque limit is then 1.6 r_max²/r_min times its
    // force limit before both units are rounded down to powers of two, at least 0.8 r
    // after: with equal radii it is not reached before the force limit for μ ≤ 0.8 (and
    // a torque beyond it is an error naming the contact, never a wrap).
    let angular_momentum = 0.4 * m_max * r_max * r_max * (4.0 * v / r_min);
    let units = Units::for_scene(momentum, angular_momentum, c.dt);
    let weight = m_min * c.gravity.length();
    let finest = weight * libm::ldexp(1.0, -WEIGHT_RESOLUTION_BITS);
    if weight > 0.0 && units.force_unit() > finest {
        let dt_min = c.dt * units.force_unit() / finest * 2.0;
        return Err(ConfigError::new(
            "dt",
            format!("{:e} s", c.dt),
            format!(
                "dt >= {dt_min:.2e} s (or a lower impact_velocity, or a narrower size range): \
                 the force unit, {:.2e} N, is set by the heaviest particle's momentum at \
                 {VELOCITY_HEADROOM} x impact_velocity and must be at most 2^-{WEIGHT_RESOLUTION_BITS} \
                 of the lightest particle's weight ({weight:.2e} N)",
                units.force_unit()
            ),
        ));
    }
    if m_max * c.gravity.length() >= 0.5 * units.force_limit() {
        return Err(ConfigError::new(
            "gravity",
            c.gravity.length(),
            format!(
                "a weight below half the contact-force limit {:.2e} N (a shorter dt)",
                units.force_limit()
            ),
        ));
    }
    Ok(units)
}

/// How contact forces and torques are summed per particle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Accumulation {
    /// Integer fixed point: the sum does not depend on the order contacts are visited.
    #[default]
    Fixed,
    /// Plain f64 sums in visiting order, converted once per particle: cheaper, but the
    /// bits depend on storage order and decomposition. For measuring the cost of
    /// determinism only.
    Float,
}

fn finite_positive(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "a finite number > 0"))
    }
}

fn finite(field: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, x, "a finite number"))
    }
}

fn restitution_ok(field: &str, e: f64) -> Result<(), ConfigError> {
    if e > 0.0 && e <= 1.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, e, "0 < e_n <= 1"))
    }
}

fn friction_ok(field: &str, mu: f64) -> Result<(), ConfigError> {
    if mu.is_finite() && mu >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, mu, "a finite μ >= 0"))
    }
}

/// Hertz contact duration 2.87 (m_r²/(R_e Y² v))^{1/5}, s.
pub fn hertz_contact_time(reduced_mass: f64, r_eff: f64, youngs: f64, impact_velocity: f64) -> f64 {
    2.87 * libm::pow(
        reduced_mass * reduced_mass / (r_eff * youngs * youngs * impact_velocity),
        0.2,
    )
}

/// Half period π √(m_r / (3.5 k_t)) of a sticking tangential spring, s: a tangential
/// force F moves the contact point of two solid spheres (or of a sphere on a wall) apart at
/// F (1/m + r²/I) each, 3.5 F / m_r in all. k_t at its largest: a linear spring's constant,
/// or (`Mindlin` under Hooke) Mindlin's 8 G* √(R_e δ) at the linear normal spring's largest
/// overlap v √(m_r / k_n) (impact velocity `v`). `None` for the springs whose step the
/// normal law's time already bounds (`Native`, Mindlin's under Hertz).
pub fn tangential_half_period(
    reduced_mass: f64,
    r_eff: f64,
    law: &PairLaw,
    contact: &ContactLaw,
    impact_velocity: f64,
) -> Option<f64> {
    let kt = match contact.tangential {
        TangentialModel::Linear { stiffness } => stiffness,
        TangentialModel::Mindlin if contact.linear() => {
            let overlap = impact_velocity * libm::sqrt(reduced_mass / law.stiffness);
            crate::contact::mindlin_tangential_stiffness(law.shear, libm::sqrt(r_eff * overlap))
        }
        _ => return None,
    };
    Some(PI * libm::sqrt(reduced_mass / (3.5 * kt)))
}

/// Rayleigh time π r √(ρ/G_s)/(0.1631 ν + 0.8766), s.
pub fn rayleigh_time(radius: f64, density: f64, shear_modulus: f64, poisson: f64) -> f64 {
    PI * radius * libm::sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766)
}

/// Sphere mass (4/3) π r³ ρ, kg.
pub fn sphere_mass(radius: f64, density: f64) -> f64 {
    (4.0 / 3.0) * PI * radius * radius * radius * density
}

impl Plan {
    /// Validate `config` for particles whose radii span `radius_range` and whose
    /// materials are `particle_materials` (indices), then compile it.
    pub fn new(
        config: Config,
        radius_range: (f64, f64),
        particle_materials: &[u16],
    ) -> Result<Plan, ConfigError> {
        let c = &config;
        finite_positive("dt", c.dt)?;
        for (k, g) in c.gravity.to_array().iter().enumerate() {
            finite(&format!("gravity[{k}]"), *g)?;
        }
        for (k, o) in c.origin.to_array().iter().enumerate() {
            if !(o.abs() <= POS_LIMIT_M) {
                return Err(ConfigError::new(
                    format!("origin[{k}]"),
                    o,
                    format!("|x| <= {POS_LIMIT_M} m"),
                ));
            }
        }
        finite_positive("impact_velocity", c.impact_velocity)?;
        if !(c.skin.is_finite() && c.skin >= 0.0) {
            return Err(ConfigError::new(
                "skin",
                c.skin,
                "a finite length >= 0 m (0: default)",
            ));
        }
        let n = c.materials.len();
        if n == 0 || n > 64 {
            return Err(ConfigError::new(
                "materials",
                format!("{n} entries"),
                "1 to 64 materials",
            ));
        }
        for (k, m) in c.materials.iter().enumerate() {
            finite_positive(&format!("materials[{k}].density"), m.density)?;
            finite_positive(&format!("materials[{k}].youngs_modulus"), m.youngs_modulus)?;
            if !(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5) {
                return Err(ConfigError::new(
                    format!("materials[{k}].poisson_ratio"),
                    m.poisson_ratio,
                    "-1 < ν < 0.5",
                ));
            }
        }
        c.law.validate()?;
        match &c.contact {
            ContactModel::Effective {
                youngs_modulus,
                shear_modulus,
                restitution,
                friction,
            } => {
                finite_positive("contact.youngs_modulus", *youngs_modulus)?;
                finite_positive("contact.shear_modulus", *shear_modulus)?;
                restitution_ok("contact.restitution", *restitution)?;
                friction_ok("contact.friction", *friction)?;
            }
            ContactModel::Mixed {
                restitution,
                friction,
                rolling_friction,
                cohesion,
            } => {
                // A slot's table needs its slot: the table gives the slot's value per pair.
                for (name, table, slot) in [
                    (
                        "contact.rolling.friction",
                        rolling_friction,
                        c.law.rolling != crate::contact::RollingModel::None,
                    ),
                    (
                        "contact.cohesion.energy_density",
                        cohesion,
                        c.law.cohesion != crate::contact::CohesionModel::None,
                    ),
                ] {
                    if !table.is_empty() && !slot {
                        return Err(ConfigError::new(
                            name,
                            "a table",
                            "absent without its model (a table gives the model's value per material pair)",
                        ));
                    }
                }
                // e_n and μ always; the slots' tables where given.
                let tables = [
                    ("restitution", restitution, true),
                    ("friction", friction, true),
                    ("rolling.friction", rolling_friction, false),
                    ("cohesion.energy_density", cohesion, false),
                ];
                for (name, table, required) in tables {
                    if table.is_empty() && !required {
                        continue;
                    }
                    if table.len() != n * n {
                        return Err(ConfigError::new(
                            format!("contact.{name}"),
                            format!("{} entries", table.len()),
                            format!("{} entries (materials²)", n * n),
                        ));
                    }
                    for a in 0..n {
                        for b in 0..n {
                            if table[a * n + b] != table[b * n + a] {
                                return Err(ConfigError::new(
                                    format!("contact.{name}[{a}][{b}]"),
                                    table[a * n + b],
                                    format!(
                                        "equal to contact.{name}[{b}][{a}] = {}",
                                        table[b * n + a]
                                    ),
                                ));
                            }
                        }
                    }
                }
                for (k, e) in restitution.iter().enumerate() {
                    restitution_ok(&format!("contact.restitution[{}][{}]", k / n, k % n), *e)?;
                }
                for (k, mu) in friction.iter().enumerate() {
                    friction_ok(&format!("contact.friction[{}][{}]", k / n, k % n), *mu)?;
                }
                for (k, &mu_r) in rolling_friction.iter().enumerate() {
                    let field = format!("contact.rolling.friction[{}][{}]", k / n, k % n);
                    crate::contact::spec::rolling_friction_ok(&field, mu_r)?;
                }
                for (k, &k_c) in cohesion.iter().enumerate() {
                    let field = format!("contact.cohesion.energy_density[{}][{}]", k / n, k % n);
                    crate::contact::spec::energy_density_ok(&field, k_c)?;
                }
            }
        }
        let (r_min, r_max) = radius_range;
        finite_positive("particles.radius (smallest)", r_min)?;
        if !(r_max.is_finite() && r_max >= r_min && r_max <= 1.0) {
            return Err(ConfigError::new(
                "particles.radius (largest)",
                r_max,
                format!("a finite radius in [{r_min}, 1] m"),
            ));
        }
        for (k, &m) in particle_materials.iter().enumerate() {
            if m as usize >= n {
                return Err(ConfigError::new(
                    format!("particles[{k}].material"),
                    m,
                    format!("an index below {n}"),
                ));
            }
        }
        // Walls validate themselves (walls/*.rs): confining walls (cylinders) first,
        // because an opening of another wall must fit inside the narrowest one.
        let mut ctx = WallContext {
            r_max,
            confining_radius: f64::INFINITY,
            margin: if c.skin > 0.0 { c.skin } else { 0.4 * r_min },
        };
        for (w, wall) in c.walls.iter().enumerate() {
            if wall.material as usize >= n {
                return Err(ConfigError::new(
                    format!("walls[{w}].material"),
                    wall.material,
                    format!("an index below {n}"),
                ));
            }
            if let Some(radius) = wall.confining_radius() {
                wall.shape.validate(w, &ctx)?;
                if radius < ctx.confining_radius {
                    ctx.confining_radius = radius;
                }
            }
        }
        for (w, wall) in c.walls.iter().enumerate() {
            wall.validate(w, &ctx)?;
        }
        let skin = if c.skin > 0.0 { c.skin } else { 0.4 * r_min };
        c.periodic.validate(
            crate::periodic::cell_steps(2.0 * r_max + skin),
            r_max + skin,
            &c.walls,
        )?;

        let mut laws = Vec::with_capacity(n * n);
        for a in 0..n {
            for b in 0..n {
                laws.push(c.contact.law(&c.law, &c.materials, a, b));
            }
        }
        let mut wall_laws = Vec::with_capacity(c.walls.len() * n);
        for wall in &c.walls {
            for m in 0..n {
                wall_laws.push(
                    c.contact
                        .law(&c.law, &c.materials, wall.material as usize, m),
                );
            }
        }
        // What the slots compute: some pair or wall with μ_r > 0, or k_c > 0 (from the
        // laws, which the slots' tables may give per pair).
        let all_laws = || laws.iter().chain(wall_laws.iter());
        let rolling = all_laws().any(|l| l.rolling_friction > 0.0);
        let rolling_history = rolling && c.law.rolling.has_history();
        let tangential = rolling_history || all_laws().any(|l| l.friction > 0.0);
        let cohesion = all_laws().any(|l| l.cohesion > 0.0);
        let models = Models {
            tangential,
            rotation: tangential || rolling,
            wall_velocity: c.walls.iter().any(Wall::moves),
            wall_translation: c.walls.iter().any(|w| w.translation.is_some()),
            wall_pose: c
                .walls
                .iter()
                .any(|w| w.rotation.is_some() && w.shape.posed().is_some()),
            wall_frames: c.walls.iter().any(|w| w.pose.is_some()),
            orientation: c.track_orientation,
            wall_features: c.walls.iter().any(|w| w.shape.multi_feature()),
            wall_removal: c.walls.iter().any(|w| w.removal.is_some()),
            linear: c.law.linear(),
            crossed: tangential && c.law.tangential_crossed(),
            rolling,
            rolling_history,
            cohesion,
        };

        // Time scales for the worst case among the materials present.
        let mut present: Vec<usize> = particle_materials.iter().map(|&m| m as usize).collect();
        present.sort_unstable();
        present.dedup();
        if present.is_empty() {
            present.push(0);
        }
        let mut contact = f64::INFINITY;
        let mut rayleigh = f64::INFINITY;
        let v = c.impact_velocity;
        let linear = c.law.linear();
        // Under Hertz with cohesion, a contact also oscillates about the overlap where it
        // rests, δ₀ (`sjkr_hertz_rest_overlap`), at the spring's stiffness there,
        // 2 Y √(R_e δ₀): its half period π √(m_r / (2 Y √(R_e δ₀))) bounds the step when it
        // is the shorter (strong attraction between soft spheres); `cohesive` says so.
        let mut cohesive = false;
        // A tangential spring the scene gives (a linear one, or Mindlin's under Hooke), with
        // friction modelled, also bounds the step by its own half period where that is
        // the shorter; `sticking` says so.
        let given = models.tangential.then_some(&c.law);
        let mut sticking = false;
        let mut contact_time = |m_r: f64, r_eff: f64, law: &PairLaw, rj: Option<f64>| {
            // The normal law's time, and whether the cohesive rest overlap gave it.
            let (normal, held) = if linear {
                (
                    hooke_contact_time(m_r, law.stiffness, law.restitution),
                    false,
                )
            } else {
                let t = hertz_contact_time(m_r, r_eff, law.youngs, v);
                let rest = sjkr_hertz_rest_overlap(law.cohesion, law.youngs, r_min, rj);
                let held = if rest > 0.0 {
                    PI * libm::sqrt(m_r / (2.0 * law.youngs * libm::sqrt(r_eff * rest)))
                } else {
                    f64::INFINITY
                };
                if held < t {
                    (held, true)
                } else {
                    (t, false)
                }
            };
            match given.and_then(|l| tangential_half_period(m_r, r_eff, law, l, v)) {
                Some(t) if t < normal => {
                    sticking = true;
                    t
                }
                _ => {
                    cohesive |= held;
                    normal
                }
            }
        };
        for &a in &present {
            let ma = sphere_mass(r_min, c.materials[a].density);
            for &b in &present {
                let mb = sphere_mass(r_min, c.materials[b].density);
                let law = &laws[a * n + b];
                let t = contact_time(ma * mb / (ma + mb), 0.5 * r_min, law, Some(r_min));
                if t < contact {
                    contact = t;
                }
            }
            for w in 0..c.walls.len() {
                let t = contact_time(ma, r_min, &wall_laws[w * n + a], None);
                if t < contact {
                    contact = t;
                }
            }
            let mat = &c.materials[a];
            let (shear, nu) = match &c.contact {
                ContactModel::Effective { youngs_modulus, .. } => (
                    youngs_modulus * (1.0 - EFFECTIVE_POISSON),
                    EFFECTIVE_POISSON,
                ),
                ContactModel::Mixed { .. } => (
                    mat.youngs_modulus / (2.0 * (1.0 + mat.poisson_ratio)),
                    mat.poisson_ratio,
                ),
            };
            let t = rayleigh_time(r_min, mat.density, shear, nu);
            if t < rayleigh {
                rayleigh = t;
            }
        }
        let contact_bound = CONTACT_FRACTION * contact;
        let rayleigh_bound = RAYLEIGH_FRACTION * rayleigh;
        let dt_max = if contact_bound < rayleigh_bound {
            contact_bound
        } else {
            rayleigh_bound
        };
        if c.dt > dt_max {
            let t_c = if sticking {
                "t_tangential (the half period π √(m_r / (3.5 k_t)) of a sticking contact)"
            } else if linear {
                "t_Hooke"
            } else if cohesive {
                "t_SJKR (a Hertz contact held at its cohesive rest overlap)"
            } else {
                "t_Hertz"
            };
            return Err(ConfigError::new(
                "dt",
                format!("{:e} s", c.dt),
                format!(
                    "dt <= {dt_max:.3e} s = min(0.1 {t_c} = {contact_bound:.3e} s, 0.2 t_Rayleigh = {rayleigh_bound:.3e} s) \
                     at impact velocity {v} m/s; a safe choice is dt = {:.2e} s",
                    0.5 * dt_max
                ),
            ));
        }
        let units = fixed_units(c, &present, radius_range)?;
        Ok(Plan {
            config,
            laws,
            wall_laws,
            models,
            times: TimeScales {
                contact,
                rayleigh,
                dt_max,
            },
            radius_range,
            skin,
            accumulation: Accumulation::Fixed,
            units,
            materials_present: present.iter().map(|&m| m as u16).collect(),
        })
    }

    /// Validate against a concrete particle list (radii, materials) and compile.
    pub fn for_particles(config: Config, particles: &[ParticleInit]) -> Result<Plan, ConfigError> {
        let mut r_min = f64::INFINITY;
        let mut r_max = 0.0f64;
        for p in particles {
            if !(p.radius.is_finite() && p.radius > 0.0) {
                return Err(ConfigError::new(
                    format!("particles[id={}].radius", p.id),
                    p.radius,
                    "a finite radius > 0 m",
                ));
            }
            if p.radius < r_min {
                r_min = p.radius;
            }
            if p.radius > r_max {
                r_max = p.radius;
            }
        }
        if particles.is_empty() {
            return Err(ConfigError::new(
                "particles",
                "0 particles",
                "at least one particle",
            ));
        }
        let mats: Vec<u16> = particles.iter().map(|p| p.material).collect();
        Plan::new(config, (r_min, r_max), &mats)
    }

    /// The same plan with another accumulation mode.
    pub fn with_accumulation(mut self, accumulation: Accumulation) -> Plan {
        self.accumulation = accumulation;
        self
    }

    /// Number of materials.
    pub fn material_count(&self) -> usize {
        self.config.materials.len()
    }

    /// Bytes of kernel state per particle (for memory estimates), from the real sizes of
    /// the per-particle arrays and of the candidate-list slots (pair and, with friction,
    /// its spring, and the rolling spring's torque), at [`PAIRS_PER_PARTICLE`] candidate pairs a particle
    /// (a settled bed). [`crate::World::state_bytes`] measures a world.
    pub fn bytes_per_particle(&self) -> usize {
        use core::mem::size_of;
        let per_particle = size_of::<u32>() // id
            + size_of::<u16>() // material
            + size_of::<u8>() // flags
            + 2 * size_of::<f64>() // radius, mass
            + 2 * size_of::<[i64; 3]>() // position, position at the last build
            + 4 * size_of::<[i64; 3]>() // momentum, angular momentum, force, torque
            + size_of::<u32>() // species (gravity, velocity per momentum unit, … shared)
            + 2 * size_of::<glam::DVec3>() // velocity, angular velocity
            + if self.models.orientation { size_of::<glam::DQuat>() } else { 0 };
        let per_pair = size_of::<[u32; 2]>()
            + if self.models.tangential {
                size_of::<glam::DVec3>() + size_of::<bool>()
            } else {
                0
            }
            + if self.models.rolling_history {
                size_of::<glam::DVec3>()
            } else {
                0
            };
        per_particle + (per_pair as f64 * PAIRS_PER_PARTICLE) as usize
    }
}
