//! `pcbend light --serve`: a live 3D preview in the browser.
//!
//! A small HTTP/1.1 server on `std::net` (one thread per connection; the page, its script and
//! the map are tiny, and only a handful of browsers watch at once) serves:
//!
//! * `/` — the page (`web/index.html`), `/app.js` — its script (`web/app.js`), `/view.js` —
//!   the renderer (`web/view.js`, Canvas 2D, written for pcbend, also the web page's 3D view:
//!   nothing is fetched from the internet);
//! * `/map` — the folded object as JSON ([`scene_json`]): mesh triangles, LED positions and
//!   normals;
//! * `/events` — server-sent events: `frame` (the RGB bytes of one frame, base64, chain order,
//!   exactly what DDP/serial receive), `error` (the shader failed to load or run:
//!   `file:line: message`), `ok` (that error is gone), `reload` (the shader file changed and
//!   loaded).
//!
//! The live loop ([`super::run_live`]) feeds a [`ServeSink`] like any device, so the page shows
//! the frames the LEDs get, and `--ddp`/`--serial` run at the same time. Server-sent events
//! rather than a WebSocket: one-way is all the page needs, and it needs no handshake hashing or
//! framing on either side. A browser that falls behind gets the newest frame, never a backlog,
//! so a slow page cannot slow the LEDs.

use super::map::LedMap;
use super::output::{FrameSink, LiveNote};
use serde::Serialize;
use std::io::{self, BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// Where `--serve` listens when given no address: this machine only.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8080";
/// Most browsers watching at once (each holds one thread and one event stream).
pub const MAX_CLIENTS: usize = 32;
/// A client that has seen nothing for this long gets an SSE comment, so a closed tab is noticed
/// (the write fails) even while the loop is stopped.
const KEEPALIVE: Duration = Duration::from_secs(10);
/// Notes (errors, reloads) kept for clients that are between two reads.
const NOTES_KEPT: usize = 32;

const INDEX_HTML: &str = include_str!("web/index.html");
const APP_JS: &str = include_str!("web/app.js");
const VIEW_JS: &str = include_str!("web/view.js");

/// Parses `--serve`'s value: `ADDR:PORT`, `HOST:PORT` or a bare `PORT` (on 127.0.0.1).
pub fn parse_addr(s: &str) -> Result<SocketAddr, String> {
    let s = s.trim();
    let with_host = if s.parse::<u16>().is_ok() {
        format!("127.0.0.1:{s}")
    } else {
        s.to_string()
    };
    with_host
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| {
            format!("--serve expects ADDR:PORT (e.g. {DEFAULT_ADDR}) or PORT, got {s:?}")
        })
}

/// The folded object as the page draws it (`/map`).
#[derive(Serialize)]
struct Scene<'a> {
    name: &'a str,
    leds: usize,
    /// LED positions (mm), chain order.
    positions: Vec<[f32; 3]>,
    /// LED outward normals.
    normals: Vec<[f32; 3]>,
    /// Face of each LED (the page draws an LED just after its face, painter's order).
    led_faces: Vec<usize>,
    vertices: Vec<[f32; 3]>,
    faces: &'a [[usize; 3]],
    face_normals: Vec<[f32; 3]>,
}

/// `/map`: the mesh and the LEDs of `map` as JSON (f32 is plenty for drawing).
pub fn scene_json(map: &LedMap, name: &str) -> String {
    let f = |p: &[f64; 3]| p.map(|v| v as f32);
    let scene = Scene {
        name,
        leds: map.len(),
        positions: map.leds.iter().map(|l| f(&l.position)).collect(),
        normals: map.leds.iter().map(|l| f(&l.normal)).collect(),
        led_faces: map.leds.iter().map(|l| l.face).collect(),
        vertices: map.mesh.vertices.iter().map(f).collect(),
        faces: &map.mesh.faces,
        face_normals: map.mesh.normals.iter().map(f).collect(),
    };
    serde_json::to_string(&scene).expect("scene serialises")
}

/// Standard base64 with padding (RFC 4648 §4), how a frame travels in an event.
pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// One server-sent event; a multi-line text becomes several `data:` lines (the browser joins
/// them with newlines).
fn sse_event(name: &str, id: Option<u64>, text: &str) -> String {
    let mut s = format!("event: {name}\n");
    if let Some(id) = id {
        s.push_str(&format!("id: {id}\n"));
    }
    for line in text.split('\n') {
        s.push_str("data: ");
        s.push_str(line.trim_end_matches('\r'));
        s.push('\n');
    }
    s.push('\n');
    s
}

