//! `silodem run`: fill, settle, open, discharge — with M(t), Q, clogs, dumps, plots,
//! atomic checkpoints and resume.
//!
//! Everything the run needs to continue lives in the checkpoint (the kernel's state and,
//! in its extra section, this module's [`RunState`] as JSON), so `silodem resume DIR`
//! ends with the same state hash as an uninterrupted run.

pub mod plot;
use crate::dump::{particles_csv, particles_vtu, write_atomically};
use crate::flow::{measure, Exit, FlowRate};
use crate::scene::{Scene, SceneError};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use silodem_core::{ParticleInit, Plan, World};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Index of the bottom wall in the walls a scene compiles to.
pub const BOTTOM_WALL: usize = 1;

/// Where a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// Filling and settling with the plug in.
    Fill,
    /// The orifice is open.
    Discharge,
    /// Finished.
    Done,
}

/// One M(t) sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time, s.
    pub time: f64,
    /// Discharged mass, kg.
    pub mass: f64,
    /// Discharged particles.
    pub count: u64,
}

/// How the fill ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FillReport {
    /// Whether the kinetic-energy threshold was reached (else `max_time` ran out).
    pub settled: bool,
    /// When the orifice opened, s.
    pub opening_time_s: f64,
    /// Mean kinetic energy per particle at the opening, J.
    pub mean_kinetic_energy_j: f64,
    /// The threshold, J.
    pub threshold_j: f64,
    /// Top of the settled bed at the opening (highest z + r), m: recycled particles are
    /// put back just above it (0 in checkpoints written before this field existed).
    #[serde(default)]
    pub bed_top_m: f64,
}

/// The runner's own state (saved in checkpoints next to the kernel's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    /// Phase.
    pub phase: Phase,
    /// Particles at the start.
    pub initial_count: usize,
    /// Next fill check index (times k·check_interval).
    pub next_check: u64,
    /// The fill's outcome once the orifice is open.
    pub fill: Option<FillReport>,
    /// Exit events.
    pub exits: Vec<Exit>,
    /// M(t) samples.
    pub samples: Vec<Sample>,
    /// Next sample index after the opening.
    pub next_sample: u64,
    /// Next checkpoint index.
    pub next_checkpoint: u64,
    /// Next dump index.
    pub next_dump: u64,
    /// Particles put back so far (recycling).
    pub recycled: u64,
    /// Time Q measurement stops (fewer than the minimum fraction left), s.
    pub measure_until: Option<f64>,
    /// Why the discharge ended.
    pub end_reason: Option<String>,
    /// Wall-clock seconds spent in earlier sessions of this run.
    pub wall_time_s: f64,
    /// Particle-steps done in earlier sessions.
    pub particle_steps: f64,
    /// Coarse-graining averages so far (with a `[cg]` table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg: Option<crate::cg::CgState>,
}

/// The summary written to `summary.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// Scene name.
    pub scene: String,
    /// silodem version.
    pub software_version: String,
    /// Particles at the start.
    pub particles: usize,
    /// Particles left in the silo.
    pub particles_remaining: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub simulated_time_s: f64,
    /// Wall-clock time of the whole run (all sessions), s.
    pub wall_time_s: f64,
    /// Particle-steps per wall-clock second.
    pub particle_steps_per_second: f64,
    /// Fill outcome.
    pub fill: Option<FillReport>,
    /// Q, kg/s.
    pub flow_rate_kg_per_s: Option<f64>,
    /// Half-width of Q's 95 % interval, kg/s.
    pub flow_rate_ci95_kg_per_s: Option<f64>,
    /// Q in particles/s.
    pub flow_rate_particles_per_s: Option<f64>,
    /// Half-width of its 95 % interval, particles/s.
    pub flow_rate_ci95_particles_per_s: Option<f64>,
    /// Flowing intervals used for Q, s.
    pub flowing_intervals: Vec<[f64; 2]>,
    /// Q_cg = −∫ ⟨P_z⟩ dA over z = 0 from the coarse-grained fields, kg/s.
    #[serde(default)]
    pub flow_rate_cg_kg_per_s: Option<f64>,
    /// Half-width of Q_cg's 95 % interval (batch means over samples), kg/s.
    #[serde(default)]
    pub flow_rate_cg_ci95_kg_per_s: Option<f64>,
    /// ⟨p^k⟩ = Tr⟨σ^k⟩ averaged over the cylinder r < R, 0 < z < R, Pa.
    #[serde(default)]
    pub kinetic_pressure_orifice_pa: Option<f64>,
    /// Half-width of its 95 % interval (batch means over samples), Pa.
    #[serde(default)]
    pub kinetic_pressure_orifice_ci95_pa: Option<f64>,
    /// Coarse-graining samples averaged (`null` without a `[cg]` table).
    #[serde(default)]
    pub cg_samples: Option<u64>,
    /// Whether the run ended in a permanent clog.
    pub clogged: bool,
    /// When that clog began, s.
    pub clog_time_s: Option<f64>,
    /// Every gap of at least `clog_time` with no particle out.
    pub clogs: Vec<crate::flow::Clog>,
    /// Mass out, kg.
    pub discharged_mass_kg: f64,
    /// Particles out.
    pub discharged_count: u64,
    /// Particles put back at the top.
    pub recycled_count: u64,
    /// Why the discharge ended ("duration", "clogged", "empty", "interrupted", ...).
    pub end_reason: Option<String>,
    /// Whether the run finished (false: interrupted, resumable).
    pub finished: bool,
    /// Final state hash (hex).
    pub state_hash: String,
    /// Domains of the last session and their particle counts at the end.
    pub domains: Vec<usize>,
}

