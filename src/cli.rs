//! The `metro` command line.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use crate::entry::Entry;
use crate::error::{Error, Result};
use crate::experiment::{Ctx, DEFAULT_SEED};
use crate::grade::{Assignment, Solution};
use crate::params::{merge, parse_set, read_config};
use crate::runner::{overrides_for, report_one, run_one, write_index};
use crate::stdout::{emit, emit_json};
use crate::threads::{thread_count, with_threads};

#[derive(Parser, Debug)]
#[command(
    name = "metro",
    version,
    about = "Metropolis sampling workbench: reproduce and measure the slides of Pharr's cs348b lecture",
    long_about = "Metropolis sampling workbench.\n\nEvery experiment reproduces one slide result of \
                  \"Metropolis Sampling\" (M. Pharr, cs348b, 2003) and measures it: error against run \
                  time, acceptance, effective sample size, and a computed verdict per claim.\n\n\
                  Exit codes: 0 success, 2 bad input, 1 any other failure."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List the experiments: name, slides, one line each.
    List,
    /// Run experiments and write their reports (figures, results.json, README.md).
    Run(RunArgs),
    /// Print an experiment's default parameters as TOML, each with its doc and
    /// allowed values as comments (edit, pass back with --config).
    Params {
        /// Experiment name (see `metro list`).
        name: String,
        /// The --quick size instead of the full one.
        #[arg(long)]
        quick: bool,
    },
    /// Re-draw reports from their saved measurements (DIR/NAME/measurements.json)
    /// without running anything: figures, README.md, results.json.
    Report(ReportArgs),
    /// Grade coursework: fixed-seed checks of your coursework/NN-…/solution.rs,
    /// one line per check, a report per assignment (see coursework/README.md).
    Grade(GradeArgs),
    /// Sample a 1D target typed as an expression (the coursework playground).
    Sample(crate::sample::SampleArgs),
    /// The playground in a browser: a page on 127.0.0.1 that runs `metro sample`'s
    /// chains and draws them live (histogram, L1 error, acceptance, traces, R̂, ESS).
    Serve(crate::serve::ServeArgs),
    /// Time the engine on the slide's f1 chain, then camera samples and Metropolis
    /// image steps on the default motion-blur scene; one JSON line each.
    Bench(BenchArgs),
}

#[derive(Args, Debug)]
struct RunArgs {
    /// Experiment names, or `all`.
    #[arg(required = true)]
    names: Vec<String>,
    /// Small sizes that run in seconds (used by tests and CI).
    #[arg(long)]
    quick: bool,
    /// Seed of the run; chains get seeds derived from it.
    #[arg(long, default_value_t = DEFAULT_SEED, allow_hyphen_values = true)]
    seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_hyphen_values = true)]
    threads: Option<usize>,
    /// Output folder: DIR/NAME/ per experiment and DIR/README.md.
    #[arg(long, default_value = "reports")]
    out: PathBuf,
    /// Override a parameter: key=value (TOML value; `NAME.key=value` for one experiment only).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Parameters from a TOML file (flat keys, or an [experiment-name] section per experiment).
    #[arg(long, value_name = "FILE.toml")]
    config: Option<PathBuf>,
    /// Check every parameter and print the resolved ones as TOML, each
    /// experiment with its estimated run time; run nothing.
    #[arg(long)]
    dry_run: bool,
    /// Run even when the estimated time is above an hour (a run that large
    /// is refused without it, since a typo in a count is the likely cause).
    #[arg(long)]
    yes: bool,
    /// PNG figures at this many device pixels per figure pixel (1–4; the same
    /// layout, sharper, for slides).
    #[arg(long, default_value_t = 1)]
    scale: u32,
}

