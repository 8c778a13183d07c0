//! `silodem run`: fill, settle, open, discharge — with M(t), Q, clogs, dumps, plots,
//! atomic checkpoints and resume.
//!
//! Everything the run needs to continue lives in the checkpoint (the kernel's state and,
//! in its extra section, this module's [`RunState`] as JSON), so `silodem resume DIR`
//! ends with the same state hash as an uninterrupted run.
//!
//! [`Run::advance`] steps the engine and, after each step, calls the stages below in
//! this order (`docs/architecture.md`, "After a step"; the golden runner test pins it):
//!
//! 1. **fill** ([`fill`]) — while filling: open the orifice when the bed has settled;
//! 2. **observe** ([`observer`]) — while discharging: each observer sees the state the
//!    step produced (the coarse-graining samples its fields);
//! 3. **outflow** ([`outflow`]) — remove the particles below the orifice, log their
//!    exits, recycle them or stop measuring Q;
//! 4. **observe exits** — each observer learns the step's exits;
//! 5. **mass curve and end** ([`outflow`]) — M(t) samples, then the end reason;
//! 6. **outputs** ([`outputs`]) — checkpoint, then particle dump (every phase);
//! 7. **progress** ([`progress`]) — the progress bar.
//!
//! At the end of a session: a checkpoint, the observers' data, `summary.json`,
//! `discharge.csv`, and then the figures (the observers' and [`plot`]'s). [`plan`] compiles a scene and describes it.

pub mod cg_dumps;
pub mod error;
pub mod fill;
pub mod observer;
pub mod outflow;
pub mod outputs;
pub mod plan;
pub mod plot;
mod progress;
pub mod slice;

pub use error::{CheckpointCause, RunError};
pub use fill::insert_particles;
pub use observer::{observers_of, CgObserver, Observer};
pub use plan::{describe_plan, plan_scene};

use crate::engine::Engine;
use crate::flow::Exit;
use crate::io::{create_dir_all, read, read_to_string, write_atomically};
use crate::parallel::{Comm, Distributed};
use crate::scene::Scene;
use progress::Progress;
use serde::{Deserialize, Serialize};
use silodem_core::{Plan, World};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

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
pub struct MassSample {
    /// Simulated time, s.
    pub time: f64,
    /// Discharged mass, kg.
    pub mass: f64,
    /// Discharged particles.
    pub count: u64,
}

/// How the fill ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct FillOutcome {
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

/// An opening the fill decided on but has not done: a settled bed saved for branching
/// (`Run::settle_bed`); the run that continues from it opens first thing.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PendingOpening {
    /// Whether the kinetic-energy threshold was reached.
    pub settled: bool,
    /// Mean kinetic energy per particle when the fill decided, J.
    pub mean_kinetic_energy_j: f64,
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
    pub fill: Option<FillOutcome>,
    /// Exit events.
    pub exits: Vec<Exit>,
    /// M(t) samples.
    pub samples: Vec<MassSample>,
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
    /// A bed waiting at its opening (only in beds; absent from every other run's state,
    /// so their checkpoints and run hashes are unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub opening: Option<PendingOpening>,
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
    pub fill: Option<FillOutcome>,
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
    /// With `discharge.until_end`: the criterion of a permanent clog (no particle out
    /// for this long), s; `clogged` then means the run ended in one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub permanent_clog_time_s: Option<f64>,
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
    /// Final state hash (hex): the kernel's particle state.
    pub state_hash: String,
    /// Hash of the whole run's state (hex): the kernel's state hash, the walls' runtime
    /// state (plug, rotation schedule) and the runner's state (exits, M(t) samples,
    /// recycling and fill records, coarse-graining sums; not the wall-clock time, how
    /// the run was split into sessions or which particle dumps it wrote). Equal runs have
    /// equal run hashes.
    #[serde(default)]
    pub run_hash: String,
    /// Domains of the last session and their particle counts at the end.
    pub domains: Vec<usize>,
}

