//! `triseme-view` owns the viewer page: one self-contained HTML file that plays a triseme
//! `.glb` animation (a mesh whose morph-target weights are keyed per frame) in sync with an
//! optional WAV, in any browser with WebGL, with no network.
//!
//! Design choice: **everything is inlined, nothing is fetched.** The page carries a vendored,
//! pinned three.js bundle (the WebGL renderer and `GLTFLoader`, [`THREE_VERSION`]; see
//! `assets/refresh-three.sh`), the player script (`assets/viewer.js`), and the `.glb` and WAV
//! bytes as base64 data blocks; a `Content-Security-Policy` of `default-src 'none'` makes the
//! browser refuse any request the page might try. The page is a pure function of its inputs:
//! the same bytes and title give the same HTML, byte for byte. Inputs are checked here
//! ([`inspect_glb`], [`inspect_wav`]) so that a file the page could not play is an error at
//! write time, not a blank page.
//!
//! The page's controls, clock and test hooks (`?t=SECONDS`, `window.trisemeReady`,
//! `window.trisemeTime`) are described in `docs/viewer.md`.

mod base64;
mod cues;
mod error;
mod glb;
mod wav;

use std::path::Path;

pub use base64::encode as base64_encode;
pub use cues::{MouthCue, SHAPES, parse_rhubarb_tsv};
pub use error::ViewError;
pub use glb::{GlbInfo, inspect_glb};
pub use wav::{WavInfo, inspect_wav};

/// The vendored three.js bundle (`assets/three.bundle.min.js`), inlined into every page.
pub const THREE_BUNDLE: &str = include_str!("../assets/three.bundle.min.js");

/// three.js's MIT licence, as shipped in the npm package the bundle was made from.
pub const THREE_LICENSE: &str = include_str!("../assets/LICENSE-three.txt");

/// The npm version of three.js in [`THREE_BUNDLE`] (a test checks it against
/// `assets/three.version`, which `refresh-three.sh` writes).
pub const THREE_VERSION: &str = "0.187.0";

/// The npm version of esbuild that made [`THREE_BUNDLE`] (checked like [`THREE_VERSION`]).
pub const ESBUILD_VERSION: &str = "0.28.2";

const VIEWER_JS: &str = include_str!("../assets/viewer.js");
const VIEWER_CSS: &str = include_str!("../assets/viewer.css");
const LIVE_JS: &str = include_str!("../assets/live.js");

/// The title a page gets when the caller gives an empty one.
pub const DEFAULT_TITLE: &str = "triseme animation";

/// The page's `Content-Security-Policy`: inline script and style only, media from the page's
/// own `blob:` URL, and no network requests of any kind.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; \
     style-src 'unsafe-inline'; media-src blob:; img-src blob: data:";

/// What a written page holds.
#[derive(Debug, Clone, PartialEq)]
pub struct PageInfo {
    /// The size of the HTML file in bytes.
    pub bytes: usize,
    /// The animation.
    pub glb: GlbInfo,
    /// The audio, when given.
    pub audio: Option<WavInfo>,
}

/// What a page shows besides the animation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PageOptions<'a> {
    /// WAV bytes to play as the page's clock.
    pub audio_wav: Option<&'a [u8]>,
    /// Rhubarb mouth cues of the same animation: the page then shows the current cue's mouth
    /// shape (a drawing, its letter and meaning) next to the face.
    pub cues: Option<&'a [MouthCue]>,
    /// The title (HTML-escaped; empty gives [`DEFAULT_TITLE`]).
    pub title: &'a str,
}

/// The HTML of the viewer page for the `.glb` bytes `glb`, with the WAV bytes `audio_wav`
/// (optional) as its clock, titled `title` (HTML-escaped; empty gives [`DEFAULT_TITLE`]).
///
/// Both inputs are checked first ([`inspect_glb`], [`inspect_wav`]). The result depends only
/// on the arguments.
pub fn page_html(glb: &[u8], audio_wav: Option<&[u8]>, title: &str) -> Result<String, ViewError> {
    page_html_with(glb, &PageOptions { audio_wav, cues: None, title })
}

/// [`page_html`] with every option, mouth cues included.
pub fn page_html_with(glb: &[u8], options: &PageOptions<'_>) -> Result<String, ViewError> {
    Ok(build_page(glb, options)?.0)
}

/// Writes the viewer page (see [`page_html`]) to `path`, atomically: a failed write leaves
/// any existing file as it was.
pub fn write_page(
    path: &Path,
    glb: &[u8],
    audio_wav: Option<&[u8]>,
    title: &str,
) -> Result<PageInfo, ViewError> {
    write_page_with(path, glb, &PageOptions { audio_wav, cues: None, title })
}

/// [`write_page`] with every option, mouth cues included.
pub fn write_page_with(path: &Path, glb: &[u8], options: &PageOptions<'_>) -> Result<PageInfo, ViewError> {
    let (html, info) = build_page(glb, options)?;
    triseme_formats::atomic::write_with(path, |w| w.write_all(html.as_bytes()))
        .map_err(|source| ViewError::Io { path: path.to_path_buf(), source })?;
    Ok(info)
}