#[derive(Args, Debug)]
struct ReportArgs {
    /// Experiment names, or `all` (every experiment with saved measurements).
    #[arg(required = true)]
    names: Vec<String>,
    /// Folder the measurements are read from: DIR/NAME/measurements.json.
    #[arg(long, default_value = "reports")]
    from: PathBuf,
    /// Output folder (default: the folder they were read from).
    #[arg(long)]
    out: Option<PathBuf>,
    /// PNG figures at this many device pixels per figure pixel (1–4; the same
    /// layout, sharper, for slides).
    #[arg(long, default_value_t = 1)]
    scale: u32,
    /// Change how the figures are drawn, not what was measured: `exposure=F`
    /// (every image's exposure × F), `error_range=F` (every error map's
    /// saturation value × F). The page says what was changed. Histogram bins
    /// are part of the measurement: changing them needs `metro run`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(Args, Debug)]
struct GradeArgs {
    /// Assignment ids (`01`), folder names (`01-metropolis-step`), or `all`.
    names: Vec<String>,
    /// List the assignments and exit.
    #[arg(long)]
    list: bool,
    /// Grade the built-in reference solutions instead of yours.
    #[arg(long)]
    reference: bool,
    /// Folder of the grading reports: DIR/NN-…/README.md.
    #[arg(long, default_value = "grades")]
    out: PathBuf,
    /// Seed of the checks (the reference solutions pass at every seed).
    #[arg(long, default_value_t = DEFAULT_SEED, allow_hyphen_values = true)]
    seed: u64,
    /// Seconds an assignment may take before grading stops with "did not finish".
    #[arg(
        long,
        default_value_t = 60.0,
        value_name = "SECONDS",
        allow_hyphen_values = true
    )]
    timeout: f64,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// Mutations per measurement.
    #[arg(long, default_value_t = 400_000_000, allow_hyphen_values = true)]
    mutations: u64,
    /// Seed of the chains.
    #[arg(long, default_value_t = DEFAULT_SEED, allow_hyphen_values = true)]
    seed: u64,
    /// Camera samples per measurement on the motion-blur experiment's default scene (576×384)
    /// (0 skips the image benchmarks).
    #[arg(long, default_value_t = 20_000_000)]
    camera_samples: u64,
    /// Measure the f1 chain this many times, alternating the thread counts;
    /// after every round from the second, one more line per thread count
    /// with the best run and the median rate so far (`best_of`,
    /// `median_mutations_per_s`), so a run cut short keeps its summary: on
    /// a shared machine one run can be a quarter off.
    #[arg(long, default_value_t = 1)]
    repeat: usize,
}

/// Entry point over the experiments `registry` lists and the coursework
/// `assignments`: returns the process exit code.
pub fn main(registry: fn() -> Vec<Entry>, assignments: fn() -> Vec<Assignment>) -> i32 {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("metro: internal error: {}", crate::panics::message(info));
    }));
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return clap_error(&e),
    };
    match std::panic::catch_unwind(|| dispatch(cli, registry, assignments)) {
        Ok(Ok(())) => 0,
        Ok(Err(e)) => {
            // One line whatever a key or value held (TOML keys may quote "\n").
            eprintln!("metro: {}", e.to_string().replace(['\n', '\r'], " "));
            e.exit_code()
        }
        Err(_) => 1,
    }
}

/// Help and version go to stdout as clap writes them; a usage error becomes
/// one line on stderr (clap's message and tip, without the usage block).
fn clap_error(e: &clap::Error) -> i32 {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        let _ = e.print();
        return e.exit_code();
    }
    let text = e.render().to_string();
    let words: Vec<&str> = text
        .lines()
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let line = words.join(" ");
    let line = line.strip_prefix("error: ").unwrap_or(&line);
    eprintln!("metro: {line} (see `metro --help`)");
    2
}

fn dispatch(
    cli: Cli,
    registry: fn() -> Vec<Entry>,
    assignments: fn() -> Vec<Assignment>,
) -> Result<()> {
    match cli.command {
        Command::List => {
            for e in registry() {
                emit(&format!(
                    "{:<22} slides {:<8} {}\n",
                    e.name, e.slides, e.summary
                ))?;
            }
            Ok(())
        }
        Command::Params { name, quick } => {
            let all = registry();
            let e = find(&all, &name)?;
            emit(&(e.params_toml)(quick)?)?;
            Ok(())
        }
        Command::Run(args) => run(args, &registry()),
        Command::Report(args) => report(args, &registry()),
        Command::Grade(args) => grade(args, &assignments()),
        Command::Sample(args) => crate::sample::run(args),
        Command::Serve(args) => crate::serve::run(args),
        Command::Bench(args) => {
            if args.mutations < 1000 {
                return Err(Error::bad(format!(
                    "--mutations must be >= 1000, got {}",
                    args.mutations
                )));
            }
            let all = std::thread::available_parallelism().map_or(1, |n| n.get());
            let mut counts = vec![1];
            if all > 1 {
                counts.push(all);
            }
            if args.repeat == 0 {
                return Err(Error::bad("--repeat must be >= 1, got 0"));
            }
            let mut runs: Vec<Vec<crate::bench::BenchResult>> = vec![Vec::new(); counts.len()];
            for round in 1..=args.repeat {
                for (i, &t) in counts.iter().enumerate() {
                    let r = with_threads(Some(t), |t| {
                        crate::bench::bench_f1(args.mutations, t, args.seed)
                    })?;
                    emit_json(&r)?;
                    runs[i].push(r);
                }
                // The summary so far after every round: a run cut short
                // keeps the best and median of the rounds it finished.
                if round > 1 {
                    for r in &runs {
                        if let Some(s) = crate::bench::BenchSummary::of(r) {
                            emit_json(&s)?;
                        }
                    }
                }
            }
            if args.camera_samples > 0 {
                for &t in &counts {
                    let rs = with_threads(Some(t), |t| {
                        [
                            crate::bench::bench_camera(args.camera_samples, t, args.seed),
                            crate::bench::bench_metropolis_image(args.camera_samples, t, args.seed),
                        ]
                    })?;
                    for r in rs {
                        emit_json(&r)?;
                    }
                }
            }
            Ok(())
        }
    }
}

