//! `triseme live --serve ADDR`: the live viewer over HTTP on a loopback address (issue 15 item 4).
//!
//! A small hand-written HTTP/1.1 responder on `std::net` (one request per connection, then
//! `Connection: close`), enough for a browser on the same machine:
//!
//! * `GET /`: the live viewer page ([`triseme_view::live_page_html`]) with the model's face as
//!   its rig `.glb` (what `synth -o x.glb` writes, with one keyframe of zero weights);
//! * `GET /events`: `text/event-stream`, one `data: {"t":T,"weights":[…]}` event per frame from
//!   the moment the client connected (the JSON of `--format json`'s stdout lines, whatever
//!   `--format` is), then `event: end` when the input has ended, and the connection closes;
//! * any other path: 404; another method: 405; a request that is not HTTP: 400 (never a panic).
//!
//! The stream never waits for the server: [`Server::frame`] formats the line once and hands it
//! to each client's bounded queue ([`QUEUE`] frames) without blocking; a client whose queue is
//! full (it does not read) loses that frame, counted and reported on stderr at the end. Each
//! connection has its own thread; at most [`MAX_CONNECTIONS`] are open at once (more get 503),
//! so memory stays bounded whatever the clients do. The `Host` header must name a loopback
//! address or `localhost`, so that a web page elsewhere cannot reach the stream through DNS
//! rebinding.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

/// Frames one client may have waiting (10 s at 25 fps); more are dropped for that client.
pub(crate) const QUEUE: usize = 256;
/// Connections open at once (page loads and event streams together).
pub(crate) const MAX_CONNECTIONS: usize = 32;
/// The longest request head read (request line and headers).
const MAX_HEAD: usize = 8 * 1024;
/// How long a connection may take to send its request, and the longest a write may block.
const IO_TIMEOUT: Duration = Duration::from_secs(5);
/// After the input ends, how long the clients get to receive their last frames and the end.
const DRAIN: Duration = Duration::from_secs(3);

/// `--serve ADDR`: a loopback socket address (`127.0.0.1:8765`, `[::1]:0`, `localhost:8765`).
pub(crate) fn loopback_addr(s: &str) -> Result<SocketAddr, String> {
    let addr = match s.strip_prefix("localhost:") {
        Some(port) => port
            .parse::<u16>()
            .map(|p| SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), p))
            .map_err(|_| format!("{s:?}: the port is not a number from 0 to 65535"))?,
        None => s.parse::<SocketAddr>().map_err(|_| {
            format!("{s:?} is not an address and port such as 127.0.0.1:8765 (port 0 picks a free one)")
        })?,
    };
    if !addr.ip().is_loopback() {
        return Err(format!(
            "{s}: the live viewer serves on a loopback address only (127.0.0.1, [::1] or localhost), so that \
             only this machine sees the stream; use e.g. --serve 127.0.0.1:{}",
            addr.port()
        ));
    }
    Ok(addr)
}

/// The running server.
pub(crate) struct Server {
    shared: Arc<Shared>,
    url: String,
}

struct Shared {
    page: Vec<u8>,
    clients: Mutex<Vec<Client>>,
    /// Signalled when a client connects to `/events` and when a connection ends.
    changed: Condvar,
    ended: AtomicBool,
    /// Event-stream clients so far.
    viewers: AtomicU64,
    /// Frames dropped for clients that fell behind.
    dropped: AtomicU64,
    /// Connections open now.
    open: AtomicUsize,
}

struct Client {
    queue: SyncSender<Arc<str>>,
}

impl Server {
    /// Binds `addr` (already checked to be loopback), prints `serving http://ADDR/` on stderr
    /// and starts accepting connections on a thread of its own; `/` serves `page`.
    pub(crate) fn start(addr: SocketAddr, page: String) -> Result<Server> {
        let listener = TcpListener::bind(addr).with_context(|| format!("--serve {addr}: cannot listen"))?;
        let local = listener.local_addr().context("--serve: the listening address")?;
        let url = format!("http://{local}/");
        let shared = Arc::new(Shared::new(page.into_bytes()));
        let accepting = Arc::clone(&shared);
        std::thread::Builder::new()
            .name("serve".into())
            .spawn(move || accept(&listener, &accepting))
            .context("starting the server thread")?;
        eprintln!("serving {url}");
        Ok(Server { shared, url })
    }

