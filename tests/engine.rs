//! The engine's numerics and bookkeeping.

use metro::engine::{
    Chain, Recorder, Visited, acceptance_general, acceptance_symmetric, run_parallel,
};
use metro::mutations::{Mixture, Step1D};
use metro::oned::Interval;
use metro::rng::stream;
use metro::stats::Histogram;
use metro::threads::with_threads;

#[test]
fn acceptance_survives_zeros_and_extreme_ranges() {
    assert_eq!(acceptance_symmetric(0.0, 0.0), 1.0);
    assert_eq!(acceptance_symmetric(0.0, 1.0), 1.0);
    assert_eq!(acceptance_symmetric(1.0, 0.0), 0.0);
    assert_eq!(acceptance_symmetric(1e-300, 1e300), 1.0);
    assert_eq!(acceptance_symmetric(1e300, 1e-300), 0.0);
    assert!((acceptance_symmetric(4e-320, 2e-320) - 0.5).abs() < 1e-3);
    assert!((acceptance_symmetric(2e300, 1e300) - 0.5).abs() < 1e-15);
    // Log domain: densities of 1e-300 against 1e300 do not overflow.
    let a = acceptance_general(1e300, 1e-300, 700.0, -700.0);
    assert_eq!(a, 0.0);
    let a = acceptance_general(1.0, 2.0, (1e300f64).ln(), (1e300f64).ln());
    assert_eq!(a, 1.0);
    assert_eq!(acceptance_general(1.0, 1.0, 0.0, f64::NEG_INFINITY), 0.0);
    assert_eq!(acceptance_general(0.0, 1.0, 0.0, 0.0), 1.0);
}

#[test]
fn a_nan_negative_or_infinite_target_is_an_error_naming_the_state() {
    for bad in [f64::NAN, -1.0, f64::INFINITY] {
        let f = move |x: &f64| if *x > 0.5 { bad } else { 1.0 };
        let mut chain =
            Chain::new(&f, Step1D::uniform(0.0, 1.0).unwrap(), 0.25, stream(1, 0)).unwrap();
        let err = chain.run(1000, &mut ()).unwrap_err();
        assert_eq!(err.value.to_bits(), bad.to_bits());
        let x: f64 = err.state.parse().unwrap();
        assert!(x > 0.5, "state {x} named");
        assert!(err.to_string().contains("f must be finite and >= 0"));
    }
    let f = |_: &f64| f64::NAN;
    assert!(Chain::new(&f, Step1D::uniform(0.0, 1.0).unwrap(), 0.25, stream(1, 0)).is_err());
}

#[test]
fn a_zero_start_moves_on_and_scaled_targets_give_the_same_chain() {
    let zero_start = Interval {
        lo: 0.0,
        hi: 1.0,
        f: |x: f64| if x > 0.5 { 1.0 } else { 0.0 },
    };
    let mut chain = Chain::new(
        &zero_start,
        Step1D::uniform(0.0, 1.0).unwrap(),
        0.1,
        stream(3, 0),
    )
    .unwrap();
    chain.run(1, &mut ()).unwrap();
    assert_ne!(chain.x, 0.1, "a zero-valued start accepts its first move");

    // f1 times 1e-300 or 1e300 gives exactly the same decisions as f1.
    let run = |scale: f64| {
        let t = Interval {
            lo: 0.0,
            hi: 1.0,
            f: move |x: f64| scale * (x - 0.5) * (x - 0.5),
        };
        let mut h = Histogram::new(0.0, 1.0, 20);
        let mix = Mixture::new(vec![
            (0.1, Step1D::uniform(0.0, 1.0).unwrap()),
            (0.9, Step1D::walk(0.1).unwrap()),
        ])
        .unwrap();
        let mut c = Chain::new(&t, mix, 0.3, stream(9, 0)).unwrap();
        c.run(100_000, &mut h).unwrap();
        (h.masses(), c.stats)
    };
    let (m1, s1) = run(1.0);
    for scale in [1e-300, 1e300] {
        let (m, s) = run(scale);
        assert_eq!(s, s1, "acceptance decisions differ at scale {scale}");
        let l1: f64 = m.iter().zip(&m1).map(|(a, b)| (a - b).abs()).sum();
        assert!(l1 < 1e-9, "scale {scale}: L1 {l1}");
    }
}

