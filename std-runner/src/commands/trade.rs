//! `silodem trade`: the speed–accuracy study over Young's modulus × time step.

use super::{install_ctrl_c, quiet, CommandError, STOP};
use crate::trade::{write_trade, TradeOptions, DIVISORS, YOUNGS};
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
    let opts = TradeOptions {
        youngs: a.youngs.clone(),
        divisors: a.divisors.clone(),
        discharges: !a.no_discharges,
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