/// What the live loop has published, shared with every client thread.
#[derive(Default)]
struct State {
    /// Frame number of `frame` (0: none yet).
    seq: u64,
    frame: Vec<u8>,
    /// Recent notes with increasing ids; `next_note` is the id the next one gets.
    notes: Vec<(u64, LiveNote)>,
    next_note: u64,
    /// The shader error showing now, for pages that connect while it lasts.
    error: Option<String>,
    closed: bool,
}

/// The meeting point of the live loop (one writer) and the event streams (readers).
#[derive(Default)]
struct Hub {
    state: Mutex<State>,
    changed: Condvar,
}

impl Hub {
    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // a client thread that panicked holding the lock leaves plain data behind: keep going
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn publish_frame(&self, rgb: &[u8]) {
        let mut s = self.lock();
        s.seq += 1;
        s.frame.clear();
        s.frame.extend_from_slice(rgb);
        drop(s);
        self.changed.notify_all();
    }

    fn publish_note(&self, note: &LiveNote) {
        let mut s = self.lock();
        match note {
            LiveNote::Error(m) => s.error = Some(m.clone()),
            LiveNote::Cleared | LiveNote::Reloaded => s.error = None,
        }
        let id = s.next_note;
        s.next_note += 1;
        s.notes.push((id, note.clone()));
        if s.notes.len() > NOTES_KEPT {
            s.notes.remove(0);
        }
        drop(s);
        self.changed.notify_all();
    }

    fn close(&self) {
        self.lock().closed = true;
        self.changed.notify_all();
    }
}

/// The `--serve` frame sink: the running server. Frames and notes sent to it go to every page
/// watching; dropping it stops the server.
pub struct ServeSink {
    hub: Arc<Hub>,
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
}

impl ServeSink {
    /// Binds `addr` (port 0 picks a free port; [`ServeSink::url`] says which) and starts
    /// serving `map` in a background thread.
    pub fn start(addr: SocketAddr, map: &LedMap, name: &str) -> io::Result<Self> {
        let listener = TcpListener::bind(addr)?;
        let addr = listener.local_addr()?;
        let hub = Arc::new(Hub::default());
        let stop = Arc::new(AtomicBool::new(false));
        let scene: Arc<str> = scene_json(map, name).into();
        let (h, st) = (hub.clone(), stop.clone());
        std::thread::Builder::new()
            .name("pcbend-serve".into())
            .spawn(move || accept_loop(listener, h, st, scene))?;
        Ok(Self { hub, addr, stop })
    }

    /// The address actually bound.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's address, for people (`http://127.0.0.1:8080/`).
    pub fn url(&self) -> String {
        format!("http://{}/", self.addr)
    }
}

impl FrameSink for ServeSink {
    fn send(&mut self, rgb: &[u8]) -> io::Result<()> {
        self.hub.publish_frame(rgb);
        Ok(())
    }

    fn note(&mut self, note: &LiveNote) {
        self.hub.publish_note(note);
    }
}

impl Drop for ServeSink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        self.hub.close();
        // wake the accept loop so it sees the flag (an unspecified bind address is reached on
        // loopback)
        let mut wake = self.addr;
        if wake.ip().is_unspecified() {
            wake.set_ip(if wake.is_ipv4() {
                std::net::Ipv4Addr::LOCALHOST.into()
            } else {
                std::net::Ipv6Addr::LOCALHOST.into()
            });
        }
        let _ = TcpStream::connect_timeout(&wake, Duration::from_millis(200));
    }
}

fn accept_loop(listener: TcpListener, hub: Arc<Hub>, stop: Arc<AtomicBool>, scene: Arc<str>) {
    let clients = Arc::new(AtomicUsize::new(0));
    for conn in listener.incoming() {
        if stop.load(Ordering::SeqCst) {
            break;
        }
        let Ok(stream) = conn else { continue };
        let (hub, scene, clients) = (hub.clone(), scene.clone(), clients.clone());
        let _ = std::thread::Builder::new()
            .name("pcbend-serve-conn".into())
            .spawn(move || {
                let _ = handle(stream, &hub, &scene, &clients);
            });
    }
}

