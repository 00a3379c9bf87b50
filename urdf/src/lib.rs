//! # vengine-urdf
//!
//! The cranktrain in URDF, both ways, and into rapier:
//! - [`write_cranktrain`]: an engine (analytic geometry, masses, phasing) → URDF text;
//! - [`load_model`] / [`load_cranktrain`]: URDF text → rapier bodies and joints
//!   ([`vengine_multibody::model::Model`]), a general loader for the subset used here;
//! - [`loop_closures`]: the loop closures a URDF carries by vengine's convention.
//!
//! ## Loop closures in URDF
//! URDF describes trees only; a cranktrain has one loop per cylinder (crank → rod → piston →
//! ground). vengine writes each loop closure as a top-level element that standard URDF readers
//! ignore (urdfdom, urdf-rs and most tools skip unknown elements), in the form NVIDIA Isaac
//! Sim's URDF importer reads as `<loop_joint>`:
//!
//! ```xml
//! <loop_joint name="small_end_1" type="revolute">
//!   <link1 link="rod_1" xyz="0 0.13 0" rpy="0 0 0"/>     <!-- frame on the first link -->
//!   <link2 link="piston_1" xyz="0 0 0" rpy="0 0 0"/>     <!-- frame on the second link -->
//!   <axis xyz="0 0 -1"/>                                 <!-- hinge axis, in frame 1 -->
//! </loop_joint>
//! ```
//! The two frames coincide but for rotation about the axis. Only `type="revolute"` is used.
//!
//! ## The subset of URDF the loader reads
//! Links with `<inertial>` (origin `xyz` and `rpy` honoured: the tensor is rotated into the link
//! frame); a link without mass is allowed only as the fixed root. Joints `continuous`,
//! `revolute`, `prismatic` and `fixed` with `origin` (`xyz`, `rpy`) and `axis`; limits, dynamics,
//! mimic and safety elements are ignored (the model has neither limits nor friction). Visual and
//! collision geometry are ignored. Anything else (`floating`, `planar`, `spherical` joints,
//! several roots, a link with two parents) is refused with a message naming it.
#![deny(missing_docs)]

mod loader;
mod writer;

pub use loader::{load_cranktrain, load_model, loop_closures, LoopClosure};
pub use urdf_rs;
pub use writer::{write_cranktrain, CranktrainUrdf, CYLINDER_PITCH_BORES};

use thiserror::Error;

/// Why a URDF could not be read, written or turned into a model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum UrdfError {
    /// Not well-formed XML or not URDF.
    #[error("not a readable URDF: {reason}")]
    Parse {
        /// The parser's reason.
        reason: String,
    },
    /// A joint type the loader does not support.
    #[error("joint {joint}: type {kind} is not supported (continuous, revolute, prismatic and fixed are)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A `<loop_joint>` element is malformed.
    #[error("loop_joint {name}: {reason}")]
    LoopJoint {
        /// Its name (or "?" when it has none).
        name: String,
        /// Why.
        reason: String,
    },
    /// A joint or loop joint names a link the file does not have.
    #[error("{element} {name} refers to link {link}, which the file does not define")]
    UnknownLink {
        /// "joint" or "loop_joint".
        element: &'static str,
        /// The element's name.
        name: String,
        /// The missing link.
        link: String,
    },
    /// A value is not a finite number.
    #[error("{element} {name}: {reason}")]
    Value {
        /// "link", "joint" or "loop_joint".
        element: &'static str,
        /// The element's name.
        name: String,
        /// Why.
        reason: String,
    },
    /// The rapier model refused the structure.
    #[error(transparent)]
    Model(#[from] vengine_multibody::MultibodyError),
}
