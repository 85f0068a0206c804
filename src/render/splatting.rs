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

/// A recorder that splats into a film.
pub trait Splatter {
    fn film(&self) -> &Film;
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
pub fn run_to_marks<S, T, M, P, R>(
    chains: &mut [(Chain<'_, S, T, M>, P)],
    (start_samples, b): (u64, f64),
    shape: &Film,
    marks: &[u64],
    mut seconds: Seconds,
    mut measure: impl FnMut(&Film) -> R,
) -> Result<Splatted<R>, InvalidTarget>
where
    S: Clone + Debug + Send,
    T: Target<S> + Sync + ?Sized,
    M: Mutation<S> + Send,
    P: Recorder<S> + Splatter + Send,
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
            film.add_film(splat.film());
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
