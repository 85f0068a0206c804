//! Every number the page states, once: each method's summary, the MSE and
//! efficiency ratios of slide 42, slide 43's parts, the regime map's cells,
//! the mechanism's acceptances and travel, and the motion-following
//! comparisons.

use serde::Serialize;

use crate::image::study::mean_luminance;
use crate::image::summary::{mean_of, summary};
use crate::image::{Efficiency, MethodRuns, MethodSummary, Region};
use metro::experiment::RunOf;
use metro::image_mlt::MechanismSummary;
use metro::stats::Estimate;
use metro::stats::interval::{self, ratio_of_means};
use metro::verdict::Parts;

use super::mechanism::{per_chain, travel_frac, travel_px};
use super::{MechanismCase, MotionBlur, RegimeCell, RegimeScale};

#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// stratified, metropolis (slide 41), big, small (slide 43), follow.
    pub methods: Vec<MethodSummary>,
    /// The reference's own bright MSE as a share of stratified's (%).
    pub reference_share_bright_percent: f64,
    /// The first replicate's Metropolis image total over the reference's, − 1.
    pub metropolis_total_offset: Option<f64>,
    /// Slide 42 at equal time: efficiency Metropolis / stratified by region.
    pub efficiency_bright: Efficiency,
    pub efficiency_dim: Efficiency,
    pub efficiency_whole: Efficiency,
    /// Slide 43: acceptance ratio and whole-image MSE ratio to slide 41's.
    pub slide43_big: Parts,
    pub slide43_small: Parts,
    /// Slide 42's bright MSE ratio at the narrowest film and at the
    /// set-up's, when both were measured.
    pub regime_claim: Option<RegimeClaim>,
    pub scales: Vec<ScaleSummary>,
    /// Every regime cell, both strategies.
    pub regime: Vec<CellSummary>,
    /// Every mechanism case at the set-up's size.
    pub mechanism: Vec<MechanismRow>,
    /// Slide 41's (u, v) part's acceptance minus its t part's, per chain.
    pub uv_minus_t_acceptance: Estimate,
    /// RMS travel along the streak as a fraction of it, following / slide 41.
    pub travel_ratio_follow_over_slide41: Estimate,
    pub follow_bright_mse_ratio_vs_slide41: Estimate,
    pub follow_efficiency_bright_vs_slide41: Efficiency,
    pub follow_vs_box: Option<FollowVsBox>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RegimeClaim {
    pub narrowest_width: usize,
    pub ball_radius_narrowest: f64,
    pub ball_radius_setup: f64,
    /// Bright MSE ratio Metropolis / stratified at the narrowest width and
    /// at the set-up's.
    pub bright_mse_ratio: Parts,
}