fn find<'a>(all: &'a [crate::entry::Entry], name: &str) -> Result<&'a crate::entry::Entry> {
    all.iter().find(|e| e.name == name).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|e| e.name).collect();
        Error::bad(format!(
            "unknown experiment {name:?}; known: {}",
            names.join(", ")
        ))
    })
}

/// Draw every figure of this process with `--scale` and the `--set` keys of
/// [`crate::plot::Look`], each checked like an experiment's parameter.
fn set_look(scale: u32, sets: &[String]) -> Result<()> {
    let mut table = toml::Table::new();
    for s in sets {
        merge(&mut table, &parse_set(s)?);
    }
    use crate::params::ParamSet;
    let keys: Vec<&str> = crate::plot::Look::fields().iter().map(|f| f.name).collect();
    if let Some(k) = table.keys().find(|k| !keys.contains(&k.as_str())) {
        return Err(Error::bad(format!(
            "--set {k}: not a drawing parameter (those are {}); what was measured changes only with `metro run`",
            keys.join(", ")
        )));
    }
    if scale != 1 {
        table.insert("scale".into(), toml::Value::Integer(scale.into()));
    }
    let look = crate::params::resolve::<crate::plot::Look>("figures", false, &table)?;
    crate::plot::set_look(look);
    Ok(())
}

