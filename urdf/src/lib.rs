//! # vengine-urdf
//!
//! Conversions between the engine description, URDF (read and written with urdf-rs) and the
//! rapier3d-f64 bodies and joints of `vengine-multibody`.
#![deny(missing_docs)]

pub use urdf_rs;
