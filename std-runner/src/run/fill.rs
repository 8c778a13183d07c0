//! The fill: where the particles start (counter-based insertion without overlap), when
//! the orifice opens (settled bed, or the scene's fixed opening time), and what opening
//! does (plug out, rotation on, the bed top kept for recycling).

use super::{FillOutcome, MassSample, PendingOpening, Phase, Run, RunError};
use crate::rng::counter_uniform;
use crate::scene::{Scene, SceneError};
use glam::DVec3;
use silodem_core::walls::Kinematics;
use silodem_core::{ParticleInit, Wall, WallChange, WallShape};
use std::collections::HashMap;

/// Deterministic insertion: particle `id` tries positions drawn from counters
/// (seed, id, attempt) in the cylinder above the closed bottom until one does not
/// overlap the particles already placed.
pub fn insert_particles(scene: &Scene) -> Result<Vec<ParticleInit>, SceneError> {
    let p = &scene.particles;
    let (r_lo, r_hi) = scene.radius_range()?;
    let sizes = (p.distribution.as_ref()).map(|d| d.sizes()).transpose()?;
    let height = scene.fill_height()?;
    let rc = scene.silo.half_width();
    // In a periodic bin, the images across its depth too.
    let images = scene.silo.images_y();
    let cell = 2.0 * r_hi;
    let key = |x: DVec3| {
        (
            (x.x / cell).floor() as i64,
            (x.y / cell).floor() as i64,
            (x.z / cell).floor() as i64,
        )
    };
    // The walls inside the silo that insertion must keep clear of: its cones and meshes
    // (a hopper's face, an obstacle), as the scene compiles them.
    let obstacles: Vec<Wall> = scene
        .config()
        .map_err(SceneError::from)?
        .walls
        .into_iter()
        .filter(|w| matches!(w.shape, WallShape::Cone(_) | WallShape::Mesh(_)))
        .collect();
    let on_obstacle = |x: DVec3, r: f64| {
        let mut hit = false;
        for w in &obstacles {
            w.contacts(x, r, &Kinematics::REST, |_, _| hit = true);
        }
        hit
    };
    let base = scene.fill.insert_from;
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    let mut out: Vec<ParticleInit> = Vec::with_capacity(p.count);
    for id in 0..p.count as u64 {
        let u = counter_uniform(scene.seed, id, 0);
        let r = match &sizes {
            Some(s) => 0.5 * s.diameter(u),
            None => r_lo + (r_hi - r_lo) * u,
        };
        let mut placed = None;
        for attempt in 0..10_000u64 {
            let k = 1 + 3 * attempt;
            let x = match &scene.fill.region {
                Some(region) => region.point(scene.seed, id, k, r),
                None => scene.silo.insertion_point(scene.seed, id, k, r, |w| {
                    if base == 0.0 {
                        r * 1.001 + (height - 2.0 * r) * w
                    } else {
                        base + r * 1.001 + (height - base - 2.0 * r) * w
                    }
                }),
            };
            if on_obstacle(x, r * 1.001) {
                continue;
            }
            let mut free = true;
            'near: for &shift in &images {
                let x = x + DVec3::new(0.0, shift, 0.0);
                let (cx, cy, cz) = key(x);
                for dx in -1..=1 {
                    for dy in -1..=1 {
                        for dz in -1..=1 {
                            if let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                                for &j in list {
                                    let q = &out[j];
                                    if (q.position - x).length() < q.radius + r {
                                        free = false;
                                        break 'near;
                                    }
                                }
                            }
                        }
                    }
                }
            }
            if free {
                placed = Some(x);
                break;
            }
        }
        let Some(x) = placed else {
            if scene.fill.region.is_some() {
                return Err(SceneError::unlocated(format!(
                    "could not insert particle {id} of {} without overlap in fill.region: \
                     widen it, raise its top or lower particles.count",
                    p.count
                )));
            }
            return Err(SceneError::unlocated(format!(
                "could not insert particle {id} of {} without overlap in a silo of half width {rc} m up to {height:.4} m: \
                 raise silo.height or lower particles.count",
                p.count
            )));
        };
        grid.entry(key(x)).or_default().push(out.len());
        out.push(ParticleInit {
            id: id as u32,
            material: p.material,
            radius: r,
            position: x,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
        });
    }
    Ok(out)
}

