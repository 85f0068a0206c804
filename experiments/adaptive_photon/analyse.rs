//! Analyse: every interval, slope, efficiency and ratio the claims compare
//! and the page shows, computed once from the measurements. Judge compares
//! them with thresholds; draw formats them.

use serde::{Deserialize, Serialize};

use metro::curve::{Runs, efficiency_ratio_at, off_regime, paired_efficiency_ratio_at, slope};
use metro::experiment::RunOf;
use metro::photon::metric::{GLOBAL, PER_POINT};
use metro::stats::interval::{self, Estimate, Scale, difference_at, ratio_of_means};
use metro::verdict::Parts;

use super::*;

/// One family member's speed-ups (adaptive over uniform, efficiency ratios
/// of the floor-corrected runs), per metric, at 95%.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub vc: Estimate,
    pub speedup: Vec<Estimate>,
    pub known: Vec<Estimate>,
    /// Why a speed-up is no equal-time statement, if it is not.
    pub regime: Vec<Option<String>>,
    pub regime_known: Vec<Option<String>>,
}

/// A family member's set-up and the numbers of its table row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    pub vc_target: Option<f64>,
    pub cone_degrees: Option<f64>,
    pub vc_reference: Estimate,
    pub g: f64,
    pub lit_points: usize,
    pub bright_points: usize,
    pub uniform_per_iteration: u32,
    pub uniform_paths: u64,
    pub chain_iterations: u64,
    /// Mean visible uniform samples per run: uniform tracing, the chain.
    pub visible_per_run: (f64, f64),
    pub time_ratio_chain_over_uniform: f64,
    pub cost_iteration_over_path: f64,
    /// The per-point speed-up's quartiles over lit points (q1, median, q3).
    pub point_speedup_quartiles: (f64, f64, f64),
    /// The global metric's cap k_u·c_u·k/(G·c_c).
    pub global_cap: f64,
    /// Per-point efficiency 1/(MSE·t): uniform, adaptive, adaptive with V_c known.
    pub efficiency: (f64, f64, f64),
}

/// "The family varies V_c and nothing else".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Family {
    pub g_median: f64,
    /// Largest |G/median − 1|.
    pub g_spread: f64,
    /// The last member's V_c is at most 1/300 of the first's (intervals' edges).
    pub spans: bool,
}

/// A reference's own per-point error against the smallest error it is
/// compared with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorCheck {
    pub reference: Estimate,
    pub smallest: Estimate,
    /// The method (and variant) with the smallest error.
    pub smallest_of: String,
    pub ratio: Estimate,
}

/// The chains' V_c against the reference's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VcCheck {
    pub chains: Estimate,
    pub reference: Estimate,
    pub ratio: Estimate,
}

/// An adaptive chain's acceptance at the θ member.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Acceptance {
    pub key: String,
    pub goal: f64,
    /// Cumulative acceptance and over the last checkpoint interval.
    pub parts: Parts,
    pub final_theta: Estimate,
}

/// The θ study at the θ member (per-point metric, paired over runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThetaStudy {
    pub acceptance: Vec<Acceptance>,
    /// Efficiency of each fixed θ, in the order of `fixed_thetas`.
    pub fixed_efficiency: Vec<Estimate>,
    /// Largest over smallest fixed-θ efficiency.
    pub fixed_spread: f64,
    /// Paired efficiency ratio of every pair (i < j) of fixed θ.
    pub fixed_pairs: Parts,
    pub fixed_pairs_regime: Vec<Option<String>>,
    pub adaptive_efficiency: Estimate,
    /// Adaptive over each fixed θ, paired.
    pub adaptive_over_fixed: Parts,
    pub adaptive_over_fixed_regime: Vec<Option<String>>,
    /// Target over the alternative target, paired.
    pub target_over_alt: Estimate,
    pub target_over_alt_regime: Option<String>,
    /// Ratio of mean fractions of contributing traced paths, chain over
    /// uniform, and the two means.
    pub contributing_ratio: Estimate,
    pub contributing: (f64, f64),
}

/// `two-slits`: the light-0 share across runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Slits {
    /// SD ratio without / with replica exchange, and the share with it
    /// minus the reference's.
    pub parts: Parts,
    pub sd_without: f64,
    pub sd_with: f64,
}

