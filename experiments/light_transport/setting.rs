//! What one measurement is of: a scene at a film size and door gap (a
//! [`Setting`]), rendered by a [`Method`] to the checkpoints of a [`Budget`].

use serde::{Deserialize, Serialize};

use metro::error::Result;
use metro::render::Filter;
use metro::render::QuadScene;

/// The pixel filter of every render (PSSMLT's default, a tent of radius 1).
pub const FILTER: Filter = Filter::Tent { radius: 1.0 };

/// The scenes: Veach's set-up, its counterexample, and path tracing's
/// home ground.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scene {
    /// Slides 60–61: lit only through the gap of a door barely open, the
    /// camera seeing only the camera room.
    Door,
    /// The same, the camera looking at the doorway: the gap and a sliver of
    /// the lit next room in view.
    DoorSeen,
    /// The same rooms with the light in the camera room.
    Open,
}

impl Scene {
    pub fn name(self) -> &'static str {
        match self {
            Scene::Door => "door",
            Scene::DoorSeen => "door_seen",
            Scene::Open => "open",
        }
    }

    /// How the report names what the camera sees.
    pub fn view(self) -> &'static str {
        match self {
            Scene::Door => "gap hidden",
            Scene::DoorSeen => "gap visible",
            Scene::Open => "light in the room",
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

    pub fn scene(&self) -> Result<QuadScene> {
        let (w, h, gap) = (self.width, self.height, self.gap);
        match self.scene {
            Scene::Door => QuadScene::door(w, h, gap),
            Scene::DoorSeen => QuadScene::door_seen(w, h, gap),
            Scene::Open => QuadScene::door_lit_inside(w, h, gap),
        }
    }

    pub fn pixels(&self) -> usize {
        self.width * self.height
    }

    /// `door 256×192, gap 0.02`.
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

/// How a setting is rendered. PSSMLT's s1, s2 and p_large are the run's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Stratified path tracing with next-event estimation.
    Pt,
    /// Kelemen's PSSMLT, small and large steps.
    Pssmlt,
    /// PSSMLT without large steps (slide 57's ergodicity): biased, so
    /// measured only by the regions it misses.
    PssmltNoLarge,
    /// Bidirectional path tracing with the power heuristic (slide 58).
    Bdpt,
    /// PSSMLT over bidirectional samples (Kelemen's own construction).
    PssmltBdpt,
}

impl Method {
    pub fn label(self) -> &'static str {
        match self {
            Method::Pt => "path tracing",
            Method::Pssmlt => "PSSMLT",
            Method::PssmltNoLarge => "PSSMLT, p_large = 0",
            Method::Bdpt => "BDPT",
            Method::PssmltBdpt => "PSSMLT over BDPT",
        }
    }

    /// The file-name part of its images and series.
    pub fn key(self) -> &'static str {
        match self {
            Method::Pt => "pt",
            Method::Pssmlt => "pssmlt",
            Method::PssmltNoLarge => "pssmlt_p0",
            Method::Bdpt => "bdpt",
            Method::PssmltBdpt => "pssmlt_bdpt",
        }
    }

    /// Unbiased for the image, so its error is its spread across runs.
    pub fn unbiased(self) -> bool {
        self != Method::PssmltNoLarge
    }

    /// A sampler of independent samples (per pixel), not a Markov chain
    /// (mutations per pixel).
    pub fn independent(self) -> bool {
        matches!(self, Method::Pt | Method::Bdpt)
    }
}

/// The checkpoints of one progressive run of each method: path tracing's
/// cumulative samples per pixel, and PSSMLT's mutations per pixel at the
/// same checkpoint, `mutations_per_spp` × that (the slides' mix, 100
/// mutations per 210 samples).
#[derive(Debug, Clone, PartialEq)]
pub struct Budget {
    pub spp: Vec<usize>,
    pub mutations_per_spp: f64,
}

impl Budget {
    /// PSSMLT's mutations per pixel at each checkpoint.
    pub fn mutations_per_pixel(&self) -> Vec<f64> {
        self.spp
            .iter()
            .map(|&s| s as f64 * self.mutations_per_spp)
            .collect()
    }

    /// Index of the checkpoint at `spp` samples per pixel.
    pub fn index_of(&self, spp: usize) -> Option<usize> {
        self.spp.iter().position(|&s| s == spp)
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
