//! From landmark sequences to composed preview frames: coordinate convention, views,
//! auto-framing, shading, layout and labels.

use triseme_core::LandmarkSeq;
use triseme_core::mesh::drop_triangles_within;

use crate::font::{self, HEIGHT};
use crate::raster::{Canvas, ScreenVertex};
use crate::{RenderError, RgbImage};

/// How input coordinates map onto the renderer's camera space, in which `x` points right,
/// `y` up and `z` towards the camera: input axis `i` is multiplied by `scale[i]`.
///
/// The factors carry both the units and the axis directions, so one parameter covers data in
/// image coordinates ([`Convention::GRID`]) and data in a y-up model frame ([`Convention::Y_UP`]).
/// Two sign flips are a rotation; an odd number of flips mirrors the face (the renderer shades
/// both sides of a triangle, so a mirrored face still renders, mirrored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convention {
    /// Factor for input x, y, z.
    pub scale: [f32; 3],
}

impl Convention {
    /// GRID / MediaPipe FaceMesh landmarks: x / 360 and y / 288 of the video image with y down,
    /// z at x's scale with smaller z nearer the camera. Maps to pixels with y up and z towards
    /// the camera: `(360 x, −288 y, −360 z)`.
    pub const GRID: Convention = Convention { scale: [360.0, -288.0, -360.0] };
    /// Already x right, y up, z towards the camera (e.g. the canonical face model, in cm).
    pub const Y_UP: Convention = Convention { scale: [1.0, 1.0, 1.0] };
}

impl Default for Convention {
    fn default() -> Convention {
        Convention::GRID
    }
}

/// A camera orbiting the face about the vertical axis through the centre of its bounding box.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// Label drawn on the panel, e.g. `"FRONT"`.
    pub name: String,
    /// Orbit angle in degrees: 0 looks at the face from the front; 90 looks at its right side
    /// (the side on the left of the frontal view), so the nose points to the right.
    pub yaw_degrees: f32,
}

impl View {
    /// The frontal view (yaw 0).
    pub fn frontal() -> View {
        View { name: "FRONT".into(), yaw_degrees: 0.0 }
    }

    /// The profile view (yaw 90°).
    pub fn profile() -> View {
        View { name: "PROFILE".into(), yaw_degrees: 90.0 }
    }
}

/// Flat (one normal per triangle) or Gouraud (area-weighted vertex normals, intensity
/// interpolated across the triangle) Lambert shading.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shading {
    /// One intensity per triangle.
    Flat,
    /// Intensities at the corners, interpolated.
    #[default]
    Gouraud,
}

/// Where the truth animation goes when there is one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// A second row of views under the main animation's row.
    #[default]
    TruthBelow,
    /// The truth's views to the right of the main animation's views, in one row.
    TruthRight,
}

/// How to draw. Every field has a sensible default ([`RenderOptions::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Input coordinate convention.
    pub convention: Convention,
    /// The views, left to right (default: frontal and profile).
    pub views: Vec<View>,
    /// Width of one view's panel in pixels.
    pub panel_width: u32,
    /// Height of one view's drawing area in pixels (the label strip comes on top).
    pub panel_height: u32,
    /// Free border on every side of the framed face, as a fraction of the panel, in `[0, 0.45]`.
    pub margin: f32,
    /// Flat or Gouraud shading.
    pub shading: Shading,
    /// Direction towards the light in camera space (x right, y up, z towards the camera); fixed
    /// to the camera, so every view is lit alike. Need not be normalised; must not be zero.
    pub light: [f32; 3],
    /// Ambient share of the intensity, in `[0, 1]`: intensity = ambient + (1 − ambient) · max(0, n·l).
    pub ambient: f32,
    /// Base colour of the main animation's surface.
    pub colour: [u8; 3],
    /// Base colour of the truth animation's surface.
    pub truth_colour: [u8; 3],
    /// Triangles whose three corners are all in this set are not drawn (e.g. the triangles that
    /// close the mouth and eyes of the FaceMesh topology, see [`crate::mediapipe`]). Indices at or
    /// beyond the vertex count never match a corner.
    pub drop_within: Vec<usize>,
    /// Where the truth animation goes.
    pub layout: Layout,
    /// Whether to draw the label strip (view names, row labels, frame counter).
    pub labels: bool,
    /// Row label of the main animation when a truth animation is shown.
    pub main_label: String,
    /// Row label of the truth animation.
    pub truth_label: String,
    /// Font pixel size of the labels (1 = 5×7 pixels a glyph), in `1..=8`.
    pub text_scale: u32,
    /// Supersampling factor per axis (anti-aliasing), in `1..=8`.
    pub supersample: u32,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        RenderOptions {
            convention: Convention::GRID,
            views: vec![View::frontal(), View::profile()],
            panel_width: 240,
            panel_height: 280,
            margin: 0.06,
            shading: Shading::Gouraud,
            light: [-0.4, 0.5, 1.0],
            ambient: 0.2,
            colour: [226, 188, 164],
            truth_colour: [160, 182, 222],
            drop_within: Vec::new(),
            layout: Layout::TruthBelow,
            labels: true,
            main_label: "SYNTHESIS".into(),
            truth_label: "TRUTH".into(),
            text_scale: 2,
            supersample: 2,
        }
    }
}

