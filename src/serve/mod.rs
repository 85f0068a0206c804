//! `metro serve`: the playground of `metro sample` as a page in a browser,
//! for the lecture hall and for students.
//!
//! One page (plain HTML, CSS and JavaScript, embedded in the binary, no
//! build step and nothing fetched from the network) types a target, a
//! mutation mix and a budget, and draws the run while the chains make it:
//! the histogram against the exact density, the L1 error against the
//! mutations, the acceptance of each mutation, the chains' traces, R̂ and
//! ESS with the stuck-chain flag, and in compare mode two mixes side by
//! side with the verdict of which has the lower L1 error. The numbers are
//! `metro sample`'s ([`api`]).
//!
//! The HTTP is tiny_http's: a small synchronous server on std threads,
//! which is all a page on one machine needs. An async stack (axum on
//! tokio) would bring some fifty crates for no gain here: the work is the
//! chains, which run on rayon's pool whatever serves the bytes. A response
//! streams JSON lines in HTTP chunks ([`http::Lines`]), read by the page
//! with `fetch`, so a run is a plain POST with a JSON body (bounded) rather
//! than the query string that server-sent events would need.
//!
//! Safe by default: it listens on 127.0.0.1 only, answers only requests
//! that name the loopback address as their Host, bounds the request body,
//! the steps, chains, repeats and bins of a run, the mutations of a request
//! and the runs at once ([`MAX_RUNS`]), each with a one-line answer, and
//! stops a run whose page has closed. A failing request fails alone: every
//! request has its own thread.

pub mod api;
pub mod compare;
pub mod http;
mod page;

use std::net::{Ipv4Addr, TcpListener};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::Args;
use serde_json::json;
use tiny_http::{Method, Request, Server};

use crate::error::{Error, Result};
use crate::sample::Sampler;
use http::Refusal;

/// Largest request body, in bytes: a run's settings with the longest
/// target the expression parser accepts (10,000 bytes), escaped, for both
/// sides of a comparison.
pub const MAX_BODY_BYTES: usize = 64 * 1024;

/// Most runs going at once (a comparison is one): the chains of each share
/// the machine's cores, so more would only slow every page down.
pub const MAX_RUNS: usize = 2;

/// The port `metro serve` listens on unless told otherwise.
pub const DEFAULT_PORT: u16 = 8017;

#[derive(Args, Debug)]
#[command(
    after_help = "The page: type f(x) (the expression language of `metro sample`), \
    pick mutations and their weights, press run, and watch the histogram fill against the exact \
    density, the L1 error fall against the mutations, the acceptance of each mutation, the traces, \
    R̂ and ESS. Compare runs two mixes on the same target, budget and seeds over repeats and says \
    which has the lower L1 error, with its 95% interval. The page's numbers are those of the \
    `metro sample` command it shows (same seed, same bits).\n\n\
    Listens on 127.0.0.1 only. Bounds: at most 10^8 steps per chain, 64 chains, 100 repeats, \
    2000 bins and 10^9 mutations a request, 2 runs at once; closing the page stops its run.\n\n\
    Example: metro serve --open"
)]
pub struct ServeArgs {
    /// Port on 127.0.0.1 (0: any free port; the address is printed).
    #[arg(long, default_value_t = DEFAULT_PORT)]
    port: u16,
    /// Open the page in the default browser.
    #[arg(long)]
    open: bool,
}

/// Serve until the process is stopped (Ctrl-C).
pub fn run(args: ServeArgs) -> Result<()> {
    let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, args.port)).map_err(|e| {
        Error::bad(format!(
            "--port {}: cannot listen on 127.0.0.1:{}: {e}",
            args.port, args.port
        ))
    })?;
    let port = listener.local_addr()?.port();
    let server = Server::from_listener(listener, None)
        .map_err(|e| Error::failed(format!("cannot start the server: {e}")))?;
    let url = format!("http://127.0.0.1:{port}/");
    // The first line of stdout is the address, for a script (or a test)
    // that asked for any free port.
    crate::stdout::emit(&format!(
        "metro serve: {url} (127.0.0.1 only; Ctrl-C stops)\n"
    ))?;
    if args.open {
        open_browser(&url);
    }
    let runs = Arc::new(AtomicUsize::new(0));
    loop {
        let request = server.recv()?;
        let runs = Arc::clone(&runs);
        // A thread per request: a long run, a slow client or a panic in
        // one never holds up another.
        std::thread::spawn(move || handle(request, port, &runs));
    }
}

/// Best effort: the address is printed either way.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(target_os = "windows") {
        "explorer"
    } else {
        "xdg-open"
    };
    if let Err(e) = std::process::Command::new(opener).arg(url).spawn() {
        eprintln!("metro serve: cannot open a browser ({opener}: {e}); open {url}");
    }
}

/// A place among the [`MAX_RUNS`], given back when dropped.
struct Slot<'a>(&'a AtomicUsize);