fn run(args: RunArgs, all: &[Entry]) -> Result<()> {
    thread_count(args.threads)?;
    set_look(args.scale, &[])?;
    let names: Vec<&str> = all.iter().map(|e| e.name).collect();
    let selected: Vec<&crate::entry::Entry> = if args.names.iter().any(|n| n == "all") {
        if args.names.len() > 1 {
            return Err(Error::bad(
                "`all` runs every experiment; name no others with it",
            ));
        }
        all.iter().collect()
    } else {
        let mut v = Vec::new();
        for n in &args.names {
            let e = find(all, n)?;
            if !v.iter().any(|x: &&crate::entry::Entry| x.name == e.name) {
                v.push(e);
            }
        }
        v
    };
    // Every override is parsed and every experiment's parameters resolved
    // before anything runs, so a typo fails in a second, not after an hour.
    let mut overrides = match &args.config {
        Some(path) => read_config(path)?,
        None => toml::Table::new(),
    };
    for s in &args.sets {
        merge(&mut overrides, &parse_set(s)?);
    }
    for (k, v) in &overrides {
        if names.contains(&k.as_str()) && !v.is_table() {
            return Err(Error::bad(format!(
                "{k} is an experiment, not a parameter: give its parameters as {k}.KEY=VALUE or in a [{k}] section"
            )));
        }
    }
    let mut resolved = Vec::new();
    for e in &selected {
        resolved.push((e.resolve)(
            args.quick,
            &overrides_for(e.name, &overrides, &names),
        )?);
    }
    // A section for an experiment that is not run is checked too: a typo in
    // a shared config file should not wait for the day that section is used.
    for e in all
        .iter()
        .filter(|e| !selected.iter().any(|s| s.name == e.name))
    {
        if let Some(toml::Value::Table(section)) = overrides.get(e.name) {
            (e.resolve)(args.quick, section)?;
        }
    }
    // The estimate scales the time of a run measured on this machine (the
    // previous report in --out, else the committed one) by the work counts.
    let basis = [args.out.as_path(), std::path::Path::new("reports")];
    let costs: Vec<Option<crate::entry::Cost>> = selected
        .iter()
        .zip(&resolved)
        .map(|(e, table)| (e.estimate)(table, &basis))
        .collect();
    if args.dry_run {
        for ((e, table), cost) in selected.iter().zip(resolved).zip(&costs) {
            emit(&format!("# {}: {}\n", e.name, estimate_text(cost.as_ref())))?;
            let mut doc = toml::Table::new();
            doc.insert(e.name.to_string(), toml::Value::Table(table));
            emit(&toml::to_string(&doc).map_err(|err| Error::failed(err.to_string()))?)?;
        }
        return Ok(());
    }
    if !args.yes {
        let long: Vec<String> = selected
            .iter()
            .zip(&costs)
            .filter_map(|(e, c)| {
                let c = c.as_ref()?;
                (c.seconds > LONG_RUN_S).then(|| format!("{} ≈ {}", e.name, duration(c.seconds)))
            })
            .collect();
        if !long.is_empty() {
            return Err(Error::bad(format!(
                "estimated above an hour: {}; check the counts (`--dry-run` shows the estimates) or pass --yes to run anyway",
                long.join(", ")
            )));
        }
    }
    let targets: Vec<&str> = selected.iter().map(|e| e.name).collect();
    check_out(&args.out, &targets)?;
    with_threads(args.threads, |threads| {
        let ctx = Ctx {
            seed: args.seed,
            quick: args.quick,
            threads,
        };
        // Every experiment runs even when one fails: a failure costs its
        // own report, never the others'.
        let mut failed: Vec<(&str, Error)> = Vec::new();
        for (e, cost) in selected.iter().zip(&costs) {
            eprintln!(
                "metro: running {} ({}), {}",
                e.name,
                if args.quick { "quick" } else { "full" },
                estimate_text(cost.as_ref())
            );
            match run_one(
                e,
                &overrides_for(e.name, &overrides, &names),
                &ctx,
                &args.out,
            ) {
                Ok(r) => eprintln!(
                    "metro: {} measured in {:.1} s, {} -> {}",
                    e.name,
                    r.elapsed.0,
                    tally(&r.claims),
                    args.out.join(e.name).display()
                ),
                Err(err) if selected.len() == 1 => return Err(err),
                Err(err) => {
                    eprintln!("metro: {} failed: {err}", e.name);
                    failed.push((e.name, err));
                }
            }
        }
        write_index(&args.out, &names)?;
        if failed.is_empty() {
            return Ok(());
        }
        let summary = format!(
            "{} of {} experiments failed (their previous reports are left as they were): {}",
            failed.len(),
            selected.len(),
            failed
                .iter()
                .map(|(n, e)| format!("{n}: {e}"))
                .collect::<Vec<_>>()
                .join("; ")
        );
        Err(
            if failed.iter().all(|(_, e)| matches!(e, Error::BadInput(_))) {
                Error::bad(summary)
            } else {
                Error::failed(summary)
            },
        )
    })?
}

