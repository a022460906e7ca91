//! The `f32` crates (`coreg codegen --precision f32`) against the f64 reference of the
//! discrete law, and what their code may contain.
//!
//! Equivalence: for every agent of each f32 example, from a random initial state, 300
//! steps with random velocities, neighbour sets and step sizes (as in `equivalence.rs`),
//! every input rounded to `f32` once and given to both controllers (so the comparison
//! measures the f32 arithmetic and the f32 constants, not the inputs' rounding). At every
//! step the control and the whole state agree with the reference within
//! [`F32_BOUND`] relative (max-norm), and the worst figure is printed.
//!
//! The bound: one step computes each entry from at most k = n(m+3) + m + 4 products and
//! sums (the control's dot product of the augmented state, an observer slot's free motion
//! and coupling), with the constants themselves rounded once: at most (k + 1) roundings of
//! u = 2⁻²⁴ relative to the entry's terms per step. The random inputs of the test keep
//! the state of order one (entries within ±3, weights within [0, 1], a few seconds of
//! horizon) and the law's free motion grows an error at most as the polynomial
//! `E(t)` grows the state, so over the 300 steps the first-order error is below
//! 300 (k + 1) u ‖E(t)‖ relative. With k ≤ 20 for these examples and ‖E‖ ≤ 10 over the
//! ≤ 3 s of steps, that is 300 · 21 · 6e-8 · 10 ≈ 3.8e-3: [`F32_BOUND`] is that figure
//! rounded up. The measured worst is about a hundred times lower (the roundings do not add
//! up in one direction); the test prints it.
//!
//! No promotion: the f32 crates' Rust code names no `f64` (every literal takes its type
//! from an `f32` context, every operation is an `f32` operation).

use super::support::{repo, Rng, EXAMPLES};
use coreg_certify::synthesis::design;
use coreg_codegen::{Language, Precision};
use coreg_design::scenario::Scenario;
use coreg_sim::controller::{AgentController, CompensatorState, Neighbour, ReferenceController};
use coreg_sim::metrics::max_or_nan;

/// The bound of the module docs on the f32 crates' relative difference from the f64
/// reference over 300 random steps.
const F32_BOUND: f64 = 4e-3;
const STEPS: usize = 300;
const STEP_SIZES: [f32; 4] = [1e-3, 2.5e-3, 5e-3, 1e-2];

/// Max-norm relative difference of `ours` (widened exactly) from `reference`.
fn relative_error(ours: &[f32], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let diff = max_or_nan(
        ours.iter()
            .zip(reference)
            .map(|(a, b)| (f64::from(*a) - b).abs()),
    );
    let scale = max_or_nan(reference.iter().map(|b| b.abs()));
    if diff == 0.0 {
        0.0
    } else {
        diff / scale.max(f64::MIN_POSITIVE)
    }
}

/// `n` entries uniform in `[lo, hi)`, rounded to f32.
fn f32_vector(rng: &mut Rng, n: usize, lo: f64, hi: f64) -> Vec<f32> {
    rng.vector(n, lo, hi)
        .into_iter()
        .map(|x| x as f32)
        .collect()
}

fn widen(v: &[f32]) -> Vec<f64> {
    v.iter().map(|&x| f64::from(x)).collect()
}

/// A random message in f32: the leader (with probability 1/4) or another agent.
struct Message {
    leader: bool,
    weight: f32,
    path: Vec<f32>,
    pseudo: Vec<f32>,
    relative: Vec<f32>,
}

