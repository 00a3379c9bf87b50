//! The one error type of the recording crate.

/// Why a recording could not be made or read back.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The Rerun SDK refused: opening the sink, logging or flushing.
    #[error("rerun: could not {action}: {reason}")]
    Rerun {
        /// What was being done ("save to out.rrd", "log engine/cylinder_1/rod", …).
        action: String,
        /// The SDK's message.
        reason: String,
    },
    /// A setting outside its range.
    #[error("{setting}: {reason}")]
    Setting {
        /// The setting's name.
        setting: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// A recording could not be read back.
    #[error("{path}: {reason}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// The engine could not be drawn.
    #[error("engine drawing: {reason}")]
    Scene {
        /// Why.
        reason: String,
    },
}

impl RecordError {
    pub(crate) fn rerun(action: impl Into<String>, error: impl std::fmt::Display) -> Self {
        RecordError::Rerun {
            action: action.into(),
            reason: error.to_string(),
        }
    }
}
