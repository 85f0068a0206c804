//! The tiny light-transport scene's reference and the bounds its renders
//! are held to, shared by the path-space tests (`light.rs`, `bdpt.rs`).

use std::sync::OnceLock;

use metro::light::{Lighting, render_pt};
use metro::render::{Film, Filter, QuadScene};

pub const FILTER: Filter = Filter::Tent { radius: 1.0 };
/// Relative MSE a correct estimate of the tiny scene stays under (they
/// measure about 0.002).
pub const BOUND: f64 = 0.01;
/// Relative MSE every broken variant exceeds (the mildest, PSSMLT without
/// the 1 − a records, measures about 0.09).
pub const BROKEN: f64 = 3.0 * BOUND;

/// The tiny scene's reference: path tracing with next-event estimation.
pub fn reference() -> &'static Film {
    static REF: OnceLock<Film> = OnceLock::new();
    REF.get_or_init(|| render_pt(&QuadScene::tiny(), Lighting::NextEvent, 4096, FILTER, 5))
}