macro_rules! single_precision_test {
    ($test:ident, $krate:ident, $scenario:literal, $seed:literal) => {
        #[test]
        fn $test() {
            use $krate as generated;
            let text = std::fs::read_to_string(repo().join($scenario)).expect("scenario");
            let scenario = Scenario::from_toml_str(&text).expect("valid scenario");
            let d = design(&scenario).expect("design");
            let n = generated::DIMENSION;
            let l = generated::STATES;
            let mut rng = Rng::new($seed);
            let mut worst: f64 = 0.0;
            let vector = |v: &[f32]| -> generated::Vector { v.try_into().expect("n") };
            let state = |v: &[f32]| -> generated::StateVector { v.try_into().expect("states") };
            for agent in 1..=generated::AGENT_COUNT {
                let (eta, zeta, z) = (
                    f32_vector(&mut rng, l, -1.0, 1.0),
                    f32_vector(&mut rng, n, -1.0, 1.0),
                    f32_vector(&mut rng, l, -1.0, 1.0),
                );
                let initial = CompensatorState {
                    eta: widen(&eta),
                    zeta: widen(&zeta),
                    z: widen(&z),
                };
                let mut reference =
                    ReferenceController::new(&d, agent, &initial).expect("reference controller");
                let mut ours =
                    generated::Controller::with_state(agent, state(&eta), vector(&zeta), state(&z))
                        .expect("generated controller");
                for step in 0..STEPS {
                    let dt = STEP_SIZES[rng.range(0, STEP_SIZES.len())];
                    let velocity = f32_vector(&mut rng, n, -2.0, 2.0);
                    let messages: Vec<Message> = (0..rng.range(0, 5))
                        .map(|_| Message {
                            leader: rng.range(0, 4) == 0,
                            weight: rng.uniform(0.0, 1.0) as f32,
                            path: f32_vector(&mut rng, n, -3.0, 3.0),
                            pseudo: f32_vector(&mut rng, n, -3.0, 3.0),
                            relative: f32_vector(&mut rng, n, -3.0, 3.0),
                        })
                        .collect();
                    let wide: Vec<[Vec<f64>; 3]> = messages
                        .iter()
                        .map(|m| [widen(&m.path), widen(&m.pseudo), widen(&m.relative)])
                        .collect();
                    let reference_messages: Vec<Neighbour<'_>> = messages
                        .iter()
                        .zip(&wide)
                        .map(|(m, [path, pseudo, relative])| {
                            let weight = f64::from(m.weight);
                            if m.leader {
                                Neighbour::Leader { weight, path }
                            } else {
                                Neighbour::Agent {
                                    weight,
                                    path_estimate: path,
                                    pseudo_position: pseudo,
                                    relative_position: relative,
                                }
                            }
                        })
                        .collect();
                    let our_messages: Vec<generated::Neighbour> = messages
                        .iter()
                        .map(|m| {
                            if m.leader {
                                generated::Neighbour::Leader {
                                    weight: m.weight,
                                    path: vector(&m.path),
                                }
                            } else {
                                generated::Neighbour::Agent {
                                    weight: m.weight,
                                    path_estimate: vector(&m.path),
                                    pseudo_position: vector(&m.pseudo),
                                    relative_position: vector(&m.relative),
                                }
                            }
                        })
                        .collect();
                    let mut u_ref = vec![0.0; n];
                    reference
                        .step(
                            &widen(&velocity),
                            &reference_messages,
                            f64::from(dt),
                            &mut u_ref,
                        )
                        .expect("reference step");
                    let out = ours
                        .step(&vector(&velocity), &our_messages, dt)
                        .expect("generated step");
                    let expected = reference.state();
                    let (eta, zeta, z) = ours.state();
                    for (what, a, b) in [
                        ("u", &out.control[..], &u_ref[..]),
                        ("η", &eta[..], &expected.eta[..]),
                        ("ζ", &zeta[..], &expected.zeta[..]),
                        ("z", &z[..], &expected.z[..]),
                    ] {
                        let e = relative_error(a, b);
                        worst = worst.max(e);
                        assert!(
                            e <= F32_BOUND,
                            "{} f32: agent {agent}, step {step} (dt = {dt}): {what} differs by \
                             {e:e} relative\n  f32:       {a:?}\n  reference: {b:?}",
                            $scenario
                        );
                    }
                }
            }
            eprintln!("{} f32: worst relative difference {worst:e}", $scenario);
        }
    };
}

single_precision_test!(
    paper_f32_stays_within_the_bound_of_the_reference,
    coreg_controller_paper_f32,
    "specs/paper.toml",
    11
);
single_precision_test!(
    comparative_f32_stays_within_the_bound_of_the_reference,
    coreg_controller_comparative_f32,
    "specs/comparative.toml",
    12
);
single_precision_test!(
    n2m3_f32_stays_within_the_bound_of_the_reference,
    coreg_controller_n2m3_f32,
    "codegen/scenarios/n2m3.toml",
    13
);

/// Where `text` first names the type `f64`: as a word or a literal suffix (`1.0f64`),
/// not inside a longer identifier (`f64_literal`, `af64`).
fn names_f64(text: &str) -> Option<usize> {
    text.match_indices("f64").map(|(i, _)| i).find(|&i| {
        let before = text[..i].chars().next_back();
        let after = text[i + 3..].chars().next();
        let letter = |c: Option<char>| c.is_some_and(|c| c.is_alphabetic() || c == '_');
        let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        !letter(before) && !ident(after)
    })
}

