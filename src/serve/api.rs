//! The page's API: a run's settings in, its progress out as JSON lines.
//!
//! `POST /api/run` takes `{"settings": {...}, "pause_ms": 0}`, where
//! `settings` is [`Settings`] with `metro sample`'s option names
//! (`target`, `domain`, `mutations`, `steps`, `chains`, `start`, `bins`,
//! `seed`, `repeat`, `recording`). Bad settings are answered 400 with the
//! very message `metro sample` prints. Otherwise the answer streams lines:
//! `start` (the reference density, the mutations' names and the
//! reproducing command line), `progress` after each segment of the chains
//! (histogram, L1 error, acceptance, traces, and every quarter second the
//! rank diagnostics), `repeat` after each repeat, and `done` with the
//! [`crate::sample::SampleResult`] that `metro sample --json` writes for
//! the same settings, bit for bit. `POST /api/compare` takes two settings
//! `a` and `b` that differ only in their mutations and recording, runs
//! their repeats in turn on the same seeds, and ends with a `verdict`
//! ([`super::compare`]). `POST /api/check` answers whether settings would
//! run, without running them.
//!
//! The run goes through [`Sampler::once`], the function `metro sample`
//! calls; the server only chooses where the chains stop to report, which
//! changes no number. A page that closes its connection stops its run at
//! the next stop: the next line cannot be sent.

use std::time::{Duration, Instant};

use serde::Deserialize;
use serde_json::{Value, json};

use crate::error::Error;
use crate::sample::{Once, Progress, Sampler, Settings, Watch};
use crate::stats::MIN_ESS_PER_CHAIN;

use super::compare;
use super::http::{Lines, Refusal};

/// Most mutations per chain a request may ask for (about 3 s of one core on
/// f1): a larger run belongs to `metro sample`, which has no such bound.
pub const MAX_STEPS: u64 = 100_000_000;
/// Most chains of a request (the page draws the first 8 traces).
pub const MAX_CHAINS: usize = 64;
/// Most repeats of a request (each side's, in a comparison).
pub const MAX_REPEAT: usize = 100;
/// Most histogram bins of a request.
pub const MAX_BINS: usize = 2_000;
/// Most mutations of one request in all: steps × chains × repeats, summed
/// over both sides of a comparison (about 15 s of a 2-core machine on f1),
/// so that one request cannot hold the machine for long.
pub const MAX_MUTATIONS: u64 = 1_000_000_000;
/// Longest pause between two progress lines (the page's slow motion).
pub const MAX_PAUSE_MS: u64 = 1_000;
/// Most states of each chain's trace sent in one progress line.
const TRACE_POINTS: usize = 300;
/// Most chains whose traces are sent.
const TRACE_CHAINS: usize = 8;
/// The first stop, in steps per chain: the page's first histogram comes
/// after this many steps, within milliseconds of pressing run.
const FIRST_STOP: u64 = 1_000;
/// Stops grow by this factor (ten per decade), so the L1 curve's points lie
/// evenly on the page's log–log axes...
const STOP_GROWTH: f64 = 1.258_925_411_794_167_2;
/// ...but a segment lasts at most about this long, so that the page hears
/// from the run, and the run hears of a closed page, several times a second.
const SEGMENT: Duration = Duration::from_millis(100);
/// The rank diagnostics sort every kept state: computed at most this often.
const DIAGNOSTICS_EVERY: Duration = Duration::from_millis(250);

/// `POST /api/run`'s body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRequest {
    pub settings: Settings,
    /// Pause after each progress line, in ms (slow motion for a lecture;
    /// it changes no number).
    #[serde(default)]
    pub pause_ms: u64,
}

/// `POST /api/compare`'s body.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    pub a: Settings,
    pub b: Settings,
    #[serde(default)]
    pub pause_ms: u64,
}

fn bad(message: impl Into<String>) -> Refusal {
    Refusal::new(400, message)
}

/// Parse a request body, with serde's message when it is not one.
pub fn parse<T: for<'de> Deserialize<'de>>(body: &str) -> Result<T, Refusal> {
    serde_json::from_str(body).map_err(|e| bad(format!("the request is not valid: {e}")))
}

/// The server's bounds on one run's settings, then `metro sample`'s own
/// checks ([`Settings::prepare`]): the message names the option as the
/// command line would.
pub fn prepare(s: &Settings) -> Result<Sampler, Refusal> {
    let within = |name: &str, v: u64, max: u64| {
        if v > max {
            Err(bad(format!(
                "--{name} must be at most {max} in metro serve (metro sample takes more), got {v}"
            )))
        } else {
            Ok(())
        }
    };
    within("steps", s.steps, MAX_STEPS)?;
    within("chains", s.chains as u64, MAX_CHAINS as u64)?;
    within("repeat", s.repeat as u64, MAX_REPEAT as u64)?;
    within("bins", s.bins as u64, MAX_BINS as u64)?;
    s.prepare().map_err(|e| match e {
        Error::BadInput(m) => bad(m),
        Error::Failed(m) => Refusal::new(500, m),
    })
}

