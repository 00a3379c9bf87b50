//! # vengine
//!
//! A physics-based, cycle-by-cycle virtual spark-ignition engine whose closed-form mechanism
//! equations are verified against a rigid-body model. This crate is the command-line tool and
//! a thin façade over the workspace:
//!
//! - [`analytic`]: the closed-form crank mechanism (thesis Ch. 4), pure math;
//! - [`multibody`]: the rapier3d-f64 rigid-body model of the cranktrain;
//! - [`urdf`]: URDF ⇄ engine ⇄ rapier conversions;
//! - [`verify`]: analytic against multibody cross-checks;
//! - [`engine_file`]: the engine file (TOML) and its validation;
//! - [`tables`]: the CSV tables the command line writes;
//! - [`review`]: the Rerun recordings (`animate`, `verify --rrd`, `simulate --rrd`);
//! - [`plot`]: `--plot FILE.svg|png`, the curves of a table;
//! - [`logs`]: the run-up logs and component files the inertia commands read;
//! - [`mean_value_file`]: the mean-value engine fitted to a map (`map --fit`, `transient`);
//! - [`scenario`]: the simulation scenarios `vengine simulate` reads;
//! - [`traces_file`]: the reduced engine's tables as CSV (`transient --traced-tables`);
//! - [`valvetrain`]: the engine's valvetrain from its `[cams.*]` and `[valves.*]`.
#![deny(missing_docs)]

pub use vengine_analytic as analytic;
pub use vengine_multibody as multibody;
pub use vengine_record as record;
pub use vengine_urdf as urdf;
pub use vengine_verify as verify;

pub mod dcm;
pub mod engine_file;
pub mod logs;
pub mod mean_value_file;
pub mod plot;
pub mod review;
pub mod scenario;
#[cfg(test)]
mod scratch;
pub mod tables;
pub mod traces_file;
pub mod valvetrain;