/// One method's row of a scene's table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodRow {
    pub key: String,
    pub final_rmse: Estimate,
    pub median_seconds: f64,
    pub efficiency: Estimate,
    /// Over uniform tracing (none for uniform tracing itself).
    pub speedup_per_point: Option<Estimate>,
    pub speedup_global: Option<Estimate>,
    pub speedup_known_vc: Option<Estimate>,
    pub time_slope: Estimate,
    pub acceptance: Option<Estimate>,
    pub final_theta: Option<Estimate>,
    pub contributing: f64,
    pub ess_per_second: Option<Estimate>,
}

/// The numbers of a scene shown with its images and table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneStats {
    pub vc_reference: Estimate,
    /// The reference's own per-point relative RMSE.
    pub reference_noise: Estimate,
    pub methods: Vec<MethodRow>,
}

impl SceneStats {
    pub fn row(&self, key: &str) -> &MethodRow {
        self.methods
            .iter()
            .find(|r| r.key == key)
            .unwrap_or_else(|| panic!("method {key} analysed"))
    }
}

/// Everything judge and draw read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    pub points: Vec<Point>,
    pub members: Vec<Member>,
    /// Per-point speed-ups at both levels: V̂_c, V_c known.
    pub speedup_per_point: Parts,
    pub speedup_per_point_known: Parts,
    /// Slope of ln(speed-up) against ln V_c per metric (`metric::NAMES`).
    pub slopes: Vec<Estimate>,
    pub slope_per_point_known: Estimate,
    /// Where the per-point speed-up crosses the target (V_c: mid, early,
    /// late): V̂_c, V_c known.
    pub crossing_per_point: Option<(f64, f64, f64)>,
    pub crossing_per_point_known: Option<(f64, f64, f64)>,
    pub family: Family,
    /// (ESS/s speed-up)/(efficiency speed-up) per member: V̂_c, V_c known.
    pub ess_over_efficiency: Parts,
    pub ess_over_efficiency_known: Parts,
    /// The `spot` family, `two-slits`, `open`.
    pub floors: Vec<FloorCheck>,
    /// The θ member, `two-slits`, `open`.
    pub vc: Vec<VcCheck>,
    pub theta: ThetaStudy,
    /// (chain − uniform)/reference per region: the θ member, `two-slits`, `open`.
    pub regions: Vec<Parts>,
    pub slits: Slits,
    pub theta_scene: SceneStats,
    pub two_slits: SceneStats,
    pub open: SceneStats,
}

pub fn analyse(run: &RunOf<AdaptivePhoton>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let points = sweep_points_at(run, interval::LEVEL);
    let per_point = |known: bool| {
        Parts::of(|level| {
            sweep_points_at(run, level)
                .iter()
                .map(|pt| {
                    if known {
                        pt.known[PER_POINT]
                    } else {
                        pt.speedup[PER_POINT]
                    }
                })
                .collect()
        })
    };
    let target = p.speedup_target;
    let members = m.sweep.iter().map(member).collect::<Vec<_>>();
    let theta = m.theta_scene(p);
    let ess = |known: bool| {
        Parts::of(|level| {
            m.sweep
                .iter()
                .map(|s| ess_vs_efficiency(s, known, level))
                .collect()
        })
    };
    Analysis {
        speedup_per_point: per_point(false),
        speedup_per_point_known: per_point(true),
        slopes: (0..metric::NAMES.len())
            .map(|k| speedup_slope(run, k, false))
            .collect(),
        slope_per_point_known: speedup_slope(run, PER_POINT, true),
        crossing_per_point: crossing(&points, target, |pt| pt.speedup[PER_POINT]),
        crossing_per_point_known: crossing(&points, target, |pt| pt.known[PER_POINT]),
        family: family(m),
        ess_over_efficiency: ess(false),
        ess_over_efficiency_known: ess(true),
        floors: m
            .sweep
            .iter()
            .chain([&m.two_slits, &m.open])
            .map(floor_check)
            .collect(),
        vc: [theta, &m.two_slits, &m.open]
            .into_iter()
            .map(vc_check)
            .collect(),
        theta: theta_study(p, theta),
        regions: [theta, &m.two_slits, &m.open]
            .into_iter()
            .map(|s| Parts::of(|level| region_differences(s, ADAPTIVE, level)))
            .collect(),
        slits: slits(&m.two_slits),
        theta_scene: scene_stats(theta),
        two_slits: scene_stats(&m.two_slits),
        open: scene_stats(&m.open),
        points,
        members,
    }
}