/// What to render: a triangle mesh animated by one landmark sequence, optionally beside a second
/// ("truth") sequence with the same vertices. Frame `t` of the output shows frame `t` of each; when
/// one sequence is shorter, its last frame is held.
#[derive(Debug, Clone)]
pub struct RenderInput<'a> {
    /// Triangles as 0-based vertex indices.
    pub triangles: &'a [[usize; 3]],
    /// The animation.
    pub animation: &'a LandmarkSeq,
    /// The ground truth to show beside it.
    pub truth: Option<&'a LandmarkSeq>,
    /// How to draw.
    pub options: RenderOptions,
}

const WHITE: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [0, 0, 0];
const GRID_LINE: [u8; 3] = [210, 210, 210];

fn invalid(name: &'static str, value: impl std::fmt::Display, reason: &'static str) -> RenderError {
    RenderError::InvalidOption { name, value: value.to_string(), reason }
}

fn validate(o: &RenderOptions) -> Result<(), RenderError> {
    if o.convention.scale.iter().any(|s| !s.is_finite() || *s == 0.0) {
        return Err(invalid(
            "convention.scale",
            format!("{:?}", o.convention.scale),
            "finite, non-zero factors",
        ));
    }
    if o.views.is_empty() {
        return Err(invalid("views", "[]", "at least one view"));
    }
    if let Some(v) = o.views.iter().find(|v| !v.yaw_degrees.is_finite()) {
        return Err(invalid("views.yaw_degrees", v.yaw_degrees, "a finite angle"));
    }
    if !(16..=4096).contains(&o.panel_width) {
        return Err(invalid("panel_width", o.panel_width, "between 16 and 4096 pixels"));
    }
    if !(16..=4096).contains(&o.panel_height) {
        return Err(invalid("panel_height", o.panel_height, "between 16 and 4096 pixels"));
    }
    if !(0.0..=0.45).contains(&o.margin) {
        return Err(invalid("margin", o.margin, "a fraction in [0, 0.45]"));
    }
    let l2: f32 = o.light.iter().map(|v| v * v).sum();
    if !l2.is_finite() || l2 == 0.0 {
        return Err(invalid("light", format!("{:?}", o.light), "a finite, non-zero direction"));
    }
    if !(0.0..=1.0).contains(&o.ambient) {
        return Err(invalid("ambient", o.ambient, "a share in [0, 1]"));
    }
    if !(1..=8).contains(&o.text_scale) {
        return Err(invalid("text_scale", o.text_scale, "an integer in 1..=8"));
    }
    if !(1..=8).contains(&o.supersample) {
        return Err(invalid("supersample", o.supersample, "an integer in 1..=8"));
    }
    Ok(())
}

/// Per-view camera: rotation and the 2-D centre of the framed box.
#[derive(Debug)]
struct Camera {
    cos: f32,
    sin: f32,
    centre: [f32; 2],
}

/// Everything fixed for the whole animation.
#[derive(Debug)]
struct Frame3 {
    convention: [f32; 3],
    centre: [f32; 3],
    scale: f32,
    cameras: Vec<Camera>,
}

impl Frame3 {
    /// Camera-space position of raw point `p` in view `v` (before framing).
    fn to_view(&self, p: [f32; 3], cam: &Camera) -> [f32; 3] {
        let x = p[0] * self.convention[0] - self.centre[0];
        let y = p[1] * self.convention[1] - self.centre[1];
        let z = p[2] * self.convention[2] - self.centre[2];
        [x * cam.cos + z * cam.sin, y, -x * cam.sin + z * cam.cos]
    }
}