/// Reads the `.glb` at `glb_path` (and the WAV at `audio_path`) and writes their viewer page to
/// `out`; errors name the file they come from.
pub fn write_page_from_files(
    out: &Path,
    glb_path: &Path,
    audio_path: Option<&Path>,
    title: &str,
) -> Result<PageInfo, ViewError> {
    write_page_from_files_with(out, glb_path, audio_path, None, title)
}

/// [`write_page_from_files`] with the Rhubarb mouth cues (TSV, [`parse_rhubarb_tsv`]) at
/// `cues_path` shown next to the face.
pub fn write_page_from_files_with(
    out: &Path,
    glb_path: &Path,
    audio_path: Option<&Path>,
    cues_path: Option<&Path>,
    title: &str,
) -> Result<PageInfo, ViewError> {
    let read = |p: &Path| std::fs::read(p).map_err(|source| ViewError::Io { path: p.to_path_buf(), source });
    let glb = read(glb_path)?;
    inspect_glb(&glb).map_err(|e| e.in_file(glb_path))?;
    let audio = audio_path.map(|p| read(p).map(|bytes| (p, bytes))).transpose()?;
    if let Some((p, bytes)) = &audio {
        inspect_wav(bytes).map_err(|e| e.in_file(p))?;
    }
    let cues = match cues_path {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|source| ViewError::Io { path: p.to_path_buf(), source })?;
            Some(parse_rhubarb_tsv(&text, &p.display().to_string())?)
        }
        None => None,
    };
    let audio_wav = audio.as_ref().map(|(_, b)| b.as_slice());
    write_page_with(out, &glb, &PageOptions { audio_wav, cues: cues.as_deref(), title })
}

fn build_page(glb: &[u8], options: &PageOptions<'_>) -> Result<(String, PageInfo), ViewError> {
    let (audio_wav, title) = (options.audio_wav, options.title);
    let glb_info = inspect_glb(glb)?;
    let audio_info = audio_wav.map(inspect_wav).transpose()?;
    let title = if title.trim().is_empty() { DEFAULT_TITLE } else { title };
    let title = escape_html(title);

    let glb64 = base64::encode(glb);
    let wav64 = audio_wav.map(base64::encode);
    let mut html = String::with_capacity(
        THREE_BUNDLE.len() + VIEWER_JS.len() + glb64.len() + wav64.as_ref().map_or(0, String::len) + 4096,
    );
    push_head(&mut html, CONTENT_SECURITY_POLICY, &title);
    html.push_str(
        "<div id=\"stage\"><canvas id=\"view\"></canvas><div id=\"message\" role=\"alert\" hidden></div>",
    );
    if options.cues.is_some() {
        // Filled by viewer.js: the current cue's mouth drawing, letter and meaning.
        html.push_str("<div id=\"mouth\" aria-live=\"polite\" hidden></div>");
    }
    html.push_str("</div>\n");
    html.push_str("<div id=\"bar\">\n");
    html.push_str("<button id=\"play\" type=\"button\" aria-pressed=\"false\">Play</button>\n");
    html.push_str(
        "<input id=\"seek\" type=\"range\" min=\"0\" max=\"0\" step=\"any\" value=\"0\" aria-label=\"time\">\n",
    );
    html.push_str("<span id=\"clock\">0.00 / 0.00 s</span>\n");
    html.push_str("<label><input id=\"loop\" type=\"checkbox\" checked> loop</label>\n");
    push_line(&mut html, &format!("<span id=\"title\" title=\"{title}\">{title}</span>"));
    html.push_str("</div>\n");
    push_data_block(&mut html, "triseme-glb", "model/gltf-binary", &glb64);
    if let Some(wav64) = &wav64 {
        push_data_block(&mut html, "triseme-wav", "audio/wav", wav64);
    }
    if let Some(cues) = options.cues {
        html.push_str("<script type=\"application/json\" id=\"triseme-cues\">");
        html.push_str(&cues::cues_json(cues));
        html.push_str("</script>\n");
    }
    push_line(&mut html, &format!("<script>\n{THREE_BUNDLE}\n</script>"));
    push_line(&mut html, &format!("<script>\n{VIEWER_JS}</script>"));
    html.push_str("</body>\n</html>\n");

    let info = PageInfo { bytes: html.len(), glb: glb_info, audio: audio_info };
    Ok((html, info))
}

/// `<!DOCTYPE html>` up to and including `<body>`: the CSP, the generator, the (escaped) title
/// and the style sheet.
fn push_head(html: &mut String, csp: &str, title: &str) {
    let generator = format!("triseme-view {} (three.js {THREE_VERSION})", env!("CARGO_PKG_VERSION"));
    html.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    push_line(html, &format!("<meta http-equiv=\"Content-Security-Policy\" content=\"{csp}\">"));
    html.push_str("<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    push_line(html, &format!("<meta name=\"generator\" content=\"{}\">", escape_html(&generator)));
    push_line(html, &format!("<title>{title}</title>"));
    push_line(html, &format!("<style>\n{VIEWER_CSS}</style>"));
    html.push_str("</head>\n<body>\n");
}