/// Add a byte string to a hash: its length, then little-endian 8-byte words (the last
/// one padded with zeros).
pub(crate) fn hash_bytes(h: &mut silodem_core::hash::StateHasher, bytes: &[u8]) {
    h.word(bytes.len() as u64);
    for chunk in bytes.chunks(8) {
        let mut w = [0u8; 8];
        w[..chunk.len()].copy_from_slice(chunk);
        h.word(u64::from_le_bytes(w));
    }
}

/// The world and runner state of a checkpoint image `bytes` read from `path`.
fn restore_checkpoint(
    plan: Plan,
    bytes: &[u8],
    path: &Path,
) -> Result<(World, RunState), RunError> {
    let (world, extra) = World::restore(plan, bytes).map_err(|e| RunError::Checkpoint {
        path: path.to_path_buf(),
        cause: CheckpointCause::Image(e),
    })?;
    Ok((world, runner_state(&extra, path)?))
}

/// The runner's state from a checkpoint's extra bytes (`path`: the image, for errors).
fn runner_state(extra: &[u8], path: &Path) -> Result<RunState, RunError> {
    serde_json::from_slice(extra).map_err(|e| RunError::Checkpoint {
        path: path.to_path_buf(),
        cause: CheckpointCause::RunnerState(e),
    })
}

/// The file a CSV particle list is copied to in a run folder ([`saved_scene`]).
const PARTICLES_COPY: &str = "particles_input.csv";

/// The file mesh k's STL is copied to in a run folder ([`saved_scene`]).
fn mesh_copy(k: usize) -> String {
    format!("mesh_{k}.stl")
}

/// The text a run of `scene` (from the TOML `source`) saves as its `scene.toml`: the
/// source, or, for a scene naming a CSV particle list or STL meshes, the scene pointing
/// at the copies of those files in the run folder (whatever the path they were read
/// from).
pub fn saved_scene(scene: &Scene, source: &str) -> String {
    if scene.particles.csv.is_none() && scene.mesh_files().next().is_none() {
        return source.to_string();
    }
    let mut saved = scene.clone();
    if saved.particles.csv.is_some() {
        saved.particles.csv = Some(PARTICLES_COPY.into());
    }
    for (k, stl) in saved.mesh_files_mut().enumerate() {
        *stl = mesh_copy(k);
    }
    saved.to_toml()
}

