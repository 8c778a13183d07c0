//! `silodem plan`: what a scene models, its derived constants and its cost.

use super::CommandError;
use crate::run::{describe_plan, plan_scene};
use crate::scene::Scene;

/// Arguments of `silodem plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Scene file, or a preset.
    #[arg(default_value = "default")]
    pub scene: String,
}

/// `silodem plan`.
pub fn plan(a: &PlanArgs) -> Result<(), CommandError> {
    let scene_error = |source| CommandError::Scene {
        what: a.scene.clone(),
        source,
    };
    let (parsed, source) = Scene::load(&a.scene).map_err(scene_error)?;
    let plan = plan_scene(&parsed, &source).map_err(scene_error)?;
    print!("{}", describe_plan(&parsed, &plan));
    Ok(())
}
