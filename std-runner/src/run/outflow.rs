//! The discharge: particles that fell below the orifice leave the silo (and are put
//! back at the top when recycling), M(t) is sampled, the flow rate and the clogs are
//! measured, and the discharge ends (duration, empty silo, clog or drained silo).

use super::{MassSample, Phase, Run, RunError};
use crate::flow::{measure, Exit, FlowRate};
use crate::scene::OutletRegion;
use silodem_core::world::Removed;
use silodem_core::ParticleInit;

impl Run {
    /// Stage 3 of the after-step order (`outflow`): remove every particle whose centre is
    /// in an outlet (`Scene::outlets`: below `discharge.removal_depth` for the shorthand),
    /// log its exit, put it back at the top when recycling, else stop measuring Q once
    /// too few are left.
    pub(super) fn outflow_stage(
        &mut self,
        t: f64,
        removed: &mut Vec<Removed>,
    ) -> Result<(), RunError> {
        removed.clear();
        let outlets = &self.outlets;
        match OutletRegion::below_only(outlets) {
            // Below heights only (the shorthand among them): z alone decides.
            Some(height) => self
                .engine
                .remove_where(|w, k| w.relative_position(k).z < height, removed),
            None => self.engine.remove_where(
                |w, k| {
                    let p = w.relative_position(k);
                    outlets.iter().any(|o| o.contains(p))
                },
                removed,
            ),
        }
        for r in removed.iter() {
            self.state.exits.push(Exit {
                time: t,
                mass: r.mass,
            });
        }
        if self.scene.discharge.recycle {
            for r in removed.clone() {
                self.reinsert(r.id, r.radius, r.material)?;
            }
        } else if self.state.measure_until.is_none()
            && (self.engine.len() as f64)
                < self.scene.discharge.min_remaining_fraction * self.state.initial_count as f64
        {
            self.state.measure_until = Some(t);
        }
        Ok(())
    }

    /// Stage 5 of the after-step order (`mass curve and end`): the M(t) samples due by
    /// `t`, then whether the discharge is over.
    pub(super) fn mass_curve_and_end_stage(&mut self, t: f64) {
        let opened = self.state.fill.expect("open").opening_time_s;
        let interval = self.scene.output.sample_interval;
        while t >= opened + self.state.next_sample as f64 * interval {
            let (mass, count) = self.discharged();
            self.state.samples.push(MassSample {
                time: opened + self.state.next_sample as f64 * interval,
                mass,
                count,
            });
            self.state.next_sample += 1;
        }
        if let Some(r) = self.end_reason(t, opened) {
            self.state.end_reason = Some(r.to_string());
            self.state.phase = Phase::Done;
        }
    }

