//! silodem: the runner library (validation scenarios for now; scenes, runs and analysis follow).

pub mod validate;