/// Reads one request head: the method and the path (without the query).
fn read_request(stream: &TcpStream) -> io::Result<(String, String)> {
    let mut r = BufReader::new(stream.take(16 * 1024));
    let mut first = String::new();
    r.read_line(&mut first)?;
    // the headers: read and ignore (up to the blank line), so the client is not reset
    let mut line = String::new();
    loop {
        line.clear();
        if r.read_line(&mut line)? == 0 || line.trim().is_empty() {
            break;
        }
    }
    let mut words = first.split_whitespace();
    let method = words.next().unwrap_or("").to_string();
    let target = words.next().unwrap_or("");
    let path = target.split(['?', '#']).next().unwrap_or("").to_string();
    Ok((method, path))
}

fn respond(
    mut stream: &TcpStream,
    status: &str,
    ctype: &str,
    body: &[u8],
    head_only: bool,
) -> io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\n\
         Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if !head_only {
        stream.write_all(body)?;
    }
    stream.flush()
}

fn handle(stream: TcpStream, hub: &Hub, scene: &str, clients: &AtomicUsize) -> io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(5)))?;
    // a browser that stops reading (a suspended laptop) ends its own thread, nothing else
    stream.set_write_timeout(Some(Duration::from_secs(30)))?;
    stream.set_nodelay(true)?;
    let (method, path) = read_request(&stream)?;
    let head_only = method == "HEAD";
    if method != "GET" && !head_only {
        return respond(
            &stream,
            "405 Method Not Allowed",
            "text/plain",
            b"only GET",
            false,
        );
    }
    let page =
        |ctype: &str, body: &str| respond(&stream, "200 OK", ctype, body.as_bytes(), head_only);
    match path.as_str() {
        "/" | "/index.html" => page("text/html; charset=utf-8", INDEX_HTML),
        "/app.js" => page("text/javascript; charset=utf-8", APP_JS),
        "/view.js" => page("text/javascript; charset=utf-8", VIEW_JS),
        "/map" => page("application/json", scene),
        "/events" if !head_only => {
            if clients.fetch_add(1, Ordering::SeqCst) >= MAX_CLIENTS {
                clients.fetch_sub(1, Ordering::SeqCst);
                return respond(
                    &stream,
                    "503 Service Unavailable",
                    "text/plain",
                    b"too many viewers",
                    false,
                );
            }
            let r = stream_events(&stream, hub);
            clients.fetch_sub(1, Ordering::SeqCst);
            r
        }
        _ => respond(
            &stream,
            "404 Not Found",
            "text/plain",
            b"not found",
            head_only,
        ),
    }
}

