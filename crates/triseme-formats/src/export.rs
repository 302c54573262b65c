//! Exporters for a synthesised [`Animation`]: NPY frames, a CSV of coefficients, an OBJ
//! sequence, and a glTF `.glb` (through [`crate::gltf`]), plus [`Exporter`] implementations
//! so a caller can pick one by the output's extension ([`ExportFormat::from_path`]).
//!
//! Every exporter refuses non-finite values (naming the frame and the point or column) rather
//! than writing NaN, and produces the same bytes for the same input. Frame `n` is at its
//! centre, `(n + 0.5) / fps` seconds, in the CSV's `time` column and the `.glb`'s keyframes.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use triseme_core::{Animation, Exporter, Matrix};

use crate::gltf::{GlbScene, glb_bytes, keyframe_time};
use crate::{FormatError, FormatErrorKind, MEMORY_ORIGIN, atomic, write_npy_f32_to};

/// The output formats an [`Animation`] can be exported to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ExportFormat {
    /// `.npy`: the frames, `(T, P, 3)` float32 ([`NpyExporter`]).
    Npy,
    /// `.csv`: the coefficients per frame ([`CsvExporter`]).
    Csv,
    /// `.glb`: mean mesh, morph targets and a weight animation ([`GlbExporter`]).
    Glb,
}

impl ExportFormat {
    /// The format named by `path`'s extension (case-insensitive `npy`, `csv`, `glb`), if any.
    /// An OBJ sequence is a folder, not one file, so no extension names it: use
    /// [`write_obj_sequence`].
    pub fn from_path(path: &Path) -> Option<ExportFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "npy" => Some(ExportFormat::Npy),
            "csv" => Some(ExportFormat::Csv),
            "glb" => Some(ExportFormat::Glb),
            _ => None,
        }
    }

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Npy => "npy",
            ExportFormat::Csv => "csv",
            ExportFormat::Glb => "glb",
        }
    }
}

fn fail(kind: FormatErrorKind) -> FormatError {
    FormatError::new(MEMORY_ORIGIN, None, kind)
}

fn unrepresentable(detail: String) -> FormatError {
    fail(FormatErrorKind::Unrepresentable { detail })
}

/// Runs `write` into `path` atomically, attributing errors to the path. `check` runs first,
/// so a refused animation never touches the disk.
fn write_path(
    path: &Path,
    check: impl FnOnce() -> Result<(), FormatError>,
    write: impl FnOnce(&mut dyn Write) -> Result<(), FormatError>,
) -> Result<(), FormatError> {
    let origin = path.display().to_string();
    check().map_err(|e| e.with_origin(&origin))?;
    atomic::try_write_with(path, write).map_err(|e| e.with_origin(&origin))
}

/// Checks that every coordinate of every frame is finite.
fn check_frames(animation: &Animation) -> Result<(), FormatError> {
    let frames = &animation.frames;
    let points = frames.points();
    if let Some(i) = frames.as_slice().iter().position(|v| !v.is_finite()) {
        let (t, rest) = (i / (points * 3), i % (points * 3));
        return Err(fail(FormatErrorKind::NonFinite {
            what: format!("frame {t} point {} coordinate {} (0-based)", rest / 3, ["x", "y", "z"][rest % 3]),
            value: f64::from(frames.as_slice()[i]),
        }));
    }
    Ok(())
}

/// The animation's coefficients, checked: present, one row per frame, finite.
fn coefficients(animation: &Animation) -> Result<&Matrix, FormatError> {
    let c = animation.coefficients.as_ref().ok_or_else(|| {
        unrepresentable(
            "an animation without coefficients as coefficients or morph-target weights".to_owned(),
        )
    })?;
    if c.rows() != animation.frames.frames() {
        return Err(fail(FormatErrorKind::Shape {
            shape: vec![c.rows(), c.cols()],
            detail: format!(
                "coefficients for {} frames of an animation of {}",
                c.rows(),
                animation.frames.frames()
            ),
        }));
    }
    if let Some(i) = c.as_slice().iter().position(|v| !v.is_finite()) {
        return Err(fail(FormatErrorKind::NonFinite {
            what: format!("coefficient {} of frame {} (0-based)", i % c.cols(), i / c.cols()),
            value: c.as_slice()[i],
        }));
    }
    Ok(c)
}