/// Write `scene.toml` into the run folder `dir` (created). The folder must be
/// self-contained for `resume`: a CSV particle list and the STL meshes are copied next
/// to the scene and the saved scene points at the copies ([`saved_scene`]).
fn save_scene(scene: &Scene, source: &str, dir: &Path) -> Result<(), RunError> {
    create_dir_all(dir)?;
    let copies = scene
        .particles
        .csv
        .iter()
        .map(|csv| (csv.clone(), PARTICLES_COPY.to_string()))
        .chain(
            scene
                .mesh_files()
                .enumerate()
                .map(|(k, stl)| (stl.clone(), mesh_copy(k))),
        );
    for (from, to) in copies {
        let copy = dir.join(to);
        // Resuming in place reads the copy itself.
        if Path::new(&from) != copy {
            std::fs::copy(&from, &copy).map_err(crate::io::at(&copy))?;
        }
    }
    write_atomically(
        &dir.join("scene.toml"),
        saved_scene(scene, source).as_bytes(),
    )?;
    Ok(())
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

/// Called with each M(t) sample as the run takes it ([`Run::on_sample`]); returning
/// `false` stops the run after that step, resumably, as a Ctrl-C does.
pub type SampleHook = Box<dyn FnMut(&MassSample) -> bool + Send>;

/// A run in progress: the world, the runner state and where outputs go.
pub struct Run {
    /// The scene.
    pub scene: Scene,
    /// Output folder.
    pub dir: PathBuf,
    /// The engine (serial or decomposed).
    pub engine: Engine,
    /// Runner state.
    pub state: RunState,
    /// The observers the scene asks for (the coarse-graining with a `[cg]` table).
    observers: Vec<Box<dyn Observer>>,
    /// Whether the engine records contact forces now (for a coming observer sample or
    /// dump).
    recording: bool,
    /// Whether the observers asked for this recording (what they are told: a dump's
    /// recording does not make their samples complete, so they see what they would
    /// without dumps).
    observers_recording: bool,
    /// The VTK time series written so far.
    series: outputs::Series,
    /// Stop when the fill decides to open, without opening (a bed for branching).
    until_opening: bool,
    /// Whether this process writes the run's files (false on MPI ranks other than 0,
    /// which compute the same run in lock-step).
    writes: bool,
    /// Told each M(t) sample ([`Run::on_sample`]).
    sample_hook: Option<SampleHook>,
    /// The sample hook asked to stop.
    hook_stop: bool,
    /// Record contact forces in every step, whatever the observers want
    /// ([`Run::keep_contact_records`]).
    keep_contacts: bool,
    /// Where the discharge takes particles out (`Scene::outlets`).
    outlets: Vec<crate::scene::OutletRegion>,
}

impl Run {
    /// The run hash of [`Summary::run_hash`].
    pub fn run_hash(&self) -> u64 {
        let mut h = silodem_core::hash::StateHasher::new();
        h.word(self.engine.state_hash());
        // Every domain holds the same walls: read them from the first (no gather).
        for wall in self.engine.worlds()[0].walls() {
            h.word(wall.shape.plugged() as u64);
            match wall.rotation {
                None => h.word(0),
                Some(silodem_core::FrequencySchedule::Constant(f)) => {
                    h.word(1);
                    h.f64(f);
                }
                Some(silodem_core::FrequencySchedule::Step { start, frequency }) => {
                    h.word(2);
                    h.f64(start);
                    h.f64(frequency);
                }
                Some(silodem_core::FrequencySchedule::Ramp {
                    start,
                    end,
                    frequency,
                }) => {
                    h.word(3);
                    h.f64(start);
                    h.f64(end);
                    h.f64(frequency);
                }
            }
            // A translation, where a wall has one (nothing for the others: the run
            // hashes of scenes without one are those of earlier builds).
            match wall.translation {
                None => {}
                Some(silodem_core::Translation::Linear {
                    velocity,
                    start,
                    stop,
                }) => {
                    h.word(4);
                    for x in velocity.into_iter().chain([start, stop]) {
                        h.f64(x);
                    }
                }
                Some(silodem_core::Translation::Vibration {
                    amplitude,
                    frequency,
                    direction,
                    start,
                    stop,
                }) => {
                    h.word(5);
                    for x in [amplitude, frequency]
                        .into_iter()
                        .chain(direction)
                        .chain([start, stop])
                    {
                        h.f64(x);
                    }
                }
            }
            // A removal time, where a wall has one (as the translation).
            if let Some(at) = wall.removal {
                h.word(6);
                h.f64(at);
            }
        }
        // The runner's state as the checkpoint stores it (JSON: shortest round-trip
        // decimals, the same text on every platform), less what depends on the clock
        // or on where sessions were split, and the dump counter (dumps are outputs: a
        // run with them is the run without them).
        let mut state = self.state.clone();
        state.wall_time_s = 0.0;
        state.particle_steps = 0.0;
        state.next_dump = 0;
        let bytes = serde_json::to_vec(&state).expect("the runner state serialises");
        hash_bytes(&mut h, &bytes);
        h.finish()
    }

    /// Start a new run of `scene` (its TOML `source` is copied into `dir`).
    pub fn start(scene: Scene, source: &str, dir: &Path) -> Result<Run, RunError> {
        Run::start_writing(scene, source, dir, true)
    }

    /// [`Run::start`], writing the run's files only when `writes` (on one MPI rank of
    /// several: the others compute the same run and write nothing).
    pub fn start_writing(
        scene: Scene,
        source: &str,
        dir: &Path,
        writes: bool,
    ) -> Result<Run, RunError> {
        let plan = plan_scene(&scene, source)?;
        let particles = if scene.particles.list.is_empty() && scene.particles.csv.is_none() {
            insert_particles(&scene)?
        } else {
            scene.explicit_particles()?
        };
        let world = World::new(plan, &particles)?;
        if writes {
            save_scene(&scene, source, dir)?;
        }
        let state = RunState {
            cg: None,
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
            opening: None,
        };
        Run::assemble(scene, dir, world, state, writes)
    }

    /// A serial run of `scene` in `dir` from `world` and `state`, with the scene's
    /// observers attached to the state.
    fn assemble(
        scene: Scene,
        dir: &Path,
        world: World,
        mut state: RunState,
        writes: bool,
    ) -> Result<Run, RunError> {
        let observers = observers_of(&scene, dir)?;
        for o in &observers {
            o.attach(&mut state);
        }
        let outlets = scene.outlets()?;
        Ok(Run {
            outlets,
            scene,
            dir: dir.to_path_buf(),
            engine: Engine::Serial(world),
            state,
            observers,
            recording: false,
            observers_recording: false,
            series: outputs::Series::default(),
            until_opening: false,
            writes,
            sample_hook: None,
            hook_stop: false,
            keep_contacts: false,
        })
    }

    /// Start a run of `scene` from the bed settled in `bed_dir` by [`Run::settle_bed`]
    /// for its fill scene: it opens where the bed's fill decided to and ends with the
    /// same state hash and run hash as the run done alone. The bed's scene must be the
    /// run's fill scene, and the bed's kernel image the run's configuration with only
    /// the orifice (closed by the plug) different: the kernel restores it for the run's
    /// configuration (`World::restore_behind_plugs`). The bed's particle dumps are copied
    /// into `dir`.
    pub fn branch(bed_dir: &Path, scene: Scene, source: &str, dir: &Path) -> Result<Run, RunError> {
        let plan = plan_scene(&scene, source)?;
        let mut fill = scene.fill_scene();
        if fill.particles.csv.is_some() {
            // The bed keeps its own copy of the list (`save_scene`); the key hashed its rows.
            fill.particles.csv = Some(PARTICLES_COPY.into());
        }
        // So do the meshes; the key hashed their triangles.
        for (k, stl) in fill.mesh_files_mut().enumerate() {
            *stl = mesh_copy(k);
        }
        let bed_scene_path = bed_dir.join("scene.toml");
        let bed_scene = Scene::parse(&read_to_string(&bed_scene_path)?).map_err(|source| {
            RunError::SceneFile {
                path: bed_scene_path.clone(),
                source,
            }
        })?;
        let path = bed_dir.join("checkpoint.bin");
        let mismatch = || RunError::Bed {
            dir: bed_dir.to_path_buf(),
            problem: "it was settled for another fill",
        };
        if bed_scene != fill {
            return Err(mismatch());
        }
        let bytes = read(&path)?;
        // The bed's configuration: the run's with the fill scene's orifice, which the
        // plug hid while it settled (the kernel checks that nothing else differs).
        let mut as_bed = plan.config.clone();
        match &mut as_bed.walls[fill.bottom_wall()].shape {
            silodem_core::WallShape::Bottom(b) => {
                b.orifice_diameter = fill.silo.orifice_diameter;
                b.orifice_offset = fill.silo.orifice_offset;
            }
            silodem_core::WallShape::HolePlate(p) => *p = fill.silo.bin_bottom(p.plugged),
            _ => {}
        }
        let (world, extra) = match World::restore_behind_plugs(plan, &as_bed, &bytes) {
            Err(silodem_core::checkpoint::CheckpointError::SceneMismatch) => return Err(mismatch()),
            other => other.map_err(|e| RunError::Checkpoint {
                path: path.clone(),
                cause: CheckpointCause::Image(e),
            })?,
        };
        let state = runner_state(&extra, &path)?;
        if state.phase != Phase::Fill || state.opening.is_none() {
            return Err(RunError::Bed {
                dir: bed_dir.to_path_buf(),
                problem: "its fill has not reached the opening",
            });
        }
        save_scene(&scene, source, dir)?;
        let t = world.time();
        let mut series = outputs::Series::default();
        if scene.output.dump_interval > 0.0 {
            for k in 0..state.next_dump {
                for fmt in &scene.output.dump_formats {
                    let name = format!("particles_{k:06}.{fmt}");
                    let to = dir.join(&name);
                    std::fs::copy(bed_dir.join(&name), &to).map_err(crate::io::at(&to))?;
                    let contacts = bed_dir.join(format!("contacts_{k:06}.csv"));
                    if fmt == "csv" && contacts.exists() {
                        let to = dir.join(contacts.file_name().expect("a file name"));
                        std::fs::copy(&contacts, &to).map_err(crate::io::at(&to))?;
                    }
                }
            }
            // The bed's VTK series and the files they list.
            series = outputs::Series::load(bed_dir, t)?;
            for file in series.files() {
                let to = dir.join(file);
                std::fs::copy(bed_dir.join(file), &to).map_err(crate::io::at(&to))?;
            }
            series.write(dir)?;
        }
        let mut run = Run::assemble(scene, dir, world, state, true)?;
        run.series = series;
        Ok(run)
    }

    /// Continue the run saved in `dir` (its `scene.toml` and `checkpoint.bin`).
    pub fn resume(dir: &Path) -> Result<Run, RunError> {
        let source = read_to_string(&dir.join("scene.toml"))?;
        // The copies of the scene's files lie beside it (`save_scene`).
        let scene = Scene::parse_in(&source, dir)?;
        let plan = plan_scene(&scene, &source)?;
        let path = dir.join("checkpoint.bin");
        let bytes = read(&path)?;
        let (world, state) = restore_checkpoint(plan, &bytes, &path)?;
        let series = outputs::Series::load(dir, world.time())?;
        let mut run = Run::assemble(scene, dir, world, state, true)?;
        run.series = series;
        Ok(run)
    }

    /// Keep a slice frame every `frame_interval` s of the discharge from now on and write
    /// them as `plots/slice.gif` at the end of the session (`silodem run --animate`).
    /// Results do not change (an observer, rule 9).
    pub fn animate(&mut self, frame_interval: f64) -> Result<(), RunError> {
        let animation = slice::Animation::new(&self.scene, frame_interval)?;
        self.observers.push(Box::new(animation));
        Ok(())
    }

    /// Tell the sample hook the samples taken since there were `taken`.
    fn tell_samples(&mut self, taken: usize) {
        if let Some(hook) = self.sample_hook.as_mut() {
            for s in &self.state.samples[taken..] {
                self.hook_stop |= !hook(s);
            }
        }
    }

    /// Call `hook` with each M(t) sample as it is taken, from now on (`None`: no hook).
    /// When it returns `false` the run stops after that step, resumably, as a Ctrl-C
    /// does. Results do not change.
    pub fn on_sample(&mut self, hook: Option<SampleHook>) {
        self.sample_hook = hook;
    }

    /// Record the contact forces of every step from now on (`true`), so that
    /// [`Engine::contact_records`] lists the contacts of the last step, or only when an
    /// observer needs them (`false`). Results do not change.
    pub fn keep_contact_records(&mut self, on: bool) {
        self.keep_contacts = on;
    }

    /// Run on `n` domains from now on (1: serial). Results do not change.
    pub fn set_domains(&mut self, n: usize) {
        let world = self.take_world();
        self.engine = Engine::new(world, n);
        // The new engine records nothing until asked.
        self.recording = false;
        self.observers_recording = false;
    }

    /// Run as rank `rank` of the processes `comm` connects, one domain each, from now on
    /// (every rank calls it on the same run, and then advances it in lock-step; only
    /// rank 0 writes files). Results do not change. Refused for scenes whose observers
    /// read the particles of every domain (the coarse-graining, `[cg]`).
    pub fn set_ranks(&mut self, comm: Box<dyn Comm>, rank: usize) -> Result<(), RunError> {
        Run::check_ranks(&self.scene)?;
        let world = self.take_world();
        self.engine = Engine::Distributed(Distributed::new(&world, comm, rank));
        self.recording = false;
        self.observers_recording = false;
        self.writes = rank == 0;
        Ok(())
    }

    /// Whether `scene` can run on MPI ranks: not with a `[cg]` table, whose sampler reads
    /// the particles and contacts of every domain of one process.
    pub fn check_ranks(scene: &Scene) -> Result<(), RunError> {
        match scene.cg {
            Some(_) => Err(RunError::Scene(crate::scene::SceneError::unlocated(
                "cg: a [cg] table is not supported on MPI ranks (its fields are sampled from \
                 every domain of one process): run it serially or with --domains",
            ))),
            None => Ok(()),
        }
    }

    /// The whole state as one world, leaving a placeholder in the engine (a collective
    /// over processes).
    fn take_world(&mut self) -> World {
        let placeholder = Engine::Serial(self.engine.empty_like());
        match std::mem::replace(&mut self.engine, placeholder) {
            Engine::Serial(w) => w,
            Engine::Parallel(d) => d.gather(),
            Engine::Distributed(d) => d.gather(),
        }
    }

    /// Whether this process writes the run's files.
    pub fn writes(&self) -> bool {
        self.writes
    }

    /// Step until the run is done or stopped; write checkpoints, dumps and outputs.
    /// After each step the stages run in the order of the module documentation.
    pub fn advance(&mut self, opts: &RunOptions) -> Result<Summary, RunError> {
        let (wall, ps) = self.step_until_stop(opts)?;
        self.write_outputs(wall, ps)
    }

    /// The stepping loop of [`Run::advance`], ending with the checkpoint; returns the
    /// run's wall-clock seconds and particle-steps over all sessions.
    fn step_until_stop(&mut self, opts: &RunOptions) -> Result<(f64, f64), RunError> {
        crate::fpenv::check_float_environment()?;
        let started = Instant::now();
        let steps_at_start = self.engine.steps();
        let mut particle_steps = 0.0f64;
        let mut progress = Progress::new(opts.quiet);
        let fall_time = (2.0 * self.scene.fill_height().unwrap_or(self.scene.silo.height)
            / crate::maths::max(self.scene.gravity, 1e-9))
        .sqrt();
        let mut removed = Vec::new();
        self.hook_stop = false;
        if !self.until_opening {
            if let Some(p) = self.state.opening.take() {
                // Branched from a bed: the opening its fill decided on, then the rest
                // of that step's stages, as the run done alone does them.
                // Its contacts were not recorded (the bed's step is not
                // repeated): the opening's dump holds none.
                self.open(p.settled, p.mean_kinetic_energy_j)?;
                self.outputs_stage(self.engine.time(), started, 0.0, false, true)?;
            }
        }
        if self.state.next_dump == 0 && self.scene.output.dump_interval > 0.0 {
            // Before the first force evaluation: no contacts, forces zero.
            self.write_dump("000000", false)?;
            self.state.next_dump = 1;
        }
        // An interrupted run keeps its phase: the summary says `finished: false` and
        // `silodem resume` continues from the checkpoint written below.
        while !self.stops(opts, steps_at_start) {
            self.prepare_contact_recording();
            particle_steps += self.engine.len() as f64;
            self.engine.step()?;
            // Recording is set before the step and kept by a domain refresh.
            let records_complete = self.observers_recording;
            let records = self.recording;
            let t = self.engine.time();
            let filling = self.state.phase == Phase::Fill;
            match self.state.phase {
                Phase::Fill => {
                    let taken = self.state.samples.len();
                    self.fill_stage(t, fall_time)?;
                    // The opening's step takes the first M(t) sample.
                    self.tell_samples(taken);
                    if self.state.opening.is_some() {
                        // A bed: saved as it is when the fill decides to open.
                        break;
                    }
                }
                Phase::Discharge => {
                    for o in &self.observers {
                        o.after_step(&mut self.state, &self.engine, records_complete);
                    }
                    self.outflow_stage(t, &mut removed)?;
                    for o in &self.observers {
                        o.after_exits(&self.scene, &mut self.state);
                    }
                    let taken = self.state.samples.len();
                    self.mass_curve_and_end_stage(t);
                    self.tell_samples(taken);
                }
                Phase::Done => {}
            }
            let opened = filling && self.state.phase != Phase::Fill;
            self.outputs_stage(t, started, particle_steps, records, opened)?;
            progress.update(self, t, particle_steps, started);
        }
        progress.finish();
        self.save(started, particle_steps)
    }

    /// Fill until the fill decides to open, and stop there without opening: the
    /// checkpoint is then a bed every run with the same fill scene can start from
    /// ([`Run::branch`]). Resumable like any run; writes only `checkpoint.bin`.
    /// Returns the fill's wall-clock seconds and particle-steps (all sessions) once the
    /// bed is ready, `None` when stopped before the opening.
    pub fn settle_bed(&mut self, opts: &RunOptions) -> Result<Option<(f64, f64)>, RunError> {
        self.until_opening = true;
        let result = self.step_until_stop(opts);
        self.until_opening = false;
        let cost = result?;
        Ok(self.state.opening.is_some().then_some(cost))
    }

    /// Whether to stop before the next step: done, asked to stop, or out of steps. Over
    /// processes a stop asked on one rank (its Ctrl-C flag) is told to the others in the
    /// next step, and all stop after that same step.
    fn stops(&mut self, opts: &RunOptions, steps_at_start: u64) -> bool {
        let asked = self.hook_stop || opts.stop.is_some_and(|s| s.load(Ordering::Relaxed));
        let stopped = match &mut self.engine {
            Engine::Distributed(d) => {
                if asked {
                    d.ask_stop();
                }
                d.stop_agreed()
            }
            _ => asked,
        };
        self.state.phase == Phase::Done
            || (self.until_opening && self.state.opening.is_some())
            || stopped
            || opts
                .max_steps
                .is_some_and(|m| self.engine.steps() - steps_at_start >= m)
    }

    /// Turn contact recording on for the coming step when an observer needs contact
    /// forces at its end or a dump its contacts, off otherwise.
    fn prepare_contact_recording(&mut self) {
        let next = self.engine.time() + self.scene.time.dt;
        let observers = self
            .observers
            .iter()
            .any(|o| o.wants_contacts(&self.state, next));
        // The dump's test at the time the step will end, exactly as stage 6 computes it.
        let end = (self.engine.steps() + 1) as f64 * self.scene.time.dt;
        let want = observers || self.keep_contacts || self.dump_wants_contacts(end);
        if want != self.recording {
            self.engine.set_record_contacts(want);
            self.recording = want;
        }
        self.observers_recording = observers;
    }

    /// The summary of the run so far.
    pub fn summary(&self, wall: f64, particle_steps: f64) -> Summary {
        let q = self.flow();
        let (mass, count) = self.discharged();
        let permanent = q.clogs.iter().find(|c| c.permanent);
        let d = &self.scene.discharge;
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
            clogged: if d.until_end {
                self.state.end_reason.as_deref() == Some("clogged")
            } else {
                self.state.phase != Phase::Fill
                    && permanent.is_some()
                    && self.particles_over_orifice()
            },
            clog_time_s: permanent.map(|c| c.start),
            permanent_clog_time_s: d.permanent_clog_time.filter(|_| d.until_end),
            clogs: q.clogs.clone(),
            discharged_mass_kg: mass,
            discharged_count: count,
            recycled_count: self.state.recycled,
            end_reason: self.state.end_reason.clone(),
            finished: self.state.phase == Phase::Done,
            state_hash: format!("{:016x}", self.engine.state_hash()),
            run_hash: format!("{:016x}", self.run_hash()),
            domains: self.engine.balance(),
        }
    }
}
