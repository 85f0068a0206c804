//! Light transport in primary sample space (slides 46–61): path tracing
//! with next-event estimation, bidirectional path tracing, and Kelemen et
//! al.'s PSSMLT over either, each built on a path function of u ∈ [0,1)^D.
//!
//! The scenes are [`crate::render::QuadScene`]'s one-light scenes
//! ([`crate::render::quad_scene::rooms`]: `door`, Veach's light through a
//! door barely open, slides 60–61; `door_seen`; `door_lit_inside`; `tiny`).
//!
//! - [`path`]: the camera path of u (film point, then per vertex: light
//!   sample, direction, roulette), coordinates read lazily through
//!   [`crate::render::sampling::Coords`].
//! - [`pt`]: stratified path tracing of that function, progressive
//!   checkpoints for error-against-time curves.
//! - [`bdpt`]: bidirectional path tracing (camera and light walks, every
//!   connection strategy, the power heuristic), its stratified render, and
//!   its samples as a function of u ([`bdpt::primary`]) for PSSMLT.
//! - [`mutation`]: slide 57's small (exponential, slide 44) and large steps,
//!   with their constants.
//! - [`pssmlt`]: the state, target, recorder, bootstrap (b̂ and slide 37's
//!   start) and the parallel chains on [`crate::engine::Chain`], over any
//!   [`pssmlt::PathSpace`] (camera paths or bidirectional samples); it uses
//!   [`mutation`], never the other way round.
//! - [`spread`]: the error of unbiased renders without a reference, from
//!   their spread across independent runs, and efficiencies from it.
//!
//! Defaults: PSSMLT's in one place, [`pssmlt::PssmltParams`] (its
//! [`Default`] is [`mutation::S1`] = 1/1024, [`mutation::S2`] = 1/64,
//! [`mutation::P_LARGE`] = 0.3, [`pssmlt::BOOTSTRAP`] = 100 000 paths,
//! [`pssmlt::CHAINS`] = 32, next-event estimation, tent filter of radius 1);
//! the scenes' and the path's where they are defined:
//! [`crate::render::quad_scene::DEFAULT_GAP`] = 0.02 (door width 0.4),
//! [`path::MAX_VERTICES`] = 16,
//! [`path::ROULETTE_FROM`] = 3.

pub mod bdpt;
pub mod mutation;
pub mod path;
pub mod pssmlt;
pub mod pt;
pub mod spread;

pub use bdpt::{Bdpt, bdpt_curve, render_bdpt};
pub use mutation::{Kelemen, SmallStep};
pub use path::{Lighting, MAX_DIM, MAX_VERTICES, PathValue, trace};
pub use pssmlt::{
    Bootstrap, CameraPaths, PathLuminance, PathSample, PathSpace, PssmltParams, PssmltRun, Splat,
    Traced, render_pssmlt, render_pssmlt_in,
};
pub use pt::{PtRun, pt_curve, render_pt};
pub use spread::Spread;
