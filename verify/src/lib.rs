//! # vengine-verify
//!
//! Cross-checks of the analytic equations (`vengine-analytic`) against the rapier multibody
//! model (`vengine-multibody`, built through `vengine-urdf`).
#![deny(missing_docs)]

pub use vengine_analytic as analytic;
pub use vengine_multibody as multibody;
pub use vengine_urdf as urdf;