/// Counts the expected-values weight per step: it must be exactly 1.
struct WeightPerStep {
    step: f64,
    worst: f64,
    steps: u64,
}
impl Recorder<f64> for WeightPerStep {
    fn record(&mut self, _x: &f64, w: f64) {
        assert!((0.0..=1.0).contains(&w));
        self.step += w;
    }
    fn end_step(&mut self, _x: &f64) {
        self.worst = self.worst.max((self.step - 1.0).abs());
        self.step = 0.0;
        self.steps += 1;
    }
}

#[test]
fn expected_values_weights_sum_to_one_per_step_and_visited_records_states() {
    let t = Interval {
        lo: 0.0,
        hi: 1.0,
        f: |x: f64| (x - 0.5) * (x - 0.5),
    };
    let mut rec = WeightPerStep {
        step: 0.0,
        worst: 0.0,
        steps: 0,
    };
    let mut c = Chain::new(&t, Step1D::walk(0.1).unwrap(), 0.3, stream(2, 0)).unwrap();
    c.run(10_000, &mut rec).unwrap();
    assert_eq!(rec.steps, 10_000);
    assert!(rec.worst < 1e-15);

    let mut v = Visited(Histogram::new(0.0, 1.0, 10));
    let mut c = Chain::new(&t, Step1D::walk(0.1).unwrap(), 0.3, stream(2, 0)).unwrap();
    c.run(1000, &mut v).unwrap();
    assert_eq!(v.0.records(), 1000);
    assert_eq!(v.0.total_weight(), 1000.0);
}

#[test]
fn acceptance_is_counted_per_mutation_kind() {
    let t = Interval {
        lo: 0.0,
        hi: 1.0,
        f: |x: f64| (x - 0.5) * (x - 0.5),
    };
    let mix = Mixture::new(vec![
        (0.25, Step1D::uniform(0.0, 1.0).unwrap()),
        (0.75, Step1D::walk(0.1).unwrap()),
    ])
    .unwrap();
    let mut c = Chain::new(&t, mix, 0.3, stream(4, 0)).unwrap();
    c.run(100_000, &mut ()).unwrap();
    let share = c.stats.proposed[0] as f64 / 100_000.0;
    assert!((share - 0.25).abs() < 0.01, "uniform share {share}");
    // mutate1 on f1 accepts half its proposals: E[min(1, f(y)/f(x))] = 1/2.
    assert!(
        (c.stats.rate_of(0) - 0.5).abs() < 0.02,
        "mutate1 acceptance {}",
        c.stats.rate_of(0)
    );
    assert!(c.stats.rate_of(1) > c.stats.rate_of(0));
    assert_eq!(c.stats.total_proposed(), 100_000);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let job = || {
        run_parallel(16, 42, |_, rng| {
            let t = Interval {
                lo: 0.0,
                hi: 1.0,
                f: |x: f64| (x - 0.5) * (x - 0.5),
            };
            let mut h = Histogram::new(0.0, 1.0, 50);
            let mix = Mixture::new(vec![
                (0.1, Step1D::uniform(0.0, 1.0).unwrap()),
                (0.9, Step1D::walk(0.1).unwrap()),
            ])
            .unwrap();
            let mut c = Chain::new(&t, mix, 0.3, rng).unwrap();
            c.run(20_000, &mut h).unwrap();
            h.weights()
        })
    };
    let one = with_threads(Some(1), |_| job()).unwrap();
    let two = with_threads(Some(2), |_| job()).unwrap();
    let bits = |v: &Vec<Vec<f64>>| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&two));
}
