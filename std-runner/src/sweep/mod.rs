//! `silodem sweep SWEEP.toml`: a grid of runs over any scene fields (orifice, rotation,
//! seed, ...), several at once, each in its own folder, resumable: a finished run is
//! never redone, an interrupted one continues from its checkpoint, and a killed sweep
//! loses no finished run. The results table is rebuilt from the run folders. Runs that
//! share a fill start from one bed settled once in `beds/KEY/` ([`run_jobs`]).
//!
//! ```toml
//! name = "scaled"
//! base = "default"                 # a preset or a scene file (relative to this file)
//! parallel = 2                     # runs at once (default: the cores)
//! [grid]
//! "silo.orifice_diameter" = [0.0116, 0.0174]
//! "rotation.frequency" = [0.0, 1.0]
//! seed = [1, 2]
//! ```

pub mod claims;
pub mod data;
pub mod error;
pub mod figures;
pub mod fits;
pub mod report;
pub mod shard;
pub mod table;

pub use error::SweepError;
pub use shard::Shard;
pub use table::Table;

use crate::io::write_atomically;
use crate::run::fill::fill_key;
use crate::run::{Run, RunError, RunOptions, Summary};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// A sweep file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Name of the sweep.
    pub name: String,
    /// Base scene: a preset name or a path relative to the sweep file.
    pub base: String,
    /// Runs at once (default: the cores).
    #[serde(default)]
    pub parallel: Option<usize>,
    /// Scene fields (dotted paths) and the values each takes; the runs are their product.
    pub grid: BTreeMap<String, Vec<toml::Value>>,
}

/// One run of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// Folder name (from the values, stable across restarts).
    pub name: String,
    /// (field, value) pairs.
    pub values: Vec<(String, toml::Value)>,
    /// The scene TOML of this run.
    pub scene_toml: String,
}

/// What a sweep call did.
#[derive(Clone, Debug, Default)]
pub struct SweepOutcome {
    /// Runs started from scratch or resumed, and finished now.
    pub ran: Vec<String>,
    /// Runs already finished before (not redone).
    pub skipped: Vec<String>,
    /// Runs left unfinished (stopped).
    pub unfinished: Vec<String>,
    /// The shared fills (beds) and the fill time they saved.
    pub fill: FillSharing,
}

fn set_path(value: &mut toml::Value, path: &str, v: toml::Value) -> Result<(), SweepError> {
    let mut cur = value;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let table = cur.as_table_mut().ok_or_else(|| {
            SweepError::Grid(format!("grid field {path}: {part} is not inside a table"))
        })?;
        if k + 1 == parts.len() {
            table.insert(part.to_string(), v);
            return Ok(());
        }
        cur = table.get_mut(*part).ok_or_else(|| {
            SweepError::Grid(format!("grid field {path}: the scene has no table {part}"))
        })?;
    }
    Ok(())
}

/// Each value at the dotted `path` of a TOML document: one, or one per element where a
/// part of the path names an array of tables (`meshes.stl`), or none.
fn each_at_path_mut(value: &mut toml::Value, path: &str, f: &mut dyn FnMut(&mut toml::Value)) {
    match path.split_once('.') {
        _ if value.is_array() => {
            for v in value.as_array_mut().into_iter().flatten() {
                each_at_path_mut(v, path, f);
            }
        }
        None => {
            if let Some(v) = value.as_table_mut().and_then(|t| t.get_mut(path)) {
                f(v);
            }
        }
        Some((head, rest)) => {
            if let Some(v) = value.as_table_mut().and_then(|t| t.get_mut(head)) {
                each_at_path_mut(v, rest, f);
            }
        }
    }
}

/// A file field's relative path (a string) resolved against `dir` ([`scene::resolve_path`](crate::scene::resolve_path)).
fn resolve_file(value: &mut toml::Value, dir: &Path) {
    if let toml::Value::String(path) = value {
        *path = crate::scene::resolve_path(dir, path);
    }
}

