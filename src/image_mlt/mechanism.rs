//! Why a perturbation mixes well or badly on moving objects, measured on
//! chains of the perturbation alone (`p_new = 0`) started ∝ `Y` from
//! stratified candidates:
//!
//! - a *probe* box `±du px ±dt t` is tried at every state the chain visits
//!   (without moving it): its `(u, v)` part alone, its `t` part alone and both
//!   together, each scored by its acceptance probability `min(1, f(x')/f(x))`
//!   — where the state is on a moving object, which is where the streaks are;
//! - every `lag` steps the chain's position *along the streak* of the object
//!   it is on: the projection of `(u, v)` on the object's image displacement
//!   over the shutter. Over a window of `lag` steps that starts and ends on
//!   the same object, the change of that coordinate is how far the chain
//!   travelled along the streak.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::engine::{Chain, Mutation, Recorder};
use crate::error::Result;
use crate::render::{Scene, luminance};
use crate::rng::{Generator, derive_seed, stream, uniform};

use super::follow::MotionField;
use super::mutation::Traced;
use super::startup::StartUp;
use super::state::{Luminance, Shaded, Uvt};

/// What one diagnostic chain measured.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MechanismSummary {
    pub steps: u64,
    /// Steps whose state was on a moving object.
    pub on_mover: u64,
    /// Mean acceptance probability on moving objects of the probe's `(u, v)`
    /// part, its `t` part, and both (0 when `on_mover` = 0).
    pub accept_uv: f64,
    pub accept_t: f64,
    pub accept_both: f64,
    /// The chain's own acceptance of its proposals made from a moving object.
    pub accept_own: f64,
    /// Windows of `lag` steps that started and ended on the same object.
    pub windows: u64,
    /// Windows that started on an object.
    pub windows_started: u64,
    /// Mean of (travel along the streak)² over those windows, in px², and of
    /// (travel / streak length)².
    pub travel_px2: f64,
    pub travel_frac2: f64,
}

/// The recorder behind [`measure_mechanism`].
pub struct Mechanism<'s> {
    scene: &'s Scene,
    field: &'s MotionField,
    probe: (f64, f64),
    lag: u64,
    rng: Generator,
    /// Streak direction (unit) and length of every object.
    streaks: Vec<((f64, f64), f64)>,
    step: u64,
    on_mover: u64,
    sums: [f64; 3],
    /// Object and along-streak coordinate at the start of the window.
    window: Option<(usize, f64)>,
    windows: u64,
    windows_started: u64,
    travel2: [f64; 2],
    /// The previous state (to score the chain's own move from it).
    prev: Option<(Shaded, bool)>,
    own: (u64, u64),
}

impl<'s> Mechanism<'s> {
    pub fn new(
        scene: &'s Scene,
        field: &'s MotionField,
        probe: (f64, f64),
        lag: u64,
        rng: Generator,
    ) -> Self {
        let streaks = field
            .movers
            .iter()
            .map(|m| {
                let (su, sv) = m.streak();
                let len = su.hypot(sv);
                ((su / len.max(1e-300), sv / len.max(1e-300)), len)
            })
            .collect();
        Mechanism {
            scene,
            field,
            probe,
            lag: lag.max(1),
            rng,
            streaks,
            step: 0,
            on_mover: 0,
            sums: [0.0; 3],
            window: None,
            windows: 0,
            windows_started: 0,
            travel2: [0.0; 2],
            prev: None,
            own: (0, 0),
        }
    }

    fn along(&self, k: usize, x: &Uvt) -> f64 {
        let (u0, v0, _, _) = self.field.movers[k].at(0.0);
        let ((eu, ev), _) = self.streaks[k];
        (x.u - u0) * eu + (x.v - v0) * ev
    }