#[test]
fn the_f32_crates_name_no_f64() {
    // The scan itself: it finds the token and passes over longer identifiers.
    assert_eq!(names_f64("let x: f64 = 1.0;"), Some(7));
    assert_eq!(names_f64("1.0f64"), Some(3));
    assert_eq!(names_f64("f64_literal and af64"), None);
    assert_eq!(names_f64("(f64::MAX)"), Some(1));
    let mut checked = 0;
    let rust_f32 = |e: &&super::support::Example| {
        e.precision == Precision::F32 && e.language == Language::Rust
    };
    for example in EXAMPLES.iter().filter(rust_f32) {
        let dir = repo().join(example.dir);
        for file in ["src/lib.rs", "examples/usage.rs"] {
            let text = std::fs::read_to_string(dir.join(file)).expect("generated file");
            if let Some(at) = names_f64(&text) {
                let line = text[..at].lines().count();
                panic!("{}/{file}:{line} names f64", example.dir);
            }
            assert!(text.contains("f32"), "{}/{file} names no f32", example.dir);
            checked += 1;
        }
    }
    assert_eq!(checked, 6, "three f32 examples, two Rust files each");
}

/// Every constant of an f32 crate is the f64 crate's constant of the same design rounded
/// to the nearest f32, exactly (the literals are f32 round-trips of the casts).
macro_rules! same_tables_test {
    ($test:ident, $single:ident, $double:ident) => {
        #[test]
        fn $test() {
            use $double as wide;
            use $single as narrow;
            let round = |x: f64| x as f32;
            assert_eq!(narrow::OBSERVER_MU, round(wide::OBSERVER_MU));
            assert_eq!(narrow::ESTIMATOR_MU, round(wide::ESTIMATOR_MU));
            assert_eq!(narrow::SAMPLE_TIME, round(wide::SAMPLE_TIME));
            assert_eq!(narrow::MAX_LINK_WEIGHT, round(wide::MAX_LINK_WEIGHT));
            assert_eq!(narrow::INPUT_SATURATION, wide::INPUT_SATURATION.map(round));
            assert_eq!(
                narrow::OBSERVER_INJECTION,
                wide::OBSERVER_INJECTION.map(round)
            );
            assert_eq!(
                narrow::INVERSE_FACTORIALS,
                wide::INVERSE_FACTORIALS.map(round)
            );
            assert_eq!(
                narrow::STATE_GAINS,
                wide::STATE_GAINS.map(|set| set.map(|row| row.map(round)))
            );
            assert_eq!(
                narrow::COMPENSATOR_GAINS,
                wide::COMPENSATOR_GAINS.map(|set| set.map(|row| row.map(round)))
            );
            assert_eq!(narrow::OFFSETS, wide::OFFSETS.map(|o| o.map(round)));
            assert_eq!(narrow::AGENT_GAIN_SET, wide::AGENT_GAIN_SET);
            assert_eq!(
                (narrow::TAYLOR_DEGREE, narrow::MAX_HALVINGS),
                (wide::TAYLOR_DEGREE, wide::MAX_HALVINGS)
            );
            // The default path bound is the type's own, 2^64 = √(2^128) against 2^512.
            assert_eq!(narrow::MAX_PATH_MAGNITUDE, 2f32.powi(64));
            assert_eq!(wide::MAX_PATH_MAGNITUDE, 2f64.powi(512));
            // The certificate's figures are the same decimals, cut toward zero: an f32
            // figure never exceeds the f64 one.
            let (Some(a), Some(b)) = (narrow::CERTIFICATE, wide::CERTIFICATE) else {
                panic!("both crates record a certificate");
            };
            assert_eq!(a.sample_time_certified, b.sample_time_certified);
            for (x, y) in [
                (a.certified_sample_time_max, b.certified_sample_time_max),
                (a.necessary_sample_time_bound, b.necessary_sample_time_bound),
                (a.predicted_rate, b.predicted_rate),
            ] {
                let (Some(x), Some(y)) = (x, y) else {
                    assert_eq!(x.is_some(), y.is_some());
                    continue;
                };
                assert!(f64::from(x) <= y, "{x} above {y}");
                assert!(
                    (f64::from(x) - y).abs() <= 1e-7 * y.abs(),
                    "{x} against {y}"
                );
            }
        }
    };
}

same_tables_test!(
    paper_f32_tables_are_the_f64_tables_rounded,
    coreg_controller_paper_f32,
    coreg_controller_paper
);
same_tables_test!(
    comparative_f32_tables_are_the_f64_tables_rounded,
    coreg_controller_comparative_f32,
    coreg_controller_comparative
);
same_tables_test!(
    n2m3_f32_tables_are_the_f64_tables_rounded,
    coreg_controller_n2m3_f32,
    coreg_controller_n2m3
);