#[derive(Debug, Clone, Serialize)]
pub struct ScaleSummary {
    pub width: usize,
    pub height: usize,
    pub ball_radius_px: f64,
    /// The reference's own bright MSE as a share of stratified's (%).
    pub reference_share_bright_percent: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct CellSummary {
    pub strategy: String,
    pub width: usize,
    pub dt: f64,
    pub du: f64,
    pub ball_radius_px: Option<f64>,
    /// Bright MSE ratio to stratified at the cell's width.
    pub bright_mse_ratio: Option<Estimate>,
    /// Acceptance of the perturbation in the cell's renders.
    pub acceptance: Option<Estimate>,
    /// The probe's parts on the balls, and travel, over its chains.
    pub accept_uv: Option<Estimate>,
    pub accept_t: Option<Estimate>,
    pub accept_both: Option<Estimate>,
    pub travel_px_rms: Option<Estimate>,
}

#[derive(Debug, Clone, Serialize)]
pub struct MechanismRow {
    pub key: String,
    pub label: String,
    pub probe: (f64, f64),
    pub chains: usize,
    pub accept_own: Option<Estimate>,
    pub accept_uv: Option<Estimate>,
    pub accept_t: Option<Estimate>,
    pub accept_both: Option<Estimate>,
    pub travel_px_rms: Option<Estimate>,
    pub travel_streak_fraction_rms: Option<Estimate>,
    pub travel_streak_percent_rms: Option<Estimate>,
    pub windows: u64,
    pub windows_started: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct FollowVsBox {
    /// Bright MSE ratio following / slide 41's box at the long time step.
    pub bright_mse_ratio: Estimate,
    /// The box's time step with the lowest ratio to stratified, and it.
    pub best_box: Option<(f64, Estimate)>,
    pub follow_vs_stratified: Option<Estimate>,
    pub box_vs_stratified: Option<Estimate>,
}

/// Bright-region MSE ratio of a regime cell to stratified at its width.
fn cell_ratio(cell: &RegimeCell, scale: &RegimeScale, level: f64) -> Estimate {
    interval::ratio_of_means_at(
        &cell.runs.mse(Region::Bright),
        &scale.stratified.mse(Region::Bright),
        level,
    )
}

fn chains_mean(c: &[MechanismSummary], f: fn(&MechanismSummary) -> f64) -> Option<Estimate> {
    mean_of(&per_chain(c, f))
}

fn mechanism_row(c: &MechanismCase) -> MechanismRow {
    let percent: Vec<f64> = travel_frac(&c.chains).iter().map(|x| 100.0 * x).collect();
    MechanismRow {
        key: c.key.clone(),
        label: c.label.clone(),
        probe: c.probe,
        chains: c.chains.len(),
        accept_own: chains_mean(&c.chains, |x| x.accept_own),
        accept_uv: chains_mean(&c.chains, |x| x.accept_uv),
        accept_t: chains_mean(&c.chains, |x| x.accept_t),
        accept_both: chains_mean(&c.chains, |x| x.accept_both),
        travel_px_rms: mean_of(&travel_px(&c.chains)),
        travel_streak_fraction_rms: mean_of(&travel_frac(&c.chains)),
        travel_streak_percent_rms: mean_of(&percent),
        windows: c.chains.iter().map(|x| x.windows).sum(),
        windows_started: c.chains.iter().map(|x| x.windows_started).sum(),
    }
}

/// Acceptance ratio and whole-image MSE ratio of `x` to slide 41's `mlt`.
fn slide43(x: &MethodRuns, mlt: &MethodRuns) -> Parts {
    let acc = |x: &MethodRuns| x.acceptance(1);
    Parts::of(|level| {
        vec![
            interval::ratio_of_means_at(&acc(x), &acc(mlt), level),
            interval::ratio_of_means_at(&x.mse(Region::Whole), &mlt.mse(Region::Whole), level),
        ]
    })
}

/// A film size of the regime map.
fn scale_summary(x: &RegimeScale) -> ScaleSummary {
    ScaleSummary {
        width: x.width,
        height: x.height,
        ball_radius_px: x.ball_radius,
        reference_share_bright_percent: 100.0 * x.reference.mse_bright
            / metro::stats::mean(&x.stratified.mse(Region::Bright)),
    }
}

/// A cell of the regime map (or of the motion-following sweep).
fn cell_summary(run: &RunOf<MotionBlur>, c: &RegimeCell) -> CellSummary {
    let m = &run.measurements;
    CellSummary {
        strategy: c.strategy.clone(),
        width: c.width,
        dt: c.dt,
        du: run.params.du,
        ball_radius_px: m.scale(c.width).map(|x| x.ball_radius),
        bright_mse_ratio: m
            .scale(c.width)
            .map(|sc| cell_ratio(c, sc, interval::LEVEL)),
        acceptance: mean_of(&c.runs.acceptance(1)),
        accept_uv: chains_mean(&c.mechanism, |x| x.accept_uv),
        accept_t: chains_mean(&c.mechanism, |x| x.accept_t),
        accept_both: chains_mean(&c.mechanism, |x| x.accept_both),
        travel_px_rms: mean_of(&travel_px(&c.mechanism)),
    }
}

pub(super) fn analyse(run: &RunOf<MotionBlur>) -> Analysis {
    let (p, m) = (&run.params, &run.measurements);
    let s = &p.setup;
    let (strat, mlt, follow) = (
        m.method("stratified"),
        m.method("metropolis"),
        m.method("follow"),
    );
    let ratio_at = |strategy: &str, w: usize, dt: f64, level: f64| {
        Some(cell_ratio(m.cell(strategy, w, dt)?, m.scale(w)?, level))
    };
    let ratio = |strategy: &str, w: usize, dt: f64| ratio_at(strategy, w, dt, interval::LEVEL);
    let efficiency = |region| {
        Efficiency::of(
            ("Metropolis", &mlt.curve(region)),
            ("stratified", &strat.curve(region)),
        )
    };

    let w0 = p.regime_widths.iter().min().copied();
    let regime_claim = w0
        .filter(|&w0| {
            ratio("perturb", w0, p.dt).is_some() && ratio("perturb", s.width, p.dt).is_some()
        })
        .map(|w0| RegimeClaim {
            narrowest_width: w0,
            ball_radius_narrowest: m.scale(w0).map_or(f64::NAN, |x| x.ball_radius),
            ball_radius_setup: m.scale(s.width).map_or(f64::NAN, |x| x.ball_radius),
            bright_mse_ratio: Parts::of(|level| {
                [w0, s.width]
                    .iter()
                    .filter_map(|&w| ratio_at("perturb", w, p.dt, level))
                    .collect()
            }),
        });

    let c41 = &m.case("metropolis").chains;
    let cf = &m.case("follow").chains;
    let d_parts: Vec<f64> = c41.iter().map(|c| c.accept_uv - c.accept_t).collect();
    let follow_vs_box = match (
        m.cell("follow", s.width, p.follow_dt),
        m.cell("perturb", s.width, p.follow_dt),
    ) {
        (Some(f), Some(b)) => Some(FollowVsBox {
            bright_mse_ratio: ratio_of_means(
                &f.runs.mse(Region::Bright),
                &b.runs.mse(Region::Bright),
            ),
            best_box: p
                .regime_dts
                .iter()
                .filter_map(|&dt| Some((dt, ratio("perturb", s.width, dt)?)))
                .min_by(|a, b| a.1.value.total_cmp(&b.1.value)),
            follow_vs_stratified: ratio("follow", s.width, p.follow_dt),
            box_vs_stratified: ratio("perturb", s.width, p.follow_dt),
        }),
        _ => None,
    };
    let reference_y = m
        .reference_image
        .to_film(metro::image_mlt::filter_from_radius(s.filter_radius))
        .mean_luminance();
    let (cb, c41b) = (follow.curve(Region::Bright), mlt.curve(Region::Bright));
    Analysis {
        methods: MethodSummary::all(&m.methods),
        reference_share_bright_percent: 100.0 * m.reference.mse_bright
            / metro::stats::mean(&strat.mse(Region::Bright)),
        metropolis_total_offset: mlt.image().map(|i| mean_luminance(i) / reference_y - 1.0),
        efficiency_bright: efficiency(Region::Bright),
        efficiency_dim: efficiency(Region::Dim),
        efficiency_whole: efficiency(Region::Whole),
        slide43_big: slide43(m.method("big"), mlt),
        slide43_small: slide43(m.method("small"), mlt),
        regime_claim,
        scales: m.scales.iter().map(scale_summary).collect(),
        regime: m.regime.iter().map(|c| cell_summary(run, c)).collect(),
        mechanism: m.mechanism.iter().map(mechanism_row).collect(),
        uv_minus_t_acceptance: interval::mean(&d_parts),
        travel_ratio_follow_over_slide41: ratio_of_means(&travel_frac(cf), &travel_frac(c41)),
        follow_bright_mse_ratio_vs_slide41: ratio_of_means(
            &follow.mse(Region::Bright),
            &mlt.mse(Region::Bright),
        ),
        follow_efficiency_bright_vs_slide41: Efficiency::of(
            ("following", &cb),
            ("slide 41", &c41b),
        ),
        follow_vs_box,
    }
}

impl Analysis {
    pub fn method(&self, key: &str) -> &MethodSummary {
        summary(&self.methods, key)
    }

    pub fn mechanism(&self, key: &str) -> &MechanismRow {
        self.mechanism
            .iter()
            .find(|c| c.key == key)
            .expect("mechanism case measured")
    }

    /// The regime cell of `strategy` at `width` and `dt`.
    pub fn cell(&self, strategy: &str, width: usize, dt: f64) -> Option<&CellSummary> {
        self.regime
            .iter()
            .find(|c| c.strategy == strategy && c.width == width && c.dt == dt)
    }

    /// Its bright MSE ratio to stratified.
    pub fn cell_ratio(&self, strategy: &str, width: usize, dt: f64) -> Option<Estimate> {
        self.cell(strategy, width, dt)?.bright_mse_ratio
    }

    pub fn scale(&self, width: usize) -> Option<&ScaleSummary> {
        self.scales.iter().find(|s| s.width == width)
    }
}
