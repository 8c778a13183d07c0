//! silodem: the runner library — scene files, runs (fill, discharge, outputs,
//! checkpoints), flow-rate analysis, plots and the kernel's validation scenarios.

pub mod cg;
pub mod dump;
pub mod engine;
pub mod fit;
pub mod flow;
pub mod fpenv;
pub mod parallel;
pub mod plot;
pub mod run;
pub mod scene;
pub mod sweep;
pub mod trade;
pub mod validate;
