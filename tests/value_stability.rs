//! Value stability, as rand keeps it: for a fixed seed the first proposals
//! of every mutation and a few pixels of the tiny scenes' renders are
//! pinned, so "same seed, same bits" is a test and not only a promise. A
//! change that moves any of them changes every committed report's numbers:
//! such a change must say so and update the pins in the same commit.

use metro::engine::Mutation;
use metro::light::bdpt::Bdpt;
use metro::light::{Kelemen, Lighting, render_bdpt, render_pt};
use metro::mutations::{ExpStep, Gauss, Uniform, Walk, uniform_or_walk};
use metro::render::{Filter, QuadScene};
use metro::rng::{stream, uniform};

/// The first `n` proposals of `m` from x = 0.3, each from the last accepted
/// as a chain would see them if every proposal were accepted.
fn first<M: Mutation<f64>>(m: &M, n: usize) -> Vec<f64> {
    let mut rng = stream(2003, 0);
    let mut x = 0.3;
    (0..n)
        .map(|_| {
            x = m.propose(&x, &mut rng).state;
            x
        })
        .collect()
}

fn pinned(name: &str, got: &[f64], want: &[f64]) {
    assert_eq!(
        got.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        "{name}: the stream moved; got {got:?}"
    );
}

#[test]
fn the_generator_is_pinned() {
    let mut rng = stream(2003, 0);
    let got: Vec<f64> = (0..4).map(|_| uniform(&mut rng)).collect();
    pinned("uniform(stream(2003, 0))", &got, GENERATOR);
}

#[test]
fn every_mutations_first_proposals_are_pinned() {
    pinned(
        "mutate1",
        &first(&Uniform::new(0.0, 1.0).unwrap(), 4),
        MUTATE1,
    );
    pinned("mutate2", &first(&Walk::new(0.1).unwrap(), 4), MUTATE2);
    pinned("gauss:0.05", &first(&Gauss::new(0.05).unwrap(), 4), GAUSS);
    pinned(
        "exp:0.001:0.1",
        &first(&ExpStep::new(0.001, 0.1).unwrap(), 4),
        EXP,
    );
    pinned(
        "slide 27's mix",
        &first(&uniform_or_walk(0.1, 0.0, 1.0, 0.1).unwrap(), 6),
        MIX,
    );
    let mut rng = stream(2003, 1);
    let u = vec![0.25, 0.5, 0.75];
    let got: Vec<f64> = (0..2)
        .flat_map(|_| Kelemen::default().propose(&u, &mut rng).state)
        .collect();
    pinned("Kelemen's small and large steps", &got, KELEMEN);
}

#[test]
fn pixels_of_the_tiny_scenes_are_pinned() {
    let scene = QuadScene::tiny();
    let f = Filter::Tent { radius: 1.0 };
    let px = |film: metro::render::Film| -> Vec<f64> {
        let y = film.luminance_image();
        [(3usize, 4usize), (8, 6), (12, 9)]
            .iter()
            .map(|&(i, k)| y[k * scene.width() + i])
            .collect()
    };
    pinned(
        "path tracing, tiny, 4 spp",
        &px(render_pt(&scene, Lighting::NextEvent, 4, f, 7)),
        PT,
    );
    pinned(
        "BDPT, tiny, 4 spp",
        &px(render_bdpt(&scene, Bdpt::default(), 4, f, 7)),
        BDPT,
    );
}

/// A pin catches a change: another seed moves the values.
#[test]
fn a_moved_stream_is_caught() {
    let mut rng = stream(2004, 0);
    let got: Vec<f64> = (0..4).map(|_| uniform(&mut rng)).collect();
    let caught = std::panic::catch_unwind(|| pinned("seed 2004", &got, GENERATOR));
    assert!(caught.is_err());
}

// The pins: the values the code gave when they were written (printed
// with `{:?}`, which round-trips every f64 exactly).
const GENERATOR: &[f64] = &[
    0.26979045670074253,
    0.44773045332546246,
    0.9022802347006724,
    0.07766795213557576,
];
const MUTATE1: &[f64] = &[
    0.26979045670074253,
    0.44773045332546246,
    0.9022802347006724,
    0.07766795213557576,
];
const MUTATE2: &[f64] = &[
    0.27697904567007425,
    0.2717520910026205,
    0.31198011447268775,
    0.2697469096862453,
];
const GAUSS: &[f64] = &[
    0.27968119396228663,
    0.27465252829850545,
    0.3069930076847545,
    0.2483849827451629,
];
const EXP: &[f64] = &[
    0.328868158864381,
    0.3161466362775029,
    0.3177149737910288,
    0.38764506516797703,
];
const MIX: &[f64] = &[
    0.2947730453325462,
    0.2525398405461038,
    0.2149493831305629,
    0.25050515317605254,
    0.2048379688856602,
    0.23139093311372136,
];
const KELEMEN: &[f64] = &[
    0.2578612165545096,
    0.5010927333938078,
    0.7562039266407178,
    0.24875038718716577,
    0.4966360222224244,
    0.7466636539208262,
];
const PT: &[f64] = &[
    0.07262638330451619,
    0.19685434500017512,
    0.055430629501387274,
];
const BDPT: &[f64] = &[
    0.08058185371470007,
    0.22023673964892865,
    0.061166524384270296,
];