/// Options of a run.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// No progress bar.
    pub quiet: bool,
    /// Set to stop cleanly (Ctrl-C): checkpoint and summary are written.
    pub stop: Option<&'a AtomicBool>,
    /// Stop (resumably) after this many steps in this session.
    pub max_steps: Option<u64>,
}

/// Errors of a run.
#[derive(Debug)]
pub enum RunError {
    /// The scene is invalid.
    Scene(SceneError),
    /// The kernel refused to continue (blow-up).
    Step(silodem_core::StepError),
    /// Files.
    Io(String),
    /// A checkpoint could not be read.
    Checkpoint(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Scene(e) => write!(f, "scene: {e}"),
            RunError::Step(e) => write!(f, "simulation stopped: {e}"),
            RunError::Io(e) => write!(f, "{e}"),
            RunError::Checkpoint(e) => write!(f, "checkpoint: {e}"),
        }
    }
}

impl std::error::Error for RunError {}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

/// A uniform number in [0, 1) from a counter: the same for the same (seed, id, k)
/// whatever else happens in the run (splitmix64 of the combined counter).
pub fn counter_uniform(seed: u64, id: u64, k: u64) -> f64 {
    let mut z = seed
        .wrapping_mul(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(id.wrapping_mul(0xd1b5_4a32_d192_ed03))
        .wrapping_add(k.wrapping_mul(0x8cb9_2ba7_2f3d_8dd7));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

/// Deterministic insertion: particle `id` tries positions drawn from counters
/// (seed, id, attempt) in the cylinder above the closed bottom until one does not
/// overlap the particles already placed.
pub fn insert_particles(scene: &Scene) -> Result<Vec<ParticleInit>, SceneError> {
    let err = |m: String| SceneError {
        message: m,
        line: None,
    };
    let p = &scene.particles;
    let (r_lo, r_hi) = scene.radius_range().map_err(|e| err(e.to_string()))?;
    let height = scene.fill_height().map_err(|e| err(e.to_string()))?;
    let rc = scene.silo.radius;
    let cell = 2.0 * r_hi;
    let key = |x: DVec3| {
        (
            (x.x / cell).floor() as i64,
            (x.y / cell).floor() as i64,
            (x.z / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<usize>> = HashMap::new();
    let mut out: Vec<ParticleInit> = Vec::with_capacity(p.count);
    for id in 0..p.count as u64 {
        let r = r_lo + (r_hi - r_lo) * counter_uniform(scene.seed, id, 0);
        let mut placed = None;
        for attempt in 0..10_000u64 {
            let k = 1 + 3 * attempt;
            let (u, v, w) = (
                counter_uniform(scene.seed, id, k),
                counter_uniform(scene.seed, id, k + 1),
                counter_uniform(scene.seed, id, k + 2),
            );
            let rho = (rc - r * 1.001) * u.sqrt();
            let phi = 2.0 * std::f64::consts::PI * v;
            let x = DVec3::new(
                rho * phi.cos(),
                rho * phi.sin(),
                r * 1.001 + (height - 2.0 * r) * w,
            );
            let (cx, cy, cz) = key(x);
            let mut free = true;
            'near: for dx in -1..=1 {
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
            if free {
                placed = Some(x);
                break;
            }
        }
        let Some(x) = placed else {
            return Err(err(format!(
                "could not insert particle {id} of {} without overlap in a silo of radius {rc} m up to {height:.4} m: \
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

/// The Plan for a scene (validated, with line numbers in errors).
pub fn plan_scene(scene: &Scene, source: &str) -> Result<Plan, SceneError> {
    let config = scene.compile_checked(source)?;
    let range = scene.radius_range().map_err(|e| SceneError {
        message: e.to_string(),
        line: None,
    })?;
    let mats = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
        vec![scene.particles.material]
    } else {
        scene
            .explicit_particles()
            .map_err(|e| SceneError {
                message: e.to_string(),
                line: None,
            })?
            .iter()
            .map(|p| p.material)
            .collect()
    };
    Plan::new(config, range, &mats).map_err(|e| SceneError {
        line: crate::scene::locate_field(source, &e.field),
        message: e.to_string(),
    })
}

/// A run in progress: the world, the runner state and where outputs go.
pub struct Run {
    /// The scene.
    pub scene: Scene,
    /// Output folder.
    pub dir: PathBuf,
    /// The engine (serial or decomposed).
    pub engine: crate::engine::Engine,
    /// Runner state.
    pub state: RunState,
    /// The coarse-graining observer (with a `[cg]` table).
    pub cg: Option<crate::cg::Sampler>,
    /// Whether the engine records contact forces now (for a coming cg sample).
    recording: bool,
}

fn cg_sampler(scene: &Scene) -> Result<Option<crate::cg::Sampler>, RunError> {
    scene
        .cg
        .as_ref()
        .map(|spec| crate::cg::Sampler::new(scene, spec))
        .transpose()
        .map_err(|message| {
            RunError::Scene(SceneError {
                message,
                line: None,
            })
        })
}

impl Run {
    /// Start a new run of `scene` (its TOML `source` is copied into `dir`).
    pub fn start(scene: Scene, source: &str, dir: &Path) -> Result<Run, RunError> {
        let plan = plan_scene(&scene, source).map_err(RunError::Scene)?;
        let particles = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
            insert_particles(&scene).map_err(RunError::Scene)?
        } else {
            scene.explicit_particles().map_err(|e| {
                RunError::Scene(SceneError {
                    message: e.to_string(),
                    line: None,
                })
            })?
        };
        let world = World::new(plan, &particles).map_err(|e| {
            RunError::Scene(SceneError {
                message: e.to_string(),
                line: None,
            })
        })?;
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let scene_path = dir.join("scene.toml");
        match &scene.particles.csv {
            // The run folder must be self-contained for `resume`: copy the particle list
            // next to the scene and point the saved scene at the copy.
            Some(csv) => {
                let copy = dir.join("particles_input.csv");
                std::fs::copy(csv, &copy).map_err(io(&copy))?;
                let mut saved = scene.clone();
                saved.particles.csv = Some("particles_input.csv".into());
                write_atomically(&scene_path, saved.to_toml().as_bytes())
                    .map_err(io(&scene_path))?;
            }
            None => write_atomically(&scene_path, source.as_bytes()).map_err(io(&scene_path))?,
        }
        let cg = cg_sampler(&scene)?;
        let state = RunState {
            cg: cg.as_ref().map(|s| s.new_state()),
            phase: Phase::Fill,
            initial_count: world.len(),
            next_check: 1,
            fill: None,
            exits: Vec::new(),
            samples: Vec::new(),
            next_sample: 0,
            next_checkpoint: 1,
            next_dump: 0,
            recycled: 0,
            measure_until: None,
            end_reason: None,
            wall_time_s: 0.0,
            particle_steps: 0.0,
        };
        Ok(Run {
            scene,
            dir: dir.to_path_buf(),
            engine: crate::engine::Engine::Serial(world),
            state,
            cg,
            recording: false,
        })
    }

    /// Continue the run saved in `dir` (its `scene.toml` and `checkpoint.bin`).
    pub fn resume(dir: &Path) -> Result<Run, RunError> {
        let scene_path = dir.join("scene.toml");
        let source = std::fs::read_to_string(&scene_path).map_err(io(&scene_path))?;
        let mut scene = Scene::parse(&source).map_err(RunError::Scene)?;
        if let Some(csv) = &scene.particles.csv {
            scene.particles.csv = Some(dir.join(csv).to_string_lossy().into_owned());
        }
        let plan = plan_scene(&scene, &source).map_err(RunError::Scene)?;
        let cp = dir.join("checkpoint.bin");
        let bytes = std::fs::read(&cp).map_err(io(&cp))?;
        let (world, extra) = World::restore(plan, &bytes)
            .map_err(|e| RunError::Checkpoint(format!("{}: {e}", cp.display())))?;
        let mut state: RunState = serde_json::from_slice(&extra)
            .map_err(|e| RunError::Checkpoint(format!("{}: runner state: {e}", cp.display())))?;
        let cg = cg_sampler(&scene)?;
        if let (Some(s), None) = (&cg, &state.cg) {
            state.cg = Some(s.new_state());
        }
        Ok(Run {
            scene,
            dir: dir.to_path_buf(),
            engine: crate::engine::Engine::Serial(world),
            state,
            cg,
            recording: false,
        })
    }

    /// Run on `n` domains from now on (1: serial). Results do not change.
    pub fn set_domains(&mut self, n: usize) {
        let placeholder = crate::engine::Engine::Serial(self.engine.empty_like());
        let world = match std::mem::replace(&mut self.engine, placeholder) {
            crate::engine::Engine::Serial(w) => w,
            crate::engine::Engine::Parallel(d) => d.gather(),
        };
        self.engine = crate::engine::Engine::new(world, n);
        // The new engine records nothing until asked.
        self.recording = false;
    }

    /// Turn contact recording on for the coming step when a coarse-graining sample
    /// with contact stress falls due at its end, off otherwise.
    fn prepare_contact_recording(&mut self) {
        let want = match (&self.cg, &self.state.cg, self.state.fill) {
            (Some(s), Some(st), Some(fill))
                if s.contact_stress && self.state.phase == Phase::Discharge =>
            {
                st.due(
                    s,
                    self.engine.time() + self.scene.time.dt,
                    fill.opening_time_s,
                    self.state.measure_until,
                )
            }
            _ => false,
        };
        if want != self.recording {
            self.engine.set_record_contacts(want);
            self.recording = want;
        }
    }

    /// Take a coarse-graining sample if one is due (with contact stress only when the
    /// last step's contact records are complete; else at the next step).
    fn cg_sample(&mut self, records_complete: bool) {
        let (Some(sampler), Some(st), Some(fill)) = (&self.cg, &mut self.state.cg, self.state.fill)
        else {
            return;
        };
        let opened = fill.opening_time_s;
        if !st.due(
            sampler,
            self.engine.time(),
            opened,
            self.state.measure_until,
        ) || (sampler.contact_stress && !records_complete)
        {
            return;
        }
        let worlds = self.engine.worlds();
        let snap = crate::cg::Snapshot::from_worlds(&worlds, sampler.contact_stress);
        st.record(sampler, &sampler.take(&snap), opened);
    }

    /// Let the coarse-graining judge its pending samples by the new exits.
    fn cg_exits(&mut self) {
        if let (Some(sampler), Some(st), Some(fill)) =
            (&self.cg, &mut self.state.cg, self.state.fill)
        {
            st.exits(
                sampler,
                &self.state.exits,
                fill.opening_time_s,
                self.scene.discharge.clog_time,
                self.state.measure_until,
            );
        }
    }

    fn write_checkpoint(&self) -> Result<(), RunError> {
        let extra = serde_json::to_vec(&self.state).expect("run state serialises");
        let image = self.engine.checkpoint(&extra);
        let path = self.dir.join("checkpoint.bin");
        write_atomically(&path, &image).map_err(io(&path))
    }

    fn write_dump(&self, index: u64) -> Result<(), RunError> {
        for fmt in &self.scene.output.dump_formats {
            let path = self.dir.join(format!("particles_{index:06}.{fmt}"));
            let world = self.engine.snapshot();
            let text = if fmt == "vtu" {
                particles_vtu(&world)
            } else {
                particles_csv(&world)
            };
            write_atomically(&path, text.as_bytes()).map_err(io(&path))?;
        }
        Ok(())
    }

    fn discharged(&self) -> (f64, u64) {
        let mass = self.state.exits.iter().fold(0.0, |m, e| m + e.mass);
        (mass, self.state.exits.len() as u64)
    }

    /// Whether particles sit over the orifice (an arch), as opposed to a silo that has
    /// drained down to its dead zones: some centre within D/2 + r of the orifice axis
    /// and less than three diameters above the bottom.
    pub fn particles_over_orifice(&self) -> bool {
        let world = self.engine.snapshot();
        let frame = world.wall_frames()[BOTTOM_WALL];
        let [ox, oy] = self.scene.silo.orifice_offset;
        let centre = (
            frame.cos * ox - frame.sin * oy,
            frame.sin * ox + frame.cos * oy,
        );
        let half = 0.5 * self.scene.silo.orifice_diameter;
        (0..world.len()).any(|k| {
            let x = world.relative_position(k);
            let r = world.particles().radius[k];
            let (dx, dy) = (x.x - centre.0, x.y - centre.1);
            (dx * dx + dy * dy).sqrt() < half + r && x.z > -r && x.z < 6.0 * r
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

    /// The summary of the run so far.
    pub fn summary(&self, wall: f64, particle_steps: f64) -> Summary {
        let q = self.flow();
        let (mass, count) = self.discharged();
        let permanent = q.clogs.iter().find(|c| c.permanent);
        let cg = self.state.cg.as_ref().map(|c| c.kept.results());
        Summary {
            scene: self.scene.name.clone(),
            software_version: env!("CARGO_PKG_VERSION").to_string(),
            particles: self.state.initial_count,
            particles_remaining: self.engine.len(),
            steps: self.engine.steps(),
            dt: self.scene.time.dt,
            simulated_time_s: self.engine.time(),
            wall_time_s: wall,
            particle_steps_per_second: if wall > 0.0 {
                particle_steps / wall
            } else {
                0.0
            },
            fill: self.state.fill,
            flow_rate_kg_per_s: q.mass_rate,
            flow_rate_ci95_kg_per_s: q.mass_ci95,
            flow_rate_particles_per_s: q.count_rate,
            flow_rate_ci95_particles_per_s: q.count_ci95,
            flowing_intervals: q.flowing.clone(),
            flow_rate_cg_kg_per_s: cg.and_then(|r| r.flow_rate),
            flow_rate_cg_ci95_kg_per_s: cg.and_then(|r| r.flow_rate_ci95),
            kinetic_pressure_orifice_pa: cg.and_then(|r| r.kinetic_pressure),
            kinetic_pressure_orifice_ci95_pa: cg.and_then(|r| r.kinetic_pressure_ci95),
            cg_samples: cg.map(|r| r.samples),
            clogged: self.state.phase != Phase::Fill
                && permanent.is_some()
                && self.particles_over_orifice(),
            clog_time_s: permanent.map(|c| c.start),
            clogs: q.clogs.clone(),
            discharged_mass_kg: mass,
            discharged_count: count,
            recycled_count: self.state.recycled,
            end_reason: self.state.end_reason.clone(),
            finished: self.state.phase == Phase::Done,
            state_hash: format!("{:016x}", self.engine.state_hash()),
            domains: self.engine.balance(),
        }
    }

    fn write_outputs(&self, wall: f64, particle_steps: f64) -> Result<Summary, RunError> {
        let summary = self.summary(wall, particle_steps);
        if let (Some(sampler), Some(st)) = (&self.cg, &self.state.cg) {
            let label = crate::cg::label(&self.scene, st.kept.samples(), sampler.spec.flowing_only);
            crate::cg::write_all(
                &self.dir,
                sampler,
                &st.kept,
                self.scene.output.plots,
                &label,
            )
            .map_err(RunError::Io)?;
        }
        let path = self.dir.join("summary.json");
        let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
        write_atomically(&path, json.as_bytes()).map_err(io(&path))?;
        let mut csv =
            String::from("time_s,time_since_opening_s,discharged_mass_kg,discharged_count\n");
        let opened = self.state.fill.map_or(0.0, |f| f.opening_time_s);
        for s in &self.state.samples {
            csv.push_str(&format!(
                "{},{},{},{}\n",
                s.time,
                s.time - opened,
                s.mass,
                s.count
            ));
        }
        let path = self.dir.join("discharge.csv");
        write_atomically(&path, csv.as_bytes()).map_err(io(&path))?;
        if self.scene.output.plots {
            plot::discharge_plot(self, &summary)?;
        }
        Ok(summary)
    }

    /// Put a removed particle back at the top at a free position (recycling).
    fn reinsert(&mut self, id: u32, radius: f64) -> Result<(), RunError> {
        let world = self.engine.snapshot().into_owned();
        // Just above the bed as it was at the opening — not above the highest particle,
        // which is often one recycled a moment ago and still falling: stacking on that
        // would build a column of falling particles ever higher and drain the bed.
        let top = match self.state.fill.map(|f| f.bed_top_m) {
            Some(t) if t > 0.0 => t,
            _ => (0..world.len())
                .map(|k| world.position(k).z + world.particles().radius[k])
                .fold(0.0f64, f64::max),
        };
        let rc = self.scene.silo.radius;
        let n = self.state.recycled;
        for attempt in 0..1000u64 {
            let k = 1_000_000 + 3 * (attempt + 1000 * n);
            let (u, v, w) = (
                counter_uniform(self.scene.seed, id as u64, k),
                counter_uniform(self.scene.seed, id as u64, k + 1),
                counter_uniform(self.scene.seed, id as u64, k + 2),
            );
            let rho = (rc - radius * 1.001) * u.sqrt();
            let phi = 2.0 * std::f64::consts::PI * v;
            let x = DVec3::new(
                rho * phi.cos(),
                rho * phi.sin(),
                top + radius * (1.0 + 4.0 * w),
            );
            let free = (0..world.len())
                .all(|j| (world.position(j) - x).length() >= world.particles().radius[j] + radius);
            if free {
                let init = ParticleInit {
                    id,
                    material: self.scene.particles.material,
                    radius,
                    position: x,
                    velocity: DVec3::ZERO,
                    angular_velocity: DVec3::ZERO,
                };
                self.engine
                    .insert(&init)
                    .map_err(|e| RunError::Io(format!("recycling particle {id}: {e}")))?;
                self.state.recycled += 1;
                return Ok(());
            }
        }
        Err(RunError::Io(format!(
            "recycling: no free position at the top for particle {id}"
        )))
    }

    /// Open the orifice now: remove the plug and start the rotation.
    fn open(&mut self, settled: bool, ke: f64) -> Result<(), RunError> {
        let t = self.engine.time();
        self.engine.set_plugged(false);
        let r = &self.scene.rotation;
        if r.frequency != 0.0 && !r.during_fill {
            let schedule = self.scene.schedule_from(t);
            self.engine
                .set_wall_rotation(BOTTOM_WALL, Some(schedule))
                .map_err(|e| {
                    RunError::Scene(SceneError {
                        message: e.to_string(),
                        line: None,
                    })
                })?;
        }
        let world = self.engine.snapshot();
        let bed_top_m = (0..world.len())
            .filter(|&k| !world.is_ghost(k))
            .map(|k| world.position(k).z + world.particles().radius[k])
            .fold(0.0f64, f64::max);
        self.state.fill = Some(FillReport {
            settled,
            opening_time_s: t,
            mean_kinetic_energy_j: ke,
            threshold_j: self.scene.fill.settle_kinetic_energy,
            bed_top_m,
        });
        self.state.phase = Phase::Discharge;
        self.state.samples.push(Sample {
            time: t,
            mass: 0.0,
            count: 0,
        });
        self.state.next_sample = 1;
        Ok(())
    }

    /// Step until the run is done or stopped; write checkpoints, dumps and outputs.
    pub fn advance(&mut self, opts: &RunOptions) -> Result<Summary, RunError> {
        crate::fpenv::check_float_environment().map_err(RunError::Io)?;
        let started = Instant::now();
        let steps_at_start = self.engine.steps();
        let mut particle_steps = 0.0f64;
        let bar = if opts.quiet {
            ProgressBar::hidden()
        } else {
            let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} (ETA {eta})")
                    .expect("valid template"),
            );
            b
        };
        let fill_end = self
            .scene
            .fill
            .opening_time
            .unwrap_or(self.scene.fill.max_time);
        let duration = self.scene.discharge.duration;
        let depth = self.scene.discharge.removal_depth;
        let fall_time = (2.0 * self.scene.fill_height().unwrap_or(self.scene.silo.height)
            / self.scene.gravity.max(1e-9))
        .sqrt();
        let mut removed = Vec::new();
        let mut last_bar = Instant::now();
        if self.state.next_dump == 0 && self.scene.output.dump_interval > 0.0 {
            self.write_dump(0)?;
            self.state.next_dump = 1;
        }
        let interrupted = loop {
            if self.state.phase == Phase::Done {
                break false;
            }
            if opts.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                break true;
            }
            if opts
                .max_steps
                .is_some_and(|m| self.engine.steps() - steps_at_start >= m)
            {
                break true;
            }
            self.prepare_contact_recording();
            let refreshes = self.engine.refresh_count();
            particle_steps += self.engine.len() as f64;
            self.engine.step().map_err(RunError::Step)?;
            let records_complete = self.recording && self.engine.refresh_count() == refreshes;
            let t = self.engine.time();
            match self.state.phase {
                Phase::Fill if self.scene.fill.opening_time.is_some() => {
                    if t >= self.scene.fill.opening_time.unwrap_or(0.0) {
                        let ke = self.engine.mean_kinetic_energy();
                        self.open(ke < self.scene.fill.settle_kinetic_energy, ke)?;
                    }
                }
                Phase::Fill => {
                    let check_at = self.state.next_check as f64 * self.scene.fill.check_interval;
                    if t >= check_at {
                        self.state.next_check += 1;
                        let ke = self.engine.mean_kinetic_energy();
                        let settled = t >= fall_time && ke < self.scene.fill.settle_kinetic_energy;
                        if settled || t >= fill_end {
                            self.open(settled, ke)?;
                        }
                    }
                }
                Phase::Discharge => {
                    self.cg_sample(records_complete);
                    removed.clear();
                    self.engine
                        .remove_where(|w, k| w.relative_position(k).z < -depth, &mut removed);
                    for r in &removed {
                        self.state.exits.push(Exit {
                            time: t,
                            mass: r.mass,
                        });
                    }
                    if self.scene.discharge.recycle {
                        for r in removed.clone() {
                            self.reinsert(r.id, r.radius)?;
                        }
                    } else if self.state.measure_until.is_none()
                        && (self.engine.len() as f64)
                            < self.scene.discharge.min_remaining_fraction
                                * self.state.initial_count as f64
                    {
                        self.state.measure_until = Some(t);
                    }
                    self.cg_exits();
                    let opened = self.state.fill.expect("open").opening_time_s;
                    let interval = self.scene.output.sample_interval;
                    while t >= opened + self.state.next_sample as f64 * interval {
                        let (mass, count) = self.discharged();
                        self.state.samples.push(Sample {
                            time: opened + self.state.next_sample as f64 * interval,
                            mass,
                            count,
                        });
                        self.state.next_sample += 1;
                    }
                    let last_exit = self.state.exits.last().map_or(opened, |e| e.time);
                    let reason = if t >= opened + duration {
                        Some("duration")
                    } else if self.engine.is_empty() {
                        Some("empty")
                    } else if self.scene.discharge.stop_at_clog
                        && t - last_exit >= self.scene.discharge.clog_time
                    {
                        Some(if self.particles_over_orifice() {
                            "clogged"
                        } else {
                            "drained"
                        })
                    } else {
                        None
                    };
                    if let Some(r) = reason {
                        self.state.end_reason = Some(r.to_string());
                        self.state.phase = Phase::Done;
                    }
                }
                Phase::Done => {}
            }
            let ci = self.scene.output.checkpoint_interval;
            if ci > 0.0 && t >= self.state.next_checkpoint as f64 * ci {
                self.state.next_checkpoint = (t / ci).floor() as u64 + 1;
                self.save(started, particle_steps)?;
            }
            let di = self.scene.output.dump_interval;
            if di > 0.0 && t >= self.state.next_dump as f64 * di {
                self.write_dump(self.state.next_dump)?;
                self.state.next_dump = (t / di).floor() as u64 + 1;
            }
            if !opts.quiet && last_bar.elapsed().as_secs_f64() > 0.2 {
                last_bar = Instant::now();
                let total =
                    fill_end.min(self.state.fill.map_or(fill_end, |f| f.opening_time_s)) + duration;
                bar.set_position(((t / total) * 1000.0).min(1000.0) as u64);
                let (mass, _) = self.discharged();
                let q = self
                    .flow()
                    .mass_rate
                    .map_or("-".into(), |q| format!("{q:.4}"));
                let rate = particle_steps / started.elapsed().as_secs_f64().max(1e-9);
                bar.set_message(format!(
                    "t = {t:.3} s  M = {mass:.4} kg  Q = {q} kg/s  {rate:.2e} p-steps/s  {:?}",
                    self.state.phase
                ));
            }
        };
        bar.finish_and_clear();
        // An interrupted run keeps its phase: the summary says `finished: false` and
        // `silodem resume` continues from the checkpoint written here.
        let _ = interrupted;
        let (wall, ps) = self.save(started, particle_steps)?;
        let summary = self.write_outputs(wall, ps)?;
        Ok(summary)
    }

    /// Checkpoint with the wall time and particle-steps of this session folded in.
    fn save(&mut self, started: Instant, particle_steps: f64) -> Result<(f64, f64), RunError> {
        let wall = self.state.wall_time_s + started.elapsed().as_secs_f64();
        let ps = self.state.particle_steps + particle_steps;
        let saved = self.state.clone();
        self.state.wall_time_s = wall;
        self.state.particle_steps = ps;
        let result = self.write_checkpoint();
        self.state = saved;
        result.map(|_| (wall, ps))
    }
}

/// What `silodem plan` prints: what is modelled, the derived constants and the cost.
pub fn describe_plan(scene: &Scene, plan: &Plan) -> String {
    let m = plan.models;
    let t = plan.times;
    let c = &plan.config;
    let n = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
        scene.particles.count
    } else {
        scene.explicit_particles().map_or(0, |v| v.len())
    };
    let (r_lo, r_hi) = plan.radius_range;
    let sim = scene.fill.opening_time.unwrap_or(scene.fill.max_time) + scene.discharge.duration;
    let steps = (sim / c.dt).ceil();
    let yes = |b: bool| if b { "yes" } else { "no" };
    let mut s = String::new();
    s.push_str(&format!("scene: {}\n", scene.name));
    s.push_str(&format!(
        "particles: {n}, radius {:.4e}..{:.4e} m, material {}\n",
        r_lo, r_hi, scene.particles.material
    ));
    s.push_str(&format!(
        "silo: R_c = {} m, h = {} m, D = {} m ({:.2} d), rotation f = {} Hz{}\n",
        scene.silo.radius,
        scene.silo.height,
        scene.silo.orifice_diameter,
        scene.silo.orifice_diameter / (2.0 * r_hi),
        scene.rotation.frequency,
        if scene.rotation.during_fill {
            " (also during the fill)"
        } else {
            " (from the opening)"
        }
    ));
    s.push_str("modelled:\n");
    s.push_str(&format!(
        "  tangential springs and friction: {}\n",
        yes(m.tangential)
    ));
    s.push_str(&format!(
        "  rotation (torques, angular momentum): {}\n",
        yes(m.rotation)
    ));
    s.push_str(&format!(
        "  wall velocities: {} (the bottom rotates{})\n",
        yes(m.wall_velocity || scene.rotation.frequency != 0.0),
        if scene.rotation.frequency == 0.0 {
            ": no"
        } else {
            ""
        }
    ));
    s.push_str(&format!(
        "  orientation quaternions: {}\n",
        yes(m.orientation)
    ));
    s.push_str("derived:\n");
    s.push_str(&format!(
        "  impact velocity assumed: {:.3} m/s\n",
        c.impact_velocity
    ));
    s.push_str(&format!("  Hertz contact time t_H: {:.4e} s\n", t.hertz));
    s.push_str(&format!("  Rayleigh time t_R: {:.4e} s\n", t.rayleigh));
    s.push_str(&format!(
        "  dt = {:e} s; bound min(0.1 t_H, 0.2 t_R) = {:.4e} s; steps per contact ≈ {:.1}\n",
        c.dt,
        t.dt_max,
        t.hertz / c.dt
    ));
    s.push_str(&format!(
        "  fixed point: positions 2^-{} m (±2048 m), forces 2^-64 N, torques 2^-80 N·m\n",
        silodem_core::fixed::POS_BITS
    ));
    s.push_str(&format!("  Verlet skin: {:.4e} m\n", plan.skin));
    let bytes = n * plan.bytes_per_particle();
    s.push_str(&format!(
        "  memory for particle state: ≈ {:.1} MiB\n",
        bytes as f64 / 1048576.0
    ));
    s.push_str(&format!(
        "cost: at most {:.0} steps ({} s fill + {} s discharge) ≈ {:.3e} particle-steps\n",
        steps,
        scene.fill.max_time,
        scene.discharge.duration,
        steps * n as f64
    ));
    s.push_str(&format!(
        "  ≈ {:.0} s at 4e6 particle-steps/s (one core, measured on this kind of machine)\n",
        steps * n as f64 / 4e6
    ));
    if let Some(spec) = &scene.cg {
        match crate::cg::Sampler::new(scene, spec) {
            Ok(cg) => {
                let g = &cg.main;
                s.push_str(&format!(
                    "coarse-graining: {} kernel, w = {:.4e} m (cut-off {:.4e} m), {} grid {:?} nodes, \
                     a sample every {} s from {} s after the opening{}; contact forces recorded: {}\n",
                    spec.kernel.name(),
                    cg.width,
                    crate::cg::Kernel::cutoff(&cg.kernel),
                    g.geometry.name(),
                    [g.n[0], g.n[1], g.n[2]],
                    spec.interval,
                    cg.start,
                    if spec.flowing_only {
                        ", flowing intervals only"
                    } else {
                        ""
                    },
                    if spec.contact_stress {
                        "at sample steps only (contact stress)"
                    } else {
                        "no"
                    }
                ));
            }
            Err(e) => s.push_str(&format!("coarse-graining: {e}\n")),
        }
    }
    s
}
