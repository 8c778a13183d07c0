//! What a run writes into its folder: the checkpoint (kernel image plus the runner
//! state), particle dumps, and at the end of each session the observers' data,
//! `summary.json`, `discharge.csv` and, last, the plots (a figure that cannot be written
//! never costs the results). Every file is written atomically.

use super::plot::{discharge_plot, DischargePlot};
use super::{Run, RunError, Summary};
use crate::dump::{contacts_csv, contacts_vtp, particles_csv, particles_vtu, walls_vtp};
use crate::io::write_atomically;
use crate::vtk::{add_frame, read_pvd, write_pvd, Frame};
use std::path::Path;
use std::time::Instant;

/// The `.pvd` time series of the VTK dumps, in the order of [`Series::frames`].
pub const SERIES: [&str; 3] = ["particles", "walls", "contacts"];

/// The frames of each VTK time series of a run (particles, walls, contacts) with their
/// times, as their `.pvd` files list them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    /// One list per name of [`SERIES`], in time order.
    pub frames: [Vec<Frame>; 3],
}

impl Series {
    /// The series of the run folder `dir` up to time `t` (s): what its `.pvd` files list
    /// up to then, for a run that continues from a checkpoint at `t` (the frames after it
    /// are written again).
    pub fn load(dir: &Path, t: f64) -> Result<Series, RunError> {
        let mut s = Series::default();
        for (frames, name) in s.frames.iter_mut().zip(SERIES) {
            *frames = read_pvd(&dir.join(format!("{name}.pvd")))?;
            frames.retain(|f| f.time <= t && dir.join(&f.file).exists());
        }
        Ok(s)
    }

    /// Write every `.pvd` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), RunError> {
        for (frames, name) in self.frames.iter().zip(SERIES) {
            if !frames.is_empty() {
                write_pvd(&dir.join(format!("{name}.pvd")), frames)?;
            }
        }
        Ok(())
    }

    /// Every file the series list.
    pub fn files(&self) -> impl Iterator<Item = &str> {
        self.frames.iter().flatten().map(|f| f.file.as_str())
    }
}

impl Run {
    /// Stage 6 of the after-step order (`outputs`): a checkpoint every
    /// `output.checkpoint_interval`, then a particle dump every `output.dump_interval`,
    /// and the opening's dump (`particles_opening.*`) after the step that opened.
    /// `records`: the step recorded its contacts.
    pub(super) fn outputs_stage(
        &mut self,
        t: f64,
        started: Instant,
        particle_steps: f64,
        records: bool,
        opened: bool,
    ) -> Result<(), RunError> {
        let ci = self.scene.output.checkpoint_interval;
        if ci > 0.0 && t >= self.state.next_checkpoint as f64 * ci {
            self.state.next_checkpoint = (t / ci).floor() as u64 + 1;
            self.save(started, particle_steps)?;
        }
        let di = self.scene.output.dump_interval;
        if di > 0.0 && self.dump_due(t) {
            self.write_dump(&format!("{:06}", self.state.next_dump), records)?;
            self.state.next_dump = (t / di).floor() as u64 + 1;
        }
        if di > 0.0 && opened {
            self.write_dump("opening", records)?;
        }
        Ok(())
    }

    /// Whether the periodic dump is due at time `t` (s).
    pub(super) fn dump_due(&self, t: f64) -> bool {
        t >= self.state.next_dump as f64 * self.scene.output.dump_interval
    }

    /// Whether the step ending at `t` (s) must record its contacts for a dump: the
    /// periodic one is due then, or the fill may open then (a dump follows the opening).
    pub(super) fn dump_wants_contacts(&self, t: f64) -> bool {
        let o = &self.scene.output;
        if !(o.dump_interval > 0.0 && o.contacts()) {
            return false;
        }
        let f = &self.scene.fill;
        let may_open = self.state.phase == super::Phase::Fill
            && match f.opening_time {
                Some(opening) => t >= opening,
                None => t >= self.state.next_check as f64 * f.check_interval,
            };
        self.dump_due(t) || may_open
    }
    /// Checkpoint with the wall time and particle-steps of this session folded in.
    pub(super) fn save(
        &mut self,
        started: Instant,
        particle_steps: f64,
    ) -> Result<(f64, f64), RunError> {
        let wall = self.state.wall_time_s + started.elapsed().as_secs_f64();
        let ps = self.state.particle_steps + particle_steps;
        let saved = self.state.clone();
        self.state.wall_time_s = wall;
        self.state.particle_steps = ps;
        let result = self.write_checkpoint();
        self.state = saved;
        result.map(|_| (wall, ps))
    }

