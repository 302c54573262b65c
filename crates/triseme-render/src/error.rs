//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while rendering or writing a preview.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The mesh has no triangles to draw.
    #[error("the mesh has no triangles")]
    EmptyMesh,
    /// A triangle names a vertex the animation does not have.
    #[error("triangle {triangle} names vertex {index}, but the animation has {vertices} vertices")]
    TriangleIndex {
        /// 0-based triangle number.
        triangle: usize,
        /// The offending vertex index.
        index: usize,
        /// Vertices per frame in the animation.
        vertices: usize,
    },
    /// The animation has no frames.
    #[error("the {which} animation has no frames")]
    NoFrames {
        /// `"main"` or `"truth"`.
        which: &'static str,
    },
    /// The truth animation's vertex count differs from the main animation's.
    #[error("the truth animation has {truth} vertices per frame, the main animation {main}")]
    VertexCountMismatch {
        /// Vertices per frame of the main animation.
        main: usize,
        /// Vertices per frame of the truth animation.
        truth: usize,
    },
    /// No frame has a single triangle whose corners are all finite.
    #[error("no frame has a triangle with finite corners (every used vertex is NaN or infinite)")]
    NoFiniteGeometry,
    /// A render option is out of range.
    #[error("render option {name} = {value} is invalid: {reason}")]
    InvalidOption {
        /// The option's field name.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What a valid value looks like.
        reason: &'static str,
    },
    /// There are no frames to encode.
    #[error("no frames to write")]
    NoImages,
    /// Frames of one animation differ in size.
    #[error("frame {index} is {width}x{height}, frame 0 is {first_width}x{first_height}")]
    FrameSizeMismatch {
        /// The first frame that differs.
        index: usize,
        /// Its width.
        width: u32,
        /// Its height.
        height: u32,
        /// Width of frame 0.
        first_width: u32,
        /// Height of frame 0.
        first_height: u32,
    },
    /// The frames are larger than a GIF can hold (65535 pixels a side).
    #[error("a {width}x{height} frame is too large for a GIF (at most 65535 pixels a side)")]
    TooLargeForGif {
        /// Frame width.
        width: u32,
        /// Frame height.
        height: u32,
    },
    /// The frame rate cannot be written as GIF delays.
    #[error("frame rate {fps} fps cannot be played by a GIF (expected a finite rate in (0, 50])")]
    FrameRate {
        /// The offending rate.
        fps: f64,
    },
    /// The PNG or GIF encoder failed.
    #[error("encoding {format} failed: {message}")]
    Encode {
        /// `"PNG"` or `"GIF"`.
        format: &'static str,
        /// The encoder's message.
        message: String,
    },
    /// Writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}
