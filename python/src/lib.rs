//! `silodem._native`: the Python extension of silodem. Scenes are parsed and validated
//! by the runner's own `Scene` code, runs go through its `Run` (the same stages, outputs,
//! checkpoints and hashes as `silodem run`), and the stepping API steps a `Run` that
//! writes nothing unless given a folder. The Python package (`silodem/`) wraps this
//! module and adds the readers.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use silodem::commands::run::default_domains;
use silodem::dump::id_order;
use silodem::run::{MassSample, Phase, Run, RunOptions, SampleHook, Summary};
use silodem::scene::{preset, Scene};
use silodem_core::history::WALL_KEY;
use silodem_core::World;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, TryLockError};

create_exception!(
    _native,
    SceneError,
    PyValueError,
    "A scene that cannot be read or does not validate: the message names the field, the value, the allowed range and the line, as `silodem run` does."
);
create_exception!(
    _native,
    RunError,
    PyRuntimeError,
    "A run that cannot start, or failed (a file that cannot be written, a step out of range)."
);

/// A parsed, validated scene: what `silodem run SCENE` reads.
#[pyclass(frozen, name = "Scene", module = "silodem")]
#[derive(Clone)]
struct PyScene {
    scene: Scene,
    /// The TOML text (what the run folder's `scene.toml` gets).
    source: String,
    /// What the scene was read from (a path, a preset, "<string>", "<dict>"), for messages.
    what: String,
}

impl PyScene {
    /// Validate `scene` as a run's start does (the same checks, the same messages).
    fn checked(scene: Scene, source: String, what: String) -> PyResult<PyScene> {
        // Worded as `silodem run` words it: `PATH: scene: line N: ...` for a value out
        // of range (a syntax error has no `scene:`, as on the command line).
        silodem::run::plan_scene(&scene, &source)
            .map_err(|e| SceneError::new_err(format!("{what}: scene: {e}")))?;
        Ok(PyScene {
            scene,
            source,
            what,
        })
    }

    fn from_path_or_preset(name: &str) -> PyResult<PyScene> {
        let (scene, source) =
            Scene::load(name).map_err(|e| SceneError::new_err(format!("{name}: {e}")))?;
        PyScene::checked(scene, source, name.to_string())
    }

    fn from_text(text: &str, what: &str) -> PyResult<PyScene> {
        let scene = Scene::parse(text).map_err(|e| SceneError::new_err(format!("{what}: {e}")))?;
        PyScene::checked(scene, text.to_string(), what.to_string())
    }

    /// A scene from a `Scene`, a preset name, a path (str or `os.PathLike`), a TOML
    /// text or a dict (the TOML document as nested dicts and lists).
    fn from_any(obj: &Bound<'_, PyAny>) -> PyResult<PyScene> {
        if let Ok(s) = obj.cast::<PyScene>() {
            return Ok(s.get().clone());
        }
        let py = obj.py();
        if obj.is_instance_of::<PyDict>() {
            let json: String = py
                .import("json")?
                .call_method1("dumps", (obj,))?
                .extract()?;
            let value: toml::Value = serde_json::from_str(&json)
                .map_err(|e| SceneError::new_err(format!("<dict>: not a TOML document: {e}")))?;
            let text = toml::to_string(&value)
                .map_err(|e| SceneError::new_err(format!("<dict>: not a TOML document: {e}")))?;
            return PyScene::from_text(&text, "<dict>");
        }
        if let Ok(s) = obj.cast::<PyString>() {
            let s: String = s.extract()?;
            let s = s.as_str();
            // A file or a preset first: run folders of a sweep have `=` in their names.
            let named = preset(s).is_some() || std::path::Path::new(s).is_file();
            if !named && (s.contains('\n') || s.contains('=')) {
                return PyScene::from_text(s, "<string>");
            }
            return PyScene::from_path_or_preset(s);
        }
        let path = py
            .import("os")?
            .call_method1("fspath", (obj,))
            .map_err(|_| {
                SceneError::new_err(format!(
                    "scene: {}: allowed a Scene, a preset name, a path, a TOML text or a dict",
                    obj.get_type().name().map_or("?".into(), |n| n.to_string())
                ))
            })?;
        PyScene::from_path_or_preset(&path.extract::<String>()?)
    }
}

