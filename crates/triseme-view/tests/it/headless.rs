//! The page in a real browser: headless Chromium (Debian's `chromium`, or `$TRISEME_CHROMIUM`)
//! with WebGL through SwiftShader, no network and no GPU. Each test writes a page, loads it from
//! a `file://` URL, and reads back a screenshot (`--screenshot`) or the DOM (`--dump-dom`) after
//! a virtual-time budget. The tests are `#[ignore = "needs Chromium ..."]`, so a plain
//! `cargo test` lists them as ignored with that reason; CI runs them (`--include-ignored`, see
//! `.ci/run`), and run so without Chromium each one fails, saying what is missing.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::mouth;

/// Screenshot size; the page's control bar takes the bottom [`BAR`] rows.
const WIDTH: usize = 640;
const HEIGHT: usize = 480;
const BAR: usize = 56;
/// The page's background, `#dcdcdc`.
const BACKGROUND: [u8; 3] = [220, 220, 220];
/// A channel this far from the background counts as drawn.
const DRAWN: u8 = 24;
/// One Chromium at a time: the machine has 2 cores shared with the build.
static BROWSER: Mutex<()> = Mutex::new(());
/// A page that has not settled by then has hung.
const DEADLINE: Duration = Duration::from_secs(120);

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TRISEME_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join("chromium")).find(|p| p.is_file())
}

/// Chromium, or a failure naming what is missing (the tests only run when asked for).
fn chromium_or_fail() -> PathBuf {
    chromium().unwrap_or_else(|| {
        panic!("this test needs Chromium: chromium is not on PATH and TRISEME_CHROMIUM is not set")
    })
}

/// Runs Chromium headless on `url` with `extra` arguments and returns its stdout.
fn run(exe: &Path, url: &str, extra: &[String]) -> Vec<u8> {
    let _one = BROWSER.lock().unwrap_or_else(|e| e.into_inner());
    let profile = tempfile::tempdir().unwrap();
    let mut child = Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--use-gl=angle",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--mute-audio",
            &format!("--window-size={WIDTH},{HEIGHT}"),
            &format!("--user-data-dir={}", profile.path().display()),
        ])
        .args(extra)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let stdout = child.stdout.take().unwrap();
    let stderr = child.stderr.take().unwrap();
    let out = std::thread::spawn(move || read_all(stdout));
    let err = std::thread::spawn(move || read_all(stderr));
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > DEADLINE {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("chromium did not finish {url} within {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = out.join().unwrap();
    let stderr = err.join().unwrap();
    assert!(status.success(), "chromium failed on {url} ({status}):\n{}", String::from_utf8_lossy(&stderr));
    stdout
}

fn read_all(mut from: impl Read) -> Vec<u8> {
    let mut bytes = Vec::new();
    from.read_to_end(&mut bytes).unwrap();
    bytes
}

/// A page written into a temporary folder.
struct Page {
    _dir: tempfile::TempDir,
    url: String,
}

fn write(name: &str, glb: &[u8], wav: Option<&[u8]>) -> Page {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    triseme_view::write_page(&path, glb, wav, "headless test").unwrap();
    Page { url: format!("file://{}", path.display()), _dir: dir }
}

/// An RGB screenshot, row-major.
struct Shot {
    rgb: Vec<[u8; 3]>,
}

impl Shot {
    fn take(exe: &Path, url: &str, budget_ms: u32) -> Shot {
        let dir = tempfile::tempdir().unwrap();
        let png_path = dir.path().join("shot.png");
        run(
            exe,
            url,
            &[format!("--virtual-time-budget={budget_ms}"), format!("--screenshot={}", png_path.display())],
        );
        let file = std::fs::File::open(&png_path).unwrap_or_else(|e| panic!("no screenshot of {url}: {e}"));
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width as usize, info.height as usize), (WIDTH, HEIGHT), "screenshot size of {url}");
        let channels = info.color_type.samples();
        let rgb = buf[..info.buffer_size()]
            .chunks_exact(channels)
            .map(|p| if channels >= 3 { [p[0], p[1], p[2]] } else { [p[0]; 3] })
            .collect();
        Shot { rgb }
    }

    /// The pixels of the 3-D view (above the control bar).
    fn view(&self) -> &[[u8; 3]] {
        &self.rgb[..WIDTH * (HEIGHT - BAR)]
    }

    /// The fraction of the view's pixels that are not background.
    fn drawn(&self) -> f64 {
        let n = self.view().iter().filter(|p| differs(**p, BACKGROUND)).count();
        n as f64 / self.view().len() as f64
    }

    /// The fraction of the view's pixels that differ between `self` and `other`.
    fn changed(&self, other: &Shot) -> f64 {
        let n = self.view().iter().zip(other.view()).filter(|(a, b)| differs(**a, **b)).count();
        n as f64 / self.view().len() as f64
    }
}