fn finite3(p: [f32; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

/// The vertices any kept triangle uses.
fn used_vertices(triangles: &[[usize; 3]], points: usize) -> Vec<usize> {
    let mut used = vec![false; points];
    for t in triangles {
        for &i in t {
            used[i] = true;
        }
    }
    (0..points).filter(|&i| used[i]).collect()
}

/// Fits the box of every finite used vertex of every frame into the panels, one scale for all views.
fn framing(
    seqs: &[&LandmarkSeq],
    used: &[usize],
    triangles: &[[usize; 3]],
    o: &RenderOptions,
) -> Result<Frame3, RenderError> {
    let conv = o.convention.scale;
    // A frame contributes only through triangles it can draw, so a stray finite vertex in an
    // otherwise missing frame cannot stretch the box.
    let drawable =
        |s: &LandmarkSeq, t: usize| triangles.iter().any(|tri| tri.iter().all(|&i| finite3(s.point(t, i))));
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    let mut any = false;
    for s in seqs {
        for t in 0..s.frames() {
            if !drawable(s, t) {
                continue;
            }
            any = true;
            for &i in used {
                let p = s.point(t, i);
                if finite3(p) {
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k] * conv[k]);
                        hi[k] = hi[k].max(p[k] * conv[k]);
                    }
                }
            }
        }
    }
    if !any {
        return Err(RenderError::NoFiniteGeometry);
    }
    let centre = [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]));
    let mut frame = Frame3 { convention: conv, centre, scale: 1.0, cameras: Vec::new() };
    let draw_w = o.panel_width as f32 * (1.0 - 2.0 * o.margin);
    let draw_h = o.panel_height as f32 * (1.0 - 2.0 * o.margin);
    let mut scale = f32::INFINITY;
    for v in &o.views {
        let (sin, cos) = v.yaw_degrees.to_radians().sin_cos();
        let mut cam = Camera { cos, sin, centre: [0.0; 2] };
        let mut lo2 = [f32::INFINITY; 2];
        let mut hi2 = [f32::NEG_INFINITY; 2];
        for s in seqs {
            for t in 0..s.frames() {
                if !drawable(s, t) {
                    continue;
                }
                for &i in used {
                    let p = s.point(t, i);
                    if finite3(p) {
                        let q = frame.to_view(p, &cam);
                        for k in 0..2 {
                            lo2[k] = lo2[k].min(q[k]);
                            hi2[k] = hi2[k].max(q[k]);
                        }
                    }
                }
            }
        }
        cam.centre = [0.5 * (lo2[0] + hi2[0]), 0.5 * (lo2[1] + hi2[1])];
        let (w, h) = (hi2[0] - lo2[0], hi2[1] - lo2[1]);
        if w > 0.0 {
            scale = scale.min(draw_w / w);
        }
        if h > 0.0 {
            scale = scale.min(draw_h / h);
        }
        frame.cameras.push(cam);
    }
    frame.scale = if scale.is_finite() { scale } else { 1.0 };
    Ok(frame)
}

/// Precomputed per-frame geometry shared by a panel's triangles.
struct PanelGeometry {
    screen: Vec<ScreenVertex>,
    view: Vec<[f32; 3]>,
}

