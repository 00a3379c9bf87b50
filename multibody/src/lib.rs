//! # vengine-multibody
//!
//! The rapier3d-f64 rigid-body model of vengine's cranktrain: the independent check of the
//! closed-form equations of `vengine-analytic`, as the thesis checked them in MSC ADAMS
//! (Ch. 4.4). Built from URDF through `vengine-urdf`.
#![deny(missing_docs)]

pub use rapier3d_f64 as rapier;
