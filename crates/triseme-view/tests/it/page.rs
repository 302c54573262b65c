//! The page's HTML: self-contained (no URL to fetch, data blocks that decode to the inputs),
//! deterministic, escaped, and written atomically.

use std::sync::LazyLock;

use proptest::prelude::*;
use triseme_view::{
    CONTENT_SECURITY_POLICY, DEFAULT_TITLE, MouthCue, PageOptions, THREE_BUNDLE, ViewError, base64_encode,
    page_html, page_html_with, write_page, write_page_from_files, write_page_from_files_with,
};

use crate::mouth;

static GLB: LazyLock<Vec<u8>> = LazyLock::new(|| mouth::mouth_glb(25));
static WAV: LazyLock<Vec<u8>> = LazyLock::new(|| mouth::tone_wav(1.0, 8000));

/// Standard base64 decoding (the test's own, to check the crate's encoder against).
fn decode_base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes = text.as_bytes();
    assert_eq!(bytes.len() % 4, 0, "base64 length {}", bytes.len());
    let mut out = Vec::new();
    for quad in bytes.chunks(4) {
        let pad = quad.iter().filter(|&&c| c == b'=').count();
        let mut v = 0u32;
        for &c in &quad[..4 - pad] {
            v = v << 6 | u32::from(value(c));
        }
        v <<= 6 * pad as u32;
        let three = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
        out.extend_from_slice(&three[..3 - pad]);
    }
    out
}

/// The text of the `<script>` data block with `id`, if any.
fn data_block<'a>(html: &'a str, id: &str) -> Option<&'a str> {
    let open = format!("id=\"{id}\"");
    let at = html.find(&open)?;
    let start = at + html[at..].find('>')? + 1;
    let end = start + html[start..].find("</script>")?;
    Some(&html[start..end])
}

#[test]
fn data_blocks_decode_to_the_inputs() {
    let html = page_html(&GLB, Some(&WAV), "t").unwrap();
    assert_eq!(decode_base64(data_block(&html, "triseme-glb").unwrap()), *GLB);
    assert_eq!(decode_base64(data_block(&html, "triseme-wav").unwrap()), *WAV);
    let silent = page_html(&GLB, None, "t").unwrap();
    assert!(data_block(&silent, "triseme-wav").is_none());
    assert!(silent.len() < html.len());
}

#[test]
fn the_page_refers_to_nothing_outside_itself() {
    let html = page_html(&GLB, Some(&WAV), "t").unwrap();
    assert_eq!(html.matches(THREE_BUNDLE).count(), 1, "the three.js bundle is inlined once");
    let own = html.replacen(THREE_BUNDLE, "", 1);
    for needle in ["http:", "https:", "//cdn", " src=", " href=", "<link", "import(", "@import"] {
        assert!(!own.contains(needle), "the page outside three.js contains {needle:?}");
    }
    // Inside the bundle, the only URL string is the XHTML namespace name (not fetched); the other
    // `http`s are GLTFLoader's URL-resolving regular expressions.
    let mut urls = Vec::new();
    for quote in ['"', '\'', '`'] {
        let open = format!("{quote}http");
        for (i, _) in THREE_BUNDLE.match_indices(&open) {
            let end = i + 1 + THREE_BUNDLE[i + 1..].find(quote).unwrap();
            urls.push(&THREE_BUNDLE[i + 1..end]);
        }
    }
    assert_eq!(urls, ["http://www.w3.org/1999/xhtml"]);
    assert!(html.contains(&format!(
        "<meta http-equiv=\"Content-Security-Policy\" content=\"{CONTENT_SECURITY_POLICY}\">"
    )));
    assert!(CONTENT_SECURITY_POLICY.starts_with("default-src 'none';"));
    // Every script element is inline: the data blocks, the bundle, and the player.
    assert_eq!(html.matches("<script").count(), 4);
    assert_eq!(html.matches("<script>").count(), 2);
}

#[test]
fn same_inputs_give_the_same_bytes() {
    // `~` is in neither base64 nor the bundle, so the titles can be found and swapped.
    let a = page_html(&GLB, Some(&WAV), "~alpha~").unwrap();
    let b = page_html(&GLB, Some(&WAV), "~alpha~").unwrap();
    assert_eq!(a, b);
    let other = page_html(&GLB, Some(&WAV), "~bravo~").unwrap();
    assert_ne!(a, other);
    assert_eq!(a.replace("~alpha~", "~bravo~"), other, "the title is the only difference");
}

#[test]
fn the_title_is_escaped_and_defaults() {
    let html = page_html(&GLB, None, "<script>alert(\"x\")</script> & 'y'").unwrap();
    let escaped = "&lt;script&gt;alert(&quot;x&quot;)&lt;/script&gt; &amp; &#39;y&#39;";
    assert!(html.contains(&format!("<title>{escaped}</title>")));
    assert!(html.contains(&format!("<span id=\"title\" title=\"{escaped}\">{escaped}</span>")));
    assert!(!html.contains("<script>alert"));
    for blank in ["", "   "] {
        let html = page_html(&GLB, None, blank).unwrap();
        assert!(html.contains(&format!("<title>{DEFAULT_TITLE}</title>")));
    }
}

