//! `metro sample`: the coursework playground. A 1D target typed as an
//! expression, a mixture of mutations typed as specs, chains started at
//! stratified points, a histogram compared with the quadrature of the
//! normalised target — and the numbers that say whether to trust it: the
//! histogram's batch-means ESS (with its worst bin) and split R̂ across
//! chains, the rank-normalised split R̂, bulk ESS and tail ESS of x as Stan
//! and ArviZ compute them ([`crate::stats::rank`]), the mass and crossings of
//! each mode, and with `--repeat K` the mean and 95% interval of every number
//! over K seeds, so that two mixes can be compared honestly. `--traces`
//! writes the (thinned) states every chain went through, for ArviZ or any
//! other tool.

mod chains;
mod result;
mod settings;
mod summary;

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;

use crate::error::{Error, Result};
use crate::plot::{HistPanel, Line, LineChart, save_histogram_and_chart_png};

pub use chains::{PROBES, Progress, Sampler, Watch, flagged_by, mode_regions};
pub use result::{Diagnostics, Mode, Once, Repeated, SampleResult, WorstBin};
pub use settings::{
    DEFAULT_BINS, DEFAULT_CHAINS, DEFAULT_MUTATIONS, DEFAULT_STEPS, MAX_BINS, MAX_CHAINS,
    MAX_REPEAT, Record, Settings, parse_domain, parse_mutation, shell_word,
};
use summary::shorten;
pub use summary::summary;

/// Most points of each chain's trace drawn by `--plot`.
const PLOT_POINTS: usize = 512;
/// Characters of the target shown in a figure's title.
const TITLE_CHARS: usize = 60;

#[derive(Args, Debug)]
#[command(
    after_help = "SPEC: uniform[@W] | walk:WIDTH[@W] | gauss:SIGMA[@W] | exp:RMIN:RMAX[@W]   (W: weight, default 1; weights are normalised)\n  \
    uniform        x' uniform on the domain (mutate1 of slide 24)\n  \
    walk:WIDTH     x' = x + WIDTH·(ξ − 0.5) (walk:0.1 is mutate2 of slide 25)\n  \
    gauss:SIGMA    x' = x + SIGMA·z, z standard normal\n  \
    exp:RMIN:RMAX  x' = x ± r, r = RMAX·e^(−ln(RMAX/RMIN)ξ), random sign (slide 44)\n\n\
    EXPR: a function of x with + - * / ^, parentheses, exp log sqrt abs sin cos min max, pi, e,\n  \
    comparisons < <= > >= == != (giving 1 or 0) and if(cond, a, b). Example:\n  \
    metro sample --target '(x-0.5)^2' --domain 0,1 --mutation uniform@0.1 --mutation walk:0.1@0.9 --plot f1.png\n\n\
    Chains start at stratified points of the domain (one per equal stratum) unless --start is given,\n\
    so a chain stuck in one mode shows as disagreement. Flagged: rank-normalised split R̂ of x above\n\
    1.01, bulk or tail ESS of x below 100 per chain (Stan's and ArviZ's rules, Vehtari et al. 2021),\n\
    or R̂ of the histogram's batch masses above 1.05. With --repeat K every number is the mean and\n\
    95% interval over K seeds."
)]
pub struct SampleArgs {
    #[command(flatten)]
    pub settings: Settings,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// Write the results as JSON to FILE (`-` for standard output, which then
    /// holds only the JSON; the summary goes to stderr).
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Draw the histogram against the reference density, beside the chains'
    /// traces, into FILE.png (the first repeat).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
    /// Write every chain's states as CSV (`chain,draw,x`, after a `#`
    /// comment line naming the thinning stride) into FILE: the states the
    /// rank-normalised diagnostics used, of the first repeat.
    #[arg(long, value_name = "FILE")]
    traces: Option<PathBuf>,
}

