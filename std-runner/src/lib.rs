//! silodem: the runner library — scene files, runs (fill, discharge, outputs,
//! checkpoints), flow-rate analysis, plots and the kernel's validation scenarios.
//!
//! The modules form layers; a module uses only lower layers, and inside a layer only the
//! modules listed before it (`tests/layers.rs` fails on an import that points up;
//! `docs/architecture.md` says where a change goes):
//!
//! | layer | modules | what |
//! |---|---|---|
//! | utilities | [`maths`], [`io`], [`stats`], [`rng`], [`ranges`], [`fpenv`], [`plot`], [`fit`], [`vtk`] | platform-independent float helpers, files, statistics, random draws, range checks, the float environment, figures, fits, binary VTK files and `.pvd` series |
//! | domain | [`flow`], [`cg`], [`scene`], [`dump`], [`parallel`], `mpi_comm`, [`engine`], [`validate`] | Q and clogs, coarse-graining, scene files, particle dumps, the domain decomposition, its MPI communication (feature `mpi`) and the engine over it, the kernel's validation scenes |
//! | run | [`run`] | one run: its stages, observers, outputs, checkpoints |
//! | studies | [`sweep`], [`trade`] | many runs: grids, their report, the speed–accuracy study |
//! | commands | [`commands`] | one function per `silodem` command; `main.rs` is clap and the exit status |

#![warn(missing_docs)]

pub mod cg;
pub mod commands;
pub mod dump;
pub mod engine;
pub mod fit;
pub mod flow;
pub mod fpenv;
pub mod io;
pub mod maths;
#[cfg(feature = "mpi")]
pub mod mpi_comm;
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
pub mod vtk;