#[test]
fn bad_inputs_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("page.html");
    match write_page(&path, b"not a glb", None, "t") {
        Err(ViewError::Glb { detail, .. }) => assert!(detail.contains("9 bytes"), "{detail}"),
        other => panic!("expected a .glb error, got {other:?}"),
    }
    match write_page(&path, &GLB, Some(b"RIFF"), "t") {
        Err(ViewError::Wav { .. }) => {}
        other => panic!("expected a WAV error, got {other:?}"),
    }
    assert!(!path.exists());
}

#[test]
fn write_page_replaces_a_file_atomically_and_names_bad_paths() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("page.html");
    std::fs::write(&path, "old").unwrap();
    let info = write_page(&path, &GLB, Some(&WAV), "atomic").unwrap();
    let written = std::fs::read_to_string(&path).unwrap();
    assert_eq!(written, page_html(&GLB, Some(&WAV), "atomic").unwrap());
    assert_eq!(info.bytes, written.len());
    assert_eq!(info.glb.keyframes, 25);
    assert!((info.audio.unwrap().duration_s - 1.0).abs() < 1e-12);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file is left");
    let missing = dir.path().join("no/such/dir/page.html");
    match write_page(&missing, &GLB, None, "t") {
        Err(e @ ViewError::Io { .. }) => {
            assert!(e.to_string().starts_with(&missing.display().to_string()), "{e}");
        }
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

#[test]
fn pages_from_files_name_the_file_at_fault() {
    let dir = tempfile::tempdir().unwrap();
    let glb_path = dir.path().join("anim.glb");
    let wav_path = dir.path().join("voice.wav");
    let out = dir.path().join("page.html");
    std::fs::write(&glb_path, &*GLB).unwrap();
    std::fs::write(&wav_path, b"RIFF\0\0\0\0WAVEjunk").unwrap();
    let e = write_page_from_files(&out, &glb_path, Some(&wav_path), "t").unwrap_err();
    assert_eq!(e.to_string(), format!("{}: not a playable WAV file: no fmt chunk", wav_path.display()));
    std::fs::write(&glb_path, b"glTF").unwrap();
    let e = write_page_from_files(&out, &glb_path, None, "t").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: not a playable glTF binary (.glb): 4 bytes, fewer than the 12-byte header",
            glb_path.display()
        )
    );
    let e = write_page_from_files(&out, &dir.path().join("absent.glb"), None, "t").unwrap_err();
    assert!(matches!(e, ViewError::Io { .. }), "{e:?}");
    assert!(!out.exists());
    std::fs::write(&glb_path, &*GLB).unwrap();
    std::fs::write(&wav_path, &*WAV).unwrap();
    let info = write_page_from_files(&out, &glb_path, Some(&wav_path), "t").unwrap();
    assert_eq!(std::fs::read(&out).unwrap().len(), info.bytes);
}

#[test]
fn mouth_cues_add_a_panel_and_their_data_block() {
    let cues = [MouthCue { start: 0.0, shape: 'X' }, MouthCue { start: 0.25, shape: 'D' }];
    let with = page_html_with(&GLB, &PageOptions { cues: Some(&cues), title: "t", ..PageOptions::default() })
        .unwrap();
    assert_eq!(data_block(&with, "triseme-cues"), Some("[[0,\"X\"],[0.25,\"D\"]]"));
    assert!(with.contains("<div id=\"mouth\" aria-live=\"polite\" hidden></div>"));
    // Without cues the page is what it always was.
    let without = page_html(&GLB, None, "t").unwrap();
    assert_eq!(page_html_with(&GLB, &PageOptions { title: "t", ..PageOptions::default() }).unwrap(), without);
    assert!(!without.contains("id=\"mouth\"") && data_block(&without, "triseme-cues").is_none());
}

#[test]
fn cues_from_a_file_name_the_file_and_line_at_fault() {
    let dir = tempfile::tempdir().unwrap();
    let (glb_path, cues_path, out) =
        (dir.path().join("anim.glb"), dir.path().join("cues.tsv"), dir.path().join("page.html"));
    std::fs::write(&glb_path, &*GLB).unwrap();
    std::fs::write(&cues_path, "0.00\tX\n0.10\tZ\n").unwrap();
    let e = write_page_from_files_with(&out, &glb_path, None, Some(&cues_path), "t").unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}:2: not Rhubarb mouth cues: mouth shape \"Z\" is not one of Rhubarb's A, B, C, D, E, F, G, H, X",
            cues_path.display()
        )
    );
    assert!(!out.exists());
    std::fs::write(&cues_path, "0.00\tX\n0.10\tA\n").unwrap();
    write_page_from_files_with(&out, &glb_path, None, Some(&cues_path), "t").unwrap();
    let html = std::fs::read_to_string(&out).unwrap();
    assert_eq!(data_block(&html, "triseme-cues"), Some("[[0,\"X\"],[0.1,\"A\"]]"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

    #[test]
    fn base64_round_trips(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let text = base64_encode(&bytes);
        prop_assert_eq!(text.len(), bytes.len().div_ceil(3) * 4);
        prop_assert_eq!(decode_base64(&text), bytes);
    }

    #[test]
    fn any_title_is_inert(title in "\\PC{0,40}") {
        let html = page_html(&GLB, None, &title).unwrap();
        // The title cannot open or close an element: the only tags are the page's own.
        prop_assert_eq!(html.matches("<script").count(), 3);
        prop_assert_eq!(html.matches("</script>").count(), 3);
        prop_assert_eq!(html.matches("<title>").count(), 1);
    }
}
