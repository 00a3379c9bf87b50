//! # vengine-multibody
//!
//! The rapier3d-f64 rigid-body model of vengine's cranktrain: the independent check of the
//! closed-form equations of `vengine-analytic`, as the thesis checked them in MSC ADAMS
//! (Ch. 4.4). Built from URDF through `vengine-urdf`.
//!
//! - [`model`]: a general tree of links and joints with loop closures in rapier (a
//!   reduced-coordinate multibody plus impulse-joint closures, no colliders, no gravity, no
//!   sleeping, zero joint damping).
//! - [`cam`]: the cam–flat-follower contact on parry geometry (lift and effective radius).
//! - [`cranktrain`]: the cranktrain's roles in such a model (crankshaft, rods, pistons), its
//!   two simulation modes (crank driven at a prescribed speed with the drive torque read back,
//!   or free under an applied torque), and the per-step record.
#![deny(missing_docs)]

pub mod cam;
pub mod cranktrain;
mod error;
pub mod model;

pub use error::MultibodyError;
pub use rapier3d_f64 as rapier;
pub use rapier3d_f64::na;
