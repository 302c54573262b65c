//! Readers and writers for the files triseme consumes and produces: Praat TextGrids, HTK
//! `.lab` and TIMIT `.phn` label files, triseme's JSON alignment schema, NPY arrays and OBJ
//! meshes, plus [`atomic`] file output that every writer (here and elsewhere) uses, and the
//! exporters of a synthesised animation: NPY frames, a coefficient CSV, an OBJ sequence and a
//! glTF 2.0 `.glb` with morph targets ([`gltf`], [`GlbExporter`]).
//!
//! This crate knows nothing about the algorithms: it turns bytes into `triseme-core` values
//! ([`Alignment`], [`WordSegment`], [`LandmarkSeq`](triseme_core::LandmarkSeq),
//! [`Matrix`](triseme_core::Matrix)) and plain data ([`TextGrid`], [`NpyArray`], [`Mesh`]) and back.
//!
//! Design choice: every parser is hand-written rather than taken from the `textgrid`, `npyz`
//! or `tobj` crates, because we need
//! * errors that name the file and line (or byte offset) and the offending text, all in one
//!   [`FormatError`] type;
//! * Praat's short TextGrid format, UTF-16 TextGrids and Praat string escaping;
//! * bounded memory on hostile input: no allocation is sized by a number read from the file
//!   before it is checked against the file's length (an NPY header claiming 2^40 elements fails
//!   before allocating; a TextGrid claiming `size = 10^9` allocates by what it actually holds).
//!
//! Every reader has a `read_*(path)` and a `parse_*(bytes, origin)` form; every writer that
//! takes a path writes through [`atomic::write_with`], so no partial output file ever exists.
//! See `docs/formats.md` for what each format accepts and rejects.

/// Atomic file output; the one implementation lives in `triseme-util` (re-exported here, so
/// `triseme_formats::atomic::write_with` keeps working).
pub use triseme_util::atomic;
mod error;
mod export;
mod foreign;
pub mod gltf;
mod htk;
mod interop;
mod json;
mod labfile;
pub mod limits;
mod npy;
mod obj;
mod text;
mod textgrid;

pub use error::{FormatError, FormatErrorKind, MEMORY_ORIGIN, UnmappableLabel};
pub use export::{
    CSV_DEFAULT_DIGITS, CSV_TIME_DECIMALS, CsvExporter, ExportFormat, GlbExporter, NpyExporter,
    obj_sequence_name, write_animation_npy, write_animation_npy_to, write_coefficients_csv,
    write_coefficients_csv_to, write_obj_sequence,
};
pub use gltf::{GlbScene, glb_bytes, write_glb, write_glb_to};
pub use htk::{
    TIMIT_SAMPLE_RATE, htk_lab_to_string, parse_htk_lab, parse_timit_phn, parse_timit_phn_with_rate,
    read_htk_lab, read_timit_phn, read_timit_phn_with_rate, timit_phn_to_string, write_htk_lab,
    write_timit_phn,
};
pub use interop::{
    LabelChoice, NoiseSpan, ROUNDING_OVERLAP, ReadAlignment, ReadOptions, SourceFormat, TierChoice, detect,
    is_phone_tier_name, parse_alignment, read_alignment_file, speaker_of,
};
pub use json::{
    JSON_FORMAT_TAG, JSON_VERSION, json_to_string, parse_json_alignment, read_json_alignment,
    write_json_alignment,
};
pub use npy::{
    NpyArray, NpyData, NpyDtype, parse_npy, parse_npy_landmarks, read_npy, read_npy_landmarks,
    read_npy_matrix, write_npy, write_npy_f16, write_npy_f16_to, write_npy_f32, write_npy_f32_to,
    write_npy_f64, write_npy_f64_to, write_npy_to,
};
pub use obj::{
    Mesh, parse_obj, read_obj, write_obj, write_obj_to, write_obj_with_vertices, write_obj_with_vertices_to,
};
pub use textgrid::{
    Interval, IntervalTier, Point, PointTier, TextGrid, TextGridFormat, Tier, parse_textgrid, read_textgrid,
    read_textgrid_transcript, write_alignment_textgrid, write_textgrid,
};

use triseme_core::{Alignment, WordSegment};

/// A phone alignment with its word segments, as alignment files carry them.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedTranscript {
    /// The phones.
    pub phones: Alignment,
    /// The words, when the file has them (`None` when absent; `Some(vec![])` when present and empty).
    pub words: Option<Vec<WordSegment>>,
}
