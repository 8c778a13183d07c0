//! `silodem validate`: the kernel's analytic validations, expected against measured.

use super::CommandError;

/// Arguments of `silodem validate`.
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// Steps of the energy-conservation check.
    #[arg(long, default_value_t = 100_000)]
    pub energy_steps: u64,
}

/// `silodem validate`: prints the Markdown table; fails when a check fails.
pub fn validate(a: &ValidateArgs) -> Result<(), CommandError> {
    let checks = crate::validate::all(a.energy_steps);
    print!("{}", crate::validate::markdown(&checks));
    if checks.iter().all(|c| c.passed()) {
        Ok(())
    } else {
        Err(CommandError::ValidationsFailed)
    }
}