fn differs(a: [u8; 3], b: [u8; 3]) -> bool {
    a.iter().zip(&b).any(|(x, y)| x.abs_diff(*y) > DRAWN)
}

/// The attributes of the dumped DOM's `<body>` tag (the page mirrors its state there).
fn body_state(exe: &Path, url: &str, extra: &[&str]) -> Vec<(String, String)> {
    let mut args = vec!["--virtual-time-budget=3000".to_owned(), "--dump-dom".to_owned()];
    args.extend(extra.iter().map(|s| (*s).to_owned()));
    let dom = String::from_utf8(run(exe, url, &args)).unwrap();
    let start = dom.find("<body").unwrap_or_else(|| panic!("no <body> in the DOM of {url}"));
    let tag = &dom[start..start + dom[start..].find('>').unwrap()];
    let mut attrs = Vec::new();
    let mut rest = tag.trim_start_matches("<body");
    while let Some(eq) = rest.find("=\"") {
        let name = rest[..eq].trim().to_owned();
        let value_end = rest[eq + 2..].find('"').unwrap();
        attrs.push((name, rest[eq + 2..eq + 2 + value_end].to_owned()));
        rest = &rest[eq + 2 + value_end + 1..];
    }
    attrs
}

fn attr<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn screenshots_at_two_times_are_not_blank_and_differ() {
    let exe = chromium_or_fail();
    let page = write("seek.html", &mouth::mouth_glb(75), None);
    // Frame 0 has the mouth closed (all weights 0); at 0.5 s the jaw is fully open.
    let closed = Shot::take(&exe, &format!("{}?t=0.02", page.url), 5000);
    let open = Shot::take(&exe, &format!("{}?t=0.5", page.url), 5000);
    let again = Shot::take(&exe, &format!("{}?t=0.5", page.url), 5000);
    let (drawn_closed, drawn_open) = (closed.drawn(), open.drawn());
    let changed = closed.changed(&open);
    let repeat = open.changed(&again);
    println!(
        "drawn: {drawn_closed:.4} (t=0.02), {drawn_open:.4} (t=0.5); changed {changed:.4}; repeat {repeat:.6}"
    );
    // The face covers about a fifth of the view at this framing.
    assert!(drawn_closed > 0.10 && drawn_open > 0.10, "blank: {drawn_closed} {drawn_open}");
    assert!(drawn_closed < 0.60 && drawn_open < 0.60, "not framed: {drawn_closed} {drawn_open}");
    // The opening jaw moves the lower lip and chin: hundreds of pixels.
    assert!(changed > 0.005, "t=0.02 and t=0.5 look the same: {changed}");
    // A held time draws the same picture every time.
    assert!(repeat < 0.0005, "the same time drew different pictures: {repeat}");
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn a_held_time_is_reported_and_the_page_is_ready() {
    let exe = chromium_or_fail();
    let page = write("hold.html", &mouth::mouth_glb(75), None);
    let state = body_state(&exe, &format!("{}?t=1.25", page.url), &[]);
    assert_eq!(attr(&state, "data-ready"), Some("1"), "{state:?}");
    assert_eq!(attr(&state, "data-time"), Some("1.250"), "{state:?}");
    assert_eq!(attr(&state, "data-duration"), Some("3.000"), "{state:?}");
    assert_eq!(attr(&state, "data-playing"), Some("0"), "{state:?}");
    assert_eq!(attr(&state, "data-error"), None, "{state:?}");
    // Past the end, the clock holds the end.
    let state = body_state(&exe, &format!("{}?t=99", page.url), &[]);
    assert_eq!(attr(&state, "data-time"), Some("3.000"), "{state:?}");
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn without_audio_the_page_plays_on_its_own_clock() {
    let exe = chromium_or_fail();
    let page = write("play.html", &mouth::mouth_glb(75), None);
    let state = body_state(&exe, &page.url, &[]);
    assert_eq!(attr(&state, "data-ready"), Some("1"), "{state:?}");
    assert_eq!(attr(&state, "data-playing"), Some("1"), "{state:?}");
    let t: f64 = attr(&state, "data-time").unwrap().parse().unwrap();
    assert!(t > 0.0 && t <= 3.0, "the clock did not move: {state:?}");
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn with_audio_the_audio_clock_drives_the_animation() {
    let exe = chromium_or_fail();
    let glb = mouth::mouth_glb(75);
    let wav = mouth::tone_wav(3.2, 16_000);
    let page = write("audio.html", &glb, Some(&wav));
    // The audio's length is the clock's period.
    let held = body_state(&exe, &format!("{}?t=0.5", page.url), &[]);
    assert_eq!(attr(&held, "data-ready"), Some("1"), "{held:?}");
    assert_eq!(attr(&held, "data-time"), Some("0.500"), "{held:?}");
    assert_eq!(attr(&held, "data-duration"), Some("3.200"), "{held:?}");
    // Allowed to autoplay, the audio plays and its time moves.
    let playing = body_state(&exe, &page.url, &["--autoplay-policy=no-user-gesture-required"]);
    assert_eq!(attr(&playing, "data-playing"), Some("1"), "{playing:?}");
    let t: f64 = attr(&playing, "data-time").unwrap().parse().unwrap();
    assert!(t > 0.0, "the audio clock did not move: {playing:?}");
    // Refused autoplay (the default without a click), the page waits at 0 for the Play button.
    let waiting = body_state(&exe, &page.url, &[]);
    assert_eq!(attr(&waiting, "data-ready"), Some("1"), "{waiting:?}");
    assert_eq!(attr(&waiting, "data-playing"), Some("0"), "{waiting:?}");
    assert_eq!(attr(&waiting, "data-time"), Some("0.000"), "{waiting:?}");
    // The same held time draws the same face with and without audio.
    let silent = write("silent.html", &glb, None);
    let with_audio = Shot::take(&exe, &format!("{}?t=0.5", page.url), 5000);
    let without = Shot::take(&exe, &format!("{}?t=0.5", silent.url), 5000);
    let changed = with_audio.changed(&without);
    assert!(changed < 0.0005, "audio and silent pages differ at t=0.5: {changed}");
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn a_bad_time_parameter_is_shown_as_an_error() {
    let exe = chromium_or_fail();
    let page = write("bad.html", &mouth::mouth_glb(10), None);
    let state = body_state(&exe, &format!("{}?t=soon", page.url), &[]);
    assert_eq!(attr(&state, "data-ready"), Some("0"), "{state:?}");
    let error = attr(&state, "data-error").unwrap_or_default();
    assert!(error.contains("t=soon"), "{state:?}");
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn the_mouth_panel_shows_the_cue_at_the_drawn_time() {
    let exe = chromium_or_fail();
    let cues = [
        triseme_view::MouthCue { start: 0.0, shape: 'X' },
        triseme_view::MouthCue { start: 0.3, shape: 'A' },
        triseme_view::MouthCue { start: 0.9, shape: 'D' },
        triseme_view::MouthCue { start: 2.5, shape: 'F' },
    ];
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cues.html");
    let options = triseme_view::PageOptions { cues: Some(&cues), title: "cues", ..Default::default() };
    triseme_view::write_page_with(&path, &mouth::mouth_glb(75), &options).unwrap();
    let url = format!("file://{}", path.display());
    // Before, at and between cue starts, and past the animation's end (the clock holds 3 s).
    for (t, shape) in [("0.1", "X"), ("0.3", "A"), ("0.5", "A"), ("1.25", "D"), ("2.6", "F"), ("99", "F")] {
        let state = body_state(&exe, &format!("{url}?t={t}"), &[]);
        assert_eq!(attr(&state, "data-ready"), Some("1"), "t={t}: {state:?}");
        assert_eq!(attr(&state, "data-shape"), Some(shape), "t={t}: {state:?}");
    }
    // The panel is drawn, and a closed mouth (A) and a wide open one (D) look different there:
    // the panel sits in the view's top-right corner.
    let closed = Shot::take(&exe, &format!("{url}?t=0.5"), 5000);
    let open = Shot::take(&exe, &format!("{url}?t=1.25"), 5000);
    let corner = |s: &Shot| -> Vec<[u8; 3]> {
        (12..132)
            .flat_map(|y| (WIDTH - 162..WIDTH - 12).map(move |x| (y, x)))
            .map(|(y, x)| s.rgb[y * WIDTH + x])
            .collect()
    };
    let (a, d) = (corner(&closed), corner(&open));
    let panel = a.iter().filter(|p| differs(**p, BACKGROUND)).count() as f64 / a.len() as f64;
    let changed = a.iter().zip(&d).filter(|(x, y)| differs(**x, **y)).count() as f64 / a.len() as f64;
    println!("panel drawn {panel:.3}, A vs D changed {changed:.3}");
    assert!(panel > 0.5, "no panel in the top-right corner: {panel}");
    assert!(changed > 0.02, "shapes A and D look the same in the panel: {changed}");
}

/// `node` on PATH, if it has WebSocket (Node 22+, or Node 20.10+ with the flag).
fn node() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    let node = std::env::split_paths(&path).map(|dir| dir.join("node")).find(|p| p.is_file())?;
    let probe = Command::new(&node)
        .args(["--experimental-websocket", "-e", "process.exit(typeof WebSocket === 'function' ? 0 : 1)"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .ok()?;
    probe.success().then_some(node)
}

#[test]
#[ignore = "needs Chromium and Node 20.10+ with WebSocket (scripts/view-test.mjs)"]
fn clicks_and_drags_drive_the_page() {
    let exe = chromium_or_fail();
    let node = node()
        .unwrap_or_else(|| panic!("this test needs node with WebSocket on PATH (scripts/view-test.mjs)"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/view-test.mjs");
    let glb = mouth::mouth_glb(75);
    let wav = mouth::tone_wav(3.0, 16_000);
    for (name, audio) in [("clicks-audio.html", Some(wav.as_slice())), ("clicks.html", None)] {
        let dir = tempfile::tempdir().unwrap();
        let page = dir.path().join(name);
        triseme_view::write_page(&page, &glb, audio, "clicks").unwrap();
        let output = {
            let _one = BROWSER.lock().unwrap_or_else(|e| e.into_inner());
            Command::new(&node)
                .arg("--experimental-websocket")
                .arg(&script)
                .arg(&page)
                .arg("--chromium")
                .arg(&exe)
                .stdin(Stdio::null())
                .output()
                .unwrap()
        };
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            output.status.success(),
            "{name}: view-test.mjs failed ({}):\n{stdout}\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
        let report: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
        println!("{name}: {report}");
        assert_eq!(report["ready"], true, "{report}");
        assert_eq!(report["hasAudio"], audio.is_some(), "{report}");
        // With audio the page waits for a click (browsers refuse autoplay); without, it plays.
        let initially = report["initial"]["playing"].as_bool().unwrap();
        assert_eq!(initially, audio.is_none(), "{report}");
        for (i, click) in report["clicks"].as_array().unwrap().iter().enumerate() {
            let playing = click["playing"].as_bool().unwrap();
            assert_eq!(playing, (i == 0) != initially, "click {i} toggles: {report}");
            let (t, later) = (click["time"].as_f64().unwrap(), click["later"].as_f64().unwrap());
            if playing {
                assert!(later > t + 0.05, "click {i}: playing but the clock held: {report}");
            } else {
                assert_eq!(later, t, "click {i}: paused but the clock moved: {report}");
            }
        }
        assert_eq!(report["dragChangedScreenshot"], true, "dragging did not turn the face: {report}");
    }
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn without_webgl_the_page_says_so() {
    let exe = chromium_or_fail();
    let page = write("nowebgl.html", &mouth::mouth_glb(10), None);
    let state = body_state(&exe, &page.url, &["--disable-webgl"]);
    assert_eq!(attr(&state, "data-ready"), Some("0"), "{state:?}");
    let error = attr(&state, "data-error").unwrap_or_default();
    assert!(error.starts_with("this browser cannot draw WebGL"), "{state:?}");
}

/// The CC0 test rig of `fixtures/rig` retargeted as `triseme retarget` does (here with a jaw that
/// opens linearly over 3 s at 25 fps, so the test needs no model).
fn retargeted_rig() -> Vec<u8> {
    let mut glb = triseme_rig::glb::Glb::parse(&triseme_rig::testrig::head_glb(), "head.glb").unwrap();
    let jaw = triseme_rig::arkit::index_of("jawOpen").unwrap();
    let times: Vec<f32> = (0..75).map(|i| (i as f32 + 0.5) / 25.0).collect();
    let weights: Vec<[f32; 52]> = (0..75)
        .map(|i| {
            let mut w = [0.0; 52];
            w[jaw] = i as f32 / 74.0;
            w
        })
        .collect();
    let map = triseme_rig::glb::NameMap::default();
    triseme_rig::glb::add_weight_animation(&mut glb, "head.glb", &map, &times, &weights, "lip sync").unwrap();
    glb.to_bytes()
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn a_retargeted_rig_plays_in_the_viewer() {
    let exe = chromium_or_fail();
    let page = write("rig.html", &retargeted_rig(), None);
    let state = body_state(&exe, &format!("{}?t=1.0", page.url), &[]);
    assert_eq!(attr(&state, "data-ready"), Some("1"), "{state:?}");
    assert_eq!(attr(&state, "data-error"), None, "{state:?}");
    assert_eq!(attr(&state, "data-duration"), Some("3.000"), "{state:?}");
    let closed = Shot::take(&exe, &format!("{}?t=0.02", page.url), 5000);
    let open = Shot::take(&exe, &format!("{}?t=2.9", page.url), 5000);
    let changed = closed.changed(&open);
    println!("drawn: {:.4} / {:.4}; changed {changed:.4}", closed.drawn(), open.drawn());
    assert!(closed.drawn() > 0.05 && open.drawn() > 0.05, "blank");
    // The rig's jawOpen target moves the chin by 2 cm: visible pixels.
    assert!(changed > 0.002, "the jaw did not move: {changed}");
}
