//! Measure: the scenes, their references and metrics, runs sized by V_c,
//! every run of every method as one job, and the untimed ESS re-runs.

use metro::artefact::Image;
use metro::curve::{ErrorPoint, Runs, checkpoints};
use metro::engine::run_parallel;
use metro::error::{Error, Result};
use metro::experiment::Ctx;
use metro::photon::{
    self, ChainConfig, MeasurementGrid, Method, PointMetrics, Reference, Sampler, Study, Theta,
    VisibilityChain, metric,
};
use metro::render::QuadScene;
use metro::render::geometry::Vec3;
use metro::rng::stream;

use super::*;

/// One method of a scene's comparison.
struct Spec {
    key: String,
    label: String,
    method: Method,
    /// Uniform samples per chain iteration; None: the scene's.
    uniform_per_iteration: Option<u32>,
    shown: bool,
    /// Keep its per-point error map and ESS (the methods the claims compare).
    mapped: bool,
}

fn adaptive(target: f64) -> Theta {
    Theta::Adaptive {
        target,
        floor: photon::mcmc::THETA_FLOOR,
    }
}

fn chain(theta: Theta, replica_exchange: bool) -> Method {
    Method::Chain {
        theta,
        replica_exchange,
    }
}

fn spec(key: &str, label: String, method: Method, shown: bool) -> Spec {
    Spec {
        key: key.into(),
        label,
        method,
        uniform_per_iteration: None,
        shown,
        mapped: key == UNIFORM || key == ADAPTIVE || key == NO_RE,
    }
}

/// Costs of the runs' pieces in invisible uniform paths (measured on the
/// full-size `spot` family: an invisible path 17 ns, a replica sample 37 ns,
/// a chain's mutation 1.2 µs, a visible uniform path 3.7 µs), for sizing
/// uniform runs to take about the chains' time. Only the sizes depend on
/// them; the report prints the time ratio each member got.
const REPLICA_COST: f64 = 2.2;
const MUTATION_COST: f64 = 70.0;
const VISIBLE_COST: f64 = 216.0;

/// How a scene's runs are sized.
enum Budget {
    /// By V_c: ≥ `visible_per_run` visible uniform samples per run.
    ByVc { chain_iterations: u64 },
    /// Fixed (`open`, where nearly every path is visible).
    Fixed {
        uniform_paths: u64,
        chain_iterations: u64,
    },
}

/// A scene to prepare.
struct SceneSpec {
    scene: QuadScene,
    tag: String,
    vc_target: Option<f64>,
    cone_degrees: Option<f64>,
    side: Option<f64>,
    sampler: Sampler,
    reference_paths: u64,
    budget: Budget,
    specs: Vec<Spec>,
}

/// A scene made ready to run.
struct Prepared {
    spec: SceneSpec,
    grid: MeasurementGrid,
    regions: Vec<photon::Region>,
    reference: Reference,
    metrics: PointMetrics,
    uniform_marks: Vec<u64>,
    chain_marks: Vec<u64>,
    uniform_per_iteration: u32,
}

fn prepare(p: &Params, ctx: &Ctx, spec: SceneSpec, radius: f64) -> Result<Prepared> {
    let grid = MeasurementGrid::new(&spec.scene, radius);
    let reference = photon::reference_by(
        spec.sampler,
        &spec.scene,
        &grid,
        spec.reference_paths,
        p.reference_batches,
        ctx.seed_for(&format!("{} reference", spec.tag)),
        p.cache_reference,
    )?;
    let vc = reference.vc();
    if !(vc > 0.0 && vc.is_finite()) {
        return Err(Error::failed(format!(
            "scene `{}`: the reference found no visible path (V_c = {vc})",
            spec.scene.name
        )));
    }
    let (uniform_paths, chain_iterations, k) = match spec.budget {
        Budget::ByVc { chain_iterations } => {
            let need = (p.visible_per_run as f64 / vc).ceil() as u64;
            let k = need.div_ceil(chain_iterations).max(1);
            let chain_cost = chain_iterations as f64 * (k as f64 * REPLICA_COST + MUTATION_COST);
            let equal_time = (chain_cost / (1.0 + vc * VISIBLE_COST)).ceil() as u64;
            (need.max(equal_time), chain_iterations, k)
        }
        Budget::Fixed {
            uniform_paths,
            chain_iterations,
        } => (uniform_paths, chain_iterations, 1),
    };
    let first = |total: u64| (total / 10u64.pow(p.curve_decades)).max(1);
    Ok(Prepared {
        regions: grid.surface_regions(),
        metrics: PointMetrics::new(&reference),
        uniform_marks: checkpoints(
            first(uniform_paths),
            uniform_paths,
            p.checkpoints_per_decade,
        ),
        chain_marks: checkpoints(
            first(chain_iterations),
            chain_iterations,
            p.checkpoints_per_decade,
        ),
        uniform_per_iteration: u32::try_from(k).unwrap_or(u32::MAX),
        grid,
        reference,
        spec,
    })
}

