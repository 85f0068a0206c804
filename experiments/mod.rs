//! One file per slide result. Each reads like a lab notebook: parameters,
//! run, figures, numbers, verdict.

use crate::experiment::{Entry, entry};

pub mod adaptive_photon;
pub mod mutate_mix;

/// Every experiment, in lecture order.
pub fn all() -> Vec<Entry> {
    vec![
        entry::<mutate_mix::MutateMix>(),
        entry::<adaptive_photon::AdaptivePhoton>(),
    ]
}

/// Names of every experiment, in lecture order.
pub fn names() -> Vec<&'static str> {
    all().iter().map(|e| e.name).collect()
}