    pub fn summary(&self) -> MechanismSummary {
        let per = |s: f64, n: u64| if n == 0 { 0.0 } else { s / n as f64 };
        MechanismSummary {
            steps: self.step,
            on_mover: self.on_mover,
            accept_uv: per(self.sums[0], self.on_mover),
            accept_t: per(self.sums[1], self.on_mover),
            accept_both: per(self.sums[2], self.on_mover),
            accept_own: per(self.own.1 as f64, self.own.0),
            windows: self.windows,
            windows_started: self.windows_started,
            travel_px2: per(self.travel2[0], self.windows),
            travel_frac2: per(self.travel2[1], self.windows),
        }
    }
}

impl Recorder<Shaded> for Mechanism<'_> {
    #[inline(always)]
    fn record(&mut self, _x: &Shaded, _w: f64) {}

    fn end_step(&mut self, s: &Shaded) {
        let x = s.x;
        let fx = luminance(s.l);
        // Was the previous step's proposal, made from a moving object, accepted?
        if let Some((p, true)) = self.prev {
            self.own.0 += 1;
            self.own.1 += (p.x != x) as u64;
        }
        let mover = self.field.mover_at(&x);
        self.prev = Some((*s, mover.is_some()));
        if mover.is_some() && fx > 0.0 {
            let (du, dt) = self.probe;
            let rng = &mut self.rng;
            let (eu, ev, et) = (
                du * (2.0 * uniform(rng) - 1.0),
                du * (2.0 * uniform(rng) - 1.0),
                dt * (2.0 * uniform(rng) - 1.0),
            );
            let a = |y: Uvt| (self.scene.luminance(y.u, y.v, y.t) / fx).min(1.0);
            let uv = a(Uvt {
                u: x.u + eu,
                v: x.v + ev,
                t: x.t,
            });
            let t = a(Uvt { t: x.t + et, ..x });
            let both = a(Uvt {
                u: x.u + eu,
                v: x.v + ev,
                t: x.t + et,
            });
            self.sums[0] += uv;
            self.sums[1] += t;
            self.sums[2] += both;
            self.on_mover += 1;
        }
        if self.step.is_multiple_of(self.lag) {
            if let Some((k0, s0)) = self.window
                && mover == Some(k0)
            {
                let d = self.along(k0, &x) - s0;
                self.travel2[0] += d * d;
                self.travel2[1] += (d / self.streaks[k0].1).powi(2);
                self.windows += 1;
            }
            self.window = mover.map(|k| (k, self.along(k, &x)));
            self.windows_started += mover.is_some() as u64;
        }
        self.step += 1;
    }
}

/// Run `chains` chains of `mutation` (give it `p_new = 0`: the perturbation
/// alone) for `steps` steps each, started ∝ `Y` from 1-spp stratified
/// candidates, with the probe box `probe = (du, dt)` and windows of `lag`
/// steps. One summary per chain, in chain order (the same for any thread
/// count).
#[allow(clippy::too_many_arguments)]
pub fn measure_mechanism<M>(
    scene: &Scene,
    mutation: &M,
    probe: (f64, f64),
    chains: usize,
    steps: u64,
    lag: u64,
    seed: u64,
) -> Result<Vec<MechanismSummary>>
where
    M: Mutation<Uvt> + Clone + Send + Sync,
{
    let field = MotionField::of(scene);
    let start = StartUp::stratified(scene, 1, derive_seed(seed, 0));
    (0..chains)
        .into_par_iter()
        .map(|c| {
            let mut rng = stream(derive_seed(seed, 1), c as u64);
            let x0 = start.draw(scene, &mut rng);
            let traced = Traced {
                scene,
                m: mutation.clone(),
            };
            let mut rec = Mechanism::new(
                scene,
                &field,
                probe,
                lag,
                stream(derive_seed(seed, 2), c as u64),
            );
            let mut chain = Chain::new(&Luminance, traced, x0, rng)?;
            chain.run(steps, &mut rec)?;
            Ok(rec.summary())
        })
        .collect()
}