/// What one job (one run of one method) returns.
struct JobOut {
    curves: Vec<Vec<ErrorPoint>>,
    known: Vec<Vec<ErrorPoint>>,
    point_errors: Vec<f64>,
    stats: RunStats,
    /// Run 0 of a method the report shows: its final estimate.
    shown: Option<Vec<Vec3>>,
}

/// The closed scene must fail cleanly, in bounded time.
fn closed(p: &Params, ctx: &Ctx, radius: f64) -> Result<Closed> {
    let scene = QuadScene::closed(p.resolution, p.resolution);
    let grid = MeasurementGrid::new(&scene, radius);
    let t0 = std::time::Instant::now();
    let r = VisibilityChain::new(
        &scene,
        &grid,
        ChainConfig::paper(adaptive(p.target_acceptance), true, p.closed_tries),
        stream(ctx.seed_for("closed"), 0),
        stream(ctx.seed_for("closed uniform replica"), 0),
    );
    let seconds = metro::curve::since(t0);
    Ok(match r {
        Err(Error::BadInput(message)) => Closed {
            bound: p.closed_tries,
            bad_input: true,
            message,
            seconds,
        },
        Err(e) => return Err(e),
        Ok(_) => Closed {
            bound: p.closed_tries,
            bad_input: false,
            message: "a visible start was found".into(),
            seconds,
        },
    })
}

/// V_c of the `spot` lamp with a hemisphere of emission (the family's
/// smallest), from aimed paths: every cone's is this over 1 − cos θ_max.
fn hemisphere_vc(p: &Params, ctx: &Ctx, radius: f64) -> Result<f64> {
    let scene = QuadScene::spot(p.resolution, p.resolution, 0.0);
    let grid = MeasurementGrid::new(&scene, radius);
    let pilot = photon::reference_by(
        Sampler::Aimed,
        &scene,
        &grid,
        p.pilot_paths,
        2,
        ctx.seed_for("spot pilot"),
        p.cache_reference,
    )?;
    Ok(pilot.vc())
}

/// The scenes and their methods; the `spot` members' cones from the
/// hemisphere's V_c.
fn scene_specs(p: &Params, hemisphere: f64) -> Result<Vec<SceneSpec>> {
    let res = p.resolution;
    let ta = p.target_acceptance;
    let uniform = |shown| {
        spec(
            UNIFORM,
            "uniform photon tracing".into(),
            Method::Uniform,
            shown,
        )
    };
    let adaptive_spec = |shown| {
        spec(
            ADAPTIVE,
            format!("adaptive θ (target {ta})"),
            chain(adaptive(ta), true),
            shown,
        )
    };
    let by_vc = Budget::ByVc {
        chain_iterations: p.chain_iterations,
    };
    let mut out = Vec::new();
    for (i, &vc) in p.sweep_vc.iter().enumerate() {
        let cos_max = 1.0 - hemisphere / vc;
        if !(0.0..1.0).contains(&cos_max) {
            return Err(Error::bad(format!(
                "sweep_vc value {vc:e} is below the spot lamp's V_c with a hemisphere of emission, {hemisphere:.3e}: no cone gives it"
            )));
        }
        let theta_point = vc == p.theta_vc;
        let mut specs = vec![uniform(theta_point), adaptive_spec(theta_point)];
        if theta_point {
            for &t in &p.fixed_thetas {
                specs.push(spec(
                    &fixed_key(t),
                    format!("fixed θ = {t}"),
                    chain(Theta::Fixed(t), true),
                    false,
                ));
            }
            specs.push(spec(
                ALT_TARGET,
                format!("adaptive θ (target {})", p.alt_target_acceptance),
                chain(adaptive(p.alt_target_acceptance), true),
                false,
            ));
            specs.push(Spec {
                uniform_per_iteration: Some(1),
                ..spec(
                    PAPER_RATIO,
                    format!(
                        "adaptive θ (target {ta}), one uniform sample per iteration (the paper)"
                    ),
                    chain(adaptive(ta), true),
                    false,
                )
            });
        }
        out.push(SceneSpec {
            scene: QuadScene::spot(res, res, cos_max),
            tag: format!("spot{i}"),
            vc_target: Some(vc),
            cone_degrees: Some(cos_max.acos().to_degrees()),
            side: None,
            sampler: Sampler::Aimed,
            reference_paths: p.reference_paths,
            budget: Budget::ByVc {
                chain_iterations: p.chain_iterations,
            },
            specs,
        });
    }
    out.push(SceneSpec {
        scene: QuadScene::two_slits(res, res, p.two_slits_side),
        tag: "two-slits".into(),
        vc_target: None,
        cone_degrees: None,
        side: Some(p.two_slits_side),
        sampler: Sampler::Aimed,
        reference_paths: p.reference_paths,
        budget: by_vc,
        specs: vec![
            uniform(true),
            adaptive_spec(true),
            spec(
                NO_RE,
                format!("adaptive θ (target {ta}), no replica exchange"),
                chain(adaptive(ta), false),
                true,
            ),
        ],
    });
    out.push(SceneSpec {
        scene: QuadScene::open(res, res),
        tag: "open".into(),
        vc_target: None,
        cone_degrees: None,
        side: None,
        sampler: Sampler::Uniform,
        reference_paths: p.open_reference_paths,
        budget: Budget::Fixed {
            uniform_paths: p.open_uniform_paths,
            chain_iterations: p.open_chain_iterations,
        },
        specs: vec![uniform(true), adaptive_spec(true)],
    });
    Ok(out)
}