/// Mutations a run of `s` makes in all.
fn work(s: &Settings) -> u64 {
    s.steps
        .saturating_mul(s.chains as u64)
        .saturating_mul(s.repeat as u64)
}

fn check_work(total: u64, pause_ms: u64) -> Result<(), Refusal> {
    if total > MAX_MUTATIONS {
        return Err(bad(format!(
            "steps × chains × repeats = {total} mutations, above metro serve's bound of {MAX_MUTATIONS} a request: run it with metro sample"
        )));
    }
    if pause_ms > MAX_PAUSE_MS {
        return Err(bad(format!(
            "pause_ms must be at most {MAX_PAUSE_MS}, got {pause_ms}"
        )));
    }
    Ok(())
}

/// A run request checked and prepared.
pub fn prepare_run(r: &RunRequest) -> Result<Sampler, Refusal> {
    let sampler = prepare(&r.settings)?;
    check_work(work(&r.settings), r.pause_ms)?;
    Ok(sampler)
}

/// A comparison checked and prepared: the two sides may differ only in
/// what is compared (mutations, recording), never in the target or the
/// budget, and need two repeats or more for an interval.
pub fn prepare_compare(r: &CompareRequest) -> Result<(Sampler, Sampler), Refusal> {
    let a = prepare(&r.a).map_err(|e| Refusal::new(e.status, format!("A: {}", e.message)))?;
    let b = prepare(&r.b).map_err(|e| Refusal::new(e.status, format!("B: {}", e.message)))?;
    let (x, y) = (&r.a, &r.b);
    for (name, same) in [
        ("target", x.target == y.target),
        ("domain", x.domain == y.domain),
        ("steps", x.steps == y.steps),
        ("chains", x.chains == y.chains),
        ("start", x.start == y.start),
        ("bins", x.bins == y.bins),
        ("seed", x.seed == y.seed),
        ("repeat", x.repeat == y.repeat),
    ] {
        if !same {
            return Err(bad(format!(
                "A and B differ in --{name}: a comparison runs one target on one budget and seed, and only the mutations and the recording may differ"
            )));
        }
    }
    if x.repeat < 2 {
        return Err(bad(format!(
            "--repeat must be at least 2 to compare (an interval needs two repeats), got {}",
            x.repeat
        )));
    }
    check_work(work(x).saturating_add(work(y)), r.pause_ms)?;
    Ok((a, b))
}

/// The `start` line of a side: what the page draws against, and the
/// command line that reproduces the run.
pub fn start_line(side: &str, sampler: &Sampler) -> Value {
    let s = &sampler.settings;
    json!({
        "type": "start",
        "side": side,
        "command": s.command_line(),
        "settings": s,
        "lo": sampler.lo,
        "hi": sampler.hi,
        "edges": sampler.edges,
        "reference_density": sampler.density(&sampler.reference),
        "labels": sampler.labels,
        "modes": sampler.regions,
        "min_ess": MIN_ESS_PER_CHAIN * s.chains as f64,
    })
}

/// Streams a run's progress: chooses the stops, sends a line at each, and
/// stops the run when a line cannot be sent.
pub struct Streamer<'l> {
    lines: &'l mut Lines,
    /// The side whose repeat runs: `a`, or `b` in a comparison.
    pub side: &'static str,
    repeat: usize,
    pause: Duration,
    started: Instant,
    segment_started: Instant,
    segment_from: u64,
    /// Steps per chain per second, from the last segment.
    rate: Option<f64>,
    last_diagnostics: Option<Instant>,
}

impl<'l> Streamer<'l> {
    pub fn new(lines: &'l mut Lines, pause_ms: u64) -> Streamer<'l> {
        let now = Instant::now();
        Streamer {
            lines,
            side: "a",
            repeat: 0,
            pause: Duration::from_millis(pause_ms),
            started: now,
            segment_started: now,
            segment_from: 0,
            rate: None,
            last_diagnostics: None,
        }
    }

    /// Send a line; false when the page has gone.
    pub fn send(&mut self, value: &Value) -> bool {
        self.lines.send(value).is_ok()
    }

    /// Run repeat `k` of `sampler` with this streamer watching, then send
    /// its `repeat` line; `None` when the page went away.
    pub fn repeat(&mut self, sampler: &Sampler, k: usize) -> Result<Option<Once>, Error> {
        self.repeat = k;
        self.rate = None;
        self.last_diagnostics = None;
        let seed = sampler.settings.repeat_seed(k);
        let Some(once) = sampler.once(seed, k == 0, self)? else {
            return Ok(None);
        };
        let line = json!({
            "type": "repeat",
            "side": self.side,
            "repeat": k,
            "seed": once.seed,
            "l1_error": once.l1_error,
            "flagged_by": once.diagnostics.flagged_by,
        });
        Ok(self.send(&line).then_some(once))
    }
}

impl Watch for Streamer<'_> {
    fn next_stop(&mut self, done: u64, steps: u64) -> u64 {
        self.segment_started = Instant::now();
        self.segment_from = done;
        let grown = ((done as f64 * STOP_GROWTH).ceil() as u64).max(FIRST_STOP);
        let capped = match self.rate {
            Some(r) => done + ((r * SEGMENT.as_secs_f64()) as u64).max(1),
            None => grown,
        };
        grown.min(capped).min(steps)
    }