/// A grid value as `results.csv` holds it (one cell): a string's text, any other
/// value's TOML (`0.0116`, `true`, `[0.005, 0.0]`).
pub fn cell(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// A grid value in a run folder's name: a string's text, a number or boolean as the
/// sweep file's TOML writes it (`0.0116`, `1e-5`), an array's elements joined by `x`
/// (`[0.005, 0.0]` → `0.005x0.0`). Any character outside `[A-Za-z0-9._=-]` becomes
/// `-`, and such a lossy label ends in `-` and eight hex digits of a hash of the value,
/// so values that differ only there keep apart.
fn label(value: &toml::Value) -> String {
    let raw = match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Array(items) => items.iter().map(label).collect::<Vec<_>>().join("x"),
        other => other.to_string(),
    };
    let clean: String = raw
        .chars()
        .map(|c| if name_char(c) { c } else { '-' })
        .collect();
    if clean == raw {
        clean
    } else {
        format!("{clean}-{:08x}", text_hash(&value.to_string()) >> 32)
    }
}

/// Whether `c` may appear in a run folder's name.
fn name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '=' | '-')
}

/// A hash of a text (the kernel's state hasher over its bytes): the same on every
/// platform, so folder names are too.
fn text_hash(text: &str) -> u64 {
    let mut h = silodem_core::hash::StateHasher::new();
    crate::run::hash_bytes(&mut h, text.as_bytes());
    h.finish()
}

/// The longest run folder name, bytes (file systems allow 255).
const MAX_NAME: usize = 160;

/// The run folder name of a grid point: `FIELD=LABEL` per grid field joined by `_`
/// (`f=1.0_seed=2_D=0.0116`; [`label`]), `base` for an empty grid. A name longer than
/// [`MAX_NAME`] keeps its start and ends in `-` and sixteen hex digits of a hash of the
/// grid point.
fn folder_name(values: &[(String, toml::Value)]) -> String {
    let name = values
        .iter()
        .map(|(f, v)| format!("{}={}", short(f), label(v)))
        .collect::<Vec<_>>()
        .join("_");
    if name.is_empty() {
        return "base".into();
    }
    if name.len() <= MAX_NAME {
        return name;
    }
    let point: String = values.iter().map(|(f, v)| format!("{f}={v};")).collect();
    format!("{}-{:016x}", &name[..MAX_NAME - 17], text_hash(&point))
}

/// `name`, or, when `taken` says a job has it already (two grid points whose labels are
/// one text: the string `"1"` and the integer 1, a value given twice), `name` with the
/// first suffix `-2`, `-3`, … that no job has. The jobs are made in grid order, so a grid
/// gives the same names on every start (and a resumed sweep finds its folders).
fn unique_name(name: String, taken: impl Fn(&str) -> bool) -> String {
    if !taken(&name) {
        return name;
    }
    (2u64..)
        .map(|k| format!("{name}-{k}"))
        .find(|n| !taken(n))
        .expect("some suffix is free")
}

fn short(path: &str) -> String {
    match path {
        "silo.orifice_diameter" => "D".into(),
        "rotation.frequency" => "f".into(),
        other => other.rsplit('.').next().unwrap_or(other).to_string(),
    }
}