    /// Why the discharge ends at `t`, if it does.
    fn end_reason(&self, t: f64, opened: f64) -> Option<&'static str> {
        let d = &self.scene.discharge;
        let last_exit = self.state.exits.last().map_or(opened, |e| e.time);
        let gap = t - last_exit;
        if t >= opened + d.duration {
            Some("duration")
        } else if self.engine.is_empty() {
            Some("empty")
        } else if let (true, Some(permanent)) = (d.until_end, d.permanent_clog_time) {
            // Run to the end: only a permanent clog (or a drained silo) ends it.
            (gap >= permanent).then(|| {
                if self.particles_over_orifice() {
                    "clogged"
                } else {
                    "drained"
                }
            })
        } else if d.stop_at_clog && gap >= d.clog_time {
            Some(if self.particles_over_orifice() {
                "clogged"
            } else {
                "drained"
            })
        } else {
            None
        }
    }

    /// Put a removed particle back at the top at a free position (recycling).
    fn reinsert(&mut self, id: u32, radius: f64, material: u16) -> Result<(), RunError> {
        // The new centre lies in the band z ∈ [top + r, top + 5 r] (below); only the
        // particles within reach of that band can overlap it. Those are binned on a
        // square grid in (x, y) of side `cell` (the largest reach), so an attempt tests
        // only the 3 × 3 cells around it — the same test, on every particle it could
        // fail for (the 1 µm margin covers rounding), instead of every particle.
        let (top, near, cell) = {
            let world = self.engine.snapshot();
            // Just above the bed as it was at the opening — not above the highest
            // particle, which is often one recycled a moment ago and still falling:
            // stacking on that would build a column of falling particles ever higher
            // and drain the bed.
            let top = match self.state.fill.map(|f| f.bed_top_m) {
                Some(t) if t > 0.0 => t,
                _ => (0..world.len())
                    .map(|k| world.position(k).z + world.particles().radius[k])
                    .fold(0.0f64, crate::maths::max),
            };
            let (lo, hi) = (top + radius, top + 5.0 * radius);
            let r_max = world
                .particles()
                .radius
                .iter()
                .copied()
                .fold(radius, crate::maths::max);
            let cell = r_max + radius + 1e-6;
            let mut near: Vec<((i64, i64), glam::DVec3, f64)> = (0..world.len())
                .filter_map(|j| {
                    let (p, rj) = (world.position(j), world.particles().radius[j]);
                    let reach = rj + radius + 1e-6;
                    (p.z > lo - reach && p.z < hi + reach).then_some((cell_of(p, cell), p, rj))
                })
                .collect();
            near.sort_unstable_by_key(|e| e.0);
            (top, near, cell)
        };
        let n = self.state.recycled;
        // In a periodic bin, the images across its depth too.
        let images = self.scene.silo.images_y();
        for attempt in 0..1000u64 {
            let k = 1_000_000 + 3 * (attempt + 1000 * n);
            let x = self
                .scene
                .silo
                .insertion_point(self.scene.seed, id as u64, k, radius, |w| {
                    top + radius * (1.0 + 4.0 * w)
                });
            let free = images.iter().all(|&shift| {
                let x = x + glam::DVec3::new(0.0, shift, 0.0);
                let (cx, cy) = cell_of(x, cell);
                (cx - 1..=cx + 1).all(|i| {
                    let from = near.partition_point(|e| e.0 < (i, cy - 1));
                    let to = near.partition_point(|e| e.0 <= (i, cy + 1));
                    near[from..to]
                        .iter()
                        .all(|&(_, p, rj)| (p - x).length() >= rj + radius)
                })
            });
            if free {
                let init = ParticleInit {
                    id,
                    // Its own material (a mixed list recycles each sphere as itself).
                    material,
                    radius,
                    position: x,
                    velocity: glam::DVec3::ZERO,
                    angular_velocity: glam::DVec3::ZERO,
                };
                self.engine
                    .insert(&init)
                    .map_err(|e| RunError::Recycle { id, cause: Some(e) })?;
                self.state.recycled += 1;
                return Ok(());
            }
        }
        Err(RunError::Recycle { id, cause: None })
    }

    /// Mass (kg) and number of the particles out so far.
    pub(super) fn discharged(&self) -> (f64, u64) {
        let mass = self.state.exits.iter().fold(0.0, |m, e| m + e.mass);
        (mass, self.state.exits.len() as u64)
    }

    /// Whether particles sit over the orifice (an arch), as opposed to a silo that has
    /// drained down to its dead zones: some centre within D/2 + r of the orifice axis
    /// (of a bin's slot: its mid-plane across x) and less than three diameters above the
    /// bottom.
    pub fn particles_over_orifice(&self) -> bool {
        let world = self.engine.snapshot();
        let w = self.scene.bottom_wall();
        let outlet = Outlet::of(&world, w).unwrap_or_else(|| {
            unreachable!("Scene::bottom_wall is the bottom plate (tested in scene)")
        });
        let half = 0.5 * self.scene.silo.orifice_diameter;
        (0..world.len()).any(|k| {
            let x = world.relative_position(k);
            let r = world.particles().radius[k];
            outlet.across(x) < half + r && x.z > -r && x.z < 6.0 * r
        })
    }

    /// Q and clogs so far.
    pub fn flow(&self) -> FlowRate {
        let opened = self
            .state
            .fill
            .map_or(self.engine.time(), |f| f.opening_time_s);
        let from = opened + self.scene.discharge.skip_initial;
        let to = self.state.measure_until.unwrap_or(self.engine.time());
        let mut q = measure(
            &self.state.exits,
            opened,
            from,
            to,
            self.scene.discharge.clog_time,
            10,
        );
        // Clogs are judged over the whole discharge, up to now.
        q.clogs = measure(
            &self.state.exits,
            opened,
            opened,
            self.engine.time(),
            self.scene.discharge.clog_time,
            1,
        )
        .clogs;
        q
    }
}

/// The recycling grid's cell of `p`: (⌊x / side⌋, ⌊y / side⌋).
fn cell_of(p: glam::DVec3, side: f64) -> (i64, i64) {
    ((p.x / side).floor() as i64, (p.y / side).floor() as i64)
}

/// A silo's outlet in its bottom wall at the wall's pose now: a circular orifice (its
/// centre) or a bin's slot along y (the x of its mid-plane). The orifice tests and the
/// slice pictures read it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Outlet {
    /// A circular orifice centred at (x, y), m.
    Circle([f64; 2]),
    /// A slot along y whose mid-plane is at x, m.
    Slot(f64),
}

impl Outlet {
    /// The outlet of wall `w` of `world` (None for a wall without one).
    pub(crate) fn of(world: &silodem_core::World, w: usize) -> Option<Outlet> {
        let frame = world.wall_frames()[w];
        match &world.walls()[w].shape {
            silodem_core::WallShape::Bottom(b) => Some(Outlet::Circle(b.orifice_centre(&frame))),
            silodem_core::WallShape::HolePlate(p) => {
                Some(Outlet::Slot(p.hole_centre(0, &frame)[0]))
            }
            _ => None,
        }
    }

    /// How far the point x lies across the outlet's axis, horizontally, m.
    pub(crate) fn across(&self, x: glam::DVec3) -> f64 {
        match *self {
            Outlet::Circle([cx, cy]) => {
                let (dx, dy) = (x.x - cx, x.y - cy);
                (dx * dx + dy * dy).sqrt()
            }
            Outlet::Slot(cx) => (x.x - cx).abs(),
        }
    }

    /// Where the plane y = 0 crosses an outlet `d` wide (the orifice's diameter, the
    /// slot's width), (x_left, x_right), m; None when it misses it.
    pub(crate) fn chord(&self, d: f64) -> Option<(f64, f64)> {
        let half = 0.5 * d;
        match *self {
            Outlet::Circle([cx, cy]) => {
                let chord = crate::maths::max(half * half - cy * cy, 0.0).sqrt();
                (cy.abs() < half).then_some((cx - chord, cx + chord))
            }
            Outlet::Slot(cx) => Some((cx - half, cx + half)),
        }
    }
}
