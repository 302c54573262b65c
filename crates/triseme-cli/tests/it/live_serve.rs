//! `triseme live --serve`: the live viewer page and its event stream on a loopback address, read
//! with `std::net` as a browser would, and (ignored without Chromium) the page in headless
//! Chromium moving the face from the events.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, ChildStderr, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::live::{UTTERANCE, WAV, pcm};
use crate::{root, stderr, triseme};

/// Long enough for a loaded 2-core machine.
const PATIENCE: Duration = Duration::from_secs(120);

/// `triseme live` started with `args`, its port read from the `serving http://127.0.0.1:PORT/`
/// line; stdout and the rest of stderr are collected by threads.
struct Live {
    child: Child,
    port: u16,
    stderr: std::thread::JoinHandle<String>,
    /// Read all along: a full pipe would block the stream.
    stdout: std::thread::JoinHandle<String>,
}

fn start(args: &[&str]) -> Live {
    let mut child = Command::new(env!("CARGO_BIN_EXE_triseme"))
        .current_dir(root())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let (tx, rx) = mpsc::channel();
    let err: ChildStderr = child.stderr.take().unwrap();
    let stderr = std::thread::spawn(move || {
        let mut all = String::new();
        for line in BufReader::new(err).lines() {
            let line = line.unwrap();
            if let Some(port) =
                line.strip_prefix("serving http://127.0.0.1:").and_then(|r| r.strip_suffix('/'))
            {
                let _ = tx.send(port.parse::<u16>().unwrap());
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    let port = match rx.recv_timeout(PATIENCE) {
        Ok(port) => port,
        Err(_) => {
            let _ = child.kill();
            panic!("no `serving http://127.0.0.1:PORT/` line on stderr:\n{}", stderr.join().unwrap());
        }
    };
    let mut out = child.stdout.take().unwrap();
    let stdout = std::thread::spawn(move || {
        let mut text = String::new();
        out.read_to_string(&mut text).unwrap();
        text
    });
    Live { child, port, stderr, stdout }
}

impl Live {
    /// Waits for the exit; returns (stdout, stderr).
    fn finish(mut self) -> (String, String) {
        drop(self.child.stdin.take());
        let status = self.child.wait().unwrap();
        let out = self.stdout.join().unwrap();
        let err = self.stderr.join().unwrap();
        assert!(status.success(), "{err}");
        (out, err)
    }
}

/// Sends `request` (raw) and returns the whole response (the server closes every connection).
fn exchange(port: u16, request: &[u8]) -> String {
    let mut conn = TcpStream::connect(("127.0.0.1", port)).unwrap();
    conn.set_read_timeout(Some(PATIENCE)).unwrap();
    conn.write_all(request).unwrap();
    let mut response = Vec::new();
    conn.read_to_end(&mut response).unwrap();
    String::from_utf8(response).unwrap()
}

fn get(port: u16, path: &str) -> String {
    exchange(port, format!("GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n").as_bytes())
}

/// An event stream being read: its events (`data` of each message, `"end"` for `event: end`)
/// come through a channel; the response head has been read, so the client is registered.
fn subscribe(port: u16) -> mpsc::Receiver<Result<String, String>> {
    let mut conn = TcpStream::connect(("127.0.0.1", port)).unwrap();
    conn.set_read_timeout(Some(PATIENCE)).unwrap();
    write!(conn, "GET /events HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nAccept: text/event-stream\r\n\r\n")
        .unwrap();
    let mut reader = BufReader::new(conn);
    let mut head = String::new();
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        if line == "\r\n" || line.is_empty() {
            break;
        }
        head.push_str(&line);
    }
    assert!(head.starts_with("HTTP/1.1 200 OK\r\n"), "{head}");
    assert!(head.contains("Content-Type: text/event-stream\r\n"), "{head}");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut event = None::<String>;
        let mut data = None::<String>;
        for line in reader.lines() {
            let Ok(line) = line else { break };
            if line.is_empty() {
                let item = match (event.take().as_deref(), data.take()) {
                    (None, Some(d)) => Ok(d),
                    (Some("end"), _) => Err("end".to_owned()),
                    (e, d) => Err(format!("unexpected event {e:?} with data {d:?}")),
                };
                if tx.send(item).is_err() {
                    return;
                }
            } else if let Some(e) = line.strip_prefix("event: ") {
                event = Some(e.to_owned());
            } else if let Some(d) = line.strip_prefix("data: ") {
                assert!(data.is_none(), "one data line per event");
                data = Some(d.to_owned());
            } else {
                let _ = tx.send(Err(format!("not an event-stream line: {line:?}")));
                return;
            }
        }
        let _ = tx.send(Err("closed".to_owned()));
    });
    rx
}

fn components(model: &str) -> usize {
    triseme::Model::load(std::path::Path::new(model)).unwrap().face_pca.components()
}

#[test]
fn live_serve_streams_each_frame_as_an_event_before_the_input_ends_then_the_end() {
    let model = crate::end_to_end::model();
    let k = components(model);
    let pcm = pcm();
    let (first, rest) = pcm.split_at(2 * 24_000);
    // Stdin is live: nothing waits for the viewer.
    let mut live = start(&["-q", "live", model, "--phones", UTTERANCE, "--serve", "127.0.0.1:0"]);
    let events = subscribe(live.port);
    let mut stdin = live.child.stdin.take().unwrap();
    stdin.write_all(first).unwrap();
    stdin.flush().unwrap();
    // A frame arrives while stdin is still open.
    let data =
        events.recv_timeout(PATIENCE).expect("an event before the input ended").expect("a frame event");
    let frame: serde_json::Value = serde_json::from_str(&data).unwrap();
    assert!((frame["t"].as_f64().unwrap() - 0.02).abs() < 1e-9, "{data}");
    assert_eq!(frame["weights"].as_array().unwrap().len(), k, "{data}");
    let mut got = vec![data];
    stdin.write_all(rest).unwrap();
    drop(stdin);
    loop {
        match events.recv_timeout(PATIENCE).expect("the stream goes on to its end") {
            Ok(d) => got.push(d),
            Err(end) => {
                assert_eq!(end, "end");
                break;
            }
        }
    }
    // After the end the server closes the stream.
    assert_eq!(events.recv_timeout(PATIENCE).unwrap(), Err("closed".to_owned()));
    let (out, err) = live.finish();
    // The events are the stdout lines, byte for byte.
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 75, "3.0 s at 25 fps");
    assert_eq!(got, lines);
    for (i, d) in got.iter().enumerate() {
        let v: serde_json::Value = serde_json::from_str(d).unwrap();
        assert!((v["t"].as_f64().unwrap() - (i as f64 + 0.5) / 25.0).abs() < 1e-9, "{d}");
        let w = v["weights"].as_array().unwrap();
        assert_eq!(w.len(), k);
        assert!(w.iter().all(|x| x.as_f64().unwrap().is_finite()));
    }
    assert!(err.contains("served 1 viewer(s)") && err.contains("; 0 frame(s) dropped"), "{err}");
    assert!(err.contains("latency p50 "), "{err}");
}

