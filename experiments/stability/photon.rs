//! Photons (slides 66–71): with V_c = 0 the adaptive photon chain must stop
//! with a one-line error after exactly `start_tries` uniform tries, not loop.

use serde::{Deserialize, Serialize};

use metro::curve::{Seconds, since};
use metro::error::{Error, Result};
use metro::experiment::Ctx;
use metro::photon::mcmc::THETA_FLOOR;
use metro::photon::{
    ChainConfig, MeasurementGrid, TARGET_ACCEPTANCE, Theta, Uniform, VisibilityChain,
};
use metro::render::QuadScene;
use metro::report::num;
use metro::rng::stream;

use super::{Check, Params, Row};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    pub start_tries: u64,
    /// "BadInput", "another error" or "no error".
    pub kind: String,
    pub message: String,
    /// The try counter the message reports.
    pub tries: Option<u64>,
    pub uniform_paths: u64,
    pub uniform_visible: u64,
    pub seconds: Seconds,
}

pub fn measure(p: &Params, ctx: &Ctx) -> Result<Measured> {
    let res = p.closed_resolution;
    let scene = QuadScene::closed(res, res);
    let grid = MeasurementGrid::new(&scene, p.closed_radius);
    let bound = p.closed_start_tries;
    let config = ChainConfig {
        theta: Theta::Adaptive {
            target: TARGET_ACCEPTANCE,
            floor: THETA_FLOOR,
        },
        replica_exchange: true,
        start_tries: bound,
        uniform_per_iteration: 1,
    };
    let seed = ctx.seed_for("closed");
    let clock = std::time::Instant::now();
    let result = VisibilityChain::new(&scene, &grid, config, stream(seed, 0), stream(seed, 1));
    let seconds = since(clock);
    let (kind, message) = match &result {
        Err(Error::BadInput(m)) => ("BadInput", m.clone()),
        Err(e) => ("another error", e.to_string()),
        Ok(_) => ("no error", String::new()),
    };
    // The message reports the chain's own try counter: "... in N uniform samples".
    let words: Vec<&str> = message.split_whitespace().collect();
    let tries = words
        .windows(3)
        .find(|w| w[1] == "uniform" && w[2] == "samples")
        .and_then(|w| w[0].parse::<u64>().ok());
    // Independent evidence that V_c is 0 there: as many uniform photon paths.
    let mut u = Uniform::new(&scene, &grid, stream(seed, 1));
    u.run(bound);
    Ok(Measured {
        start_tries: bound,
        kind: kind.into(),
        message,
        tries,
        uniform_paths: u.paths,
        uniform_visible: u.visible,
        seconds,
    })
}

pub fn rows(m: &Measured) -> Vec<Row> {
    let bound = m.start_tries;
    let one_line = !m.message.is_empty() && !m.message.contains('\n');
    vec![Row {
        group: "photons",
        case: format!("V_c = 0: adaptive photon chain on `closed`, start_tries = {bound}"),
        expected: format!(
            "a one-line BadInput error (exit code 2) after exactly {bound} uniform tries (bounded, not an endless loop); uniform tracing of {bound} paths finds none visible"
        ),
        measured: format!(
            "{} after {} tries: \"{}\"; uniform tracing: {} of {} paths visible",
            m.kind,
            m.tries
                .map_or("an unreported number of".into(), |t| t.to_string()),
            m.message,
            m.uniform_visible,
            m.uniform_paths
        ),
        checks: vec![Check::fact(
            m.kind == "BadInput" && one_line && m.tries == Some(bound) && m.uniform_visible == 0,
            1,
        )],
    }]
}

/// What the case measured on the clock: shown beside the table, never part
/// of its verdict.
pub fn clock(m: &Measured) -> String {
    format!(
        "The V_c = 0 error came after {} s ({} µs per try).",
        num(m.seconds.0),
        num(1e6 * m.seconds.0 / m.start_tries as f64)
    )
}
