//! `silodem scene`: print a preset scene as TOML.

use super::CommandError;

/// Arguments of `silodem scene`.
#[derive(clap::Args, Debug)]
pub struct SceneArgs {
    /// Preset name.
    #[arg(default_value = "default")]
    pub name: String,
}

/// `silodem scene`.
pub fn scene(a: &SceneArgs) -> Result<(), CommandError> {
    let text = crate::scene::preset(&a.name).ok_or_else(|| {
        CommandError::Argument(format!(
            "no preset named {:?} (presets: default, paper, tiny)",
            a.name
        ))
    })?;
    print!("{text}");
    Ok(())
}
