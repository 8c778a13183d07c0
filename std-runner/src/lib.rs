//! silodem: the runner library — scene files, runs (fill, discharge, outputs,
//! checkpoints), flow-rate analysis, plots and the kernel's validation scenarios.

pub mod cg;
pub mod commands;
pub mod dump;
pub mod engine;
pub mod fit;
pub mod flow;
pub mod fpenv;
pub mod io;
pub mod parallel;
pub mod plot;
pub mod ranges;
pub mod rng;
pub mod run;
pub mod scene;
pub mod stats;
pub mod sweep;
pub mod trade;
pub mod validate;