fn ref_summary(s: &Prepared) -> ReferenceSummary {
    let r = &s.reference;
    ReferenceSummary {
        sampler: r.sampler,
        paths: r.paths,
        batches: r.batches,
        visible: r.visible,
        vc: r.vc(),
        vc_se: r.vc_se,
        share_light0: r.share_light0,
        seconds: r.seconds,
        regions: photon::region_means(&r.values(), &s.regions),
        g: s.metrics.concentration(),
        floor: s.metrics.reference_floor().to_vec(),
    }
}

/// Mean over runs, point by point.
fn mean_points(all: &[&Vec<f64>]) -> Vec<f64> {
    let n = all.len().max(1) as f64;
    let mut out = vec![0.0; all.first().map_or(0, |v| v.len())];
    for v in all {
        for (o, x) in out.iter_mut().zip(v.iter()) {
            *o += x / n;
        }
    }
    out
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measurements> {
    let footprint = photon::pixel_footprint(&QuadScene::open(p.resolution, p.resolution));
    let radius = p.radius_px * footprint;
    let closed = closed(p, ctx, radius)?;
    let hemisphere = hemisphere_vc(p, ctx, radius)?;
    let scenes: Vec<Prepared> = scene_specs(p, hemisphere)?
        .into_iter()
        .map(|s| prepare(p, ctx, s, radius))
        .collect::<Result<_>>()?;

    // --- Every run of every method on every scene as one job, and the
    // first `ess_runs` again, untimed, with the ESS bookkeeping. Runs are
    // the outer loop, so the methods of a comparison run at the same times
    // (the machine's load changes over a run); a job's generators come from
    // its method's seed (the uniform replica's from the scene's, common to
    // its chains) and its run index, so neither the thread count nor the
    // order changes its numbers.
    let mut jobs = Vec::new();
    for ess in [false, true] {
        for r in 0..if ess { p.ess_runs } else { p.runs } {
            for (si, s) in scenes.iter().enumerate() {
                for (mi, m) in s.spec.specs.iter().enumerate() {
                    if !ess || m.mapped {
                        jobs.push((si, mi, r, ess));
                    }
                }
            }
        }
    }
    let seeds: Vec<(Vec<u64>, u64)> = scenes
        .iter()
        .map(|s| {
            let tag = &s.spec.tag;
            (
                s.spec
                    .specs
                    .iter()
                    .map(|m| ctx.seed_for(&format!("{tag} {}", m.key)))
                    .collect(),
                ctx.seed_for(&format!("{tag} uniform replica")),
            )
        })
        .collect();
    let bar = ctx.progress(jobs.len() as u64, AdaptivePhoton::NAME);
    enum Out {
        Timed(Box<JobOut>),
        Ess(EssRun),
    }
    let outs = run_parallel(jobs.len(), 0, |j, _| -> Result<Out> {
        let (si, mi, r, ess) = jobs[j];
        let s = &scenes[si];
        let m = &s.spec.specs[mi];
        let known_vc = Some(s.reference.vc());
        let study = Study {
            scene: &s.spec.scene,
            grid: &s.grid,
            metrics: &s.metrics,
            uniform_checkpoints: &s.uniform_marks,
            chain_checkpoints: &s.chain_marks,
            start_tries: p.start_tries,
            uniform_per_iteration: m.uniform_per_iteration.unwrap_or(s.uniform_per_iteration),
            ess_batches: if ess { p.ess_batches } else { 0 },
            known_vc,
        };
        let o = study.run(
            m.method,
            false,
            stream(seeds[si].0[mi], r as u64),
            stream(seeds[si].1, r as u64),
        )?;
        bar.inc(1);
        if ess {
            let e = o.ess.expect("ESS batches recorded");
            return Ok(Out::Ess(EssRun {
                ess: e.ess,
                ess_known_vc: e.ess_known_vc,
                ess_average: e.ess_average,
            }));
        }
        Ok(Out::Timed(Box::new(JobOut {
            stats: RunStats {
                counts: o.counts,
                regions: photon::region_means(&o.final_estimate, &s.regions),
                chain: o.chain,
            },
            curves: o.curves,
            known: o.known_vc_curves,
            point_errors: o.point_errors,
            shown: (r == 0 && m.shown).then_some(o.final_estimate),
        })))
    });
    bar.finish_and_clear();
    let mut outs: Vec<Option<Out>> = outs
        .into_iter()
        .map(|o| o.map(Some))
        .collect::<Result<_>>()?;

    let mut done = Vec::new();
    for (si, s) in scenes.iter().enumerate() {
        let tag = &s.spec.tag;
        let mut methods = Vec::new();
        let mut shown = Vec::new();
        for (mi, m) in s.spec.specs.iter().enumerate() {
            let mut timed: Vec<JobOut> = Vec::new();
            let mut ess = Vec::new();
            for k in 0..jobs.len() {
                if jobs[k].0 == si && jobs[k].1 == mi {
                    match outs[k].take().expect("each job once") {
                        Out::Timed(o) => timed.push(*o),
                        Out::Ess(e) => ess.push(e),
                    }
                }
            }
            let is_chain = !timed[0].known.is_empty();
            let per_metric = |pick: &dyn Fn(&JobOut) -> &Vec<Vec<ErrorPoint>>| -> Vec<Runs> {
                (0..metric::NAMES.len())
                    .map(|k| Runs::new(timed.iter().map(|o| pick(o)[k].clone()).collect()))
                    .collect()
            };
            let map =
                |name: String, v: Vec<f64>| Image::from_film(name, &photon::point_map(&s.grid, &v));
            let point_errors = m.mapped.then(|| {
                map(
                    format!("{tag}_{}_point_errors", m.key),
                    mean_points(&timed.iter().map(|o| &o.point_errors).collect::<Vec<_>>()),
                )
            });
            if let Some(est) = &timed[0].shown {
                let last = *timed[0].curves[metric::PER_POINT]
                    .last()
                    .expect("checkpoints");
                shown.push(Shown {
                    image: Image::from_film(
                        format!("{tag}_{}", m.key),
                        &photon::to_film(&s.grid, est),
                    ),
                    key: m.key.clone(),
                    seconds: last.seconds,
                    error: last.error,
                });
            }
            methods.push(MethodRuns {
                key: m.key.clone(),
                label: m.label.clone(),
                uniform_per_iteration: if is_chain {
                    m.uniform_per_iteration.unwrap_or(s.uniform_per_iteration)
                } else {
                    0
                },
                metrics: per_metric(&|o| &o.curves),
                known_vc: if is_chain {
                    per_metric(&|o| &o.known)
                } else {
                    Vec::new()
                },
                point_errors,
                stats: timed.iter().map(|o| o.stats.clone()).collect(),
                ess,
            });
        }
        done.push(SceneRuns {
            name: s.spec.scene.name.clone(),
            tag: tag.clone(),
            vc_target: s.spec.vc_target,
            cone_degrees: s.spec.cone_degrees,
            side: s.spec.side,
            points: s.grid.points.len(),
            lit: s.metrics.lit.len(),
            bright: s.metrics.bright(),
            regions: s.regions.iter().map(|r| r.name.to_string()).collect(),
            reference: ref_summary(s),
            reference_image: Image::from_film(
                format!("{tag}_reference"),
                &photon::to_film(&s.grid, &s.reference.values()),
            ),
            floor_map: Image::from_film(
                format!("{tag}_floor"),
                &photon::point_map(&s.grid, &s.metrics.point_floor()),
            ),
            methods,
            shown,
        });
    }
    let open = done.pop().expect("open");
    let two_slits = done.pop().expect("two-slits");
    Ok(Measurements {
        radius,
        footprint,
        sweep: done,
        two_slits,
        open,
        closed,
    })
}
