//! # vengine-record
//!
//! [Rerun](https://rerun.io) recordings of vengine's cranktrain: the crank webs and pins, rods,
//! pistons, bores and offset lines of every cylinder drawn to the engine's dimensions and moved
//! per step, beside the curves an engineer reviews them with (piston position, velocity and
//! acceleration, rod angle, cylinder volume, inertia torque per cylinder and in total, valve
//! lift). The same drawing records a verification run (the rapier bodies with the analytic
//! mechanism overlaid as a ghost) and a simulated run.
//!
//! The Rerun SDK is built without its viewer, telemetry, web server or importers; open the
//! recordings with the `rerun` viewer of the same version (0.36.3, `pip install
//! rerun-sdk==0.36.3`).
//!
//! A recording can be read back ([`RecordedValues::read`]): the values each entity holds at
//! each step, for checks of what a recording shows (the crate's `read_back` tests check an
//! animation's bodies and curves against the mechanism's geometry and energy) or to take
//! curves out of one.
//!
//! ## Layout of a recording
//! - Timelines: `crank_angle` (engine angle in whole degrees, counting on over revolutions) and
//!   `time` (seconds).
//! - 3D (`engine/…`, y up along the cylinder axes, x across, z along the crankshaft; metres):
//!   per cylinder n `engine/cylinder_n/{bore,axis,offset_line}` (static), and the moving
//!   `engine/cylinder_n/{crank,rod,piston}` (a transform per step over static bodies). With a
//!   valvetrain also `engine/cylinder_n/{intake,exhaust}_{valve,cam}`.
//! - Curves (`plots/…`, SI units): `plots/<quantity>/cylinder_n` and `plots/inertia_torque/total`.
#![deny(missing_docs)]

mod animation;
mod drawing;
mod error;
mod read;

pub use animation::{
    animate, blueprint, log_mechanism_series, log_scene_static, open, set_step, AnimationOptions,
    AnimationSummary, Sink, SERIES, VALVE_SERIES,
};
pub use drawing::{
    BodyFrames, CylinderPose, DrawnFollower, Scene, Style, ValveDrawing, ValvePose, ANALYTIC_GHOST,
    ENGINE, RAPIER,
};
pub use error::RecordError;
pub use read::{RecordedValues, Sample, StaticValues};

/// The Rerun SDK this crate records with, under the `rerun` crate's paths (`rerun::Scalars`,
/// `rerun::blueprint::Blueprint`, …), re-exported so the binary and the tests use the very same
/// version: `re_sdk`'s whole API and `re_sdk_types`' archetypes, components and datatypes (every
/// archetype, and the components and datatypes vengine uses, also at the top level), as the
/// `rerun` crate's `sdk` feature exports them, without the rest of that crate.
pub mod rerun {
    pub use re_sdk::*;
    pub use re_sdk_types::archetypes::*;
    pub use re_sdk_types::components::{Color, FillMode};
    pub use re_sdk_types::datatypes::{Angle, RotationAxisAngle};
    pub use re_sdk_types::{archetypes, components, datatypes};
}
