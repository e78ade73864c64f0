//! A real headless browser for the live-preview tests: Chromium driven over the DevTools
//! protocol on a pipe (`--remote-debugging-pipe`: JSON messages ending in NUL, commands on fd 3,
//! answers on fd 4), so the test needs no WebSocket client and no WebDriver. The two pipes are
//! named FIFOs opened read-write on both sides, which on Linux never blocks, whoever comes first.
//! Debian's package is `chromium` (`apt-get install --no-install-recommends chromium`);
//! `CHROMIUM` names another binary.

use serde_json::{Value, json};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// The Chromium binary: `CHROMIUM`, else the first of chromium, chromium-browser,
/// google-chrome on `PATH`. Missing: fails on CI (`CI=true`), a loud SKIPPED line elsewhere.
pub fn chromium(test: &str) -> Option<PathBuf> {
    let found = std::env::var_os("CHROMIUM").map(PathBuf::from).or_else(|| {
        let path = std::env::var_os("PATH")?;
        ["chromium", "chromium-browser", "google-chrome"]
            .iter()
            .flat_map(|n| std::env::split_paths(&path).map(move |d| d.join(n)))
            .find(|p| p.is_file())
    });
    if found.is_some() {
        return found;
    }
    if super::on_ci() {
        panic!("{test}: chromium is required on CI but was not found (.ci/run installs it)");
    }
    super::loud(&format!(
        "SKIPPED {test}: no chromium (apt-get install --no-install-recommends chromium, or set CHROMIUM)"
    ));
    None
}

/// One headless Chromium with one page.
pub struct Browser {
    child: Child,
    to: std::fs::File,
    from: Receiver<Value>,
    next_id: u64,
    session: String,
}

impl Browser {
    /// Starts `exe` headless with a fresh profile under `dir` and opens `url`.
    pub fn open(exe: &Path, dir: &Path, url: &str) -> Browser {
        let (fifo_in, fifo_out) = (dir.join("cdp-in"), dir.join("cdp-out"));
        for f in [&fifo_in, &fifo_out] {
            let _ = std::fs::remove_file(f);
            let ok = Command::new("mkfifo").arg(f).status().expect("mkfifo");
            assert!(ok.success(), "mkfifo {}", f.display());
        }
        let profile = dir.join("chromium-profile");
        let child = Command::new("sh")
            .arg("-c")
            .arg(r#"exec "$@" 3<>"$CDP_IN" 4<>"$CDP_OUT""#)
            .arg("sh")
            .arg(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--remote-debugging-pipe",
                "--no-first-run",
                "--no-default-browser-check",
                "--disable-extensions",
                "--disable-background-timer-throttling",
                "--disable-renderer-backgrounding",
                "--window-size=800,600",
                "--mute-audio",
            ])
            .arg(format!("--user-data-dir={}", profile.display()))
            .arg("about:blank")
            .env("CDP_IN", &fifo_in)
            .env("CDP_OUT", &fifo_out)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromium");
        let rw = |p: &Path| {
            std::fs::File::options()
                .read(true)
                .write(true)
                .open(p)
                .unwrap_or_else(|e| panic!("open {}: {e}", p.display()))
        };
        let to = rw(&fifo_in);
        let mut out = rw(&fifo_out);
        let (tx, from) = channel();
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            let mut chunk = [0u8; 65536];
            while let Ok(n) = out.read(&mut chunk) {
                if n == 0 {
                    break;
                }
                buf.extend_from_slice(&chunk[..n]);
                while let Some(end) = buf.iter().position(|&b| b == 0) {
                    let msg: Vec<u8> = buf.drain(..=end).collect();
                    if let Ok(v) = serde_json::from_slice::<Value>(&msg[..end])
                        && tx.send(v).is_err()
                    {
                        return;
                    }
                }
            }
        });
        let mut b = Browser {
            child,
            to,
            from,
            next_id: 0,
            session: String::new(),
        };
        let target = b.call("Target.createTarget", json!({ "url": url }));
        let id = target["targetId"].as_str().expect("targetId").to_string();
        let att = b.call(
            "Target.attachToTarget",
            json!({ "targetId": id, "flatten": true }),
        );
        b.session = att["sessionId"].as_str().expect("sessionId").to_string();
        b
    }

    /// Sends one DevTools command (to the page once attached) and returns its result.
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({ "id": id, "method": method, "params": params });
        if !self.session.is_empty() {
            msg["sessionId"] = json!(self.session);
        }
        let mut bytes = serde_json::to_vec(&msg).unwrap();
        bytes.push(0);
        self.to.write_all(&bytes).expect("write to chromium");
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.from.recv_timeout(left) {
                Ok(v) if v["id"] == id => {
                    assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                    return v["result"].clone();
                }
                Ok(_) => {} // an event or another answer
                Err(RecvTimeoutError::Timeout) => panic!("chromium did not answer {method}"),
                Err(RecvTimeoutError::Disconnected) => panic!("chromium went away ({method})"),
            }
        }
    }

    /// Evaluates a JavaScript expression in the page; its value as JSON, or the exception.
    pub fn try_eval(&mut self, expr: &str) -> Result<Value, Value> {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expr, "returnByValue": true }),
        );
        match r.get("exceptionDetails") {
            Some(e) => Err(e.clone()),
            None => Ok(r["result"]["value"].clone()),
        }
    }

    /// Evaluates a JavaScript expression in the page; its value as JSON.
    pub fn eval(&mut self, expr: &str) -> Value {
        self.try_eval(expr)
            .unwrap_or_else(|e| panic!("{expr}: {e}"))
    }

    /// A PNG of the page as base64 (for looking at what a test saw).
    pub fn screenshot_base64(&mut self) -> String {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        r["data"].as_str().expect("screenshot data").to_string()
    }

    /// Evaluates `expr` every 100 ms until `ok` holds for its value; fails after `secs` with
    /// the last value and `what`.
    pub fn wait_for(
        &mut self,
        expr: &str,
        secs: f64,
        what: &str,
        ok: impl Fn(&Value) -> bool,
    ) -> Value {
        let deadline = Instant::now() + Duration::from_secs_f64(secs);
        loop {
            // (the page may still be loading: an exception is "not yet")
            let v = self.try_eval(expr).unwrap_or_else(|e| e);
            if ok(&v) {
                return v;
            }
            assert!(
                Instant::now() < deadline,
                "{what}: still {v} after {secs} s"
            );
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        self.session.clear();
        let mut bytes = serde_json::to_vec(&json!({ "id": 0, "method": "Browser.close" })).unwrap();
        bytes.push(0);
        let _ = self.to.write_all(&bytes);
        let deadline = Instant::now() + Duration::from_secs(5);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