/// The title a live page gets when the caller gives an empty one.
pub const LIVE_DEFAULT_TITLE: &str = "triseme live";

/// The live page's `Content-Security-Policy`: [`CONTENT_SECURITY_POLICY`] without media, plus
/// `connect-src 'self'`, so that the page may read the event stream of the server that sent it
/// and nothing else.
pub const LIVE_CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'unsafe-inline'; \
     style-src 'unsafe-inline'; img-src blob: data:; connect-src 'self'";

/// The HTML of the **live** viewer page (served by `triseme live --serve`): the face of the rig
/// `.glb` `rig_glb` (its mesh and morph targets; an animation in it is ignored), whose script
/// opens `EventSource('/events')` on the server that sent the page and sets the morph-target
/// influences from each event's `{"t":T,"weights":[…]}`, titled `title` (HTML-escaped; empty
/// gives [`LIVE_DEFAULT_TITLE`]). The `.glb` is checked first ([`inspect_glb`]) and must have
/// morph targets. Its CSP is [`LIVE_CONTENT_SECURITY_POLICY`]. The result depends only on the
/// arguments. `docs/viewer.md` ("Live") describes the page and its test hooks.
pub fn live_page_html(rig_glb: &[u8], title: &str) -> Result<String, ViewError> {
    let info = inspect_glb(rig_glb)?;
    if info.morph_targets == 0 {
        return Err(ViewError::Glb {
            origin: "the .glb bytes".into(),
            detail: "meshes[0].primitives[0] has no morph targets, and the live page moves the face by them"
                .into(),
        });
    }
    let title = if title.trim().is_empty() { LIVE_DEFAULT_TITLE } else { title };
    let title = escape_html(title);
    let glb64 = base64::encode(rig_glb);
    let mut html = String::with_capacity(THREE_BUNDLE.len() + LIVE_JS.len() + glb64.len() + 4096);
    push_head(&mut html, LIVE_CONTENT_SECURITY_POLICY, &title);
    html.push_str(
        "<div id=\"stage\"><canvas id=\"view\"></canvas><div id=\"message\" role=\"alert\" hidden></div></div>\n",
    );
    html.push_str("<div id=\"bar\">\n");
    html.push_str("<span id=\"status\" aria-live=\"polite\">connecting</span>\n");
    html.push_str("<span id=\"clock\">0.00 s, 0 frames</span>\n");
    push_line(&mut html, &format!("<span id=\"title\" title=\"{title}\">{title}</span>"));
    html.push_str("</div>\n");
    push_data_block(&mut html, "triseme-glb", "model/gltf-binary", &glb64);
    push_line(&mut html, &format!("<script>\n{THREE_BUNDLE}\n</script>"));
    push_line(&mut html, &format!("<script>\n{LIVE_JS}</script>"));
    html.push_str("</body>\n</html>\n");
    Ok(html)
}

fn push_line(html: &mut String, line: &str) {
    html.push_str(line);
    html.push('\n');
}

/// A `<script>` data block (a type that is not JavaScript, so the browser does not run it): the
/// base64 alphabet holds no `<`, so the text cannot end the element early.
fn push_data_block(html: &mut String, id: &str, mime: &str, base64: &str) {
    html.push_str("<script type=\"application/octet-stream\" id=\"");
    html.push_str(id);
    html.push_str("\" data-type=\"");
    html.push_str(mime);
    html.push_str("\" data-encoding=\"base64\">");
    html.push_str(base64);
    html.push_str("</script>\n");
}

/// `text` with `& < > " '` replaced by character references, safe in element text and in
/// quoted attribute values.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_match_the_version_file() {
        let file = include_str!("../assets/three.version");
        assert_eq!(file, format!("three {THREE_VERSION}\nesbuild {ESBUILD_VERSION}\n"));
    }

    #[test]
    fn escape_html_replaces_the_five_specials() {
        assert_eq!(escape_html(r#"a<b>&"c"'d'"#), "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
        assert_eq!(escape_html("été"), "été");
    }

    #[test]
    fn inlined_scripts_cannot_end_their_element_early() {
        for (name, text) in [
            ("three bundle", THREE_BUNDLE),
            ("viewer.js", VIEWER_JS),
            ("viewer.css", VIEWER_CSS),
            ("live.js", LIVE_JS),
        ] {
            let lower = text.to_ascii_lowercase();
            assert!(!lower.contains("</script"), "{name} contains </script");
            assert!(!lower.contains("</style"), "{name} contains </style");
            assert!(!lower.contains("<!--"), "{name} contains <!--");
        }
    }

    #[test]
    fn bundle_header_names_the_versions() {
        let header: String = THREE_BUNDLE.lines().take(2).collect::<Vec<_>>().join("\n");
        assert!(header.contains(&format!("npm three@{THREE_VERSION}")), "{header}");
        assert!(header.contains(&format!("esbuild {ESBUILD_VERSION}")), "{header}");
        assert!(THREE_LICENSE.starts_with("The MIT License"), "{}", &THREE_LICENSE[..40]);
    }
}
