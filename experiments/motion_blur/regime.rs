//! The regime map: where slide 42's bright-region win holds, over film
//! width (the balls' image size against the fixed ± du px step) × time
//! step, and the motion-following perturbation's sweep over the time step.

use crate::image::{ImageStudy, MethodRuns, RunRecord, height_for};
use metro::engine::Mutation;
use metro::error::Result;
use metro::experiment::Ctx;
use metro::image_mlt::{Follow, Local, MotionField, Strategy, measure_mechanism};
use metro::plot::format_number as short;

use super::{Measurements, MechanismCase, Params, RegimeCell, RegimeScale, box_label};

/// Slide 41's ± du px box over film widths × time steps, each at the
/// set-up's spp, against stratified at that width, and at the set-up's size
/// the motion-following perturbation over the same time steps. At the
/// set-up's size, a cell that is a configuration in `methods` and
/// `mechanism` reuses those replicates (and their mechanism chains).
pub(super) fn measure(
    p: &Params,
    ctx: &Ctx,
    study: &ImageStudy,
    methods: &[MethodRuns],
    mechanism: &[MechanismCase],
    tick: &dyn Fn(),
) -> Result<(Vec<RegimeScale>, Vec<RegimeCell>)> {
    let s = &p.setup;
    let without_images = |x: &MethodRuns| MethodRuns {
        runs: x
            .runs
            .iter()
            .map(|r| RunRecord {
                image: None,
                ..r.clone()
            })
            .collect(),
        ..x.clone()
    };
    let reused = |key: &str| {
        let x = methods
            .iter()
            .find(|m| m.key == key)
            .expect("measured above");
        let c = mechanism
            .iter()
            .find(|c| c.key == key)
            .expect("measured above");
        (without_images(x), c.chains.clone())
    };
    let mut scales = Vec::new();
    let mut regime = Vec::new();
    let mut widths = p.regime_widths.clone();
    if !widths.contains(&s.width) {
        widths.push(s.width);
    }
    for &w in &widths {
        let main_size = w == s.width;
        let owned;
        let st = if main_size {
            study
        } else {
            owned = ImageStudy::new(s, w, height_for(w), ctx.seed)?;
            &owned
        };
        let stratified = if main_size {
            without_images(&methods[0])
        } else {
            let runs = (0..p.regime_seeds)
                .map(|i| {
                    st.stratified(
                        &[s.spp],
                        ctx.seed_for(&format!("regime {w} stratified #{i}")),
                        None,
                    )
                })
                .collect();
            MethodRuns {
                key: format!("regime {w} stratified"),
                label: "stratified".into(),
                kinds: Vec::new(),
                runs,
            }
        };
        let field = MotionField::of(&st.scene);
        scales.push(RegimeScale {
            width: w,
            height: st.scene.height(),
            ball_radius: field.movers.iter().map(|m| m.mean_radius()).sum::<f64>()
                / field.movers.len().max(1) as f64,
            reference: st.info,
            stratified,
        });
        tick();
        let on_map = p.regime_widths.contains(&w);
        for &dt in &p.regime_dts {
            let strategies: &[&str] = match (on_map, main_size) {
                (true, true) => &["perturb", "follow"],
                (true, false) => &["perturb"],
                _ => &["follow"],
            };
            for &strategy in strategies {
                let follow = strategy == "follow";
                let same_as_main = main_size
                    && if follow {
                        dt == p.follow_dt
                    } else {
                        dt == p.dt
                    };
                let (runs, mech) = if same_as_main {
                    reused(if follow { "follow" } else { "metropolis" })
                } else {
                    let label = if follow {
                        format!(
                            "follow, v·Δt ± {} px, Δt ±{} t",
                            short(p.follow_du),
                            short(dt)
                        )
                    } else {
                        box_label(p.du, dt)
                    };
                    let key = format!("regime {strategy} {w} {dt}");
                    let one = [st.equal];
                    let seed = |i: usize| ctx.seed_for(&format!("{key} #{i}"));
                    let mech_seed = ctx.seed_for(&format!("{key} mechanism"));
                    let chains = p.regime_mechanism_chains;
                    if follow {
                        let f = Follow::new(&st.scene, s.p_new, p.follow_du, dt);
                        let runs = (0..p.regime_seeds)
                            .map(|i| st.metropolis(&f, &one, seed(i), None))
                            .collect::<Result<Vec<_>>>()?;
                        let alone = Follow::new(&st.scene, 0.0, p.follow_du, dt);
                        let mech = measure_mechanism(
                            &st.scene,
                            &alone,
                            (p.du, p.dt),
                            chains,
                            p.mechanism_steps,
                            p.travel_lag,
                            mech_seed,
                        )?;
                        let kinds = f.kinds().to_strings();
                        (
                            MethodRuns {
                                key,
                                label,
                                kinds,
                                runs,
                            },
                            mech,
                        )
                    } else {
                        let local = Local::Fixed { du: p.du, dt };
                        let b = Strategy::new(&st.scene, s.p_new, local);
                        let runs = (0..p.regime_seeds)
                            .map(|i| st.metropolis(&b, &one, seed(i), None))
                            .collect::<Result<Vec<_>>>()?;
                        let alone = Strategy::new(&st.scene, 0.0, local);
                        let mech = measure_mechanism(
                            &st.scene,
                            &alone,
                            (p.du, dt),
                            chains,
                            p.mechanism_steps,
                            p.travel_lag,
                            mech_seed,
                        )?;
                        let kinds = b.kinds().to_strings();
                        (
                            MethodRuns {
                                key,
                                label,
                                kinds,
                                runs,
                            },
                            mech,
                        )
                    }
                };
                regime.push(RegimeCell {
                    strategy: strategy.into(),
                    width: w,
                    dt,
                    runs,
                    mechanism: mech,
                });
                tick();
            }
        }
    }
    Ok((scales, regime))
}

impl Measurements {
    pub(super) fn scale(&self, width: usize) -> Option<&RegimeScale> {
        self.scales.iter().find(|s| s.width == width)
    }
    pub(super) fn cell(&self, strategy: &str, width: usize, dt: f64) -> Option<&RegimeCell> {
        self.regime
            .iter()
            .find(|c| c.strategy == strategy && c.width == width && c.dt == dt)
    }
}
