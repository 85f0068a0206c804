//! K Metropolis chains, each splatting into a film of its own, run to marks
//! of total samples: the loop that image-space MLT (slide 42) and PSSMLT
//! (slide 57) share. The films are summed in chain order, so the image does
//! not depend on the thread count.

use rayon::prelude::*;
use std::fmt::Debug;
use std::time::Instant;

use crate::curve::{ErrorPoint, Seconds, since};
use crate::engine::{Acceptance, Chain, InvalidTarget, Mutation, Recorder, Target};

use super::Film;

/// A state the chains splat: the value `I` of the target the chain samples
/// it from, and what it adds to the film.
pub trait Splattable {
    /// `I(x)`, the luminance the chain targets: the sum of the luminances
    /// of everything [`Splattable::splat`] adds.
    fn target_value(&self) -> f64;
    /// Add the state's radiance, times `weight`, through the pixel filter
    /// where it lands (one film point, or several for a bidirectional path).
    fn splat(&self, film: &mut Film, weight: f64);
}

/// Expected values splatted with the pixel filter: `w · h_j · L / I` (the
/// film is scaled by `b̂ / N` at the end, by [`run_to_marks`]).
#[derive(Clone, Debug)]
pub struct Splat {
    pub film: Film,
}

impl<S: Splattable> Recorder<S> for Splat {
    #[inline(always)]
    fn record(&mut self, s: &S, w: f64) {
        let i = s.target_value();
        // w = 0 for rejected proposals (outside Ω among them); I = 0 only for
        // a start where every candidate was black (then b̂ = 0 anyway).
        if w > 0.0 && i > 0.0 {
            s.splat(&mut self.film, w / i);
        }
    }
}

/// What the chains made.
#[derive(Clone, Debug)]
pub struct Splatted<R> {
    /// The image at the last mark.
    pub film: Film,
    /// Chain steps of all chains (one sample each).
    pub steps: u64,
    pub acceptance: Acceptance,
    /// At each mark: `steps` = total samples (`start_samples` + chain
    /// steps), `seconds` = sampling time so far (`seconds` before the chains
    /// included; summing the films and `measure` excluded), `error` unused
    /// (0); and what `measure` returned.
    pub points: Vec<(ErrorPoint, R)>,
}

/// Runs `chains` (their films all of `shape`'s size and filter) to each of `marks` (total samples, ascending, each rounded
/// down to a whole number of steps per chain), the `start_samples` drawn
/// before them included; at each, sums the films, scales them by
/// `b / steps` (the Metropolis estimate's normalisation) and `measure`s it.
pub fn run_to_marks<S, T, M, R>(
    chains: &mut [(Chain<'_, S, T, M>, Splat)],
    (start_samples, b): (u64, f64),
    shape: &Film,
    marks: &[u64],
    mut seconds: Seconds,
    mut measure: impl FnMut(&Film) -> R,
) -> Result<Splatted<R>, InvalidTarget>
where
    S: Splattable + Clone + Debug + Send,
    T: Target<S> + Sync + ?Sized,
    M: Mutation<S> + Send,
{
    let k = chains.len().max(1) as u64;
    let blank = || Film::new(shape.width(), shape.height(), shape.filter());
    let mut film = blank();
    let mut points = Vec::with_capacity(marks.len());
    for &mark in marks {
        let per_chain = mark.saturating_sub(start_samples) / k;
        let clock = Instant::now();
        chains.par_iter_mut().try_for_each(|(chain, splat)| {
            chain.run(per_chain.saturating_sub(chain.steps), splat)
        })?;
        seconds += since(clock);
        let steps = per_chain * k;
        film = blank();
        for (_, splat) in chains.iter() {
            film.add_film(&splat.film);
        }
        if steps > 0 {
            film.scale(b / steps as f64);
        }
        let r = measure(&film);
        points.push((
            ErrorPoint {
                steps: start_samples + steps,
                seconds,
                error: 0.0,
            },
            r,
        ));
    }
    let mut acceptance = Acceptance::default();
    let mut steps = 0;
    for (chain, _) in chains.iter() {
        acceptance.merge(&chain.stats);
        steps += chain.steps;
    }
    Ok(Splatted {
        film,
        steps,
        acceptance,
        points,
    })
}
