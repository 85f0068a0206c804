//! The render loops: Metropolis chains splatting expected values into a
//! film, stopped at checkpoints of total camera samples, and the stratified
//! baseline rendered at several sample counts.

use serde::Serialize;
use std::time::Instant;

use crate::curve::{ErrorPoint, since};
use crate::engine::{Acceptance, Chain, Mutation};
use crate::error::{Error, Result};
use crate::render::splatting::run_to_marks;
use crate::render::{Film, Filter, Scene, render_stratified};
use crate::rng::{derive_seed, stream};

use super::mutation::Traced;
use super::startup::StartUp;
use super::state::{Luminance, Uvt};

pub use crate::render::splatting::Splat;

/// How [`render_metropolis`] runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MltSettings {
    /// Independent chains, each with its own film (summed in index order, so
    /// the image does not depend on the thread count).
    pub chains: usize,
    /// Start-up / normalisation candidates per pixel.
    pub startup_spp: usize,
    #[serde(skip)]
    pub filter: Filter,
}

/// What a Metropolis render produced.
#[derive(Clone, Debug)]
pub struct MltRun<R> {
    /// The image at the last checkpoint.
    pub film: Film,
    pub b: f64,
    pub startup_samples: u64,
    /// Chain steps of all chains (one camera sample each).
    pub steps: u64,
    pub acceptance: Acceptance,
    pub kinds: Vec<String>,
    /// At each checkpoint: `steps` = total camera samples (start-up + chain
    /// steps), `seconds` = wall-clock time of the sampling so far (start-up
    /// included, image assembly and `measure` excluded), `error` unused (0);
    /// and what `measure` returned.
    pub points: Vec<(ErrorPoint, R)>,
}

/// Render `scene` by Metropolis sampling with `mutation`, stopping at each
/// entry of `samples` (total camera samples, start-up included, ascending;
/// each rounded down to a whole number of steps per chain) to `measure` the
/// image so far.
pub fn render_metropolis<M, R, E>(
    scene: &Scene,
    mutation: &M,
    settings: &MltSettings,
    samples: &[u64],
    seed: u64,
    measure: E,
) -> Result<MltRun<R>>
where
    M: Mutation<Uvt> + Clone + Send + Sync,
    E: FnMut(&Film) -> R,
{
    let k = settings.chains;
    if k == 0 {
        return Err(Error::bad("chains must be >= 1"));
    }
    if samples.is_empty() || samples.windows(2).any(|w| w[0] > w[1]) {
        return Err(Error::bad("checkpoints must be a non-empty ascending list"));
    }
    let (w, h) = (scene.width(), scene.height());
    let clock = Instant::now();
    let start = StartUp::stratified(scene, settings.startup_spp.max(1), derive_seed(seed, 0));
    let seconds = since(clock);
    let chain_seed = derive_seed(seed, 1);
    let mut chains = Vec::with_capacity(k);
    for c in 0..k {
        let mut rng = stream(chain_seed, c as u64);
        let x0 = start.draw(scene, &mut rng);
        let traced = Traced {
            scene,
            m: mutation.clone(),
        };
        let chain = Chain::new(&Luminance, traced, x0, rng)?;
        chains.push((
            chain,
            Splat {
                film: Film::new(w, h, settings.filter),
            },
        ));
    }
    let kinds = mutation.kinds().to_strings();
    let done = run_to_marks(
        &mut chains,
        (start.samples, start.b),
        &Film::new(w, h, settings.filter),
        samples,
        seconds,
        measure,
    )?;
    Ok(MltRun {
        film: done.film,
        b: start.b,
        startup_samples: start.samples,
        steps: done.steps,
        acceptance: done.acceptance,
        kinds,
        points: done.points,
    })
}

/// The stratified baseline rendered independently at each `spp`: the final
/// (largest) image and, per render, `steps` = camera samples, `seconds` =
/// wall-clock render time, and what `measure` returned.
pub fn stratified_curve<R, E: FnMut(&Film) -> R>(
    scene: &Scene,
    spps: &[usize],
    filter: Filter,
    seed: u64,
    mut measure: E,
) -> (Film, Vec<(ErrorPoint, R)>) {
    let px = (scene.width() * scene.height()) as u64;
    let mut last = None;
    let mut points = Vec::with_capacity(spps.len());
    for &spp in spps {
        let clock = Instant::now();
        let film = render_stratified(scene, spp, filter, derive_seed(seed, spp as u64));
        let seconds = since(clock);
        let r = measure(&film);
        points.push((
            ErrorPoint {
                steps: spp as u64 * px,
                seconds,
                error: 0.0,
            },
            r,
        ));
        last = Some(film);
    }
    (
        last.unwrap_or_else(|| Film::new(scene.width(), scene.height(), filter)),
        points,
    )
}

/// The pixel filter of a parameter: 0 = box, > 0 = tent of that radius.
pub fn filter_from_radius(radius: f64) -> Filter {
    if radius > 0.0 {
        Filter::Tent { radius }
    } else {
        Filter::Box
    }
}
