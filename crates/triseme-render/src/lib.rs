//! Software-rendered previews of triseme animations: a triangle mesh animated by per-frame
//! vertex positions, z-buffered and Lambert-shaded, seen from the front and in profile side by
//! side (optionally beside a ground-truth animation), written as a PNG per frame or as an
//! animated GIF at the animation's frame rate.
//!
//! Design choice: everything is plain CPU code over plain data. The crate takes triangles and
//! [`LandmarkSeq`](triseme_core::LandmarkSeq)s, knows nothing about models or input files, needs
//! no GPU and no system library (pure-Rust `png` and `gif` encoders), and is deterministic: the
//! same input gives the same bytes. Framing is fixed per animation (the box of every frame),
//! so a moving head moves in the picture instead of being re-centred frame by frame.
//!
//! ```
//! use triseme_core::LandmarkSeq;
//! use triseme_render::{Convention, RenderInput, RenderOptions, View, render_frames, encode_gif};
//!
//! // One triangle, two frames, in a y-up frame.
//! let seq = LandmarkSeq::new(2, 3, vec![0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 1., 0.5])?;
//! let options = RenderOptions { convention: Convention::Y_UP, views: vec![View::frontal()], ..RenderOptions::default() };
//! let frames = render_frames(&RenderInput { triangles: &[[0, 1, 2]], animation: &seq, truth: None, options })?;
//! let gif = encode_gif(&frames, 25.0)?;
//! assert_eq!(&gif[..6], b"GIF89a");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod encode;
mod error;
mod font;
mod image;
/// The triangles not dropped by a landmark set (`triseme_core::mesh`).
pub use triseme_core::mesh::drop_triangles_within;
/// FaceMesh's opening contours (`triseme_core::mesh::mediapipe`, shared with the `.glb` export),
/// for [`RenderOptions::drop_within`].
pub use triseme_core::mesh::mediapipe;
mod raster;
mod scene;

pub use encode::{encode_gif, encode_png, gif_delays, write_gif, write_png, write_png_folder};
pub use error::RenderError;
pub use image::RgbImage;
pub use scene::{Convention, Layout, RenderInput, RenderOptions, Renderer, Shading, View, render_frames};