fn check_fps(fps: f64) -> Result<(), FormatError> {
    if !fps.is_finite() {
        return Err(fail(FormatErrorKind::NonFinite { what: "fps".to_owned(), value: fps }));
    }
    if fps <= 0.0 {
        return Err(unrepresentable(format!("an animation at {fps} fps (it must be above 0)")));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// NPY

/// Writes `animation.frames` as an NPY array of shape `(T, P, 3)`, float32, C order, in the
/// frames' own coordinates (the corpus's convention), to `w`.
pub fn write_animation_npy_to(w: &mut dyn Write, animation: &Animation) -> Result<(), FormatError> {
    check_frames(animation)?;
    let f = &animation.frames;
    write_npy_f32_to(w, &[f.frames(), f.points(), 3], f.as_slice())
}

/// Writes `animation.frames` as `(T, P, 3)` float32 NPY to `path` atomically.
pub fn write_animation_npy(path: &Path, animation: &Animation) -> Result<(), FormatError> {
    write_path(path, || check_frames(animation), |w| write_animation_npy_to(w, animation))
}

/// [`Exporter`] for [`write_animation_npy_to`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NpyExporter;

impl Exporter for NpyExporter {
    type Error = FormatError;
    fn export(&self, animation: &Animation, out: &mut dyn Write) -> Result<(), FormatError> {
        write_animation_npy_to(out, animation)
    }
}

// ---------------------------------------------------------------------------------------------
// CSV

/// Significant digits of each coefficient in the CSV by default: 9, the digits an `f32` needs to
/// come back exactly (the coefficients are `f64`; 17 digits recover those exactly).
pub const CSV_DEFAULT_DIGITS: usize = 9;

/// Decimals of the CSV's `time` column (microseconds).
pub const CSV_TIME_DECIMALS: usize = 6;

/// Writes the coefficients of an animation as CSV.
///
/// The header is `frame,time,c1,...,ck`; then one line per frame: the 0-based frame number,
/// the time of the frame's centre `(n + 0.5) / fps` in seconds with 6 decimals, and each
/// coefficient in scientific notation with `digits` significant digits (`{:.8e}` for 9:
/// `-1.23456789e-3`). Lines end with `\n`. The format is fixed, so the bytes depend on nothing
/// but the values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CsvExporter {
    /// Significant digits per coefficient, 1 to 17 (17 recovers any `f64` exactly).
    pub digits: usize,
}

impl Default for CsvExporter {
    fn default() -> Self {
        CsvExporter { digits: CSV_DEFAULT_DIGITS }
    }
}

impl CsvExporter {
    fn check(&self, animation: &Animation) -> Result<(), FormatError> {
        if !(1..=17).contains(&self.digits) {
            return Err(unrepresentable(format!(
                "coefficients with {} significant digits (1 to 17 are supported)",
                self.digits
            )));
        }
        check_fps(animation.fps)?;
        coefficients(animation).map(|_| ())
    }

    /// The whole CSV as text.
    pub fn render(&self, animation: &Animation) -> Result<String, FormatError> {
        self.check(animation)?;
        let c = coefficients(animation)?;
        let mut out = String::with_capacity((c.rows() + 1) * (16 + c.cols() * (self.digits + 8)));
        out.push_str("frame,time");
        for j in 1..=c.cols() {
            let _ = write!(out, ",c{j}");
        }
        out.push('\n');
        let precision = self.digits - 1;
        for (n, row) in c.iter_rows().enumerate() {
            let _ = write!(out, "{n},{:.*}", CSV_TIME_DECIMALS, keyframe_time(n, animation.fps));
            for &x in row {
                let _ = write!(out, ",{x:.precision$e}");
            }
            out.push('\n');
        }
        Ok(out)
    }

    /// Writes the CSV to `path` atomically.
    pub fn write(&self, path: &Path, animation: &Animation) -> Result<(), FormatError> {
        write_path(
            path,
            || self.check(animation),
            |w| w.write_all(self.render(animation)?.as_bytes()).map_err(FormatError::from),
        )
    }
}

impl Exporter for CsvExporter {
    type Error = FormatError;
    fn export(&self, animation: &Animation, out: &mut dyn Write) -> Result<(), FormatError> {
        out.write_all(self.render(animation)?.as_bytes()).map_err(FormatError::from)
    }
}

/// Writes the coefficients of `animation` as CSV to `path` atomically, with
/// [`CsvExporter::default`]'s 9 significant digits.
pub fn write_coefficients_csv(path: &Path, animation: &Animation) -> Result<(), FormatError> {
    CsvExporter::default().write(path, animation)
}

/// Like [`write_coefficients_csv`], to a writer.
pub fn write_coefficients_csv_to(w: &mut dyn Write, animation: &Animation) -> Result<(), FormatError> {
    CsvExporter::default().export(animation, w)
}

// ---------------------------------------------------------------------------------------------
// OBJ sequence

/// The file name of frame `t` of a `frames`-long sequence: `prefix_0007.obj`, with at least 4
/// digits and as many as the last frame needs, so the names sort in frame order.
pub fn obj_sequence_name(prefix: &str, t: usize, frames: usize) -> String {
    let width = frames.saturating_sub(1).max(1).ilog10() as usize + 1;
    format!("{prefix}_{t:0w$}.obj", w = width.max(4))
}

/// Writes every frame of `animation` as an OBJ file `dir/prefix_0000.obj`, ... (names from
/// [`obj_sequence_name`]) with `triangles` as faces, and returns the paths in frame order.
///
/// `dir` is created if needed; each file is written atomically. Each file starts with a comment
/// naming the frame and its time, then `v x y z` lines (shortest round-trip `f32` numbers) and
/// 1-based `f a b c` lines, the layout [`write_obj`](crate::write_obj) uses. `prefix` must be a
/// plain file-name part (non-empty, no path separator). Everything is checked before the first
/// file is written: finite coordinates, triangle indices below the point count.
///
/// The folder is replaced as a whole ([`atomic::replace_dir_with`]): the frames are written
/// into a temporary folder beside it, which is renamed over `dir` only when every frame is
/// written, so no frame of an older, longer sequence stays behind and a failure (a full disk)
/// leaves the old folder as it was. An existing `dir` that holds anything but `.obj` files is
/// refused rather than replaced (it is not an OBJ sequence). The returned paths are in `dir`.
pub fn write_obj_sequence(
    dir: &Path,
    animation: &Animation,
    triangles: &[[u32; 3]],
    prefix: &str,
) -> Result<Vec<PathBuf>, FormatError> {
    let origin = dir.display().to_string();
    let check = || -> Result<(), FormatError> {
        if prefix.is_empty() || prefix.contains(['/', '\\']) || prefix == "." || prefix == ".." {
            return Err(unrepresentable(format!(
                "an OBJ sequence with prefix {prefix:?} (it must be a non-empty file-name part without a path \
                 separator)"
            )));
        }
        check_fps(animation.fps)?;
        check_frames(animation)?;
        let points = animation.frames.points();
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(corner) = tri.iter().position(|&i| i as usize >= points) {
                return Err(fail(FormatErrorKind::FaceIndex {
                    index: i64::from(tri[corner]),
                    detail: format!(
                        "triangle {t} corner {corner} (0-based) is out of range for {points} points"
                    ),
                }));
            }
        }
        Ok(())
    };
    check().map_err(|e| e.with_origin(&origin))?;
    if dir.exists() {
        check_replaceable_sequence(dir)?;
    } else if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| FormatError::io(parent, e))?;
    }

    let frames = animation.frames.frames();
    let mut faces = String::with_capacity(triangles.len() * 16);
    for tri in triangles {
        let _ = writeln!(faces, "f {} {} {}", tri[0] + 1, tri[1] + 1, tri[2] + 1);
    }
    let names: Vec<String> = (0..frames).map(|t| obj_sequence_name(prefix, t, frames)).collect();
    let write_all = |temp: &Path| -> Result<(), FormatError> {
        let mut text = String::new();
        for (t, name) in names.iter().enumerate() {
            text.clear();
            let _ = writeln!(
                text,
                "# triseme OBJ sequence: frame {t} of {frames}, t = {:.*} s",
                CSV_TIME_DECIMALS,
                keyframe_time(t, animation.fps)
            );
            for p in animation.frames.frame(t).chunks_exact(3) {
                let _ = writeln!(text, "v {} {} {}", p[0], p[1], p[2]);
            }
            text.push_str(&faces);
            let shown = dir.join(name);
            let io = |e: std::io::Error| FormatError::io(&shown, e);
            let mut f = std::fs::File::create(temp.join(name)).map_err(io)?;
            f.write_all(text.as_bytes()).map_err(io)?;
            f.sync_all().map_err(io)?;
        }
        Ok(())
    };
    atomic::replace_dir_with(dir, write_all)
        .map_err(|e| if e.origin == MEMORY_ORIGIN { e.with_origin(dir.display().to_string()) } else { e })?;
    Ok(names.into_iter().map(|n| dir.join(n)).collect())
}

