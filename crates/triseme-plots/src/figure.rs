//! The [`Figure`] trait: one drawing routine per figure, rendered to PNG or SVG.

use std::fs;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::PlotError;

/// Output format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// 8-bit RGB PNG, rasterised by plotters' bitmap backend.
    Png,
    /// SVG 1.1 text; text stays text (font family `sans-serif`).
    Svg,
}

impl Format {
    /// Both formats, PNG first.
    pub const ALL: [Format; 2] = [Format::Png, Format::Svg];

    /// The format a path's extension names (`png` / `svg`, any case).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "png" => Some(Format::Png),
            "svg" => Some(Format::Svg),
            _ => None,
        }
    }

    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Png => "png",
            Format::Svg => "svg",
        }
    }
}

/// A drawing failure inside plotters, before the figure's title is attached.
#[derive(Debug)]
pub struct DrawError(pub(crate) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> DrawError {
        DrawError(e.to_string())
    }
}

pub(crate) mod sealed {
    use plotters::coord::Shift;
    use plotters::prelude::*;

    /// The per-figure drawing routine, generic over plotters' backends.
    pub trait Draw {
        /// Checks the data; called before any drawing.
        fn validate(&self) -> Result<(), crate::PlotError>;
        /// Draws onto a white-filled root area of the figure's size.
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), super::DrawError>;
    }
}

/// A figure: plain data plus a title, drawable as PNG or SVG by the same routine.
pub trait Figure: sealed::Draw {
    /// The title drawn on top (and used in error messages).
    fn title(&self) -> &str;

    /// Image size in pixels (SVG user units).
    fn size(&self) -> (u32, u32);

    /// Renders the figure to the bytes of a PNG or SVG file.
    fn render(&self, format: Format) -> Result<Vec<u8>, PlotError> {
        render_figure(self, format)
    }

    /// Renders and writes the figure atomically, choosing the format by `path`'s extension.
    fn save(&self, path: &Path) -> Result<Format, PlotError> {
        let format =
            Format::from_path(path).ok_or_else(|| PlotError::UnknownExtension { path: path.into() })?;
        triseme_util::atomic::write_atomic(path, &self.render(format)?)
            .map_err(|source| PlotError::Io { path: path.to_path_buf(), source })?;
        Ok(format)
    }

    /// Writes `dir/stem.png` and `dir/stem.svg` (creating `dir`) and returns their paths.
    fn save_both(&self, dir: &Path, stem: &str) -> Result<[PathBuf; 2], PlotError> {
        fs::create_dir_all(dir).map_err(|source| PlotError::Io { path: dir.into(), source })?;
        let paths = Format::ALL.map(|f| dir.join(format!("{stem}.{}", f.extension())));
        for p in &paths {
            self.save(p)?;
        }
        Ok(paths)
    }
}

fn render_figure<F: Figure + ?Sized>(fig: &F, format: Format) -> Result<Vec<u8>, PlotError> {
    let (w, h) = fig.size();
    if !(64..=8192).contains(&w) || !(64..=8192).contains(&h) {
        return Err(PlotError::Size { figure: fig.title().into(), width: w, height: h });
    }
    fig.validate()?;
    crate::font::ensure_registered()?;
    let draw_err = |e: DrawError| PlotError::Draw { figure: fig.title().into(), message: e.0 };
    match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| draw_err(e.into()))?;
                fig.draw(&root).map_err(draw_err)?;
                root.present().map_err(|e| draw_err(e.into()))?;
            }
            Ok(svg.into_bytes())
        }
        Format::Png => {
            let mut buf = vec![255u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| draw_err(e.into()))?;
                fig.draw(&root).map_err(draw_err)?;
                root.present().map_err(|e| draw_err(e.into()))?;
            }
            encode_png(w, h, &buf)
        }
    }
}

fn encode_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, PlotError> {
    let err = |e: png::EncodingError| PlotError::Encode { message: e.to_string() };
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(err)?;
        wr.write_image_data(rgb).map_err(err)?;
        wr.finish().map_err(err)?;
    }
    Ok(out)
}

/// Splits `area` into `n` panels: one row for up to three, else a near-square grid, row by row.
pub(crate) fn panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    n: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    let cols = if n <= 3 { n.max(1) } else { (n as f64).sqrt().ceil() as usize };
    let rows = n.div_ceil(cols).max(1);
    area.split_evenly((rows, cols)).into_iter().take(n).collect()
}

/// One scatter panel of coordinates `i` (x) against `j` (y) over the given ranges: caption,
/// light mesh, seven labels per axis, axes named `PREFIX n` (1-based). The manifold, cluster and
/// trajectory figures draw their panels with it.
pub(crate) fn pair_panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: String,
    (prefix, i, j): (&str, usize, usize),
    x: (f64, f64),
    y: (f64, f64),
    y_label_width: u32,
) -> Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, DrawError> {
    use crate::style::{caption_style, padded};
    let mut chart = ChartBuilder::on(area)
        .margin(8)
        .caption(caption, caption_style())
        .x_label_area_size(34)
        .y_label_area_size(y_label_width)
        .build_cartesian_2d(padded(x.0, x.1), padded(y.0, y.1))?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_labels(7)
        .y_labels(7)
        .x_desc(format!("{prefix} {}", i + 1))
        .y_desc(format!("{prefix} {}", j + 1))
        .draw()?;
    Ok(chart)
}