    /// Blocks until the first client has connected to `/events`.
    pub(crate) fn wait_for_viewer(&self) {
        eprintln!("waiting for a viewer: open {} (or pass --serve-no-wait)", self.url);
        let mut clients = self.shared.clients.lock().unwrap_or_else(|e| e.into_inner());
        while self.shared.viewers.load(Ordering::SeqCst) == 0 {
            clients = self.shared.changed.wait(clients).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Sends one frame (time, face-PCA weights) to every event-stream client, never blocking.
    pub(crate) fn frame(&self, time: f64, weights: &[f64]) {
        let mut clients = self.shared.clients.lock().unwrap_or_else(|e| e.into_inner());
        if clients.is_empty() {
            return;
        }
        let line: Arc<str> = frame_json(time, weights).into();
        clients.retain(|c| match c.queue.try_send(Arc::clone(&line)) {
            Ok(()) => true,
            Err(TrySendError::Full(_)) => {
                self.shared.dropped.fetch_add(1, Ordering::Relaxed);
                true
            }
            Err(TrySendError::Disconnected(_)) => false,
        });
    }

    /// The input has ended: every client gets its queued frames and `event: end`, then its
    /// connection closes (waiting at most [`DRAIN`] for clients that do not read); the server
    /// keeps answering for `linger` more (a new `/events` client gets `event: end` at once).
    /// Reports the viewers and the dropped frames on stderr.
    pub(crate) fn finish(self, linger: Duration) {
        self.shared.ended.store(true, Ordering::SeqCst);
        let mut clients = self.shared.clients.lock().unwrap_or_else(|e| e.into_inner());
        // Dropping the senders ends each client's queue once it is read.
        clients.clear();
        let until = Instant::now() + DRAIN;
        while self.shared.open.load(Ordering::SeqCst) > 0 {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            clients = self.shared.changed.wait_timeout(clients, left).unwrap_or_else(|e| e.into_inner()).0;
        }
        drop(clients);
        std::thread::sleep(linger);
        eprintln!(
            "served {} viewer(s) at {}; {} frame(s) dropped for viewers that fell behind",
            self.shared.viewers.load(Ordering::SeqCst),
            self.url,
            self.shared.dropped.load(Ordering::SeqCst)
        );
    }
}

impl Shared {
    /// Nothing connected yet, the input not ended, serving `page` at `/`.
    fn new(page: Vec<u8>) -> Shared {
        Shared {
            page,
            clients: Mutex::new(Vec::new()),
            changed: Condvar::new(),
            ended: AtomicBool::new(false),
            viewers: AtomicU64::new(0),
            dropped: AtomicU64::new(0),
            open: AtomicUsize::new(0),
        }
    }
}

/// Starts the live viewer of `model` (loaded from `model_path`, whose file name titles the page)
/// on `addr`: its face as the rig `.glb`, exactly as `synth -o x.glb` writes it, with one
/// keyframe of zero weights (the mean face).
pub(crate) fn start_live(
    addr: SocketAddr,
    model: &triseme::Model,
    model_path: &std::path::Path,
) -> Result<Server> {
    let exporter = triseme::export::glb_exporter(model).context("--serve needs the model's face mesh")?;
    let mean: Vec<f32> = model.mean_face.iter().map(|&v| v as f32).collect();
    let frames = triseme_core::LandmarkSeq::new(1, model.points, mean)?;
    let k = model.face_pca.components();
    let rig = triseme_core::Animation {
        fps: model.config()?.corpus.fps,
        frames,
        coefficients: Some(triseme_core::Matrix::zeros(1, k)),
    };
    let glb = exporter.glb_bytes(&rig).context("--serve: the face's .glb")?;
    let name = model_path.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let page = triseme_view::live_page_html(&glb, &format!("triseme live: {name}"))
        .context("--serve: the live viewer page")?;
    Server::start(addr, page)
}

/// The JSON of one frame, exactly as `--format json` writes it on stdout.
pub(crate) fn frame_json(time: f64, weights: &[f64]) -> String {
    let w: Vec<f32> = weights.iter().map(|&v| v as f32).collect();
    serde_json::json!({"t": time, "weights": w}).to_string()
}

fn accept(listener: &TcpListener, shared: &Arc<Shared>) {
    for conn in listener.incoming() {
        let Ok(mut conn) = conn else { continue };
        if shared.open.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
            shared.open.fetch_sub(1, Ordering::SeqCst);
            let _ = conn.set_write_timeout(Some(IO_TIMEOUT));
            let _ = respond(&mut conn, "503 Service Unavailable", "text/plain", b"too many connections\n");
            continue;
        }
        let mine = Arc::clone(shared);
        let started = std::thread::Builder::new().name("serve-conn".into()).spawn(move || {
            let _ = handle(conn, &mine);
            mine.open.fetch_sub(1, Ordering::SeqCst);
            let _guard = mine.clients.lock().unwrap_or_else(|e| e.into_inner());
            mine.changed.notify_all();
        });
        if started.is_err() {
            shared.open.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// What a request asks for.
#[derive(Debug, PartialEq, Eq)]
enum Request {
    Page,
    Events,
    NotFound,
    Method,
    Bad(&'static str),
    Host,
}

/// Reads the request head (at most [`MAX_HEAD`] bytes) and routes it.
fn read_request(conn: &TcpStream) -> std::io::Result<Request> {
    let mut reader = BufReader::new(conn).take(MAX_HEAD as u64);
    let mut line = Vec::new();
    reader.read_until(b'\n', &mut line)?;
    let Ok(request_line) = std::str::from_utf8(&line) else { return Ok(Request::Bad("not UTF-8")) };
    let mut parts = request_line.trim_end_matches(['\r', '\n']).split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Ok(Request::Bad("not an HTTP request line"));
    };
    if !line.ends_with(b"\n")
        || !version.starts_with("HTTP/1.")
        || !target.starts_with('/')
        || method.is_empty()
    {
        return Ok(Request::Bad("not an HTTP/1.x request line"));
    }
    let mut host = None;
    loop {
        let mut header = Vec::new();
        reader.read_until(b'\n', &mut header)?;
        if !header.ends_with(b"\n") {
            return Ok(Request::Bad("the request head is incomplete or too long"));
        }
        let header = String::from_utf8_lossy(&header);
        let header = header.trim_end_matches(['\r', '\n']);
        if header.is_empty() {
            break;
        }
        let Some((name, value)) = header.split_once(':') else {
            return Ok(Request::Bad("a header without ':'"));
        };
        if name.trim().eq_ignore_ascii_case("host") {
            host = Some(value.trim().to_owned());
        }
    }
    if !host.as_deref().is_some_and(loopback_host) {
        return Ok(Request::Host);
    }
    let path = target.split_once('?').map_or(target, |(p, _)| p);
    Ok(match (method, path) {
        ("GET", "/") => Request::Page,
        ("GET", "/events") => Request::Events,
        (_, "/" | "/events") => Request::Method,
        _ => Request::NotFound,
    })
}

/// Whether a `Host` header names this machine: `localhost`, `127.x.x.x` or `[::1]`, any port.
fn loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        rest.split_once(']').map_or(rest, |(h, _)| h)
    } else {
        host.rsplit_once(':').map_or(host, |(h, _)| h)
    };
    name.eq_ignore_ascii_case("localhost") || name.parse::<IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

fn handle(mut conn: TcpStream, shared: &Shared) -> std::io::Result<()> {
    conn.set_read_timeout(Some(IO_TIMEOUT))?;
    conn.set_write_timeout(Some(IO_TIMEOUT))?;
    let request = match read_request(&conn) {
        Ok(r) => r,
        Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
            Request::Bad("no complete request within 5 s")
        }
        Err(e) => return Err(e),
    };
    match request {
        Request::Page => respond(&mut conn, "200 OK", "text/html; charset=utf-8", &shared.page),
        Request::Events => events(conn, shared),
        Request::NotFound => {
            respond(&mut conn, "404 Not Found", "text/plain", b"not found: try / or /events\n")
        }
        Request::Method => {
            respond(&mut conn, "405 Method Not Allowed", "text/plain", b"only GET is served here\n")
        }
        Request::Host => respond(
            &mut conn,
            "403 Forbidden",
            "text/plain",
            b"the Host header must name this machine (localhost, 127.0.0.1 or [::1])\n",
        ),
        Request::Bad(why) => {
            respond(&mut conn, "400 Bad Request", "text/plain", format!("{why}\n").as_bytes())
        }
    }
}

fn respond(conn: &mut TcpStream, status: &str, kind: &str, body: &[u8]) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-store\r\n\
         X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    conn.write_all(head.as_bytes())?;
    conn.write_all(body)?;
    conn.flush()?;
    // Close gracefully: unread request bytes at close would make the kernel reset the
    // connection, and the client could lose the response. Read what the client still sends
    // (bounded, with the read timeout) until it closes.
    conn.shutdown(std::net::Shutdown::Write)?;
    let mut rest = [0u8; 4096];
    let mut left: usize = 64 * 1024;
    while left > 0 {
        match conn.read(&mut rest) {
            Ok(0) | Err(_) => break,
            Ok(n) => left = left.saturating_sub(n),
        }
    }
    Ok(())
}

/// An event stream: registered as a client (unless the input has ended), then every frame of
/// its queue as a `data:` event, then `event: end`.
fn events(mut conn: TcpStream, shared: &Shared) -> std::io::Result<()> {
    let queue: Option<Receiver<Arc<str>>> = {
        let mut clients = shared.clients.lock().unwrap_or_else(|e| e.into_inner());
        if shared.ended.load(Ordering::SeqCst) {
            None
        } else {
            let (tx, rx) = sync_channel(QUEUE);
            clients.push(Client { queue: tx });
            shared.viewers.fetch_add(1, Ordering::SeqCst);
            shared.changed.notify_all();
            Some(rx)
        }
    };
    conn.write_all(
        b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
          X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
    )?;
    conn.flush()?;
    if let Some(queue) = queue {
        let mut text = String::new();
        while let Ok(line) = queue.recv() {
            text.clear();
            text.push_str("data: ");
            text.push_str(&line);
            text.push_str("\n\n");
            // Whatever else is queued goes in the same write.
            while let Ok(more) = queue.try_recv() {
                text.push_str("data: ");
                text.push_str(&more);
                text.push_str("\n\n");
            }
            conn.write_all(text.as_bytes())?;
            conn.flush()?;
        }
    }
    conn.write_all(b"event: end\ndata: {}\n\n")?;
    conn.flush()?;
    let _ = conn.shutdown(std::net::Shutdown::Write);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_addresses_are_served() {
        assert!(loopback_addr("127.0.0.1:0").is_ok());
        assert!(loopback_addr("[::1]:8765").is_ok());
        assert_eq!(loopback_addr("localhost:8765").unwrap().to_string(), "127.0.0.1:8765");
        for bad in ["0.0.0.0:0", "[::]:0", "192.168.1.2:80", "example.com:80", "127.0.0.1", "localhost:x"] {
            assert!(loopback_addr(bad).is_err(), "{bad}");
        }
        assert!(loopback_addr("0.0.0.0:0").unwrap_err().contains("loopback"));
    }

    #[test]
    fn host_headers_must_name_this_machine() {
        for good in ["127.0.0.1:8765", "localhost:1", "LOCALHOST", "[::1]:80", "127.1.2.3"] {
            assert!(loopback_host(good), "{good}");
        }
        for bad in ["evil.example:8765", "192.168.0.1:80", "[::]:80", "", "localhost.evil.example"] {
            assert!(!loopback_host(bad), "{bad}");
        }
    }

    #[test]
    fn a_client_that_does_not_read_loses_frames_and_memory_stays_bounded() {
        let server = Server { shared: Arc::new(Shared::new(Vec::new())), url: String::new() };
        let (slow, slow_rx) = sync_channel(QUEUE);
        let (gone, gone_rx) = sync_channel(QUEUE);
        server.shared.clients.lock().unwrap().extend([Client { queue: slow }, Client { queue: gone }]);
        drop(gone_rx);
        for i in 0..QUEUE + 10 {
            server.frame(i as f64, &[1.0]);
        }
        assert_eq!(server.shared.dropped.load(Ordering::SeqCst), 10);
        // The disconnected client was removed at the first frame; the slow one holds QUEUE.
        assert_eq!(server.shared.clients.lock().unwrap().len(), 1);
        assert_eq!(slow_rx.try_iter().count(), QUEUE);
    }

    #[test]
    fn frames_are_the_stdout_json() {
        assert_eq!(frame_json(0.02, &[0.5, -1.25]), r#"{"t":0.02,"weights":[0.5,-1.25]}"#);
    }
}
