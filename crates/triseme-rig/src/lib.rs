//! Output for characters: what people who animate *their* characters read.
//!
//! * [`rhubarb`]: Rhubarb Lip Sync's nine mouth shapes (A–H, X) as timed cues, derived from the
//!   synthesised landmark motion (lip gap, mouth width) together with the phone labels, written
//!   as Rhubarb's TSV, JSON and XML.
//! * [`arkit`]: the 52 ARKit blendshape weights per frame, solved from geometric definitions on
//!   MediaPipe FaceMesh landmarks with per-speaker ranges ([`Calibration`]), written in the
//!   column layout of Live Link Face CSV exports.
//! * [`glb`]: reading a user's `.glb`, finding meshes whose morph targets carry ARKit names
//!   (`mesh.extras.targetNames`), and adding a morph-target weight animation.
//! * [`testrig`]: a generated CC0 head-like test rig with ARKit-named morph targets.
//!
//! Design choice: a stage crate like the others — it depends on `triseme-core` only, works on
//! plain data (landmark frames in the model's aligned frame, phone alignments) and returns
//! bytes; the facade writes them atomically.

pub mod arkit;
pub mod calibration;
mod error;
pub mod glb;
pub mod mouth;
pub mod rhubarb;
pub mod testrig;

pub use arkit::{ARKIT_NAMES, ArkitWeights};
pub use calibration::{Calibration, CalibrationSample, Range};
pub use error::RigError;
pub use mouth::{MouthFeatures, MouthFrame};
pub use rhubarb::{Cue, CueOptions, FrameTiming, Shape, ShapeSet};