fn normalise(v: [f32; 3]) -> Option<[f32; 3]> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    (n > 0.0 && n.is_finite()).then(|| v.map(|c| c / n))
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Draws one view of one frame; returns whether any triangle was drawable.
#[allow(clippy::too_many_arguments)]
fn draw_panel(
    frame: &[f32],
    triangles: &[[usize; 3]],
    used: &[usize],
    geom: &Frame3,
    cam: &Camera,
    o: &RenderOptions,
    base: [u8; 3],
    light: [f32; 3],
    scratch: &mut PanelGeometry,
) -> (RgbImage, bool) {
    let ss = o.supersample as usize;
    let (w, h) = (o.panel_width as usize * ss, o.panel_height as usize * ss);
    let k = geom.scale * ss as f32;
    let (half_w, half_h) = (w as f32 * 0.5, h as f32 * 0.5);
    let points = frame.len() / 3;
    scratch.screen.clear();
    scratch.screen.resize(points, [f32::NAN; 3]);
    scratch.view.clear();
    scratch.view.resize(points, [f32::NAN; 3]);
    for &i in used {
        let p = [frame[3 * i], frame[3 * i + 1], frame[3 * i + 2]];
        if !finite3(p) {
            continue;
        }
        let q = geom.to_view(p, cam);
        scratch.view[i] = q;
        scratch.screen[i] = [half_w + k * (q[0] - cam.centre[0]), half_h - k * (q[1] - cam.centre[1]), q[2]];
    }
    // Face normals (un-normalised, so their sum weights by area) in camera space.
    let face_n: Vec<Option<[f32; 3]>> = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| scratch.view[i]);
            (finite3(a) && finite3(b) && finite3(c)).then(|| cross(sub(b, a), sub(c, a)))
        })
        .collect();
    // Vertex normals: the area-weighted sum of the incident face normals, with the summed
    // magnitudes beside it, so a vertex whose faces cancel out (a fold, or a triangle listed
    // twice with opposite windings) can fall back to the face normal instead of noise.
    let mut vertex_n = Vec::new();
    if o.shading == Shading::Gouraud {
        vertex_n = vec![([0.0f32; 3], 0.0f32); points];
        for (t, n) in triangles.iter().zip(&face_n) {
            if let Some(n) = n {
                let len = dot(*n, *n).sqrt();
                for &i in t {
                    let (sum, magnitude) = &mut vertex_n[i];
                    for (s, c) in sum.iter_mut().zip(n) {
                        *s += c;
                    }
                    *magnitude += len;
                }
            }
        }
    }
    let lambert = |n: [f32; 3]| o.ambient + (1.0 - o.ambient) * dot(n, light).max(0.0);
    let base_f = base.map(f32::from);
    let mut canvas = Canvas::new(w, h, WHITE);
    let mut drawable = false;
    for (t, n) in triangles.iter().zip(&face_n) {
        let Some(n) = *n else { continue };
        drawable = true;
        let Some(unit) = normalise(n) else { continue };
        // Two-sided lighting: the side facing the camera is the lit side.
        let flip = if unit[2] < 0.0 { -1.0 } else { 1.0 };
        let intensity = match o.shading {
            Shading::Flat => [lambert(unit.map(|c| c * flip)); 3],
            Shading::Gouraud => t.map(|i| {
                let (sum, magnitude) = vertex_n[i];
                let vn = if dot(sum, sum).sqrt() > 0.05 * magnitude { normalise(sum) } else { None };
                let vn = vn.unwrap_or(unit);
                // Orient the vertex normal to this triangle's side, so triangles listed with
                // either winding are lit alike, then turn that side towards the camera.
                let side = if dot(vn, unit) < 0.0 { -flip } else { flip };
                lambert(vn.map(|c| c * side))
            }),
        };
        canvas.triangle(t.map(|i| scratch.screen[i]), intensity, base_f);
    }
    (canvas.downsample(ss), drawable)
}

/// `text` cut to the glyphs that fit a `width`-pixel panel with its padding.
fn fit(text: &str, width: u32, scale: u32) -> String {
    let room = width.saturating_sub(4 * scale) / (font::ADVANCE * scale);
    text.chars().take(room as usize).collect()
}

fn strip_height(o: &RenderOptions) -> u32 {
    if o.labels { HEIGHT * o.text_scale + 4 * o.text_scale } else { 0 }
}

/// A validated, framed render job that draws one composed frame at a time, for callers that
/// stream frames (e.g. to a PNG folder) instead of holding them all; [`render_frames`] draws
/// them all.
#[derive(Debug)]
pub struct Renderer<'a> {
    options: &'a RenderOptions,
    seqs: Vec<&'a LandmarkSeq>,
    triangles: Vec<[usize; 3]>,
    used: Vec<usize>,
    geom: Frame3,
    light: [f32; 3],
    cols: u32,
    rows: u32,
    strip: u32,
    total: usize,
}