/// The output folder, checked before any chain runs: it can be created and
/// written to (a probe file), and no experiment's folder in it is blocked
/// by a file (what interrupted runs left there is tidied as each report is
/// replaced, by `runner::clean_stale`). Each failure is the user's path, so
/// bad input, naming it.
fn check_out(out: &std::path::Path, names: &[&str]) -> Result<()> {
    let at = out.display();
    std::fs::create_dir_all(out)
        .map_err(|e| Error::bad(format!("--out {at}: cannot create the folder: {e}")))?;
    let probe = out.join(format!(".metro-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| Error::bad(format!("--out {at}: cannot write there: {e}")))?;
    for name in names.iter().chain(&["README.md"]) {
        let path = out.join(name);
        let blocked = if *name == "README.md" {
            path.is_dir()
        } else {
            path.exists() && !path.is_dir()
        };
        if blocked {
            return Err(Error::bad(format!(
                "--out {at}: {} is in the way of the report (move it or choose another --out)",
                path.display()
            )));
        }
    }
    Ok(())
}

/// Runs estimated above this need `--yes`.
const LONG_RUN_S: f64 = 3600.0;

/// `estimated 36 s (40.8 s measured in reports/x/measurements.json at 1.1× the work)`.
fn estimate_text(cost: Option<&crate::entry::Cost>) -> String {
    match cost {
        Some(c) => format!("estimated {} ({})", duration(c.seconds), c.basis),
        None => "no estimate (no measured run of it to scale from)".into(),
    }
}

/// `36 s`, `12 min`, `3.5 h`.
fn duration(s: f64) -> String {
    if s < 10.0 {
        format!("{s:.1} s")
    } else if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{} h", crate::format::num(s / 3600.0))
    }
}

/// `3 hold, 1 fails, 2 unresolved`.
fn tally(claims: &[crate::verdict::Claim]) -> String {
    use crate::verdict::Status;
    let n = |s: Status| claims.iter().filter(|c| c.status == s).count();
    format!(
        "{} hold, {} fail, {} unresolved",
        n(Status::Holds),
        n(Status::Fails),
        n(Status::Unresolved)
    )
}

fn grade(args: GradeArgs, all: &[Assignment]) -> Result<()> {
    if args.list {
        for a in all {
            emit(&format!(
                "{:<4} {:<32} slides {:<8} {}\n",
                a.id, a.folder, a.slides, a.title
            ))?;
        }
        return Ok(());
    }
    if args.names.is_empty() {
        return Err(Error::bad(
            "name an assignment (`metro grade 01`), or `all`; `metro grade --list` lists them",
        ));
    }
    let selected: Vec<&Assignment> = if args.names.iter().any(|n| n == "all") {
        all.iter().collect()
    } else {
        args.names
            .iter()
            .map(|n| {
                all.iter()
                    .find(|a| a.id == n || a.folder == n)
                    .ok_or_else(|| {
                        Error::bad(format!(
                            "unknown assignment {n:?}; known: {}",
                            all.iter().map(|a| a.id).collect::<Vec<_>>().join(", ")
                        ))
                    })
            })
            .collect::<Result<_>>()?
    };
    if !(args.timeout.is_finite() && args.timeout > 0.0 && args.timeout <= 1e6) {
        return Err(Error::bad(format!(
            "--timeout must be a number of seconds in (0, 1e6], got {}",
            args.timeout
        )));
    }
    let timeout = std::time::Duration::from_secs_f64(args.timeout);
    let solution = if args.reference {
        Solution::Reference
    } else {
        Solution::Student
    };
    let mut failed = Vec::new();
    for a in selected {
        let (outcome, dir) = crate::grade::grade(a, solution, &args.out, args.seed, timeout)?;
        emit(&crate::grade::summary(a, solution, &outcome))?;
        emit(&format!("  report: {}\n", dir.join("README.md").display()))?;
        if let crate::grade::Outcome::TimedOut(d) = outcome {
            // Its thread still runs and holds the workers: grading on would
            // be slowed or stalled by it, so the process ends here.
            return Err(Error::failed(format!(
                "{} did not finish in {}; grading stopped",
                a.id,
                crate::grade::seconds(d)
            )));
        }
        if !outcome.passed() {
            failed.push(a.id);
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(Error::failed(format!(
            "not passed yet: {}",
            failed.join(", ")
        )))
    }
}

fn report(args: ReportArgs, all: &[Entry]) -> Result<()> {
    set_look(args.scale, &args.sets)?;
    let names: Vec<&str> = all.iter().map(|e| e.name).collect();
    let selected: Vec<&Entry> = if args.names.iter().any(|n| n == "all") {
        if args.names.len() > 1 {
            return Err(Error::bad(
                "`all` re-draws every report; name no others with it",
            ));
        }
        all.iter()
            .filter(|e| {
                args.from
                    .join(e.name)
                    .join(crate::runner::MEASUREMENTS)
                    .exists()
            })
            .collect()
    } else {
        args.names
            .iter()
            .map(|n| find(all, n))
            .collect::<Result<_>>()?
    };
    if selected.is_empty() {
        return Err(Error::bad(format!(
            "no saved measurements under {}: run `metro run` first",
            args.from.display()
        )));
    }
    let out = args.out.unwrap_or_else(|| args.from.clone());
    for e in selected {
        let r = report_one(e, &args.from, &out)?;
        eprintln!(
            "metro: {} re-drawn, {} -> {}",
            e.name,
            tally(&r.claims),
            out.join(e.name).display()
        );
    }
    write_index(&out, &names)
}