/// The family's points with the speed-ups' intervals at `level`.
fn sweep_points_at(run: &RunOf<AdaptivePhoton>, level: f64) -> Vec<Point> {
    run.measurements
        .sweep
        .iter()
        .map(|s| {
            let (mut speedup, mut known, mut regime, mut regime_known) =
                (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for k in 0..metric::NAMES.len() {
                let u = s.runs(UNIFORM, k, false);
                let a = s.runs(ADAPTIVE, k, false);
                let ak = s.runs(ADAPTIVE, k, true);
                speedup.push(efficiency_ratio_at(&a, &u, level));
                known.push(efficiency_ratio_at(&ak, &u, level));
                regime.push(off_regime(("adaptive", &a), ("uniform", &u)));
                regime_known.push(off_regime(("adaptive, V_c known", &ak), ("uniform", &u)));
            }
            Point {
                vc: s.vc_pooled(false),
                speedup,
                known,
                regime,
                regime_known,
            }
        })
        .collect()
}

/// The slope of ln(speed-up) against ln V_c over the family on metric `k`,
/// with a jackknife-t interval that leaves out each run of every method at
/// every member in turn.
fn speedup_slope(run: &RunOf<AdaptivePhoton>, k: usize, known: bool) -> Estimate {
    let pairs: Vec<(Runs, Runs, f64)> = run
        .measurements
        .sweep
        .iter()
        .map(|s| {
            (
                s.runs(ADAPTIVE, k, known),
                s.runs(UNIFORM, k, false),
                s.vc_pooled(false).value.ln(),
            )
        })
        .collect();
    let sizes: Vec<usize> = pairs
        .iter()
        .flat_map(|(a, u, _)| [a.len(), u.len()])
        .collect();
    interval::jackknife(&sizes, Scale::Linear, |ix| {
        let pts: Vec<(f64, f64)> = pairs
            .iter()
            .enumerate()
            .map(|(i, (a, u, x))| {
                (
                    *x,
                    a.ln_efficiency(ix[2 * i]) - u.ln_efficiency(ix[2 * i + 1]),
                )
            })
            .collect();
        slope(&pts)
    })
}

/// The distribution over lit points of the per-point speed-up, each
/// point's (MSE·t) of uniform over adaptive at the last checkpoint (mean
/// squared relative error over runs, the reference's own taken out, times
/// the mean run time): quartiles (q1, median, q3).
fn point_speedups(s: &SceneRuns, key: &str) -> (f64, f64, f64) {
    let (u, a) = (s.get(UNIFORM), s.get(key));
    let t = |m: &MethodRuns| metro::stats::mean(&m.final_seconds());
    let (tu, ta) = (t(u), t(a));
    let (Some(um), Some(am)) = (s.point_mse(u), s.point_mse(a)) else {
        return (f64::NAN, f64::NAN, f64::NAN);
    };
    let ratios: Vec<f64> = um
        .iter()
        .zip(&am)
        .filter(|(eu, ea)| **eu > 0.0 && **ea > 0.0)
        .map(|(eu, ea)| eu * tu / (ea * ta))
        .collect();
    let q = |x| metro::stats::rank::quantile(&ratios, x);
    (q(0.25), q(0.5), q(0.75))
}

/// Where the speed-up curve (log-log, in family order) first reaches
/// `target`: the V_c of the point estimate's crossing, and the V_c range
/// between the crossings of the interval's upper and lower edges.
fn crossing(
    points: &[Point],
    target: f64,
    f: impl Fn(&Point) -> Estimate,
) -> Option<(f64, f64, f64)> {
    let cross = |g: &dyn Fn(&Estimate) -> f64| -> Option<f64> {
        points.windows(2).find_map(|w| {
            let (y0, y1) = (g(&f(&w[0])), g(&f(&w[1])));
            let (x0, x1) = (w[0].vc.value.ln(), w[1].vc.value.ln());
            if y0 < target && y1 >= target && y0 > 0.0 && y1 > 0.0 {
                let s = (target.ln() - y0.ln()) / (y1.ln() - y0.ln());
                Some((x0 + s * (x1 - x0)).exp())
            } else if y0 >= target {
                Some(w[0].vc.value)
            } else {
                None
            }
        })
    };
    let mid = cross(&|e| e.value)?;
    let early = cross(&|e| e.hi).unwrap_or(mid);
    let late = cross(&|e| e.lo).unwrap_or(f64::NAN);
    Some((mid, early, late))
}

fn member(s: &SceneRuns) -> Member {
    let (u, a) = (s.get(UNIFORM), s.get(ADAPTIVE));
    let secs = |x: &MethodRuns| metro::stats::median(&x.final_seconds());
    let (tu, ta) = (secs(u), secs(a));
    let up = u.stats[0].counts.uniform_samples;
    let it = a.stats[0].chain.last().map_or(0, |c| c.iterations);
    let vis = |x: &MethodRuns| {
        metro::stats::mean(
            &x.stats
                .iter()
                .map(|r| r.counts.uniform_visible as f64)
                .collect::<Vec<_>>(),
        )
    };
    // The global metric's cap: uniform tracing's squared global error
    // times its visible paths (k_u), the chain's V̂_c error ε² ≈ 1/(n·V_c)
    // adding ε²·G: the speed-up tends to k_u·c_u/(G·c_c·n/N), with n/N the
    // replica samples per iteration.
    let finals = s.runs(UNIFORM, GLOBAL, false).final_errors();
    let k_u = metro::stats::mean(
        &finals
            .iter()
            .zip(&u.stats)
            .map(|(e, st)| e * e * st.counts.uniform_visible as f64)
            .collect::<Vec<_>>(),
    );
    let c_u = tu / up as f64;
    let c_c = ta / it.max(1) as f64;
    let cap = k_u * c_u * a.uniform_per_iteration as f64 / (s.reference.g * c_c);
    let eff = |key: &str, known: bool| s.runs(key, PER_POINT, known).efficiency().value;
    Member {
        vc_target: s.vc_target,
        cone_degrees: s.cone_degrees,
        vc_reference: s.reference.vc_interval(),
        g: s.reference.g,
        lit_points: s.lit,
        bright_points: s.bright,
        uniform_per_iteration: a.uniform_per_iteration,
        uniform_paths: up,
        chain_iterations: it,
        visible_per_run: (vis(u), vis(a)),
        time_ratio_chain_over_uniform: ta / tu,
        cost_iteration_over_path: c_c / c_u,
        point_speedup_quartiles: point_speedups(s, ADAPTIVE),
        global_cap: cap,
        efficiency: (
            eff(UNIFORM, false),
            eff(ADAPTIVE, false),
            eff(ADAPTIVE, true),
        ),
    }
}

fn family(m: &Measurements) -> Family {
    let gs: Vec<f64> = m.sweep.iter().map(|s| s.reference.g).collect();
    let g_median = metro::stats::median(&gs);
    let g_spread = gs
        .iter()
        .map(|g| (g / g_median - 1.0).abs())
        .fold(0.0, f64::max);
    let (first, last) = (
        m.sweep.first().map(|s| s.reference.vc_interval()),
        m.sweep.last().map(|s| s.reference.vc_interval()),
    );
    let spans = first
        .zip(last)
        .is_some_and(|(a, b)| b.hi / a.lo <= 1.0 / 300.0);
    Family {
        g_median,
        g_spread,
        spans,
    }
}

/// ESS/s speed-up over the (global-metric) efficiency speed-up at one
/// member, jackknife-t (log scale) at `level`.
fn ess_vs_efficiency(s: &SceneRuns, known: bool, level: f64) -> Estimate {
    let (a, u) = (s.get(ADAPTIVE), s.get(UNIFORM));
    let (ra, ru) = (a.ess_rate(known), u.ess_rate(false));
    let runs_a = s.runs(ADAPTIVE, GLOBAL, known);
    let runs_u = s.runs(UNIFORM, GLOBAL, false);
    interval::jackknife_at(
        &[ra.len(), ru.len(), runs_a.len(), runs_u.len()],
        Scale::Log,
        level,
        |ix| {
            let ess = interval::mean_of(&ra, ix[0]) / interval::mean_of(&ru, ix[1]);
            let eff = (runs_a.ln_efficiency(ix[2]) - runs_u.ln_efficiency(ix[3])).exp();
            ess / eff
        },
    )
}

/// The run's relative difference (chain − uniform)/reference of each
/// region's mean luminance, Welch at `level`.
fn region_differences(s: &SceneRuns, chain_key: &str, level: f64) -> Vec<Estimate> {
    let (c, u) = (s.get(chain_key), s.get(UNIFORM));
    (0..s.regions.len())
        .map(|k| {
            let r = s.reference.regions[k];
            let rel = |m: &MethodRuns| -> Vec<f64> {
                m.stats.iter().map(|x| x.regions[k] / r - 1.0).collect()
            };
            difference_at(&rel(c), &rel(u), level)
        })
        .collect()
}

/// The V_c of the chains' uniform samples over the reference's, both intervals.
fn vc_check(s: &SceneRuns) -> VcCheck {
    let chains = s.vc_pooled(true);
    let reference = s.reference.vc_interval();
    VcCheck {
        chains,
        reference,
        ratio: chains.over(reference),
    }
}

/// The reference's own per-point relative RMSE over the smallest per-point
/// error compared on the scene (last checkpoint, RMS over runs), both
/// intervals.
fn floor_check(s: &SceneRuns) -> FloorCheck {
    let mut smallest: Option<(Estimate, String)> = None;
    for m in &s.methods {
        let mut cands = vec![(m.of(PER_POINT), String::new())];
        if m.is_chain() {
            cands.push((m.known(PER_POINT), ", V_c known".into()));
        }
        for (runs, what) in cands {
            let e = runs.rms().last().expect("checkpoints").error;
            if smallest.as_ref().is_none_or(|(b, _)| e.value < b.value) {
                smallest = Some((e, format!("{}{what}", m.label)));
            }
        }
    }
    let (e, who) = smallest.expect("methods");
    let r = s.reference.noise(PER_POINT);
    FloorCheck {
        reference: r,
        smallest: e,
        smallest_of: who,
        ratio: r.over(Estimate {
            lo: e.lo.max(1e-300),
            ..e
        }),
    }
}

fn theta_study(p: &Params, s: &SceneRuns) -> ThetaStudy {
    let acceptance = [
        (ADAPTIVE, p.target_acceptance),
        (ALT_TARGET, p.alt_target_acceptance),
    ]
    .into_iter()
    .map(|(key, goal)| {
        let o = s.get(key);
        let cumulative = o.last_chain(|c| c.acceptance);
        let last = o.last_chain(|c| c.recent_acceptance);
        Acceptance {
            key: key.to_string(),
            goal,
            parts: Parts::of(|level| {
                vec![
                    interval::mean_at(&cumulative, level),
                    interval::mean_at(&last, level),
                ]
            }),
            final_theta: interval::mean(&o.last_chain(|c| Some(c.theta))),
        }
    })
    .collect();
    let fixed: Vec<Runs> = p
        .fixed_thetas
        .iter()
        .map(|&t| s.runs(&fixed_key(t), PER_POINT, false))
        .collect();
    let ada = s.runs(ADAPTIVE, PER_POINT, false);
    let alt = s.runs(ALT_TARGET, PER_POINT, false);
    let pairs: Vec<(usize, usize)> = (0..fixed.len())
        .flat_map(|i| (i + 1..fixed.len()).map(move |j| (i, j)))
        .collect();
    let fixed_efficiency: Vec<Estimate> = fixed.iter().map(|r| r.efficiency()).collect();
    let effs: Vec<f64> = fixed_efficiency.iter().map(|e| e.value).collect();
    let fixed_spread = effs.iter().copied().fold(0.0, f64::max)
        / effs.iter().copied().fold(f64::INFINITY, f64::min);
    let fc = |o: &MethodRuns| {
        o.stats
            .iter()
            .map(|s| s.counts.fraction_contributing())
            .collect::<Vec<_>>()
    };
    let (fa, fu) = (fc(s.get(ADAPTIVE)), fc(s.get(UNIFORM)));
    ThetaStudy {
        acceptance,
        fixed_spread,
        fixed_pairs: Parts::of(|level| {
            pairs
                .iter()
                .map(|&(i, j)| paired_efficiency_ratio_at(&fixed[i], &fixed[j], level))
                .collect()
        }),
        fixed_pairs_regime: pairs
            .iter()
            .map(|&(i, j)| off_regime(("one θ", &fixed[i]), ("another", &fixed[j])))
            .collect(),
        fixed_efficiency,
        adaptive_efficiency: ada.efficiency(),
        adaptive_over_fixed: Parts::of(|level| {
            fixed
                .iter()
                .map(|r| paired_efficiency_ratio_at(&ada, r, level))
                .collect()
        }),
        adaptive_over_fixed_regime: fixed
            .iter()
            .map(|r| off_regime(("adaptive", &ada), ("fixed θ", r)))
            .collect(),
        target_over_alt: paired_efficiency_ratio_at(&ada, &alt, interval::LEVEL),
        target_over_alt_regime: off_regime(("target", &ada), ("alternative target", &alt)),
        contributing_ratio: ratio_of_means(&fa, &fu),
        contributing: (metro::stats::mean(&fa), metro::stats::mean(&fu)),
    }
}

fn slits(two: &SceneRuns) -> Slits {
    let share = two.reference.share_light0;
    let shares = |o: &MethodRuns| {
        o.stats
            .iter()
            .map(|s| s.counts.share_light0)
            .collect::<Vec<_>>()
    };
    let (re, nore) = (shares(two.get(ADAPTIVE)), shares(two.get(NO_RE)));
    let dev_re: Vec<f64> = re.iter().map(|x| x - share).collect();
    Slits {
        parts: Parts::of(|level| {
            vec![
                interval::sd_ratio_at(&nore, &re, level),
                interval::mean_at(&dev_re, level),
            ]
        }),
        sd_without: metro::stats::variance(&nore).sqrt(),
        sd_with: metro::stats::variance(&re).sqrt(),
    }
}

/// The numbers of every method of a scene.
fn scene_stats(s: &SceneRuns) -> SceneStats {
    let u_pp = s.runs(UNIFORM, PER_POINT, false);
    let u_g = s.runs(UNIFORM, GLOBAL, false);
    let methods = s
        .methods
        .iter()
        .map(|mr| {
            let pp = s.runs(&mr.key, PER_POINT, false);
            let over_uniform = |a: &Runs, b: &Runs| {
                (mr.key != UNIFORM).then(|| efficiency_ratio_at(a, b, interval::LEVEL))
            };
            let chain = |f: &dyn Fn(&ChainPoint) -> Option<f64>| {
                let v = mr.last_chain(f);
                (!v.is_empty()).then(|| interval::mean(&v))
            };
            MethodRow {
                key: mr.key.clone(),
                final_rmse: pp.rms().last().expect("checkpoints").error,
                median_seconds: metro::stats::median(&mr.final_seconds()),
                efficiency: pp.efficiency(),
                speedup_per_point: over_uniform(&pp, &u_pp),
                speedup_global: over_uniform(&s.runs(&mr.key, GLOBAL, false), &u_g),
                speedup_known_vc: mr.is_chain().then(|| {
                    efficiency_ratio_at(&s.runs(&mr.key, PER_POINT, true), &u_pp, interval::LEVEL)
                }),
                time_slope: pp.time_slope(),
                acceptance: chain(&|c| c.acceptance),
                final_theta: chain(&|c| Some(c.theta)),
                contributing: metro::stats::mean(
                    &mr.stats
                        .iter()
                        .map(|s| s.counts.fraction_contributing())
                        .collect::<Vec<_>>(),
                ),
                ess_per_second: (!mr.ess.is_empty()).then(|| interval::mean(&mr.ess_rate(false))),
            }
        })
        .collect();
    SceneStats {
        vc_reference: s.reference.vc_interval(),
        reference_noise: s.reference.noise(PER_POINT),
        methods,
    }
}
