//! Pictures of the flow: a vertical slice through the silo's axis (the plane y = 0),
//! the particles it cuts drawn to scale and coloured by speed, with the walls and the
//! orifice. Two observers take them (they read the state, never steer, rule 9):
//! [`Snapshots`] writes `plots/slice_opening.png`, `slice_mid.png` and `slice_end.png`
//! for every run with `output.plots`; [`Animation`] (`silodem run --animate`) keeps a
//! frame every `frame_interval` of the discharge and writes `plots/slice.gif`.

use super::{Observer, RunError, RunState};
use crate::engine::Engine;
use crate::plot::{slice_gif, slice_png, Disc, SlicePicture};
use crate::scene::{Scene, WallKind};
use silodem_core::walls::WallShape;
use silodem_core::World;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One slice: the time, the cut particles and where the plane crosses the orifice.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Simulated time, s.
    pub time: f64,
    /// The particles the plane y = 0 cuts.
    pub discs: Vec<Disc>,
    /// The orifice's chord along the bottom in the plane, (x_left, x_right), m.
    pub orifice: Option<(f64, f64)>,
    /// Whether the plug is in.
    pub plugged: bool,
    /// The walls the plane cuts, as segments ((x, z), (x, z)), m: the cones' (the same in
    /// every frame) and the meshes' where each mesh is at this time (a turning or moving
    /// mesh is drawn where it has gone).
    pub segments: Vec<[(f64, f64); 2]>,
}

/// The slice of the engine's state now, in the frame of `view`.
fn capture(engine: &Engine, view: &View) -> Frame {
    let (orifice_diameter, bottom) = (view.orifice_diameter, view.bottom_wall);
    let world = engine.snapshot();
    let mut discs = Vec::new();
    for k in 0..world.len() {
        if world.is_ghost(k) {
            continue;
        }
        let x = world.relative_position(k);
        let r = world.particles().radius[k];
        if x.y.abs() < r {
            discs.push(Disc {
                x: x.x,
                z: x.z,
                radius: (r * r - x.y * x.y).sqrt(),
                speed: world.velocity(k).length(),
            });
        }
    }
    let orifice =
        super::outflow::Outlet::of(&world, bottom).and_then(|o| o.chord(orifice_diameter));
    let plugged = world.walls()[bottom].shape.plugged();
    let mut segments = view.segments.clone();
    segments.extend(mesh_cuts(&world));
    Frame {
        time: engine.time(),
        discs,
        orifice,
        plugged,
        segments,
    }
}

/// Where the plane y = 0 cuts the world's mesh walls as they are now. A corner within
/// 1e-12 m of the plane counts as on it, as the scene's own zeros do: a blade that lies in
/// the plane (the stirred example's at rest) is not cut by the rounding of its pose.
fn mesh_cuts(world: &World) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for (wall, frame) in world.walls().iter().zip(world.wall_frames()) {
        let WallShape::Mesh(mesh) = &wall.shape else {
            continue;
        };
        let v = mesh.vertices();
        for k in 0..mesh.len() {
            let t = mesh.triangle(k).map(|i| {
                let [x, y, z] = wall.placed(v[i as usize], frame).to_array();
                [x, if y.abs() < 1e-12 { 0.0 } else { y }, z]
            });
            out.extend(cut(&t));
        }
    }
    out
}

/// What every picture of one run shares: the frame of the scene.
#[derive(Clone, Debug)]
struct View {
    caption: String,
    silo_radius: f64,
    orifice_diameter: f64,
    /// The bottom plate's index in the wall list.
    bottom_wall: usize,
    removal_depth: f64,
    speed_max: f64,
    z_top: f64,
    /// The cones where the plane y = 0 cuts them, two segments each (the meshes are cut
    /// in each frame, where they are then: [`mesh_cuts`]).
    segments: Vec<[(f64, f64); 2]>,
}

/// Where the plane y = 0 cuts a triangle: the segment between the points where two of
/// its edges cross it, as (x, z).
fn cut(t: &crate::scene::stl::Triangle) -> Option<[(f64, f64); 2]> {
    let mut points = Vec::with_capacity(2);
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        if (a[1] < 0.0) != (b[1] < 0.0) {
            let u = a[1] / (a[1] - b[1]);
            points.push((a[0] + u * (b[0] - a[0]), a[2] + u * (b[2] - a[2])));
        }
    }
    (points.len() == 2).then(|| [points[0], points[1]])
}