impl<'a> Renderer<'a> {
    /// Checks the input and fixes the framing for the whole animation.
    pub fn new(input: &'a RenderInput<'a>) -> Result<Renderer<'a>, RenderError> {
        let o = &input.options;
        validate(o)?;
        let anim = input.animation;
        if anim.frames() == 0 {
            return Err(RenderError::NoFrames { which: "main" });
        }
        if input.triangles.is_empty() {
            return Err(RenderError::EmptyMesh);
        }
        for (ti, t) in input.triangles.iter().enumerate() {
            if let Some(&index) = t.iter().find(|&&i| i >= anim.points()) {
                return Err(RenderError::TriangleIndex { triangle: ti, index, vertices: anim.points() });
            }
        }
        let mut seqs = vec![anim];
        if let Some(truth) = input.truth {
            if truth.frames() == 0 {
                return Err(RenderError::NoFrames { which: "truth" });
            }
            if truth.points() != anim.points() {
                return Err(RenderError::VertexCountMismatch { main: anim.points(), truth: truth.points() });
            }
            seqs.push(truth);
        }
        let triangles = drop_triangles_within(input.triangles, &o.drop_within);
        if triangles.is_empty() {
            return Err(RenderError::EmptyMesh);
        }
        let used = used_vertices(&triangles, anim.points());
        let geom = framing(&seqs, &used, &triangles, o)?;
        let light = normalise(o.light).expect("validated light");
        let views = o.views.len() as u32;
        let (cols, rows) = match (seqs.len(), o.layout) {
            (1, _) => (views, 1),
            (_, Layout::TruthBelow) => (views, 2),
            (_, Layout::TruthRight) => (2 * views, 1),
        };
        let total = seqs.iter().map(|s| s.frames()).max().unwrap_or(0);
        Ok(Renderer {
            options: o,
            seqs,
            triangles,
            used,
            geom,
            light,
            cols,
            rows,
            strip: strip_height(o),
            total,
        })
    }

    /// Number of output frames: the longer sequence's.
    pub fn frames(&self) -> usize {
        self.total
    }

    /// Width and height of every output frame.
    pub fn size(&self) -> (u32, u32) {
        let ph = self.options.panel_height + self.strip;
        (self.cols * self.options.panel_width, self.rows * ph + self.strip)
    }

    /// Draws output frame `t`.
    ///
    /// # Panics
    /// If `t >= self.frames()`.
    pub fn render(&self, t: usize) -> RgbImage {
        assert!(t < self.total, "frame {t} of {}", self.total);
        let o = self.options;
        let views = o.views.len() as u32;
        let (pw, ph) = (o.panel_width, o.panel_height + self.strip);
        let (cols, rows, strip) = (self.cols, self.rows, self.strip);
        let (w, h) = self.size();
        let mut image = RgbImage::new(w, h, WHITE);
        let mut scratch = PanelGeometry { screen: Vec::new(), view: Vec::new() };
        for (r, seq) in self.seqs.iter().enumerate() {
            let frame = seq.frame(t.min(seq.frames() - 1));
            let base = if r == 0 { o.colour } else { o.truth_colour };
            for (v, (view, cam)) in o.views.iter().zip(&self.geom.cameras).enumerate() {
                let (panel, drawable) = draw_panel(
                    frame,
                    &self.triangles,
                    &self.used,
                    &self.geom,
                    cam,
                    o,
                    base,
                    self.light,
                    &mut scratch,
                );
                let (col, row) = match o.layout {
                    Layout::TruthBelow => (v as u32, r as u32),
                    Layout::TruthRight => (r as u32 * views + v as u32, 0),
                };
                let (x0, y0) = (col * pw, row * ph);
                image.blit(&panel, x0, y0 + strip);
                let s = o.text_scale;
                if !drawable {
                    let msg = "NO DATA";
                    let tx = i64::from(x0 + pw / 2) - i64::from(font::text_width(msg, s) / 2);
                    font::draw_text(&mut image, tx, i64::from(y0 + strip + o.panel_height / 2), msg, s, INK);
                }
                if o.labels {
                    let label = if self.seqs.len() > 1 {
                        let row_label = if r == 0 { &o.main_label } else { &o.truth_label };
                        format!("{row_label} {}", view.name)
                    } else {
                        view.name.clone()
                    };
                    let label = fit(&label, pw, s);
                    let pad = i64::from(2 * s);
                    font::draw_text(&mut image, i64::from(x0) + pad, i64::from(y0) + pad, &label, s, INK);
                }
            }
        }
        if o.labels {
            let s = o.text_scale;
            let counter = fit(&format!("FRAME {}/{}", t + 1, self.total), cols * pw, s);
            let pad = i64::from(2 * s);
            font::draw_text(&mut image, pad, i64::from(rows * ph) + pad, &counter, s, INK);
        }
        // Thin separators between panels (and above the footer).
        for c in 1..cols {
            for y in 0..rows * ph {
                image.put_pixel(i64::from(c * pw), i64::from(y), GRID_LINE);
            }
        }
        for r in 1..rows + u32::from(o.labels) {
            for x in 0..cols * pw {
                image.put_pixel(i64::from(x), i64::from(r * ph), GRID_LINE);
            }
        }
        image
    }
}

/// Renders every frame of the animation (and the truth beside it) as composed preview images:
/// one panel per view, the truth in a second row or to the right (see [`Layout`]), a label strip
/// over each panel and a footer with the frame counter `FRAME t/T` (1-based), when
/// [`RenderOptions::labels`] is on. Memory: `width × height × 3` bytes a frame; see
/// [`Renderer`] to draw one frame at a time.
///
/// Framing is fixed for the whole animation: the box of every drawable vertex of every frame of
/// both sequences, seen from each view, fits its panel within the margin, at one scale for all
/// views, so sizes are comparable across views and between the two rows. Triangles with a
/// non-finite corner are skipped; a panel with nothing drawable says `NO DATA`.
pub fn render_frames(input: &RenderInput<'_>) -> Result<Vec<RgbImage>, RenderError> {
    let r = Renderer::new(input)?;
    Ok((0..r.frames()).map(|t| r.render(t)).collect())
}