/// The key of a scene's fill: a hash of what the fill starts from and reads — the
/// scene's fill scene ([`Scene::fill_scene`], every field but those acting only from the
/// opening on), the particles it starts with, exactly as drawn, and the software
/// version. Runs with equal keys settle the same bed, whatever their orifice, rotation
/// (from the opening), discharge and coarse-graining.
pub fn fill_key(scene: &Scene) -> Result<u64, super::RunError> {
    let fill = scene.fill_scene();
    let particles = if fill.particles.list.is_empty() && fill.particles.csv.is_none() {
        insert_particles(&fill)?
    } else {
        fill.explicit_particles()?
    };
    let mut h = silodem_core::hash::StateHasher::new();
    for text in [env!("CARGO_PKG_VERSION"), &fill.to_toml()] {
        super::hash_bytes(&mut h, text.as_bytes());
    }
    // A mesh's triangles, not only the name of its file.
    if fill.walls_of(crate::scene::WallKind::Mesh).next().is_some() {
        let config = fill.config().map_err(SceneError::from)?;
        for w in &config.walls {
            w.fingerprint(&mut h);
        }
    }
    h.word(particles.len() as u64);
    for p in &particles {
        h.word(u64::from(p.id));
        h.word(u64::from(p.material));
        h.f64(p.radius);
        for v in [p.position, p.velocity, p.angular_velocity] {
            for x in v.to_array() {
                h.f64(x);
            }
        }
    }
    Ok(h.finish())
}

impl Run {
    /// Stage 1 of the after-step order (`fill`): while filling, open the orifice when the
    /// bed has settled (checked every `fill.check_interval`, not before the free-fall
    /// time), at the fixed `fill.opening_time`, or when `fill.max_time` runs out.
    pub(super) fn fill_stage(&mut self, t: f64, fall_time: f64) -> Result<(), RunError> {
        let fill = &self.scene.fill;
        match (self.state.phase, fill.opening_time) {
            (Phase::Fill, Some(opening)) if t >= opening => {
                let ke = self.engine.mean_kinetic_energy();
                self.open_or_defer(ke < fill.settle_kinetic_energy, ke)?;
            }
            (Phase::Fill, None) => {
                let check_at = self.state.next_check as f64 * fill.check_interval;
                if t >= check_at {
                    self.state.next_check += 1;
                    let ke = self.engine.mean_kinetic_energy();
                    let settled = t >= fall_time && ke < self.scene.fill.settle_kinetic_energy;
                    if settled || t >= self.scene.fill.max_time {
                        self.open_or_defer(settled, ke)?;
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// Open now, or, when settling a bed, note the opening and leave it to the run
    /// that starts from the bed.
    fn open_or_defer(&mut self, settled: bool, ke: f64) -> Result<(), RunError> {
        if self.until_opening {
            self.state.opening = Some(PendingOpening {
                settled,
                mean_kinetic_energy_j: ke,
            });
            Ok(())
        } else {
            self.open(settled, ke)
        }
    }

    /// Open the orifice now: remove the plug, start the rotation and the vibration, and
    /// set the removal times of the walls taken out after the opening.
    pub(super) fn open(&mut self, settled: bool, ke: f64) -> Result<(), RunError> {
        let t = self.engine.time();
        self.engine.set_plugged(false);
        for (w, r) in self.scene.wall_rotations() {
            if !r.during_fill {
                self.engine
                    .change_wall(w, WallChange::Rotation(Some(r.schedule_from(t))))?;
            }
        }
        for (w, after) in self.scene.removals() {
            self.engine
                .change_wall(w, WallChange::Removal(Some(t + after)))?;
        }
        for (w, v) in self.scene.wall_translations() {
            if !v.during_fill() {
                self.engine
                    .change_wall(w, WallChange::Translation(v.translation_from(t)))?;
            }
        }
        let world = self.engine.snapshot();
        let bed_top_m = (0..world.len())
            .filter(|&k| !world.is_ghost(k))
            .map(|k| world.position(k).z + world.particles().radius[k])
            .fold(0.0f64, crate::maths::max);
        self.state.fill = Some(FillOutcome {
            settled,
            opening_time_s: t,
            mean_kinetic_energy_j: ke,
            threshold_j: self.scene.fill.settle_kinetic_energy,
            bed_top_m,
        });
        self.state.phase = Phase::Discharge;
        self.state.samples.push(MassSample {
            time: t,
            mass: 0.0,
            count: 0,
        });
        self.state.next_sample = 1;
        Ok(())
    }
}
