//! The progress bar of a run (stderr; hidden with `--quiet` or without a terminal).

use super::Run;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::time::Instant;

/// The bar and when it was last redrawn.
pub(super) struct Progress {
    bar: ProgressBar,
    quiet: bool,
    last: Instant,
}

impl Progress {
    /// A bar (hidden when `quiet`).
    pub(super) fn new(quiet: bool) -> Progress {
        let bar = if quiet {
            ProgressBar::hidden()
        } else {
            let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} (ETA {eta})")
                    .expect("valid template"),
            );
            b
        };
        Progress {
            bar,
            quiet,
            last: Instant::now(),
        }
    }

    /// Stage 7, the last of the after-step order (`progress`): redraw at most five times
    /// a second with the time, M, Q, the speed and the phase.
    pub(super) fn update(&mut self, run: &Run, t: f64, particle_steps: f64, started: Instant) {
        if self.quiet || self.last.elapsed().as_secs_f64() <= 0.2 {
            return;
        }
        self.last = Instant::now();
        let fill_end = run
            .scene
            .fill
            .opening_time
            .unwrap_or(run.scene.fill.max_time);
        let total = crate::maths::min(
            fill_end,
            run.state.fill.map_or(fill_end, |f| f.opening_time_s),
        ) + run.scene.discharge.duration;
        self.bar
            .set_position(crate::maths::min((t / total) * 1000.0, 1000.0) as u64);
        let (mass, _) = run.discharged();
        let q = run
            .flow()
            .mass_rate
            .map_or("-".into(), |q| format!("{q:.4}"));
        let rate = particle_steps / crate::maths::max(started.elapsed().as_secs_f64(), 1e-9);
        self.bar.set_message(format!(
            "t = {t:.3} s  M = {mass:.4} kg  Q = {q} kg/s  {rate:.2e} p-steps/s  {:?}",
            run.state.phase
        ));
    }

    /// Remove the bar.
    pub(super) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