#[test]
fn live_serve_answers_the_page_and_refuses_bad_requests_then_waits_for_a_viewer_with_input() {
    let model = crate::end_to_end::model();
    // With --input the stream waits for the first /events client, so these come first.
    let live = start(&["-q", "live", model, "--input", WAV, "--phones", UTTERANCE, "--serve", "127.0.0.1:0"]);
    let port = live.port;
    let page = get(port, "/");
    let (head, body) = page.split_once("\r\n\r\n").unwrap();
    assert!(head.starts_with("HTTP/1.1 200 OK\r\n"), "{head}");
    assert!(head.contains("Content-Type: text/html; charset=utf-8"), "{head}");
    assert!(head.contains(&format!("Content-Length: {}", body.len())), "{head}");
    assert!(body.starts_with("<!DOCTYPE html>"));
    assert!(body.contains("new EventSource('/events')"));
    assert!(body.contains("connect-src 'self'"));
    assert!(body.contains("<title>triseme live: fixture.tsm</title>"));
    assert!(body.contains("id=\"triseme-glb\" data-type=\"model/gltf-binary\""));
    // A query string is ignored.
    assert!(get(port, "/?x=1").starts_with("HTTP/1.1 200 OK\r\n"));
    for (request, status) in [
        (format!("GET /nope HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"), "404 Not Found"),
        ("garbage\r\n\r\n".to_owned(), "400 Bad Request"),
        ("GET / HTTP/1.1 extra\r\n\r\n".to_owned(), "400 Bad Request"),
        ("\u{0}\u{1}\u{2}\r\n\r\n".to_owned(), "400 Bad Request"),
        (format!("GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nno colon\r\n\r\n"), "400 Bad Request"),
        (format!("POST /events HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"), "405 Method Not Allowed"),
        // DNS rebinding: a page from elsewhere names its own host.
        ("GET /events HTTP/1.1\r\nHost: evil.example:80\r\n\r\n".to_owned(), "403 Forbidden"),
        ("GET / HTTP/1.1\r\n\r\n".to_owned(), "403 Forbidden"),
    ] {
        let response = exchange(port, request.as_bytes());
        assert!(response.starts_with(&format!("HTTP/1.1 {status}\r\n")), "{request:?} -> {response}");
    }
    // A request head that never ends: 400 once it is over 8 KiB, not a hang.
    let long = format!("GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX: {}", "a".repeat(9000));
    assert!(exchange(port, long.as_bytes()).starts_with("HTTP/1.1 400 Bad Request\r\n"));
    // No frame has been made yet: the stream waits for a viewer.
    let events = subscribe(port);
    let mut frames = 0;
    loop {
        match events.recv_timeout(PATIENCE).unwrap() {
            Ok(_) => frames += 1,
            Err(end) => {
                assert_eq!(end, "end");
                break;
            }
        }
    }
    assert_eq!(frames, 75, "the viewer that started the stream sees the whole file");
    let (out, err) = live.finish();
    assert_eq!(out.lines().count(), 75);
    assert!(err.contains("waiting for a viewer: open http://127.0.0.1:"), "{err}");
    assert!(err.contains("served 1 viewer(s)"), "{err}");
}