impl View {
    fn of(scene: &Scene) -> Result<View, RunError> {
        let d = scene.silo.orifice_diameter;
        let depth = scene.removal_depth()?;
        Ok(View {
            caption: format!(
                "{}: D = {} mm, f = {} Hz",
                scene.name,
                crate::maths::millimetres(d),
                scene.rotation.frequency
            ),
            silo_radius: scene.silo.half_width(),
            orifice_diameter: d,
            bottom_wall: scene.bottom_wall(),
            removal_depth: depth,
            // The speed of a fall from one orifice diameter above the bottom to the
            // removal depth: the colour scale of every picture of the run.
            speed_max: (2.0 * scene.gravity * (d + depth)).sqrt(),
            z_top: scene.fill_height()?,
            segments: scene
                .walls_of(WallKind::Cone)
                .filter_map(|c| c.cone())
                .flat_map(|c| {
                    [-1.0, 1.0].map(|side| {
                        [
                            (side * c.bottom_radius, c.bottom_height),
                            (side * c.top_radius, c.top_height),
                        ]
                    })
                })
                .collect(),
        })
    }

    /// The caption of a picture of `what` at `time` (`opened`: the opening time).
    fn title(&self, what: &str, time: f64, opened: f64) -> String {
        format!(
            "{} — {what}, t − t_open = {:.2} s",
            self.caption,
            time - opened
        )
    }

    fn picture<'a>(&'a self, title: &'a str, frame: &'a Frame, z_top: f64) -> SlicePicture<'a> {
        SlicePicture {
            title,
            discs: &frame.discs,
            silo_radius: self.silo_radius,
            orifice: frame.orifice,
            plugged: frame.plugged,
            segments: &frame.segments,
            z_range: (-self.removal_depth, z_top),
            speed_max: self.speed_max,
        }
    }

    /// The top of the pictures: 5 % above the bed at the opening (else the insertion
    /// height).
    fn top(&self, state: &RunState) -> f64 {
        match state.fill.map(|f| f.bed_top_m) {
            Some(t) if t > 0.0 => 1.05 * t,
            _ => self.z_top,
        }
    }
}

/// The three snapshots of a run: at the opening (the first discharge step),
/// mid-discharge (when half the particles are out or half of `discharge.duration` has
/// passed, whichever comes first) and at the end. A snapshot whose file exists is not
/// taken again (a resumed run keeps those of its earlier sessions).
pub struct Snapshots {
    dir: PathBuf,
    view: View,
    duration: f64,
    taken: Mutex<[bool; 2]>,
    /// Snapshots taken and not yet drawn: (index in [`SNAPSHOTS`], caption, frame). They
    /// are drawn at the end of the session, by the process that writes the run's files
    /// (on MPI only rank 0; every rank takes them, a snapshot being a collective).
    pending: Mutex<Vec<(usize, &'static str, Frame)>>,
}

/// The snapshot files, in `plots/`.
pub const SNAPSHOTS: [&str; 3] = ["slice_opening.png", "slice_mid.png", "slice_end.png"];

impl Snapshots {
    /// The snapshots of a run of `scene` in `dir`.
    pub fn new(scene: &Scene, dir: &Path) -> Result<Snapshots, RunError> {
        let plots = dir.join("plots");
        Ok(Snapshots {
            dir: plots.clone(),
            view: View::of(scene)?,
            duration: scene.discharge.duration,
            taken: Mutex::new([0, 1].map(|k| plots.join(SNAPSHOTS[k]).exists())),
            pending: Mutex::new(Vec::new()),
        })
    }

    fn write(&self, k: usize, what: &str, frame: &Frame, state: &RunState) -> Result<(), RunError> {
        let opened = state.fill.map_or(0.0, |f| f.opening_time_s);
        let title = self.view.title(what, frame.time, opened);
        let pic = self.view.picture(&title, frame, self.view.top(state));
        Ok(slice_png(&self.dir.join(SNAPSHOTS[k]), &pic)?)
    }
}

impl Observer for Snapshots {
    fn attach(&self, _state: &mut RunState) {}

    fn after_step(&self, state: &mut RunState, engine: &Engine, _records_complete: bool) {
        let Some(fill) = state.fill else { return };
        let mut taken = self.taken.lock().expect("snapshots");
        let half_out = 2 * state.exits.len() >= state.initial_count;
        let half_time = engine.time() >= fill.opening_time_s + 0.5 * self.duration;
        for (k, what, due) in [
            (0, "opening", true),
            (1, "mid-discharge", half_out || half_time),
        ] {
            if !taken[k] && due {
                taken[k] = true;
                let frame = capture(engine, &self.view);
                self.pending
                    .lock()
                    .expect("snapshots")
                    .push((k, what, frame));
            }
        }
    }

    fn session_end(&self, state: &RunState, engine: &Engine) {
        if state.phase == super::Phase::Done && state.fill.is_some() {
            let frame = capture(engine, &self.view);
            self.pending
                .lock()
                .expect("snapshots")
                .push((2, "end", frame));
        }
    }