    fn seen(&mut self, p: &Progress) -> bool {
        let took = self.segment_started.elapsed().as_secs_f64();
        let made = (p.steps - self.segment_from) as f64;
        if took > 0.0 {
            self.rate = Some(made / took);
        }
        let mut line = json!({
            "type": "progress",
            "side": self.side,
            "repeat": self.repeat,
            "steps": p.steps,
            "l1_error": p.l1_error(),
            "density": p.density(),
            "acceptance_rate": p.acceptance().rate(),
            "acceptance_by_mutation": p.acceptance_by_mutation(),
            "trace": trace(p),
            "elapsed_s": self.started.elapsed().as_secs_f64(),
        });
        let due = self
            .last_diagnostics
            .is_none_or(|t| t.elapsed() >= DIAGNOSTICS_EVERY);
        if due {
            self.last_diagnostics = Some(Instant::now());
            let rank = p.rank();
            line["diagnostics"] = json!({
                "steps": p.steps,
                "rank_rhat": rank.rhat,
                "bulk_ess": rank.bulk_ess,
                "tail_ess": rank.tail_ess,
                "flagged_by": p.flagged_by(&rank),
            });
        }
        let ok = self.send(&line);
        if ok && !self.pause.is_zero() {
            std::thread::sleep(self.pause);
        }
        ok
    }
}

/// The first chains' kept states, thinned to [`TRACE_POINTS`] each: state
/// `j` of a chain is the one after step `1 + j·spacing`.
fn trace(p: &Progress) -> Value {
    let traces = p.traces();
    let len = traces.iter().map(|t| t.len()).min().unwrap_or(0);
    let every = len.div_ceil(TRACE_POINTS).max(1);
    let chains: Vec<Vec<f64>> = traces
        .iter()
        .take(TRACE_CHAINS)
        .map(|t| t[..len].iter().step_by(every).copied().collect())
        .collect();
    json!({ "spacing": p.stride() * every as u64, "chains": chains })
}

/// How a streamed run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Done,
    /// The page went away; the run stopped at its next stop.
    Gone,
    /// The run met a bad value of f, and the page was told.
    Failed,
}

/// Tell the page why the run stopped.
fn failed(w: &mut Streamer, e: Error) -> Outcome {
    w.send(&json!({ "type": "error", "side": w.side, "message": e.to_string() }));
    Outcome::Failed
}

/// Run every repeat of one settings, streaming; the `done` line holds the
/// result `metro sample --json` writes for them.
pub fn run(lines: &mut Lines, r: &RunRequest, sampler: &Sampler) -> Outcome {
    let mut w = Streamer::new(lines, r.pause_ms);
    if !w.send(&start_line("a", sampler)) {
        return Outcome::Gone;
    }
    let mut all = Vec::new();
    for k in 0..sampler.settings.repeat {
        match w.repeat(sampler, k) {
            Ok(Some(o)) => all.push(o),
            Ok(None) => return Outcome::Gone,
            Err(e) => return failed(&mut w, e),
        }
    }
    let result = sampler.result(all, w.started.elapsed().as_secs_f64());
    if w.send(&json!({ "type": "done", "side": "a", "result": result })) {
        Outcome::Done
    } else {
        Outcome::Gone
    }
}

/// Run both sides' repeats in turn (A's first, B's first, A's second, ...)
/// so that both halves of the page fill together, then send each side's
/// result and the verdict.
pub fn run_compare(lines: &mut Lines, r: &CompareRequest, a: &Sampler, b: &Sampler) -> Outcome {
    let mut w = Streamer::new(lines, r.pause_ms);
    let sides = [("a", a), ("b", b)];
    for (side, sampler) in sides {
        if !w.send(&start_line(side, sampler)) {
            return Outcome::Gone;
        }
    }
    let mut all: [Vec<Once>; 2] = [Vec::new(), Vec::new()];
    let mut took = [0.0; 2];
    for k in 0..a.settings.repeat {
        for (i, (side, sampler)) in sides.into_iter().enumerate() {
            w.side = side;
            let t = Instant::now();
            match w.repeat(sampler, k) {
                Ok(Some(o)) => all[i].push(o),
                Ok(None) => return Outcome::Gone,
                Err(e) => return failed(&mut w, e),
            }
            took[i] += t.elapsed().as_secs_f64();
        }
    }
    let [all_a, all_b] = all;
    let results = [a.result(all_a, took[0]), b.result(all_b, took[1])];
    for (side, result) in ["a", "b"].into_iter().zip(&results) {
        if !w.send(&json!({ "type": "done", "side": side, "result": result })) {
            return Outcome::Gone;
        }
    }
    let verdict = compare::verdict(&results[0], &results[1]);
    if w.send(&json!({ "type": "verdict", "verdict": verdict })) {
        Outcome::Done
    } else {
        Outcome::Gone
    }
}