/// Streams events until the client goes away or the server stops: first the error showing now
/// (if any), then every note and the newest frame as they come.
fn stream_events(stream: &TcpStream, hub: &Hub) -> io::Result<()> {
    let mut out = io::BufWriter::new(stream);
    out.write_all(
        b"HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
          Connection: keep-alive\r\n\r\nretry: 1000\n\n",
    )?;
    let (mut seen_seq, mut seen_note) = {
        let s = hub.lock();
        if let Some(e) = &s.error {
            out.write_all(sse_event("error", None, e).as_bytes())?;
        }
        (0, s.next_note)
    };
    out.flush()?;
    loop {
        let (notes, frame) = {
            let mut s = hub.lock();
            let idle = |s: &mut State| !s.closed && s.seq == seen_seq && s.next_note == seen_note;
            let (g, timeout) = hub
                .changed
                .wait_timeout_while(s, KEEPALIVE, |s| idle(s))
                .unwrap_or_else(|e| e.into_inner());
            s = g;
            if s.closed {
                return Ok(());
            }
            if timeout.timed_out() {
                drop(s);
                out.write_all(b": keepalive\n\n")?;
                out.flush()?;
                continue;
            }
            let notes: Vec<LiveNote> = (s.notes.iter())
                .filter(|(id, _)| *id >= seen_note)
                .map(|(_, n)| n.clone())
                .collect();
            seen_note = s.next_note;
            let frame = (s.seq != seen_seq).then(|| (s.seq, base64(&s.frame)));
            seen_seq = s.seq;
            (notes, frame)
        };
        for n in notes {
            let ev = match &n {
                LiveNote::Error(m) => sse_event("error", None, m),
                LiveNote::Cleared => sse_event("ok", None, ""),
                LiveNote::Reloaded => sse_event("reload", None, ""),
            };
            out.write_all(ev.as_bytes())?;
        }
        if let Some((seq, data)) = frame {
            out.write_all(sse_event("frame", Some(seq), &data).as_bytes())?;
        }
        out.flush()?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        let v = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, enc) in v {
            assert_eq!(base64(plain.as_bytes()), enc, "{plain:?}");
        }
        assert_eq!(base64(&[255, 0, 254]), "/wD+");
    }

    #[test]
    fn addresses_parse() {
        assert_eq!(parse_addr("127.0.0.1:0").unwrap().port(), 0);
        assert_eq!(
            parse_addr("9000").unwrap(),
            "127.0.0.1:9000".parse().unwrap()
        );
        assert_eq!(parse_addr(DEFAULT_ADDR).unwrap().port(), 8080);
        assert!(parse_addr("[::1]:8081").unwrap().is_ipv6());
        let e = parse_addr("shader.lua").unwrap_err();
        assert!(e.contains("ADDR:PORT"), "{e}");
    }

    #[test]
    fn multi_line_errors_are_several_data_lines() {
        assert_eq!(
            sse_event("error", None, "a.lua:1: x\nmore"),
            "event: error\ndata: a.lua:1: x\ndata: more\n\n"
        );
        assert_eq!(
            sse_event("frame", Some(7), "AAA="),
            "event: frame\nid: 7\ndata: AAA=\n\n"
        );
    }

    fn get(addr: SocketAddr, req: &str) -> String {
        let mut s = TcpStream::connect(addr).unwrap();
        s.write_all(req.as_bytes()).unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out
    }

    /// Reads from an event stream until `want` has been seen (or fails after 5 s).
    fn read_until(r: &mut BufReader<TcpStream>, want: &str) -> String {
        let mut all = String::new();
        let mut line = String::new();
        while !all.contains(want) {
            line.clear();
            assert!(r.read_line(&mut line).unwrap() > 0, "stream ended: {all}");
            all.push_str(&line);
        }
        all
    }

    #[test]
    fn serves_page_script_map_and_events() {
        let map = crate::testmesh::synthetic_led_map(50, 2);
        let mut sink = ServeSink::start("127.0.0.1:0".parse().unwrap(), &map, "cube").unwrap();
        let addr = sink.local_addr();
        assert_ne!(addr.port(), 0);

        let page = get(addr, "GET / HTTP/1.1\r\nHost: x\r\n\r\n");
        assert!(page.starts_with("HTTP/1.1 200 OK\r\n"), "{page}");
        assert!(page.contains("text/html") && page.contains("<script src=\"/app.js\">"));
        let js = get(addr, "GET /app.js HTTP/1.1\r\n\r\n");
        assert!(js.contains("text/javascript") && js.contains("EventSource"));
        let view = get(addr, "GET /view.js HTTP/1.1\r\n\r\n");
        assert!(view.contains("text/javascript") && view.contains("PcbendView"));
        // nothing from the internet: the page and the scripts name no other host
        for text in [&page, &js, &view] {
            assert!(!text.contains("http://") && !text.contains("https://"));
        }
        let m = get(addr, "GET /map?x=1 HTTP/1.1\r\n\r\n");
        let body = m.split("\r\n\r\n").nth(1).unwrap();
        let v: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!(v["leds"], 50);
        assert_eq!(v["positions"].as_array().unwrap().len(), 50);
        assert_eq!(v["faces"].as_array().unwrap().len(), map.mesh.faces.len());
        assert_eq!(v["name"], "cube");
        assert!(get(addr, "GET /nope HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 404"));
        assert!(get(addr, "POST / HTTP/1.1\r\n\r\n").starts_with("HTTP/1.1 405"));

        // an error showing before the page connects is the first thing it hears
        sink.note(&LiveNote::Error("a.lua:3: boom".into()));
        let mut s = TcpStream::connect(addr).unwrap();
        s.write_all(b"GET /events HTTP/1.1\r\n\r\n").unwrap();
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let mut r = BufReader::new(s);
        let head = read_until(&mut r, "data: a.lua:3: boom\n");
        assert!(head.contains("text/event-stream"), "{head}");
        let rgb: Vec<u8> = (0..150).map(|i| i as u8).collect();
        sink.send(&rgb).unwrap();
        let ev = read_until(&mut r, "\n\n");
        assert!(ev.contains("event: frame\nid: 1\n"), "{ev}");
        assert!(ev.contains(&format!("data: {}\n", base64(&rgb))), "{ev}");
        sink.note(&LiveNote::Reloaded);
        sink.send(&[9; 150]).unwrap();
        let ev = read_until(&mut r, &format!("data: {}\n", base64(&[9; 150])));
        assert!(ev.contains("event: reload\n"), "{ev}");
        // dropping the sink ends the stream
        drop(sink);
        let mut rest = String::new();
        let _ = r.read_to_string(&mut rest);
    }
}