/// A path the run will write: its folder must exist, so a typo fails before
/// the chains run rather than after.
fn writable(option: &str, path: &Path) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(Error::bad(format!(
            "{option} {}: the folder {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    if path.is_dir() {
        return Err(Error::bad(format!(
            "{option} {}: is a folder, not a file",
            path.display()
        )));
    }
    Ok(())
}

/// Every repeat of a run, one after the other (repeat k seeded by
/// [`Settings::repeat_seed`]), each chain in one segment: the numbers
/// `metro sample` prints, and that `metro serve` streams.
pub fn run_repeats(sampler: &Sampler) -> Result<Vec<Once>> {
    (0..sampler.settings.repeat)
        .map(|k| {
            let seed = sampler.settings.repeat_seed(k);
            sampler
                .once(seed, k == 0, &mut ())?
                .ok_or_else(|| Error::failed("a run nobody watches was stopped"))
        })
        .collect()
}

pub fn run(args: SampleArgs) -> Result<()> {
    let settings = &args.settings;
    // The run's own inputs first, then where it writes, so that a typo in
    // either fails before any chain runs.
    let sampler = settings.prepare()?;
    crate::threads::thread_count(args.threads)?;
    if let Some(p) = args.json.as_ref().filter(|p| p.as_os_str() != "-") {
        writable("--json", p)?;
    }
    if let Some(p) = &args.plot {
        writable("--plot", p)?;
    }
    if let Some(p) = &args.traces {
        if p.as_os_str() == "-" {
            return Err(Error::bad(
                "--traces -: standard output is not supported, give a file",
            ));
        }
        writable("--traces", p)?;
    }
    let started = Instant::now();
    let all = crate::threads::with_threads(args.threads, |_| run_repeats(&sampler))??;
    let elapsed = started.elapsed().as_secs_f64();
    let traces = all[0].traces_kept().to_vec();
    let result = sampler.result(all, elapsed);

    // The summary goes to stdout, unless stdout is the JSON's.
    let to_stdout = args.json.as_ref().is_none_or(|p| p.as_os_str() != "-");
    let say = |text: &str| -> Result<()> {
        if to_stdout {
            crate::stdout::emit(text)
        } else {
            eprint!("{text}");
            Ok(())
        }
    };
    say(&summary(&result, settings.bins, &sampler.labels, elapsed))?;
    if let Some(path) = &args.json {
        let text =
            serde_json::to_string_pretty(&result).map_err(|e| Error::failed(e.to_string()))? + "\n";
        if path.as_os_str() == "-" {
            crate::stdout::emit(&text)?;
        } else {
            std::fs::write(path, text)
                .map_err(|e| Error::bad(format!("--json {}: {e}", path.display())))?;
        }
    }
    if let Some(path) = &args.plot {
        plot(path, settings, &result, &traces)?;
    }
    if let Some(path) = &args.traces {
        write_traces(path, settings, &traces, result.diagnostics.trace_stride)
            .map_err(|e| Error::bad(format!("--traces {}: {e}", path.display())))?;
    }
    Ok(())
}

/// Every chain's kept states as CSV, `chain,draw,x`, both counted from 0,
/// after one `#` line that says which steps they are.
fn write_traces(
    path: &Path,
    args: &Settings,
    traces: &[Vec<f64>],
    stride: u64,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let target: String = args
        .target
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    writeln!(
        w,
        "# metro sample --target '{target}' --domain {} --seed {}: {} chains x {} draws; draw d is the state after step 1 + {stride}*d of {} (stride {stride})",
        args.domain.trim(),
        args.seed,
        traces.len(),
        traces.iter().map(Vec::len).min().unwrap_or(0),
        args.steps,
    )?;
    writeln!(w, "chain,draw,x")?;
    for (c, t) in traces.iter().enumerate() {
        for (d, x) in t.iter().enumerate() {
            writeln!(w, "{c},{d},{x}")?;
        }
    }
    w.flush()
}

fn plot(path: &Path, args: &Settings, r: &SampleResult, traces: &[Vec<f64>]) -> Result<()> {
    let step: Vec<(f64, f64)> = r
        .edges
        .windows(2)
        .zip(&r.reference_density)
        .flat_map(|(e, &d)| [(e[0], d), (e[1], d)])
        .collect();
    let panel = HistPanel {
        // "R-hat": the combining hat of R̂ does not render in the plot font.
        title: format!(
            "L1 = {:.4}, acceptance {:.3}, rank R-hat = {:.3}{}",
            r.l1_error,
            r.acceptance_rate,
            r.diagnostics.rank_rhat,
            if r.diagnostics.flagged_by.is_empty() {
                String::new()
            } else {
                format!(" (flagged: {})", r.diagnostics.flagged_by.join(", "))
            }
        ),
        edges: r.edges.clone(),
        density: r.density.clone(),
        reference: step,
        reference_name: "normalised target (quadrature)".into(),
    };
    let mut chart = LineChart::new(
        format!("Traces of the {} chains (thinned)", traces.len().min(8)),
        "mutation",
        "x",
    );
    let stride = r.diagnostics.trace_stride;
    for (k, t) in traces.iter().take(8).enumerate() {
        let every = t.len().div_ceil(PLOT_POINTS).max(1);
        chart = chart.line(Line::new(
            format!("chain {}", k + 1),
            t.iter()
                .enumerate()
                .step_by(every)
                .map(|(d, &x)| ((1 + d as u64 * stride) as f64, x))
                .collect(),
        ));
    }
    let title = format!(
        "f(x) = {} — {} steps × {} chain(s)",
        shorten(&args.target, TITLE_CHARS),
        args.steps,
        args.chains
    );
    save_histogram_and_chart_png(path, &title, &panel, &chart)
        .map_err(|e| Error::bad(format!("--plot {}: {e}", path.display())))
}