/// The jobs of a sweep: the product of the grid's values applied to the base scene,
/// each validated like a scene file. Relative paths of file fields
/// ([`FILE_FIELDS`](crate::scene::FILE_FIELDS)) resolve against the folder of the file
/// that names them: the base scene's for its own, `sweep_dir` (the sweep file's) for a
/// grid value; so a sweep runs the same from any current directory. Two grid points
/// never share a run folder ([`unique_name`]).
pub fn jobs(spec: &SweepSpec, sweep_dir: &Path) -> Result<Vec<Job>, SweepError> {
    let (base_text, base_dir) = match crate::scene::preset(&spec.base) {
        Some(t) => (t.to_string(), sweep_dir.to_path_buf()),
        None => {
            let path = sweep_dir.join(&spec.base);
            let text = std::fs::read_to_string(&path).map_err(|source| SweepError::BaseScene {
                name: spec.base.clone(),
                source,
            })?;
            (text, path.parent().unwrap_or(Path::new("")).to_path_buf())
        }
    };
    let mut base: toml::Value = toml::from_str(&base_text).map_err(SweepError::BaseToml)?;
    for field in crate::scene::FILE_FIELDS {
        each_at_path_mut(&mut base, field, &mut |v| resolve_file(v, &base_dir));
    }
    let mut combos: Vec<Vec<(String, toml::Value)>> = vec![Vec::new()];
    for (field, values) in &spec.grid {
        if values.is_empty() {
            return Err(SweepError::Grid(format!(
                "grid field {field} has no values"
            )));
        }
        combos = combos
            .into_iter()
            .flat_map(|c| {
                values.iter().map(move |v| {
                    let mut c = c.clone();
                    c.push((field.clone(), v.clone()));
                    c
                })
            })
            .collect();
    }
    let mut out = Vec::new();
    for values in combos {
        let mut scene = base.clone();
        for (f, v) in &values {
            let mut v = v.clone();
            if crate::scene::FILE_FIELDS.contains(&f.as_str()) {
                resolve_file(&mut v, sweep_dir);
            }
            set_path(&mut scene, f, v)?;
        }
        let text = toml::to_string(&scene).map_err(SweepError::JobToml)?;
        let parsed = Scene::parse(&text)?;
        crate::run::plan_scene(&parsed, &text)?;
        let name = unique_name(folder_name(&values), |n| {
            out.iter().any(|j: &Job| j.name == n)
        });
        out.push(Job {
            name,
            values,
            scene_toml: text,
        });
    }
    Ok(out)
}

fn finished(dir: &Path) -> Option<Summary> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let s: Summary = serde_json::from_str(&text).ok()?;
    s.finished.then_some(s)
}

/// Options of a sweep.
#[derive(Default)]
pub struct SweepOptions<'a> {
    /// Runs at once (overrides the file).
    pub parallel: Option<usize>,
    /// Stop cleanly when set (runs in progress checkpoint and stay resumable).
    pub stop: Option<&'a AtomicBool>,
    /// Called with each run's name when it finishes.
    pub on_finished: Option<&'a (dyn Fn(&str) + Sync)>,
    /// No progress bar.
    pub quiet: bool,
    /// Run only this share of the grid ([`Shard`]; `results.csv` still has every run
    /// finished in `out`).
    pub shard: Option<Shard>,
}

/// Run (or continue) a sweep into `out`; then write `results.csv`.
pub fn run_sweep(
    spec: &SweepSpec,
    sweep_dir: &Path,
    out: &Path,
    opts: &SweepOptions,
) -> Result<SweepOutcome, SweepError> {
    let jobs = jobs(spec, sweep_dir)?;
    let mine = match opts.shard {
        Some(shard) => shard.select(&jobs),
        None => jobs.clone(),
    };
    // The table is written even when a run failed: finished runs are never lost.
    let report = run_jobs(&mine, out, spec.parallel, opts);
    write_results(&jobs, out)?;
    report
}

/// Fill once, branch many: the beds of a sweep and what they saved.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FillSharing {
    /// Beds ready (distinct fills that two runs or more of the grid share).
    pub beds: usize,
    /// Runs of the grid that start from those beds.
    pub branched: usize,
    /// Fill wall-clock time not spent: for each bed, (its runs − 1) × its fill time, s.
    pub saved_wall_s: f64,
    /// Particle-steps not computed, counted the same way.
    pub saved_particle_steps: f64,
}