    fn write_plots(
        &self,
        _dir: &Path,
        _scene: &Scene,
        state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        let pending = std::mem::take(&mut *self.pending.lock().expect("snapshots"));
        for (k, what, frame) in &pending {
            self.write(*k, what, frame, state)?;
        }
        Ok(())
    }
}

/// The animated slice of `silodem run --animate`: a frame every `frame_interval` of
/// simulated time from the opening, written as `plots/slice.gif` at the end of the
/// session (the frames of this session: a resumed run's GIF starts where it resumed).
pub struct Animation {
    view: View,
    frame_interval: f64,
    /// The frames so far and the index of the next one (due at index × interval).
    frames: Mutex<(Vec<Frame>, u64)>,
}

impl Animation {
    /// An animation of a run of `scene`, a frame every `frame_interval` s.
    pub fn new(scene: &Scene, frame_interval: f64) -> Result<Animation, RunError> {
        Ok(Animation {
            view: View::of(scene)?,
            frame_interval,
            frames: Mutex::new((Vec::new(), 0)),
        })
    }
}

impl Observer for Animation {
    fn attach(&self, _state: &mut RunState) {}

    fn after_step(&self, state: &mut RunState, engine: &Engine, _records_complete: bool) {
        let Some(fill) = state.fill else { return };
        let mut frames = self.frames.lock().expect("frames");
        let since = engine.time() - fill.opening_time_s;
        if since >= frames.1 as f64 * self.frame_interval {
            frames.0.push(capture(engine, &self.view));
            frames.1 = (since / self.frame_interval).floor() as u64 + 1;
        }
    }

    fn write_plots(
        &self,
        dir: &Path,
        _scene: &Scene,
        state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        let frames = &self.frames.lock().expect("frames").0;
        if frames.is_empty() {
            return Ok(());
        }
        let plots = dir.join("plots");
        let opened = state.fill.map_or(0.0, |f| f.opening_time_s);
        let titles: Vec<String> = frames
            .iter()
            .map(|f| self.view.title("discharge", f.time, opened))
            .collect();
        let top = self.view.top(state);
        let pics: Vec<SlicePicture> = titles
            .iter()
            .zip(frames)
            .map(|(t, f)| self.view.picture(t, f, top))
            .collect();
        // Half speed: each frame shows for twice the simulated time between frames.
        let delay =
            crate::maths::clamp((2000.0 * self.frame_interval).round(), 40.0, 1000.0) as u32;
        Ok(slice_gif(&plots.join("slice.gif"), &pics, delay)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use silodem_core::walls::{FrequencySchedule, Mesh, Pose, Wall, WallFrame};

    /// A mesh drawn where `Wall::placed` puts it is where the kernel finds it: a sphere just
    /// off each placed triangle's centre, along its placed normal, touches the wall at that
    /// overlap, for a mesh turned about a shaft of its own and translated.
    #[test]
    fn a_turned_and_moved_mesh_is_drawn_where_the_kernel_touches_it() {
        let tris = [
            [
                [0.01, -0.005, 0.0],
                [0.03, -0.005, 0.0],
                [0.03, 0.005, 0.02],
            ],
            [
                [0.01, -0.005, 0.0],
                [0.03, 0.005, 0.02],
                [0.01, 0.005, 0.02],
            ],
        ];
        let wall = Wall {
            pose: Some(Pose::new([0.0, 0.0, 0.04], [1.0, 0.0, 0.0])),
            ..Wall::turning(
                WallShape::Mesh(Mesh::new(&tris)),
                Some(FrequencySchedule::Constant(1.0)),
            )
        };
        let WallShape::Mesh(mesh) = &wall.shape else {
            unreachable!()
        };
        let angle = 2.1f64;
        let frame = WallFrame {
            cos: libm::cos(angle),
            sin: libm::sin(angle),
            offset: DVec3::new(0.002, -0.001, 0.003),
            ..WallFrame::REST
        };
        let (r, overlap) = (0.003, 1e-5);
        let v = mesh.vertices();
        for k in 0..mesh.len() {
            let [a, b, c] = mesh.triangle(k).map(|i| v[i as usize]);
            let centre = (a + b + c) / 3.0;
            let normal = (b - a).cross(c - a).normalize();
            let at = wall.placed(centre, &frame);
            let n = wall.placed(centre + normal, &frame) - at;
            let x = at + n * (r - overlap);
            let mut found = Vec::new();
            wall.contacts(x, r, &frame, |_, c| found.push(c));
            assert_eq!(found.len(), 1, "triangle {k}: {found:?}");
            assert!((found[0].overlap - overlap).abs() < 1e-12, "{found:?}");
            assert!((found[0].normal - n).length() < 1e-9, "{found:?}");
        }
        // A mesh without a pose, at rest, is drawn as its triangles are.
        let still = Wall::fixed(wall.shape.clone());
        for q in v {
            assert_eq!(still.placed(*q, &WallFrame::REST), *q);
        }
    }
}