impl<'a> Slot<'a> {
    fn take(runs: &'a AtomicUsize) -> Option<Slot<'a>> {
        runs.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
            (n < MAX_RUNS).then_some(n + 1)
        })
        .ok()
        .map(|_| Slot(runs))
    }
}

impl Drop for Slot<'_> {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

fn handle(request: Request, port: u16, runs: &AtomicUsize) {
    if let Err(r) = http::check_origin(&request, port) {
        return http::refuse(request, &r);
    }
    let path = request.url().split('?').next().unwrap_or("").to_string();
    let method = request.method().clone();
    if let Some((content_type, body)) = page::file(&path) {
        return if method == Method::Get || method == Method::Head {
            http::file(request, content_type, body)
        } else {
            http::refuse(
                request,
                &Refusal::new(405, format!("{path} answers GET only")),
            )
        };
    }
    match (method, path.as_str()) {
        (Method::Get, "/api/status") => {
            let n = runs.load(Ordering::SeqCst);
            http::json(request, 200, &json!({ "runs": n, "max_runs": MAX_RUNS }));
        }
        (Method::Post, "/api/check") => check(request),
        (Method::Post, "/api/run") => stream(request, runs, Kind::Run),
        (Method::Post, "/api/compare") => stream(request, runs, Kind::Compare),
        (_, "/api/check" | "/api/run" | "/api/compare") => http::refuse(
            request,
            &Refusal::new(405, format!("{path} answers POST only")),
        ),
        _ => http::refuse(request, &Refusal::new(404, format!("no such page: {path}"))),
    }
}

/// `POST /api/check`: would these settings run, and as which command? The
/// page asks as the target is typed, to show the parser's message beside
/// the field and the command line below the form.
fn check(mut request: Request) {
    let outcome = http::body(&mut request, MAX_BODY_BYTES)
        .and_then(|b| api::parse::<api::RunRequest>(&b))
        .and_then(|r| api::prepare_run(&r));
    match outcome {
        Ok(sampler) => {
            let command = sampler.settings.command_line();
            http::json(request, 200, &json!({ "ok": true, "command": command }));
        }
        Err(r) => http::refuse(request, &r),
    }
}

enum Kind {
    Run,
    Compare,
}

/// A request checked and prepared, ready to run.
enum Job {
    Run(Box<(api::RunRequest, Sampler)>),
    Compare(Box<(api::CompareRequest, Sampler, Sampler)>),
}

/// The job a request's body asks for, checked.
fn job(request: &mut Request, kind: Kind) -> std::result::Result<Job, Refusal> {
    let body = http::body(request, MAX_BODY_BYTES)?;
    Ok(match kind {
        Kind::Run => {
            let r = api::parse::<api::RunRequest>(&body)?;
            let s = api::prepare_run(&r)?;
            Job::Run(Box::new((r, s)))
        }
        Kind::Compare => {
            let r = api::parse::<api::CompareRequest>(&body)?;
            let (a, b) = api::prepare_compare(&r)?;
            Job::Compare(Box::new((r, a, b)))
        }
    })
}

/// `POST /api/run` and `/api/compare`: check everything, take a slot, then
/// stream the run's lines.
fn stream(mut request: Request, runs: &AtomicUsize, kind: Kind) {
    // The lines go out in HTTP/1.1 chunks, which HTTP/1.0 does not have.
    if *request.http_version() < tiny_http::HTTPVersion(1, 1) {
        let why = "a run streams its lines in HTTP/1.1 chunks: ask in HTTP/1.1";
        return http::refuse(request, &Refusal::new(505, why));
    }
    let job = match job(&mut request, kind) {
        Ok(j) => j,
        Err(r) => return http::refuse(request, &r),
    };
    let Some(_slot) = Slot::take(runs) else {
        let why = format!(
            "{MAX_RUNS} runs are going already (serve::MAX_RUNS): wait for one to end, or stop it"
        );
        return http::refuse(request, &Refusal::new(503, why));
    };
    let Ok(mut lines) = http::Lines::start(request) else {
        return;
    };
    let started = std::time::Instant::now();
    let (what, outcome) = match &job {
        Job::Run(j) => {
            let (r, s) = &**j;
            (s.settings.command_line(), api::run(&mut lines, r, s))
        }
        Job::Compare(c) => {
            let (r, a, b) = &**c;
            let what = format!(
                "compare {} with {}",
                a.settings.mutation_specs().join(" "),
                b.settings.mutation_specs().join(" ")
            );
            (what, api::run_compare(&mut lines, r, a, b))
        }
    };
    let _ = lines.finish();
    eprintln!(
        "metro serve: {what}: {} after {:.2} s",
        match outcome {
            api::Outcome::Done => "done",
            api::Outcome::Gone => "stopped (the page went away)",
            api::Outcome::Failed => "failed",
        },
        started.elapsed().as_secs_f64()
    );
}
