//! `silodem trade`: the speed–accuracy study over Young's modulus × time step.

use super::{install_ctrl_c, quiet, CommandError, STOP};
use crate::trade::{write_trade, TradeOptions, DIVISORS, DURATION, SKIP_INITIAL, YOUNGS};
use std::path::PathBuf;

/// Arguments of `silodem trade`.
#[derive(clap::Args, Debug)]
pub struct TradeArgs {
    /// Output folder.
    #[arg(long, default_value = "trade")]
    pub out: PathBuf,
    /// Young's moduli, Pa (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = YOUNGS)]
    pub youngs: Vec<f64>,
    /// Steps per Hertz time k, dt = t_H / k (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = DIVISORS)]
    pub divisors: Vec<f64>,
    /// Only the collision and energy tests (no discharges).
    #[arg(long)]
    pub no_discharges: bool,
    /// Discharge after the opening, s (Q is measured after its first 0.3 s). Longer
    /// windows resolve Q better: ±10–19 % at the default, about 1/sqrt(duration).
    #[arg(long, default_value_t = DURATION)]
    pub duration: f64,
    /// Discharges per (Y, dt) point, seeds 1..=N; Q is their mean.
    #[arg(long, default_value_t = 1)]
    pub seeds: u32,
    /// Discharges at once (default: the cores).
    #[arg(long)]
    pub parallel: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// `silodem trade`.
pub fn trade(a: &TradeArgs) -> Result<(), CommandError> {
    for (field, values, min, range) in [
        ("--youngs", &a.youngs, f64::MIN_POSITIVE, "> 0 Pa"),
        ("--divisors", &a.divisors, 1.0, ">= 1"),
    ] {
        if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v >= min)) {
            return Err(CommandError::Argument(format!(
                "{field}: {v} is outside the allowed range ({range})"
            )));
        }
    }
    if !(a.duration.is_finite() && a.duration > SKIP_INITIAL) {
        return Err(CommandError::Argument(format!(
            "--duration: {} s is outside the allowed range (> {SKIP_INITIAL} s, the start \
             that Q leaves out)",
            a.duration
        )));
    }
    if a.seeds == 0 {
        return Err(CommandError::Argument(
            "--seeds: 0 is outside the allowed range (>= 1)".into(),
        ));
    }
    let opts = TradeOptions {
        youngs: a.youngs.clone(),
        divisors: a.divisors.clone(),
        discharges: !a.no_discharges,
        model_steps: crate::trade::MODEL_STEPS,
        duration: a.duration,
        seeds: a.seeds,
        parallel: a.parallel,
        quiet: quiet(a.quiet),
        stop: Some(&STOP),
    };
    install_ctrl_c();
    let t = write_trade(&a.out, &opts)?;
    print!("{}", t.markdown());
    println!("-> {}", a.out.join("trade.md").display());
    Ok(())
}