/// `beds/KEY/bed.json`: written once a bed is ready (its `checkpoint.bin` stops where
/// the fill decided to open).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BedRecord {
    /// The fill key (`run::fill::fill_key`), hex.
    pub key: String,
    /// Wall-clock time of the fill (all sessions), s.
    pub fill_wall_time_s: f64,
    /// Particle-steps of the fill.
    pub fill_particle_steps: f64,
    /// The runs of the grid sharing it.
    pub runs: Vec<String>,
}

/// One piece of a sweep's work: settle the bed of a fill key (for job k), or run job k
/// in its folder.
enum Work<'a> {
    Bed(u64, usize),
    Job(usize, &'a Path),
}

/// Run `work` on each item, `workers` at once, until done or `stop` is set.
fn in_parallel<T: Sync>(
    items: &[T],
    workers: usize,
    stop: Option<&AtomicBool>,
    work: impl Fn(&T) + Sync,
) {
    let next = AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..workers.min(items.len().max(1)) {
            s.spawn(|| loop {
                if stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                    break;
                }
                let k = next.fetch_add(1, Ordering::SeqCst);
                let Some(item) = items.get(k) else { break };
                work(item);
            });
        }
    });
}

fn bed_record(dir: &Path) -> Option<BedRecord> {
    let text = std::fs::read_to_string(dir.join("bed.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Settle (or continue settling) the bed of `scene`'s fill in `dir`; write `bed.json`
/// when it is ready. Returns whether it is.
fn settle(
    scene: &Scene,
    key: u64,
    runs: Vec<String>,
    dir: &Path,
    stop: Option<&AtomicBool>,
) -> Result<bool, RunError> {
    let mut run = if dir.join("checkpoint.bin").exists() {
        Run::resume(dir)?
    } else {
        let fill = scene.fill_scene();
        let text = fill.to_toml();
        Run::start(fill, &text, dir)?
    };
    let opts = RunOptions {
        quiet: true,
        stop,
        max_steps: None,
    };
    let Some((wall, ps)) = run.settle_bed(&opts)? else {
        return Ok(false);
    };
    let record = BedRecord {
        key: format!("{key:016x}"),
        fill_wall_time_s: wall,
        fill_particle_steps: ps,
        runs,
    };
    let json = serde_json::to_string_pretty(&record).expect("bed record serialises");
    write_atomically(&dir.join("bed.json"), json.as_bytes())?;
    Ok(true)
}

/// Run (or continue) any list of jobs into `out/runs/NAME`, `parallel` at once (the
/// options' `parallel` wins; default: the cores). Finished runs are skipped, interrupted
/// ones resume from their checkpoints. Fill once, branch many: jobs with the same fill
/// (`run::fill::fill_key`) start from one bed settled in `out/beds/KEY/` (settled first,
/// with the jobs that need no bed beside them; resumable, kept), and end as they would
/// alone.
pub fn run_jobs(
    jobs: &[Job],
    out: &Path,
    parallel: Option<usize>,
    opts: &SweepOptions,
) -> Result<SweepOutcome, SweepError> {
    std::fs::create_dir_all(out.join("runs")).map_err(crate::io::at(out))?;
    let report = Mutex::new(SweepOutcome::default());
    let scenes: Vec<Scene> = jobs
        .iter()
        .map(|j| Scene::parse(&j.scene_toml))
        .collect::<Result<_, _>>()?;
    // A folder from another grid (same name, other scene) is never taken for this job;
    // it holds the scene as a run saves it (a CSV bed: pointing at its copy).
    for (j, scene) in jobs.iter().zip(&scenes) {
        let path = out.join("runs").join(&j.name).join("scene.toml");
        if let Ok(text) = std::fs::read_to_string(&path) {
            if text.trim() != crate::run::saved_scene(scene, &j.scene_toml).trim() {
                return Err(SweepError::ForeignFolder(path));
            }
        }
    }
    let mut groups: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (k, scene) in scenes.iter().enumerate() {
        groups.entry(fill_key(scene)?).or_default().push(k);
    }
    let bed_dir = |key: u64| out.join("beds").join(format!("{key:016x}"));
    // A fill two jobs share gets a bed (or one a bed already exists for).
    let mut bed_of: Vec<Option<u64>> = vec![None; jobs.len()];
    for (&key, members) in &groups {
        if members.len() > 1 || bed_record(&bed_dir(key)).is_some() {
            for &k in members {
                bed_of[k] = Some(key);
            }
        }
    }
    let todo: Vec<(usize, PathBuf)> = jobs
        .iter()
        .enumerate()
        .filter_map(|(k, j)| {
            let dir = out.join("runs").join(&j.name);
            if finished(&dir).is_some() {
                report.lock().expect("report").skipped.push(j.name.clone());
                None
            } else {
                Some((k, dir))
            }
        })
        .collect();
    let workers = opts
        .parallel
        .or(parallel)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let errors: Mutex<Vec<String>> = Mutex::new(Vec::new());

    // The beds the remaining jobs start from, settled first.
    let mut beds: Vec<(u64, usize)> = Vec::new();
    for (k, dir) in &todo {
        if let Some(key) = bed_of[*k] {
            let needed = !dir.join("checkpoint.bin").exists();
            if needed && bed_record(&bed_dir(key)).is_none() && !beds.iter().any(|b| b.0 == key) {
                beds.push((key, *k));
            }
        }
    }
    let bar = if opts.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::with_draw_target(
            Some(jobs.len() as u64),
            indicatif::ProgressDrawTarget::stderr(),
        )
    };
    bar.set_position((jobs.len() - todo.len()) as u64);
    let settle_bed = |key: u64, k: usize| {
        let runs = groups[&key].iter().map(|&m| jobs[m].name.clone()).collect();
        if let Err(e) = settle(&scenes[k], key, runs, &bed_dir(key), opts.stop) {
            errors
                .lock()
                .expect("errors")
                .push(format!("bed {key:016x} (for {}): {e}", jobs[k].name));
        }
    };
    let run_job = |k: usize, dir: &Path| {
        let job = &jobs[k];
        let outcome = (|| -> Result<bool, RunError> {
            let mut run = if dir.join("checkpoint.bin").exists() {
                Run::resume(dir)?
            } else if let Some(key) = bed_of[k] {
                let bed = bed_dir(key);
                if bed_record(&bed).is_none() {
                    // Its bed was stopped before the opening: left for the next session.
                    return Ok(false);
                }
                Run::branch(&bed, scenes[k].clone(), &job.scene_toml, dir)?
            } else {
                Run::start(scenes[k].clone(), &job.scene_toml, dir)?
            };
            let summary = run.advance(&RunOptions {
                quiet: true,
                stop: opts.stop,
                max_steps: None,
            })?;
            Ok(summary.finished)
        })();
        match outcome {
            Ok(true) => {
                report.lock().expect("report").ran.push(job.name.clone());
                bar.inc(1);
                if let Some(f) = opts.on_finished {
                    f(&job.name);
                }
            }
            Ok(false) => report
                .lock()
                .expect("report")
                .unfinished
                .push(job.name.clone()),
            Err(e) => errors
                .lock()
                .expect("errors")
                .push(format!("{}: {e}", job.name)),
        }
    };
    // First the beds, with the jobs that need none beside them (idle workers take
    // those), then the jobs that start from a bed settled now. A job whose bed is
    // already on disk (a resumed sweep) starts in the first round.
    let waits = |k: usize, dir: &Path| {
        bed_of[k].is_some_and(|key| beds.iter().any(|b| b.0 == key))
            && !dir.join("checkpoint.bin").exists()
    };
    let mut first: Vec<Work> = beds.iter().map(|&(key, k)| Work::Bed(key, k)).collect();
    first.extend(
        todo.iter()
            .filter(|(k, dir)| !waits(*k, dir))
            .map(|(k, dir)| Work::Job(*k, dir)),
    );
    let second: Vec<Work> = todo
        .iter()
        .filter(|(k, dir)| waits(*k, dir))
        .map(|(k, dir)| Work::Job(*k, dir))
        .collect();
    let work = |w: &Work| match *w {
        Work::Bed(key, k) => settle_bed(key, k),
        Work::Job(k, dir) => run_job(k, dir),
    };
    in_parallel(&first, workers, opts.stop, work);
    in_parallel(&second, workers, opts.stop, work);
    bar.finish_and_clear();
    let errors = errors.into_inner().expect("errors");
    if !errors.is_empty() {
        return Err(SweepError::RunsFailed(errors));
    }
    let mut report = report.into_inner().expect("report");
    for (k, _) in &todo {
        let name = &jobs[*k].name;
        if !report.ran.contains(name) && !report.unfinished.contains(name) {
            report.unfinished.push(name.clone());
        }
    }
    let mut shared: Vec<u64> = bed_of.iter().flatten().copied().collect();
    shared.sort_unstable();
    shared.dedup();
    for key in shared {
        if let Some(bed) = bed_record(&bed_dir(key)) {
            let users = groups[&key].len();
            report.fill.beds += 1;
            report.fill.branched += users;
            report.fill.saved_wall_s += (users - 1) as f64 * bed.fill_wall_time_s;
            report.fill.saved_particle_steps += (users - 1) as f64 * bed.fill_particle_steps;
        }
    }
    Ok(report)
}

/// The columns of `results.csv` after the grid fields (in this order).
pub const RESULT_COLUMNS: [&str; 19] = [
    "run",
    "flow_rate_kg_per_s",
    "flow_rate_ci95_kg_per_s",
    "flow_rate_particles_per_s",
    "clogged",
    "clog_time_s",
    "clogs",
    "discharged_count",
    "particles",
    "flow_rate_cg_kg_per_s",
    "flow_rate_cg_ci95_kg_per_s",
    "kinetic_pressure_orifice_pa",
    "kinetic_pressure_orifice_ci95_pa",
    "cg_samples",
    "volume_fraction_orifice_centre",
    "momentum_z_orifice_centre_kg_m2s",
    "velocity_z_orifice_centre_m_s",
    "state_hash",
    "permanent_clog_time_s",
];

/// `results.csv`: one row per finished run — its grid values (one cell each, [`cell`]),
/// then [`RESULT_COLUMNS`]: the run's folder, Q with its interval, clogging, the
/// coarse-grained Q_cg and ⟨p^k⟩ with their intervals, the orifice-centre values of φ,
/// P_z and V_z, the run's hash, and the permanent-clog criterion of runs to the end (cg
/// columns are empty for runs without a `[cg]` table, the last one for runs in a
/// window). `profiles.csv`: the orifice profiles of every run in one long table (grid
/// values, run, then the columns of each run's `fields/orifice_profile.csv`). Both are
/// written with quoting ([`Table`]) and read back with [`Table::read`].
pub fn write_results(jobs: &[Job], out: &Path) -> Result<(), SweepError> {
    let fields: Vec<String> = jobs
        .first()
        .map(|j| j.values.iter().map(|(f, _)| f.clone()).collect())
        .unwrap_or_default();
    let mut results = Table::new(
        fields
            .iter()
            .cloned()
            .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
            .collect(),
    );
    let mut profiles: Option<Table> = None;
    let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
    for j in jobs {
        let dir = out.join("runs").join(&j.name);
        let Some(s) = finished(&dir) else {
            continue;
        };
        let values: Vec<String> = j.values.iter().map(|(_, v)| cell(v)).collect();
        let profile = CsvTable::read(&dir.join("fields").join("orifice_profile.csv"));
        let centre = |col: &str| profile.as_ref().and_then(|p| p.first(col));
        let mut row = values.clone();
        row.extend([
            j.name.clone(),
            num(s.flow_rate_kg_per_s),
            num(s.flow_rate_ci95_kg_per_s),
            num(s.flow_rate_particles_per_s),
            s.clogged.to_string(),
            num(s.clog_time_s),
            s.clogs.len().to_string(),
            s.discharged_count.to_string(),
            s.particles.to_string(),
            num(s.flow_rate_cg_kg_per_s),
            num(s.flow_rate_cg_ci95_kg_per_s),
            num(s.kinetic_pressure_orifice_pa),
            num(s.kinetic_pressure_orifice_ci95_pa),
            s.cg_samples.map_or(String::new(), |n| n.to_string()),
            num(centre("volume_fraction")),
            num(centre("momentum_z_kg_m2s")),
            num(centre("velocity_z_m_s")),
            s.state_hash.clone(),
            num(s.permanent_clog_time_s),
        ]);
        results.rows.push(row);
        if let Some(p) = profile {
            let table = profiles.get_or_insert_with(|| {
                Table::new(
                    fields
                        .iter()
                        .cloned()
                        .chain(std::iter::once("run".to_string()))
                        .chain(p.columns.iter().cloned())
                        .collect(),
                )
            });
            for r in &p.rows {
                let mut row = values.clone();
                row.push(j.name.clone());
                row.extend(r.iter().map(|v| format!("{v}")));
                table.rows.push(row);
            }
        }
    }
    write_atomically(&out.join("results.csv"), results.to_csv().as_bytes())?;
    if let Some(p) = profiles {
        write_atomically(&out.join("profiles.csv"), p.to_csv().as_bytes())?;
    }
    Ok(())
}

/// A CSV cell of the field files: a number, or empty where the value is undefined
/// (a velocity where there is no mass), read as NaN.
pub fn parse_cell(x: &str) -> Option<f64> {
    if x.trim().is_empty() {
        Some(f64::NAN)
    } else {
        x.trim().parse().ok()
    }
}

/// A numeric CSV file a run writes (`fields/orifice_profile.csv`, `fields/fields.csv`,
/// `discharge.csv`): a header of column names, then rows of numbers (empty cells NaN).
#[derive(Clone, Debug, PartialEq)]
pub struct CsvTable {
    /// Column names (`r_m`, `r_over_Rc`, `volume_fraction`, ...).
    pub columns: Vec<String>,
    /// The rows, in file order (for a profile: from the axis outwards).
    pub rows: Vec<Vec<f64>>,
}

impl CsvTable {
    /// Read a table ([`Table::read`]); `None` when it is missing or malformed (a row of
    /// another width, a cell that is not a number).
    pub fn read(path: &Path) -> Option<Self> {
        let t = Table::read(path).ok()?;
        let rows = t
            .rows
            .iter()
            .map(|r| r.iter().map(|c| parse_cell(c)).collect())
            .collect::<Option<Vec<_>>>()?;
        Some(Self {
            columns: t.columns,
            rows,
        })
    }

    /// The values of one column, in row order.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }

    /// A column's value in the first row (for a profile: on the axis).
    pub fn first(&self, name: &str) -> Option<f64> {
        self.column(name)?.first().copied()
    }
}

/// Read a sweep file.
pub fn load(path: &Path) -> Result<SweepSpec, SweepError> {
    let text = crate::io::read_to_string(path)?;
    toml::from_str(&text).map_err(|source| SweepError::SweepFile {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_of(grid: &str) -> SweepSpec {
        toml::from_str(&format!("name = \"t\"\nbase = \"tiny\"\n[grid]\n{grid}")).unwrap()
    }

    fn names(grid: &str) -> Result<Vec<String>, SweepError> {
        let dir = std::env::temp_dir();
        Ok(jobs(&grid_of(grid), &dir)?
            .into_iter()
            .map(|j| j.name)
            .collect())
    }

    #[test]
    fn run_folders_are_named_in_a_portable_alphabet() {
        // Numbers keep the names they always had (committed sweeps resume into them).
        assert_eq!(
            names("\"rotation.frequency\" = [0.0, 0.3]\nseed = [1]\n\"silo.orifice_diameter\" = [0.012, 1e-2]")
                .unwrap(),
            [
                "f=0.0_seed=1_D=0.012",
                "f=0.0_seed=1_D=0.01",
                "f=0.3_seed=1_D=0.012",
                "f=0.3_seed=1_D=0.01"
            ]
        );
        // An array: its elements joined by x.
        assert_eq!(
            names("\"silo.orifice_offset\" = [[0.0, 0.0], [0.005, -0.001]]").unwrap(),
            ["orifice_offset=0.0x0.0", "orifice_offset=0.005x-0.001"]
        );
        // A string: as written where it can be, else - and a hash of the value.
        let n = names("name = [\"plain-name_1\", \"with space\", \"with/slash\", \"with space!\"]")
            .unwrap();
        assert_eq!(n[0], "name=plain-name_1");
        for (k, stem) in [
            (1, "name=with-space-"),
            (2, "name=with-slash-"),
            (3, "name=with-space--"),
        ] {
            assert!(
                n[k].starts_with(stem) && n[k].len() == stem.len() + 8,
                "{n:?}"
            );
        }
        for name in &n {
            assert!(name.chars().all(name_char), "{name}");
        }
        // Distinct values that clean to one text stay apart by their hashes.
        assert_ne!(n[1][n[1].len() - 8..], n[3][n[3].len() - 8..]);
        assert_ne!(label(&"a b".into()), label(&"a:b".into()));
        // A long name keeps its start and ends in a hash of the whole grid point.
        let long: Vec<String> = (0..40).map(|k| format!("{}.5", k)).collect();
        let n = names(&format!(
            "\"silo.orifice_offset\" = [[0.0, 0.0]]\nname = [\"{}\"]",
            long.join("")
        ))
        .unwrap();
        assert_eq!(n[0].len(), MAX_NAME, "{}", n[0]);
        assert!(n[0].starts_with("name=0.51.52.5"), "{}", n[0]);
    }

    #[test]
    fn two_grid_points_never_share_a_run_folder() {
        // A value given twice: the second point gets a suffix.
        assert_eq!(
            names("\"rotation.frequency\" = [0.0]\nseed = [1, 2, 1, 1]").unwrap(),
            [
                "f=0.0_seed=1",
                "f=0.0_seed=2",
                "f=0.0_seed=1-2",
                "f=0.0_seed=1-3"
            ]
        );
        // Two values whose labels are one text (a string and an integer; a string
        // that reads like an earlier suffixed name).
        assert_eq!(
            names("name = [\"x\", \"x\", \"x-2\"]").unwrap(),
            ["name=x", "name=x-2", "name=x-2-2"]
        );
        // Values whose cleaned names are one text are not a collision: hashed apart.
        let n = names("name = [\"a b\", \"a/b\", \"a-b\"]").unwrap();
        assert_eq!(n.len(), 3);
        assert_eq!(n[2], "name=a-b");
        assert!(n[0] != n[1] && n[0] != n[2] && n[1] != n[2], "{n:?}");
    }

    #[test]
    fn csv_table_reads_undefined_cells_as_nan() {
        let dir = std::env::temp_dir().join(format!("silodem-profile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("orifice_profile.csv");
        std::fs::write(
            &path,
            "r_m,r_over_Rc,volume_fraction,velocity_z_m_s\n0,0,0.35,-0.44\n0.05,1.1,0,\n",
        )
        .unwrap();
        let p = CsvTable::read(&path).expect("readable");
        assert_eq!(p.first("volume_fraction"), Some(0.35));
        assert_eq!(p.first("velocity_z_m_s"), Some(-0.44));
        let v = p.column("velocity_z_m_s").unwrap();
        assert!(v[1].is_nan());
        assert!(p.column("no_such_column").is_none());
        // A malformed number makes the whole file unreadable rather than shifting columns.
        std::fs::write(&path, "r_m,volume_fraction\n0,zero\n").unwrap();
        assert!(CsvTable::read(&path).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