#[test]
fn live_serve_refuses_an_address_other_machines_can_reach() {
    let model = crate::end_to_end::model();
    for addr in ["0.0.0.0:0", "[::]:8765", "192.168.1.20:8765"] {
        let o = triseme(&["-q", "live", model, "--phones", UTTERANCE, "--serve", addr]);
        assert!(!o.status.success(), "{addr}");
        let e = stderr(&o);
        assert!(e.contains("loopback address only") && e.contains("--serve 127.0.0.1:"), "{addr}: {e}");
    }
    let o = triseme(&["-q", "live", model, "--phones", UTTERANCE, "--serve", "nowhere"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("is not an address and port"), "{}", stderr(&o));
}

/// Chromium, as `triseme-view`'s headless tests find it.
fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TRISEME_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path).map(|dir| dir.join("chromium")).find(|p| p.is_file())
}

/// The `<body ...>` tag's attribute `name`.
fn attribute<'a>(body: &'a str, name: &str) -> Option<&'a str> {
    let start = body.find(&format!(" {name}=\""))? + name.len() + 3;
    Some(&body[start..start + body[start..].find('"')?])
}

#[test]
#[ignore = "needs Chromium (chromium on PATH or TRISEME_CHROMIUM)"]
fn live_page_in_headless_chromium_moves_the_face_as_events_arrive() {
    let exe = chromium().unwrap_or_else(|| {
        panic!("this test needs Chromium: chromium is not on PATH and TRISEME_CHROMIUM is not set")
    });
    let model = crate::end_to_end::model();
    let k = components(model);
    let live = start(&["-q", "live", model, "--input", WAV, "--phones", UTTERANCE, "--serve", "127.0.0.1:0"]);
    let url = format!("http://127.0.0.1:{}/", live.port);
    let profile = tempfile::tempdir().unwrap();
    // Virtual time stands still while the event stream is open, so the DOM is dumped after the
    // stream's end (and the page's last event) plus the budget.
    let mut browser = Command::new(&exe)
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
            "--window-size=640,480",
            &format!("--user-data-dir={}", profile.path().display()),
            "--virtual-time-budget=3000",
            "--dump-dom",
            &url,
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", exe.display()));
    let mut dom = String::new();
    let mut out = browser.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        out.read_to_string(&mut dom).unwrap();
        dom
    });
    let started = Instant::now();
    while browser.try_wait().unwrap().is_none() {
        if started.elapsed() > PATIENCE {
            browser.kill().unwrap();
            panic!("chromium did not finish {url} within {PATIENCE:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let dom = reader.join().unwrap();
    let (stdout, err) = live.finish();
    let body = &dom[dom.find("<body").expect("a body")..];
    let body = &body[..body.find('>').unwrap()];
    let lines: Vec<serde_json::Value> = stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 75);
    assert_eq!(attribute(body, "data-error"), None, "{body}");
    assert_eq!(attribute(body, "data-ready"), Some("1"), "{body}");
    assert_eq!(attribute(body, "data-state"), Some("ended"), "{body}");
    assert_eq!(attribute(body, "data-frames"), Some("75"), "{body}");
    // Consecutive frames of speech differ: the influences changed with (nearly) every event.
    let changes: usize = attribute(body, "data-changes").unwrap().parse().unwrap();
    assert!(changes >= 70, "{body}");
    assert_eq!(attribute(body, "data-time"), Some("2.980"), "{body}");
    // The mesh holds the last event's weights: the sum of |influence| read back from three.js.
    let last = lines.last().unwrap()["weights"].as_array().unwrap();
    assert_eq!(last.len(), k);
    let expected: f64 = last.iter().map(|w| w.as_f64().unwrap().abs()).sum();
    let shown: f64 = attribute(body, "data-influence").unwrap().parse().unwrap();
    assert!((shown - expected).abs() < 1e-4 * expected.max(1.0), "{shown} vs {expected}");
    assert!(err.contains("served 1 viewer(s)"), "{err}");
}