#[pymethods]
impl PyScene {
    #[new]
    fn new(scene: &Bound<'_, PyAny>) -> PyResult<PyScene> {
        PyScene::from_any(scene)
    }

    /// A scene file (relative paths in it are relative to the file) or a preset name.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<PyScene> {
        PyScene::from_path_or_preset(&path.to_string_lossy())
    }

    /// A TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<PyScene> {
        PyScene::from_text(text, "<string>")
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scene.name
    }

    /// Time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.scene.time.dt
    }

    /// The TOML text the scene was read from.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }

    /// The scene written back as TOML (every field, defaults included).
    fn to_toml(&self) -> String {
        self.scene.to_toml()
    }

    fn __repr__(&self) -> String {
        format!("silodem.Scene({:?} from {})", self.scene.name, self.what)
    }
}

/// A run of this process, serial or on threads. A `Run` is `Send` but for the MPI
/// communicator of `Engine::Distributed`; the binding never puts a run on ranks
/// (`Run::set_ranks`), and [`LocalRun::new`] checks it.
struct LocalRun(Run);

// SAFETY: the only part of a `Run` that is not `Send` is the `Box<dyn Comm>` of
// `Engine::Distributed` (an MPI handle). `LocalRun::new` refuses that variant and nothing
// here calls `Run::set_ranks`, so a `LocalRun` holds `Engine::Serial` or
// `Engine::Parallel`, whose parts are all `Send`.
unsafe impl Send for LocalRun {}

impl LocalRun {
    fn new(run: Run) -> LocalRun {
        assert!(
            !matches!(run.engine, silodem::engine::Engine::Distributed(_)),
            "the Python binding runs serially or on threads, never on MPI ranks"
        );
        LocalRun(run)
    }
}

impl std::ops::Deref for LocalRun {
    type Target = Run;
    fn deref(&self) -> &Run {
        &self.0
    }
}

impl std::ops::DerefMut for LocalRun {
    fn deref_mut(&mut self) -> &mut Run {
        &mut self.0
    }
}

/// The summary as JSON text (the Python side turns it into a dict).
fn summary_json(s: &Summary) -> String {
    serde_json::to_string(s).expect("summary serialises")
}

fn run_error(what: &str, e: impl std::fmt::Display) -> PyErr {
    RunError::new_err(format!("{what}: {e}"))
}

/// The sample hook of `silodem.run`: calls `on_sample(time, mass, count)` with the GIL,
/// and checks for Ctrl-C; an exception stops the run (resumably) and is raised after it.
fn python_hook(on_sample: Option<Py<PyAny>>, error: Arc<Mutex<Option<PyErr>>>) -> SampleHook {
    Box::new(move |s: &MassSample| {
        Python::attach(|py| {
            let result = match &on_sample {
                Some(f) => f.call1(py, (s.time, s.mass, s.count)).map(|_| ()),
                None => Ok(()),
            }
            .and_then(|_| py.check_signals());
            match result {
                Ok(()) => true,
                Err(e) => {
                    *error.lock().expect("hook error lock") = Some(e);
                    false
                }
            }
        })
    })
}

/// Advance `run` to its end (or `max_steps`) with the GIL released; the summary, or the
/// hook's exception.
fn advance_detached(
    py: Python<'_>,
    run: Run,
    on_sample: Option<Py<PyAny>>,
    quiet: bool,
    max_steps: Option<u64>,
    what: &str,
) -> PyResult<Py<PyAny>> {
    let error = Arc::new(Mutex::new(None));
    let mut run = LocalRun::new(run);
    run.on_sample(Some(python_hook(on_sample, Arc::clone(&error))));
    let result = py.detach(move || {
        run.advance(&RunOptions {
            quiet,
            stop: None,
            max_steps,
        })
    });
    if let Some(e) = error.lock().expect("hook error lock").take() {
        return Err(e);
    }
    let summary = result.map_err(|e| run_error(what, e))?;
    json_loads(py, &summary_json(&summary))
}