/// An existing folder may be replaced by an OBJ sequence only when it holds nothing but `.obj`
/// files (an earlier sequence): anything else means the path is not what it claims.
fn check_replaceable_sequence(dir: &Path) -> Result<(), FormatError> {
    let origin = dir.display().to_string();
    let meta = std::fs::symlink_metadata(dir).map_err(|e| FormatError::io(dir, e))?;
    if !meta.is_dir() {
        return Err(FormatError::new(
            origin,
            None,
            FormatErrorKind::Unrepresentable {
                detail: "an OBJ sequence here: the path exists and is not a folder; give a new folder name"
                    .into(),
            },
        ));
    }
    let entries = std::fs::read_dir(dir).map_err(|e| FormatError::io(dir, e))?;
    for e in entries {
        let e = e.map_err(|e| FormatError::io(dir, e))?;
        let path = e.path();
        let is_obj = e.file_type().is_ok_and(|t| t.is_file())
            && path.extension().is_some_and(|x| x.eq_ignore_ascii_case("obj"));
        if !is_obj {
            return Err(FormatError::new(
                origin,
                None,
                FormatErrorKind::Unrepresentable {
                    detail: format!(
                        "an OBJ sequence over this folder: it holds {:?}, which is not an OBJ frame; give a new or empty folder",
                        e.file_name().to_string_lossy()
                    ),
                },
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// glTF

/// [`Exporter`] to `.glb`: a mesh (the mean shape and its triangles) whose morph targets are a
/// linear model's basis vectors, animated by the animation's coefficients as weights (see
/// [`crate::gltf`]).
///
/// The caller converts the mean and the basis into glTF's convention (metres, `+y` up, `+z`
/// towards the viewer) with the same linear map; the coefficients then need no change. Only
/// `animation.coefficients` and `animation.fps` are written: the frames are what the viewer
/// reconstructs, so anything added to the frames but not to the coefficients (an expression
/// vector, for example) is not in the file unless the caller adds it as a target.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GlbExporter {
    /// The rest (mean) mesh, one position per vertex, glTF convention.
    pub mean: Vec<[f32; 3]>,
    /// Triangles as 0-based vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// One morph target per coefficient: a displacement per vertex (zero outside the model's
    /// region), glTF convention.
    pub targets: Vec<Vec<[f32; 3]>>,
    /// One name per target (`mesh.extras.targetNames`).
    pub target_names: Vec<String>,
    /// The node's and mesh's name, if any.
    pub name: Option<String>,
}

impl GlbExporter {
    /// The weights (`T × K`, row-major) that `animation` drives the targets with: its
    /// coefficients as `f32`, checked to have one column per target.
    pub fn weights(&self, animation: &Animation) -> Result<Vec<f32>, FormatError> {
        let c = coefficients(animation)?;
        if c.cols() != self.targets.len() {
            return Err(fail(FormatErrorKind::Shape {
                shape: vec![c.rows(), c.cols()],
                detail: format!(
                    "{} coefficients per frame for {} morph targets",
                    c.cols(),
                    self.targets.len()
                ),
            }));
        }
        let weights: Vec<f32> = c.as_slice().iter().map(|&x| x as f32).collect();
        if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
            return Err(fail(FormatErrorKind::NonFinite {
                what: format!("coefficient {} of frame {} as f32", i % c.cols(), i / c.cols()),
                value: f64::from(weights[i]),
            }));
        }
        Ok(weights)
    }

    /// The `.glb` bytes for `animation`.
    pub fn glb_bytes(&self, animation: &Animation) -> Result<Vec<u8>, FormatError> {
        check_fps(animation.fps)?;
        let weights = self.weights(animation)?;
        glb_bytes(&GlbScene {
            positions: &self.mean,
            triangles: &self.triangles,
            targets: &self.targets,
            target_names: &self.target_names,
            weights: &weights,
            fps: animation.fps,
            name: self.name.as_deref(),
        })
    }

    /// Writes the `.glb` for `animation` to `path` atomically.
    pub fn write(&self, path: &Path, animation: &Animation) -> Result<(), FormatError> {
        let origin = path.display().to_string();
        let bytes = self.glb_bytes(animation).map_err(|e| e.with_origin(&origin))?;
        atomic::write_with(path, |w| w.write_all(&bytes)).map_err(|e| FormatError::io(path, e))
    }
}

impl Exporter for GlbExporter {
    type Error = FormatError;
    fn export(&self, animation: &Animation, out: &mut dyn Write) -> Result<(), FormatError> {
        out.write_all(&self.glb_bytes(animation)?).map_err(FormatError::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_names_sort() {
        assert_eq!(obj_sequence_name("f", 7, 75), "f_0007.obj");
        assert_eq!(obj_sequence_name("f", 0, 0), "f_0000.obj");
        assert_eq!(obj_sequence_name("f", 9999, 10000), "f_9999.obj");
        assert_eq!(obj_sequence_name("f", 10000, 10001), "f_10000.obj");
        assert_eq!(obj_sequence_name("f", 3, 10001), "f_00003.obj");
    }

    #[test]
    fn formats_by_extension() {
        assert_eq!(ExportFormat::from_path(Path::new("a/b.GLB")), Some(ExportFormat::Glb));
        assert_eq!(ExportFormat::from_path(Path::new("b.npy")), Some(ExportFormat::Npy));
        assert_eq!(ExportFormat::from_path(Path::new("b.csv")), Some(ExportFormat::Csv));
        assert_eq!(ExportFormat::from_path(Path::new("b.obj")), None);
        assert_eq!(ExportFormat::from_path(Path::new("glb")), None);
    }
}
