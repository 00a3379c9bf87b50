//! The one error type of the multibody crate.

use thiserror::Error;

/// Why a multibody model could not be built or driven.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MultibodyError {
    /// Two links, joints or closures share a name.
    #[error("two {what}s are named {name}")]
    Duplicate {
        /// "link", "joint" or "loop closure".
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A link's mass properties are unphysical.
    #[error("link {link}: {reason}")]
    Inertia {
        /// The link.
        link: String,
        /// Why.
        reason: String,
    },
    /// A joint or loop closure is malformed.
    #[error("joint {joint}: {reason}")]
    Joint {
        /// The joint or closure.
        joint: String,
        /// Why.
        reason: String,
    },
    /// The links and joints do not form one tree.
    #[error("{reason}")]
    Topology {
        /// Why.
        reason: String,
    },
    /// A named part is missing.
    #[error("the model has no {what} named {name}")]
    Missing {
        /// "link", "joint" or "loop closure".
        what: &'static str,
        /// The name looked for.
        name: String,
    },
    /// A simulation setting is unusable.
    #[error("{setting}: {reason}")]
    Setting {
        /// The setting.
        setting: &'static str,
        /// Why.
        reason: String,
    },
    /// The model does not have the cranktrain's structure.
    #[error("not a vengine cranktrain: {reason}")]
    NotACranktrain {
        /// What is missing or wrong.
        reason: String,
    },
}