fn json_loads(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// `silodem run SCENE --out OUT`: fill, settle, open, discharge, writing what the CLI
/// writes into `out`; returns the summary (a dict, the fields of `summary.json`). `on_sample(time, mass, count)`
/// is called at each M(t) sample.
#[pyfunction]
#[pyo3(signature = (scene, out, on_sample=None, domains=None, max_steps=None, quiet=true))]
fn run(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    out: PathBuf,
    on_sample: Option<Py<PyAny>>,
    domains: Option<usize>,
    max_steps: Option<u64>,
    quiet: bool,
) -> PyResult<Py<PyAny>> {
    let s = PyScene::from_any(scene)?;
    let mut r = Run::start(s.scene, &s.source, &out).map_err(|e| run_error(&s.what, e))?;
    r.set_domains(domains.unwrap_or_else(|| default_domains(r.engine.len())));
    advance_detached(py, r, on_sample, quiet, max_steps, &s.what)
}

/// `silodem resume DIR`: continue the run saved in `dir`.
#[pyfunction]
#[pyo3(signature = (dir, on_sample=None, domains=None, max_steps=None, quiet=true))]
fn resume(
    py: Python<'_>,
    dir: PathBuf,
    on_sample: Option<Py<PyAny>>,
    domains: Option<usize>,
    max_steps: Option<u64>,
    quiet: bool,
) -> PyResult<Py<PyAny>> {
    let what = dir.display().to_string();
    let mut r = Run::resume(&dir).map_err(|e| run_error(&what, e))?;
    r.set_domains(domains.unwrap_or_else(|| default_domains(r.engine.len())));
    advance_detached(py, r, on_sample, quiet, max_steps, &what)
}

/// A run stepped from Python: `step(n)` does n steps of the run (fill, opening,
/// outflow, M(t) samples: every stage `silodem run` does), and the accessors read its
/// particles in id order. With `out` it writes a run folder as `silodem run` does (a
/// checkpoint and the summary at the end of each `step`); without, it writes nothing.
#[pyclass(frozen, name = "Simulation", module = "silodem")]
struct Simulation {
    run: Mutex<LocalRun>,
    what: String,
}

impl Simulation {
    fn with_run<T>(&self, f: impl FnOnce(&Run) -> T) -> PyResult<T> {
        match self.run.try_lock() {
            Ok(guard) => Ok(f(&guard)),
            Err(TryLockError::WouldBlock) => Err(PyRuntimeError::new_err(
                "the simulation is stepping in another thread",
            )),
            Err(TryLockError::Poisoned(_)) => Err(PyRuntimeError::new_err(
                "the simulation panicked in an earlier step",
            )),
        }
    }

    /// Per-particle rows of the whole state in id order.
    fn rows<const N: usize>(
        &self,
        py: Python<'_>,
        get: impl Fn(&World, usize) -> [f64; N],
    ) -> PyResult<Py<PyAny>> {
        let flat = self.with_run(|r| {
            let world = r.engine.snapshot();
            let order = id_order(&world);
            let mut flat = Vec::with_capacity(order.len() * N);
            for k in order {
                flat.extend_from_slice(&get(&world, k));
            }
            flat
        })?;
        let n = flat.len() / N;
        if N == 1 {
            return Ok(PyArray1::from_vec(py, flat).into_any().unbind());
        }
        let a = Array2::from_shape_vec((n, N), flat).expect("n rows of N");
        Ok(PyArray2::from_owned_array(py, a).into_any().unbind())
    }
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (scene, out=None, domains=None))]
    fn new(
        scene: &Bound<'_, PyAny>,
        out: Option<PathBuf>,
        domains: Option<usize>,
    ) -> PyResult<Self> {
        let s = PyScene::from_any(scene)?;
        let writes = out.is_some();
        let dir = out.unwrap_or_else(|| PathBuf::from("."));
        let mut r = Run::start_writing(s.scene, &s.source, &dir, writes)
            .map_err(|e| run_error(&s.what, e))?;
        r.set_domains(domains.unwrap_or_else(|| default_domains(r.engine.len())));
        Ok(Simulation {
            run: Mutex::new(LocalRun::new(r)),
            what: s.what,
        })
    }

    /// Continue the run saved in `dir` (a folder of `silodem run` or of a Simulation
    /// with `out`), writing into it.
    #[staticmethod]
    #[pyo3(signature = (dir, domains=None))]
    fn resume(dir: PathBuf, domains: Option<usize>) -> PyResult<Self> {
        let what = dir.display().to_string();
        let mut r = Run::resume(&dir).map_err(|e| run_error(&what, e))?;
        r.set_domains(domains.unwrap_or_else(|| default_domains(r.engine.len())));
        Ok(Simulation {
            run: Mutex::new(LocalRun::new(r)),
            what,
        })
    }

    /// Do `n` steps of the run (fewer if it ends first), with the GIL released; returns
    /// the steps done.
    #[pyo3(signature = (n=1))]
    fn step(&self, py: Python<'_>, n: u64) -> PyResult<u64> {
        let what = &self.what;
        let cell = &self.run;
        let result = py.detach(|| {
            let mut guard = match cell.try_lock() {
                Ok(g) => g,
                Err(_) => return Err("the simulation is stepping in another thread".to_string()),
            };
            let r = &mut *guard;
            let before = r.engine.steps();
            let out = r.advance(&RunOptions {
                quiet: true,
                stop: None,
                max_steps: Some(n),
            });
            let done = r.engine.steps() - before;
            out.map(|_| done).map_err(|e| format!("{what}: {e}"))
        });
        result.map_err(RunError::new_err)
    }

    /// Simulated time, s.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        self.with_run(|r| r.engine.time())
    }

    /// Steps taken.
    #[getter]
    fn steps(&self) -> PyResult<u64> {
        self.with_run(|r| r.engine.steps())
    }

    /// "fill", "discharge" or "done".
    #[getter]
    fn phase(&self) -> PyResult<&'static str> {
        self.with_run(|r| match r.state.phase {
            Phase::Fill => "fill",
            Phase::Discharge => "discharge",
            Phase::Done => "done",
        })
    }

    /// Particles in the silo.
    fn __len__(&self) -> PyResult<usize> {
        self.with_run(|r| r.engine.len())
    }

    /// The kernel's state hash, as `summary.json` writes it (16 hex digits).
    fn state_hash(&self) -> PyResult<String> {
        self.with_run(|r| format!("{:016x}", r.engine.state_hash()))
    }

    /// The run hash, as `summary.json` writes it.
    fn run_hash(&self) -> PyResult<String> {
        self.with_run(|r| format!("{:016x}", r.run_hash()))
    }

    /// The summary of the run so far (a dict, the fields of `summary.json`).
    fn summary(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let text = self
            .with_run(|r| summary_json(&r.summary(r.state.wall_time_s, r.state.particle_steps)))?;
        json_loads(py, &text)
    }

    /// M(t) so far: (time s, discharged mass kg, discharged count) arrays.
    fn mass_curve(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (t, m, c) = self.with_run(|r| {
            let s = &r.state.samples;
            (
                s.iter().map(|s| s.time).collect::<Vec<_>>(),
                s.iter().map(|s| s.mass).collect::<Vec<_>>(),
                s.iter().map(|s| s.count).collect::<Vec<_>>(),
            )
        })?;
        Ok((t.into_pyarray(py), m.into_pyarray(py), c.into_pyarray(py))
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    /// Positions, m: (N, 3) in id order.
    fn positions(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.rows(py, |w, k| w.position(k).to_array())
    }

    /// Velocities, m/s: (N, 3) in id order.
    fn velocities(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.rows(py, |w, k| w.velocity(k).to_array())
    }

    /// Angular velocities, rad/s: (N, 3) in id order.
    fn angular_velocities(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.rows(py, |w, k| w.angular_velocity(k).to_array())
    }

    /// Radii, m: (N,) in id order.
    fn radii(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.rows(py, |w, k| [w.particles().radius[k]])
    }

    /// Ids: (N,) ascending.
    fn ids(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let ids = self.with_run(|r| {
            let world = r.engine.snapshot();
            id_order(&world)
                .into_iter()
                .map(|k| world.particles().id[k])
                .collect::<Vec<u32>>()
        })?;
        Ok(ids.into_pyarray(py).into_any().unbind())
    }

    /// Record the contact forces of every step from now on (`True`), so that
    /// `contacts()` lists those of the last step; results do not change.
    fn record_contacts(&self, on: bool) -> PyResult<()> {
        let mut guard = self
            .run
            .try_lock()
            .map_err(|_| PyRuntimeError::new_err("the simulation is stepping in another thread"))?;
        guard.keep_contact_records(on);
        Ok(())
    }

    /// The contacts of the last step (after `record_contacts(True)` and a step), sorted
    /// by (i, j): i and j ids (j >= WALL_KEY: the wall j - WALL_KEY), the normal force on
    /// i (N, 3), the tangential force on i (N, 3) and the overlap (m).
    fn contacts(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let (i, j, fnorm, ftan, overlap) = self.with_run(|r| {
            let records = r.engine.contact_records();
            let world = r.engine.snapshot();
            let mut radius = std::collections::BTreeMap::new();
            for k in 0..world.len() {
                radius.insert(world.particles().id[k], world.particles().radius[k]);
            }
            let n = records.len();
            let (mut i, mut j) = (Vec::with_capacity(n), Vec::with_capacity(n));
            let (mut fnorm, mut ftan) = (Vec::with_capacity(3 * n), Vec::with_capacity(3 * n));
            let mut overlap = Vec::with_capacity(n);
            for c in &records {
                // The normal points from the partner (its centre, or the contact point on
                // a wall) to i's centre; the kernel put the wall's point r - δ/2 from it.
                let d = c.centre_i - c.other;
                let dist = d.length();
                let normal = if dist > 0.0 { d / dist } else { glam::DVec3::Z };
                let fn_ = normal * c.force.dot(normal);
                let ri = radius.get(&c.i).copied().unwrap_or(0.0);
                let delta = if c.j >= WALL_KEY {
                    2.0 * (ri - dist)
                } else {
                    ri + radius.get(&c.j).copied().unwrap_or(0.0) - dist
                };
                i.push(c.i);
                j.push(c.j);
                fnorm.extend_from_slice(&fn_.to_array());
                ftan.extend_from_slice(&(c.force - fn_).to_array());
                overlap.push(delta);
            }
            (i, j, fnorm, ftan, overlap)
        })?;
        let n = i.len();
        let fnorm = Array2::from_shape_vec((n, 3), fnorm).expect("n rows");
        let ftan = Array2::from_shape_vec((n, 3), ftan).expect("n rows");
        Ok((
            i.into_pyarray(py),
            j.into_pyarray(py),
            PyArray2::from_owned_array(py, fnorm),
            PyArray2::from_owned_array(py, ftan),
            overlap.into_pyarray(py),
        )
            .into_pyobject(py)?
            .into_any()
            .unbind())
    }

    /// Where the run writes (None without `out`).
    #[getter]
    fn out(&self) -> PyResult<Option<PathBuf>> {
        self.with_run(|r| r.writes().then(|| r.dir.clone()))
    }

    fn __repr__(&self) -> PyResult<String> {
        let what = self.what.clone();
        self.with_run(|r| {
            format!(
                "silodem.Simulation({what}: {} particles, t = {} s, step {})",
                r.engine.len(),
                r.engine.time(),
                r.engine.steps()
            )
        })
    }
}

/// The TOML text of a preset.
#[pyfunction]
fn preset_source(name: &str) -> PyResult<&'static str> {
    preset(name)
        .ok_or_else(|| SceneError::new_err(format!("preset {name}: allowed default, paper, tiny")))
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SceneError", py.get_type::<SceneError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    m.add("WALL_KEY", WALL_KEY)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyScene>()?;
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(resume, m)?)?;
    m.add_function(wrap_pyfunction!(preset_source, m)?)?;
    Ok(())
}
