//! The crate's error type.

use std::path::{Path, PathBuf};

/// Why a viewer page could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ViewError {
    /// The animation bytes are not a `.glb` the page can play.
    #[error("{origin}: not a playable glTF binary (.glb): {detail}")]
    Glb {
        /// Where the bytes came from (a path, or `the .glb bytes`).
        origin: String,
        /// What is wrong, with the byte offset or JSON field and the offending value.
        detail: String,
    },
    /// The audio bytes are not a WAV file a browser plays.
    #[error("{origin}: not a playable WAV file: {detail}")]
    Wav {
        /// Where the bytes came from (a path, or `the WAV bytes`).
        origin: String,
        /// What is wrong, with the byte offset and the offending value.
        detail: String,
    },
    /// The mouth cues are not Rhubarb cues the page can show.
    #[error("{origin}: not Rhubarb mouth cues: {detail}")]
    Cues {
        /// Where the cues came from (a path and line).
        origin: String,
        /// What is wrong, with the offending value.
        detail: String,
    },
    /// Reading an input or writing the page failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
}

impl ViewError {
    /// The same error with `path` as its origin (for bytes that were read from `path`).
    pub fn in_file(self, path: &Path) -> Self {
        let origin = path.display().to_string();
        match self {
            Self::Glb { detail, .. } => Self::Glb { origin, detail },
            Self::Wav { detail, .. } => Self::Wav { origin, detail },
            other => other,
        }
    }
}
