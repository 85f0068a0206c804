//! What one measurement is of: a scene at a film size and door gap (a
//! [`Setting`]), rendered by a [`Method`]; and the setting's long reference,
//! cached.

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::light::{LightScene, Lighting, PssmltParams, render_pt};
use metro::render::{Film, Filter};
use metro::rng::derive_seed;

/// The pixel filter of every render (PSSMLT's default, a tent of radius 1).
pub const FILTER: Filter = Filter::Tent { radius: 1.0 };
/// Bump when the reference's computation changes, so old cache entries miss.
const REFERENCE_VERSION: &str = "light-transport reference v1";

/// The two scenes of slides 58–61.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scene {
    /// Lit only through the gap of a door barely open (slides 60–61).
    Door,
    /// The same rooms with the light in the camera room.
    Open,
}

impl Scene {
    pub fn name(self) -> &'static str {
        match self {
            Scene::Door => "door",
            Scene::Open => "open",
        }
    }
}

/// A scene at one film size and door gap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setting {
    pub scene: Scene,
    pub width: usize,
    pub height: usize,
    pub gap: f64,
}

impl Setting {
    pub fn new(scene: Scene, width: usize, gap: f64) -> Setting {
        Setting {
            scene,
            width,
            height: width * 3 / 4,
            gap,
        }
    }

    pub fn scene(&self) -> Result<LightScene> {
        LightScene::by_name(self.scene.name(), self.width, self.height, self.gap)
    }

    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// `door 384×288, gap 0.02`.
    pub fn label(&self) -> String {
        format!(
            "{} {}×{}, gap {}",
            self.scene.name(),
            self.width,
            self.height,
            self.gap
        )
    }
}

/// How a setting is rendered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Method {
    /// Stratified path tracing with next-event estimation.
    Pt,
    /// Kelemen's PSSMLT with small steps up to `s2` and large steps with
    /// probability `p_large` (the rest of its parameters are the run's).
    Pssmlt { s2: f64, p_large: f64 },
}

impl Method {
    pub fn label(&self) -> String {
        match self {
            Method::Pt => "path tracing".into(),
            Method::Pssmlt { s2, p_large } => {
                format!("PSSMLT (s2 = 1/{}, p_large = {p_large})", fmt_inverse(*s2))
            }
        }
    }

    /// The PSSMLT parameters of this method, from the run's `base`.
    pub fn pssmlt(&self, base: &PssmltParams) -> Option<PssmltParams> {
        match *self {
            Method::Pt => None,
            Method::Pssmlt { s2, p_large } => Some(PssmltParams {
                s2,
                p_large,
                ..*base
            }),
        }
    }
}

/// `1/s` written as an integer when it is one (`64` for 1/64).
pub fn fmt_inverse(s: f64) -> String {
    let inv = 1.0 / s;
    if (inv - inv.round()).abs() < 1e-9 {
        format!("{}", inv.round())
    } else {
        metro::report::num(inv)
    }
}

/// The two halves of the setting's reference: path tracing with next-event
/// estimation, `spp / 2` stratified samples per pixel each, seeds derived
/// from `seed`; from the cache when the very same render was made before.
pub fn reference_halves(scene: &LightScene, spp: usize, seed: u64) -> Result<(Film, Film)> {
    let half = (spp / 2).max(1);
    let key = format!(
        "{REFERENCE_VERSION}; scene {} {:016x}; {}x{}; spp {half} twice; lighting {:?}; filter {FILTER:?}; seed {seed}",
        scene.name,
        scene.fingerprint(),
        scene.width(),
        scene.height(),
        Lighting::NextEvent
    );
    metro::cache::get_or_compute("light-reference", &key, || {
        let render = |k| {
            render_pt(
                scene,
                Lighting::NextEvent,
                half,
                FILTER,
                derive_seed(seed, k),
            )
        };
        Ok((render(1), render(2)))
    })
}
