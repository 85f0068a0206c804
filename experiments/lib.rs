//! Pharr's cs348b lecture "Metropolis Sampling", one module per slide result.
//! Each reads like a lab notebook: parameters, measure, judge, draw.

use metro::entry::{Entry, entry};

pub mod adaptive_photon;
pub mod bidirectional;
pub mod calibration;
pub mod ergodicity;
pub mod exponential_mutation;
pub mod image;
pub mod integration;
pub mod light_transport;
pub mod motion_blur;
pub mod mutate_mix;
pub mod stability;
pub mod startup_bias;

/// Every experiment, in lecture order.
pub fn all() -> Vec<Entry> {
    vec![
        entry::<mutate_mix::MutateMix>(),
        entry::<ergodicity::Ergodicity>(),
        entry::<integration::Integration>(),
        entry::<startup_bias::StartupBias>(),
        entry::<motion_blur::MotionBlur>(),
        entry::<exponential_mutation::ExponentialMutation>(),
        entry::<light_transport::LightTransport>(),
        entry::<bidirectional::Bidirectional>(),
        entry::<adaptive_photon::AdaptivePhoton>(),
        entry::<stability::Stability>(),
        entry::<calibration::Calibration>(),
    ]
}

/// Names of every experiment, in lecture order.
pub fn names() -> Vec<&'static str> {
    all().iter().map(|e| e.name).collect()
}
