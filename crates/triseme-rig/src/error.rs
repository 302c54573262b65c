//! The crate's error type.

/// What can go wrong when deriving character output or rewriting a rig.
#[derive(Debug, thiserror::Error)]
pub enum RigError {
    /// A `.glb` that cannot be read; `origin` names the file, `at` the byte offset.
    #[error("{origin}: not a valid binary glTF at byte {at}: {reason}")]
    Glb {
        /// The file (or other origin) of the bytes.
        origin: String,
        /// Byte offset of the problem.
        at: usize,
        /// What is wrong, and how to fix it.
        reason: String,
    },
    /// A rig that is valid glTF but cannot be animated as asked.
    #[error("{origin}: {reason}")]
    Rig {
        /// The file of the rig.
        origin: String,
        /// What is missing, and how to fix it.
        reason: String,
    },
    /// A name map (`--map`) that cannot be used.
    #[error("{origin}: {reason}")]
    Map {
        /// The map file.
        origin: String,
        /// What is wrong, with the place.
        reason: String,
    },
    /// Too little data to calibrate or derive output.
    #[error("{0}")]
    Insufficient(String),
    /// Invalid arguments (extended shapes, durations, frame rates).
    #[error("{0}")]
    Invalid(String),
}
