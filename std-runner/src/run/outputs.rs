//! What a run writes into its folder: the checkpoint (kernel image plus the runner
//! state), particle dumps, and at the end of each session the observers' outputs,
//! `summary.json`, `discharge.csv` and the plots. Every file is written atomically.

use super::plot::{discharge_plot, DischargePlot};
use super::{Run, RunError, Summary};
use crate::dump::{particles_csv, particles_vtu};
use crate::io::write_atomically;
use std::time::Instant;

impl Run {
    /// Stage 6 of the after-step order (`outputs`): a checkpoint every
    /// `output.checkpoint_interval`, then a particle dump every `output.dump_interval`.
    pub(super) fn outputs_stage(
        &mut self,
        t: f64,
        started: Instant,
        particle_steps: f64,
    ) -> Result<(), RunError> {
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
        Ok(())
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

    /// Particle dump number `index` in every format of `output.dump_formats`.
    pub(super) fn write_dump(&self, index: u64) -> Result<(), RunError> {
        for fmt in &self.scene.output.dump_formats {
            let path = self.dir.join(format!("particles_{index:06}.{fmt}"));
            let world = self.engine.snapshot();
            if !self.writes {
                continue;
            }
            let text = if fmt == "vtu" {
                particles_vtu(&world)
            } else {
                particles_csv(&world)
            };
            write_atomically(&path, text.as_bytes())?;
        }
        Ok(())
    }

    /// The observers' outputs, `summary.json`, `discharge.csv` and (with
    /// `output.plots`) `plots/discharge.png`.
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
