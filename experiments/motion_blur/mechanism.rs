//! The mechanism behind slide 42's win and slide 43's failures: chains of
//! each perturbation alone (p_new = 0), scored on the moving balls by the
//! acceptance of a probe box's (u, v) and t parts and by the travel along a
//! streak.

use metro::error::Result;
use metro::experiment::Ctx;
use metro::image_mlt::{Follow, Local, MechanismSummary, Strategy, measure_mechanism};
use metro::plot::format_number as short;
use metro::render::Scene;

use super::{MechanismCase, Params, box_label};

/// The cases at one film `width`: slide 41's box, slide 43's two, and the
/// motion-following perturbation scored with slide 41's probe.
pub(super) fn measure(
    p: &Params,
    ctx: &Ctx,
    scene: &Scene,
    width: usize,
    tick: &dyn Fn(),
) -> Result<Vec<MechanismCase>> {
    let mut mechanism = Vec::new();
    let probe_cases: [(&str, String, (f64, f64)); 3] = [
        ("metropolis", box_label(p.du, p.dt), (p.du, p.dt)),
        ("big", box_label(p.big_du, p.big_dt), (p.big_du, p.big_dt)),
        (
            "small",
            box_label(p.small_du, p.small_dt),
            (p.small_du, p.small_dt),
        ),
    ];
    for (key, label, probe) in probe_cases {
        let m = Strategy::new(
            scene,
            0.0,
            Local::Fixed {
                du: probe.0,
                dt: probe.1,
            },
        );
        let chains = measure_mechanism(
            scene,
            &m,
            probe,
            p.mechanism_chains,
            p.mechanism_steps,
            p.travel_lag,
            ctx.seed_for(&format!("mechanism {key}")),
        )?;
        mechanism.push(MechanismCase {
            key: key.into(),
            label,
            width,
            probe,
            chains,
        });
        tick();
    }
    let chains = measure_mechanism(
        scene,
        &Follow::new(scene, 0.0, p.follow_du, p.follow_dt),
        (p.du, p.dt),
        p.mechanism_chains,
        p.mechanism_steps,
        p.travel_lag,
        ctx.seed_for("mechanism follow"),
    )?;
    mechanism.push(MechanismCase {
        key: "follow".into(),
        label: format!(
            "follow the motion, v·Δt ± {} px, Δt ±{} t",
            short(p.follow_du),
            short(p.follow_dt)
        ),
        width,
        probe: (p.du, p.dt),
        chains,
    });
    tick();
    Ok(mechanism)
}

/// Per-chain values of a mechanism case.
pub(super) fn per_chain(c: &[MechanismSummary], f: fn(&MechanismSummary) -> f64) -> Vec<f64> {
    c.iter().map(f).collect()
}

/// RMS travel along the streak per window (px), per chain (chains without a
/// counted window left out).
pub(super) fn travel_px(c: &[MechanismSummary]) -> Vec<f64> {
    c.iter()
        .filter(|m| m.windows > 0)
        .map(|m| m.travel_px2.sqrt())
        .collect()
}

pub(super) fn travel_frac(c: &[MechanismSummary]) -> Vec<f64> {
    c.iter()
        .filter(|m| m.windows > 0)
        .map(|m| m.travel_frac2.sqrt())
        .collect()
}
