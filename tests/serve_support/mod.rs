//! What the `metro serve` tests share: the server started as the binary on
//! a free port, a small HTTP/1.1 client (chunked responses read line by
//! line), and a headless browser driven over the DevTools protocol on a
//! pipe. All of it on std alone: no HTTP, WebSocket or browser crate.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use serde_json::{Value, json};

/// `metro serve --port 0`, killed when dropped.
pub struct Server {
    child: Child,
    pub port: u16,
}

impl Server {
    pub fn start() -> Server {
        let mut child = Command::new(env!("CARGO_BIN_EXE_metro"))
            .args(["serve", "--port", "0"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("metro serve starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .expect("metro serve prints its address");
        let port = line
            .split("http://127.0.0.1:")
            .nth(1)
            .and_then(|rest| rest.split('/').next())
            .and_then(|p| p.parse().ok())
            .unwrap_or_else(|| panic!("no address in {line:?}"));
        Server { child, port }
    }

    pub fn url(&self, path: &str) -> String {
        format!("http://127.0.0.1:{}{path}", self.port)
    }

    /// Open a request and send it (`extra`: more header lines, each ended
    /// by CRLF); the answer is read from the stream.
    pub fn send(&self, method: &str, path: &str, body: Option<&str>, extra: &str) -> TcpStream {
        let mut s = TcpStream::connect(("127.0.0.1", self.port)).expect("connects");
        s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
        let body = body.unwrap_or("");
        // `extra` may name another Host (as a rebinding site's page would).
        let host = if extra.starts_with("Host:") {
            String::new()
        } else {
            format!("Host: 127.0.0.1:{}\r\n", self.port)
        };
        let head = format!(
            "{method} {path} HTTP/1.1\r\n{host}Connection: close\r\n\
             Content-Type: application/json\r\nContent-Length: {}\r\n{extra}\r\n",
            body.len()
        );
        s.write_all(head.as_bytes()).unwrap();
        s.write_all(body.as_bytes()).unwrap();
        s
    }

    /// A whole answer: status and body (chunks joined).
    pub fn request(&self, method: &str, path: &str, body: Option<&str>) -> (u16, String) {
        let mut a = Answer::read(self.send(method, path, body, ""));
        let body = a.rest();
        (a.status, body)
    }

    /// POST `body` to `path` and read every JSON line of the answer.
    pub fn lines(&self, path: &str, body: &Value) -> (u16, Vec<Value>) {
        let mut a = Answer::read(self.send("POST", path, Some(&body.to_string()), ""));
        let mut lines = Vec::new();
        if a.status != 200 {
            let text = a.rest();
            return (
                a.status,
                vec![serde_json::from_str(&text).expect("JSON error")],
            );
        }
        while let Some(l) = a.line() {
            lines.push(serde_json::from_str(&l).expect("a JSON line"));
        }
        (a.status, lines)
    }

    /// How many runs the server has going.
    pub fn runs(&self) -> u64 {
        let (_, body) = self.request("GET", "/api/status", None);
        serde_json::from_str::<Value>(&body).unwrap()["runs"]
            .as_u64()
            .unwrap()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// An HTTP answer being read: its status and headers, then its body, line
/// by line when it is chunked.
pub struct Answer {
    pub status: u16,
    pub chunked: bool,
    r: BufReader<TcpStream>,
    pending: Vec<u8>,
    ended: bool,
}

impl Answer {
    pub fn read(stream: TcpStream) -> Answer {
        let mut r = BufReader::new(stream);
        let mut line = String::new();
        r.read_line(&mut line).unwrap();
        let status = line.split(' ').nth(1).unwrap().parse().unwrap();
        let mut chunked = false;
        loop {
            line.clear();
            r.read_line(&mut line).unwrap();
            if line.trim().is_empty() {
                break;
            }
            let l = line.to_ascii_lowercase();
            chunked |= l.starts_with("transfer-encoding:") && l.contains("chunked");
        }
        Answer {
            status,
            chunked,
            r,
            pending: Vec::new(),
            ended: false,
        }
    }

    /// The next chunk's bytes, None at the end.
    fn chunk(&mut self) -> Option<Vec<u8>> {
        if self.ended {
            return None;
        }
        if !self.chunked {
            let mut all = Vec::new();
            self.r.read_to_end(&mut all).ok()?;
            self.ended = true;
            return Some(all);
        }
        let mut size = String::new();
        self.r.read_line(&mut size).ok()?;
        let n = usize::from_str_radix(size.trim(), 16).ok()?;
        let mut data = vec![0; n + 2];
        self.r.read_exact(&mut data).ok()?;
        data.truncate(n);
        if n == 0 {
            self.ended = true;
            return None;
        }
        Some(data)
    }

    /// The next line of the body, None at its end.
    pub fn line(&mut self) -> Option<String> {
        loop {
            if let Some(i) = self.pending.iter().position(|&b| b == b'\n') {
                let line: Vec<u8> = self.pending.drain(..=i).collect();
                return Some(String::from_utf8(line).unwrap().trim_end().to_string());
            }
            match self.chunk() {
                Some(c) => self.pending.extend(c),
                None if self.pending.is_empty() => return None,
                None => {
                    let rest = std::mem::take(&mut self.pending);
                    return Some(String::from_utf8(rest).unwrap());
                }
            }
        }
    }

    /// The rest of the body.
    pub fn rest(&mut self) -> String {
        let mut all = std::mem::take(&mut self.pending);
        while let Some(c) = self.chunk() {
            all.extend(c);
        }
        String::from_utf8(all).unwrap()
    }
}

/// `value` without its `elapsed_s` fields, the one number of a run that
/// depends on the machine.
pub fn without_times(value: &Value) -> Value {
    match value {
        Value::Object(m) => Value::Object(
            m.iter()
                .filter(|(k, _)| k.as_str() != "elapsed_s")
                .map(|(k, v)| (k.clone(), without_times(v)))
                .collect(),
        ),
        Value::Array(a) => Value::Array(a.iter().map(without_times).collect()),
        v => v.clone(),
    }
}

/// A headless Chromium driven over `--remote-debugging-pipe`: the
/// DevTools protocol's JSON messages, each ended by a NUL byte, go in on
/// the browser's fd 3 and come out on its fd 4. A shell moves our pipes to
/// those descriptors.
pub struct Browser {
    child: Child,
    to: ChildStdin,
    from: BufReader<ChildStdout>,
    next: u64,
    session: Option<String>,
    profile: PathBuf,
}

/// The first browser found: `$METRO_BROWSER`, else Chromium or Chrome on
/// the PATH.
pub fn find_browser() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("METRO_BROWSER") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in [
        "chromium",
        "chromium-browser",
        "google-chrome",
        "google-chrome-stable",
    ] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

impl Browser {
    /// Start the browser; an error when it does not start or answer (a
    /// browser that cannot run here, not a defect of the page).
    pub fn launch(exe: &Path, width: u32, height: u32) -> Result<Browser, String> {
        // A profile of its own: two browsers never share one (Chromium
        // refuses a profile another instance holds).
        static LAUNCHED: AtomicUsize = AtomicUsize::new(0);
        let n = LAUNCHED.fetch_add(1, Ordering::SeqCst);
        let profile =
            std::env::temp_dir().join(format!("metro-test-browser-{}-{n}", std::process::id()));
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(r#"exec "$0" "$@" 3<&0 4>&1 0</dev/null 1>/dev/null"#)
            .arg(exe)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                "--no-first-run",
                "--no-default-browser-check",
                "--hide-scrollbars",
                "--remote-debugging-pipe",
                &format!("--user-data-dir={}", profile.display()),
                &format!("--window-size={width},{height}"),
                "about:blank",
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
        let to = child.stdin.take().unwrap();
        let from = BufReader::new(child.stdout.take().unwrap());
        let mut b = Browser {
            child,
            to,
            from,
            next: 0,
            session: None,
            profile,
        };
        b.try_call("Browser.getVersion", json!({}))?;
        Ok(b)
    }

    /// Call a DevTools method and wait for its answer.
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        self.try_call(method, params)
            .unwrap_or_else(|e| panic!("{method}: {e}"))
    }

    /// [`Browser::call`], with an error instead of a panic.
    pub fn try_call(&mut self, method: &str, params: Value) -> Result<Value, String> {
        self.next += 1;
        let mut m = json!({ "id": self.next, "method": method, "params": params });
        if let Some(s) = &self.session {
            m["sessionId"] = json!(s);
        }
        let mut bytes = m.to_string().into_bytes();
        bytes.push(0);
        self.to
            .write_all(&bytes)
            .map_err(|e| format!("the browser does not read its pipe: {e}"))?;
        loop {
            let mut buf = Vec::new();
            let n = self
                .from
                .read_until(0, &mut buf)
                .map_err(|e| format!("the browser does not answer: {e}"))?;
            if n == 0 {
                return Err("the browser closed its pipe".into());
            }
            buf.pop();
            let v: Value = serde_json::from_slice(&buf).map_err(|e| format!("{e}"))?;
            if v["id"] == json!(self.next) {
                if let Some(e) = v.get("error") {
                    return Err(e.to_string());
                }
                return Ok(v["result"].clone());
            }
        }
    }

    /// Open `url` in a new tab of `width` × `height` CSS pixels, and talk to it.
    pub fn open(&mut self, url: &str, width: u32, height: u32) {
        let t = self.call("Target.createTarget", json!({ "url": "about:blank" }));
        let a = self.call(
            "Target.attachToTarget",
            json!({ "targetId": t["targetId"], "flatten": true }),
        );
        self.session = Some(a["sessionId"].as_str().unwrap().to_string());
        self.call(
            "Emulation.setDeviceMetricsOverride",
            json!({ "width": width, "height": height, "deviceScaleFactor": 1, "mobile": false }),
        );
        self.call("Page.enable", json!({}));
        self.call("Page.navigate", json!({ "url": url }));
    }

    /// The value of a JavaScript expression in the page.
    pub fn eval(&mut self, expression: &str) -> Value {
        let r = self.call(
            "Runtime.evaluate",
            json!({ "expression": expression, "returnByValue": true }),
        );
        r["result"]["value"].clone()
    }

    /// Poll `expression` until it is true; false after `timeout`.
    pub fn wait_for(&mut self, expression: &str, timeout: Duration) -> bool {
        let start = Instant::now();
        while start.elapsed() < timeout {
            if self.eval(expression) == json!(true) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        false
    }

    /// The page as a PNG.
    pub fn screenshot(&mut self, path: &Path) {
        let r = self.call("Page.captureScreenshot", json!({ "format": "png" }));
        let png = base64_decode(r["data"].as_str().unwrap());
        std::fs::write(path, png).unwrap();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        self.session = None;
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.profile);
    }
}

/// Standard base64 (the screenshot's encoding).
fn base64_decode(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let bytes: Vec<u8> = s
        .bytes()
        .filter(|&c| c != b'=' && !c.is_ascii_whitespace())
        .collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for group in bytes.chunks(4) {
        let mut n = 0u32;
        for (i, &c) in group.iter().enumerate() {
            n |= (value(c) as u32) << (18 - 6 * i);
        }
        out.extend_from_slice(&n.to_be_bytes()[1..group.len()]);
    }
    out
}
