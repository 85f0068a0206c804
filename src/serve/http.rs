//! The little HTTP that `metro serve` needs on top of tiny_http: answers
//! as JSON or as an embedded file, a request body read within a bound, the
//! checks that keep other web sites out, and a response streamed as JSON
//! lines in chunks that reach the page as soon as they are written.

use std::io::{self, Read, Write};

use serde::Serialize;
use tiny_http::{Header, Request, Response, StatusCode};

/// Why a request was refused: its status and a one-line message.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub status: u16,
    pub message: String,
}

impl Refusal {
    pub fn new(status: u16, message: impl Into<String>) -> Refusal {
        Refusal {
            status,
            message: message.into(),
        }
    }
}

fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("a valid ASCII header")
}

/// Headers of every answer: nothing cached (a page is always the binary's),
/// no type sniffing, no framing by other sites.
fn with_common<R: Read>(r: Response<R>) -> Response<R> {
    r.with_header(header("Cache-Control", "no-store"))
        .with_header(header("X-Content-Type-Options", "nosniff"))
        .with_header(header("X-Frame-Options", "DENY"))
}

/// Answer `value` as JSON with `status`.
pub fn json<T: Serialize>(request: Request, status: u16, value: &T) {
    let body = serde_json::to_vec(value).unwrap_or_else(|e| {
        format!("{{\"error\":\"cannot write the answer as JSON: {e}\"}}").into_bytes()
    });
    let r = Response::from_data(body)
        .with_status_code(StatusCode(status))
        .with_header(header("Content-Type", "application/json"));
    // A client that left does not hear the answer: nothing to do about it.
    let _ = request.respond(with_common(r));
}

/// Answer a refusal as `{"error": message}`.
pub fn refuse(request: Request, refusal: &Refusal) {
    json(
        request,
        refusal.status,
        &serde_json::json!({ "error": refusal.message }),
    );
}

/// Answer an embedded file.
pub fn file(request: Request, content_type: &str, body: &'static str) {
    let r = Response::from_data(body.as_bytes())
        .with_header(header("Content-Type", content_type))
        .with_header(header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'",
        ));
    let _ = request.respond(with_common(r));
}

/// The request's header `name`, if it has one.
pub fn header_value<'r>(request: &'r Request, name: &'static str) -> Option<&'r str> {
    request
        .headers()
        .iter()
        .find(|h| h.field.equiv(name))
        .map(|h| h.value.as_str())
}

/// Only a page served from this machine may talk to the server: the Host
/// header must name the loopback address (a page of another site that
/// rebinds its name to 127.0.0.1 still sends its own name). With
/// [`body`]'s rule that a body be JSON, which a page of another origin
/// cannot send without a preflight this server never grants, no other
/// site's page can start a run.
pub fn check_origin(request: &Request, port: u16) -> Result<(), Refusal> {
    let host = header_value(request, "Host").unwrap_or("");
    let ok = ["127.0.0.1", "localhost", "[::1]"]
        .iter()
        .any(|h| host == *h || host == format!("{h}:{port}"));
    if !ok {
        return Err(Refusal::new(
            403,
            format!(
                "Host {host:?} is not this machine's loopback address: open http://127.0.0.1:{port}/"
            ),
        ));
    }
    Ok(())
}

/// The body of a request as UTF-8, refused (413) when longer than `limit`
/// bytes, whether it says so in its Content-Length or not.
pub fn body(request: &mut Request, limit: usize) -> Result<String, Refusal> {
    let too_large = |n: String| {
        Refusal::new(
            413,
            format!(
                "the request body is {n} bytes, above the bound of {limit} (serve::MAX_BODY_BYTES)"
            ),
        )
    };
    if let Some(n) = request.body_length()
        && n > limit
    {
        return Err(too_large(n.to_string()));
    }
    let json = header_value(request, "Content-Type")
        .is_some_and(|t| t.trim().starts_with("application/json"));
    if !json {
        return Err(Refusal::new(
            415,
            "the request body must be JSON (Content-Type: application/json)",
        ));
    }
    let mut bytes = Vec::new();
    request
        .as_reader()
        .take(limit as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| Refusal::new(400, format!("cannot read the request body: {e}")))?;
    if bytes.len() > limit {
        return Err(too_large(format!("more than {limit}")));
    }
    String::from_utf8(bytes).map_err(|_| Refusal::new(400, "the request body is not UTF-8"))
}

/// A response of JSON lines (`application/x-ndjson`), each line sent and
/// flushed as one HTTP chunk when it is written, so that the page sees a
/// batch as soon as the chains have made it. tiny_http's own chunked
/// responses buffer 8 KiB before sending, which would hold a small batch
/// back; so the response is written here, on the connection's writer.
pub struct Lines {
    out: Box<dyn Write + Send>,
    finished: bool,
}

impl Lines {
    /// Start the response (status 200) to `request`.
    pub fn start(request: Request) -> io::Result<Lines> {
        let mut out = request.into_writer();
        out.write_all(
            b"HTTP/1.1 200 OK\r\n\
              Content-Type: application/x-ndjson\r\n\
              Cache-Control: no-store\r\n\
              X-Content-Type-Options: nosniff\r\n\
              Transfer-Encoding: chunked\r\n\r\n",
        )?;
        out.flush()?;
        Ok(Lines {
            out,
            finished: false,
        })
    }

    /// Send one line: `value` as JSON. An error means the page has gone.
    pub fn send<T: Serialize>(&mut self, value: &T) -> io::Result<()> {
        let mut line = serde_json::to_vec(value).map_err(io::Error::other)?;
        line.push(b'\n');
        write!(self.out, "{:x}\r\n", line.len())?;
        self.out.write_all(&line)?;
        self.out.write_all(b"\r\n")?;
        self.out.flush()
    }

    /// End the response, so that the connection can serve the next request.
    pub fn finish(mut self) -> io::Result<()> {
        self.finished = true;
        self.out.write_all(b"0\r\n\r\n")?;
        self.out.flush()
    }
}

impl Drop for Lines {
    /// A response ended early (a run that failed half-way) still ends as
    /// HTTP, so the page reads what came before.
    fn drop(&mut self) {
        if !self.finished {
            let _ = self.out.write_all(b"0\r\n\r\n");
            let _ = self.out.flush();
        }
    }
}
