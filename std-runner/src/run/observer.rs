//! Observers: what watches a run step by step without steering it. The runner calls
//! each at fixed points of the after-step order (`docs/architecture.md`, "After a
//! step"): whether the coming step must record contact forces, after the step (before
//! any particle is removed), after the step's exits are known, and when the outputs are
//! written. An observer never changes the trajectory (determinism rule 9 of
//! `docs/architecture.md`); what it must carry across a checkpoint lives in [`RunState`].
//!
//! A new observer is a new file implementing [`Observer`], pushed in [`observers_of`].

use super::{Phase, RunError, RunState};
use crate::cg::{draw_fields, write_fields, Sampler, Snapshot};
use crate::engine::Engine;
use crate::scene::Scene;
use std::path::Path;

/// Something that watches a run.
pub trait Observer: Send {
    /// Make sure this observer's part of the runner state exists (a new run, or a
    /// checkpoint written before the observer was added to the scene).
    fn attach(&self, state: &mut RunState);
    /// Whether the step about to be taken, ending at `next_time`, must record contact
    /// forces for this observer.
    fn wants_contacts(&self, _state: &RunState, _next_time: f64) -> bool {
        false
    }
    /// After the step, before particles below the orifice are removed.
    /// `records_complete`: contact forces were recorded throughout the step.
    fn after_step(&self, _state: &mut RunState, _engine: &Engine, _records_complete: bool) {}
    /// After the step's exits were appended to `state.exits`.
    fn after_exits(&self, _scene: &Scene, _state: &mut RunState) {}
    /// At the end of a session, on every process of the run (all MPI ranks, so that it
    /// may take a snapshot, which is a collective), before [`Observer::write_outputs`].
    fn session_end(&self, _state: &RunState, _engine: &Engine) {}
    /// At the end of a session, before `summary.json`, on the process that writes the
    /// run's files only: write this observer's data (`engine`: the state at the end of
    /// the session). Figures belong in [`Observer::write_plots`].
    fn write_outputs(
        &self,
        _dir: &Path,
        _scene: &Scene,
        _state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        Ok(())
    }
    /// At the end of a session, after `summary.json` and `discharge.csv` (so a figure
    /// that cannot be written never costs the results), on the process that writes the
    /// run's files only: draw this observer's figures.
    fn write_plots(
        &self,
        _dir: &Path,
        _scene: &Scene,
        _state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        Ok(())
    }
}

/// The observers a scene asks for, in the order they are called, for a run in `dir`:
/// the coarse-graining with a `[cg]` table, the slice snapshots with `output.plots`.
pub fn observers_of(scene: &Scene, dir: &Path) -> Result<Vec<Box<dyn Observer>>, RunError> {
    let mut out: Vec<Box<dyn Observer>> = Vec::new();
    if let Some(spec) = &scene.cg {
        let sampler = scene
            .cg_sampler(spec)
            .map_err(|e| RunError::Scene(e.into()))?;
        out.push(Box::new(CgObserver(sampler)));
    }
    if scene.output.plots {
        out.push(Box::new(super::slice::Snapshots::new(scene, dir)?));
    }
    Ok(out)
}

/// The coarse-graining observer of a `[cg]` table: samples the fields on the fly and
/// writes `fields/`, then (with `output.plots`) the maps and the orifice profiles.
pub struct CgObserver(pub Sampler);

impl Observer for CgObserver {
    fn attach(&self, state: &mut RunState) {
        if state.cg.is_none() {
            state.cg = Some(self.0.new_state());
        }
    }

    fn wants_contacts(&self, state: &RunState, next_time: f64) -> bool {
        match (&state.cg, state.fill) {
            (Some(st), Some(fill)) if self.0.contact_stress && state.phase == Phase::Discharge => {
                st.due(&self.0, next_time, fill.opening_time_s, state.measure_until)
            }
            _ => false,
        }
    }

    /// A sample if one is due (with contact stress only when the last step's contact
    /// records are complete; else at the next step).
    fn after_step(&self, state: &mut RunState, engine: &Engine, records_complete: bool) {
        let (Some(st), Some(fill)) = (&mut state.cg, state.fill) else {
            return;
        };
        let sampler = &self.0;
        let opened = fill.opening_time_s;
        if !st.due(sampler, engine.time(), opened, state.measure_until)
            || (sampler.contact_stress && !records_complete)
        {
            return;
        }
        let worlds = engine.worlds();
        let snap = Snapshot::from_worlds(&worlds, sampler.contact_stress);
        st.record(sampler, &sampler.take(&snap), opened);
    }

    /// Judge the pending samples by the new exits (flowing or not).
    fn after_exits(&self, scene: &Scene, state: &mut RunState) {
        if let (Some(st), Some(fill)) = (&mut state.cg, state.fill) {
            st.exits(
                &self.0,
                &state.exits,
                fill.opening_time_s,
                scene.discharge.clog_time,
                state.measure_until,
            );
        }
    }

    fn write_outputs(
        &self,
        dir: &Path,
        _scene: &Scene,
        state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        if let Some(st) = &state.cg {
            write_fields(dir, &self.0, &st.kept)?;
        }
        Ok(())
    }

    fn write_plots(
        &self,
        dir: &Path,
        scene: &Scene,
        state: &RunState,
        _engine: &Engine,
    ) -> Result<(), RunError> {
        if let (Some(st), true) = (&state.cg, scene.output.plots) {
            let label = scene.cg_label(st.kept.samples(), self.0.spec.flowing_only);
            draw_fields(dir, &self.0, &st.kept, &label)?;
        }
        Ok(())
    }
}