    fn write_checkpoint(&self) -> Result<(), RunError> {
        let extra = serde_json::to_vec(&self.state).expect("run state serialises");
        let image = self.engine.checkpoint(&extra);
        if !self.writes {
            return Ok(());
        }
        Ok(write_atomically(&self.dir.join("checkpoint.bin"), &image)?)
    }

    /// The dump `label` (`NNNNNN`, the dump index, or `opening`) in every format of
    /// `output.dump_formats`: `particles_LABEL.csv` (and `contacts_LABEL.csv`); the
    /// binary VTK `particles_LABEL.vtu`, `walls_LABEL.vtp` (and `contacts_LABEL.vtp`),
    /// each listed with its time in its `.pvd`, rewritten atomically. Contacts only
    /// with `output.dump_contacts` and when the step recorded them (`records`: not the
    /// dump at t = 0, before the first force evaluation).
    pub(super) fn write_dump(&mut self, label: &str, records: bool) -> Result<(), RunError> {
        let o = &self.scene.output;
        // Collectives over processes: every rank takes part, rank 0 writes.
        let world = self.engine.snapshot();
        let contacts = (records && o.contacts()).then(|| self.engine.contact_records());
        if !self.writes {
            return Ok(());
        }
        let dir = &self.dir;
        let t = world.time();
        let compression = o.compression();
        for fmt in &o.dump_formats {
            if fmt == "vtu" {
                let name = format!("particles_{label}.vtu");
                let bytes = particles_vtu(&world, contacts.as_deref(), compression);
                write_atomically(&dir.join(&name), &bytes)?;
                let walls = format!("walls_{label}.vtp");
                let bytes = walls_vtp(&world, self.scene.silo.height, compression);
                write_atomically(&dir.join(&walls), &bytes)?;
                let mut names = vec![(0, name), (1, walls)];
                if let Some(c) = &contacts {
                    let name = format!("contacts_{label}.vtp");
                    write_atomically(&dir.join(&name), &contacts_vtp(&world, c, compression))?;
                    names.push((2, name));
                }
                for (s, file) in names {
                    add_frame(&mut self.series.frames[s], Frame { time: t, file });
                }
                self.series.write(dir)?;
            } else {
                let path = dir.join(format!("particles_{label}.csv"));
                write_atomically(&path, particles_csv(&world).as_bytes())?;
                if let Some(c) = &contacts {
                    let path = dir.join(format!("contacts_{label}.csv"));
                    write_atomically(&path, contacts_csv(c).as_bytes())?;
                }
            }
        }
        Ok(())
    }

    /// The observers' data, `summary.json` and `discharge.csv`, and only then the
    /// figures (with `output.plots`): the observers' and `plots/discharge.png`. A figure
    /// that cannot be written ends the session with its error, the results on disk
    /// (`silodem resume` then draws what it can again: the run is done, so no step).
    pub(super) fn write_outputs(
        &self,
        wall: f64,
        particle_steps: f64,
    ) -> Result<Summary, RunError> {
        let summary = self.summary(wall, particle_steps);
        for o in &self.observers {
            o.session_end(&self.state, &self.engine);
        }
        if !self.writes {
            return Ok(summary);
        }
        for o in &self.observers {
            o.write_outputs(&self.dir, &self.scene, &self.state, &self.engine)?;
        }
        let json = serde_json::to_string_pretty(&summary).expect("summary serialises");
        write_atomically(&self.dir.join("summary.json"), json.as_bytes())?;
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
        write_atomically(&self.dir.join("discharge.csv"), csv.as_bytes())?;
        for o in &self.observers {
            o.write_plots(&self.dir, &self.scene, &self.state, &self.engine)?;
        }
        if self.scene.output.plots {
            discharge_plot(
                &self.dir.join("plots"),
                &DischargePlot {
                    scene: &self.scene,
                    opened,
                    samples: &self.state.samples,
                    exits: &self.state.exits,
                    summary: &summary,
                },
            )?;
        }
        Ok(summary)
    }
}
