//! The compiled example crates step exactly like the reference implementation of the
//! discrete law, `coreg_sim::controller::ReferenceController`, which works on the dense
//! design matrices with a Padé matrix exponential instead of the generated polynomials.
//!
//! For every agent of each example, from a random initial state, 300 steps with random
//! velocities, random neighbour sets (0 to 4 messages, leader or agent, random weights)
//! and a step `dt` drawn from four values: the control and the whole state
//! `(η, ζ, z)` agree to 1e-12 relative (max-norm of the difference over max-norm of the
//! reference) at every step; the two controllers are never resynchronised.
//!
//! Recovery (issue 9): a generated controller whose state sits at the edge of the f64
//! range refuses every step (`NonFiniteResult`, state unchanged); the issue's inputs (a
//! link weight of 1e300, a path sample of `f64::MAX`) are refused by the default limits;
//! after `Controller::reset` to a random state, the controller steps like a reference
//! controller started from that state, to the same 1e-12, for 100 random steps.

use super::support::{repo, Rng};
use coreg_certify::synthesis::design;
use coreg_design::scenario::Scenario;
use coreg_sim::controller::{AgentController, CompensatorState, Neighbour, ReferenceController};
use coreg_sim::metrics::max_or_nan;

const TOLERANCE: f64 = 1e-12;
const STEPS: usize = 300;
const STEP_SIZES: [f64; 4] = [1e-3, 2.5e-3, 5e-3, 1e-2];

/// Max-norm relative difference of `ours` from `reference`.
fn relative_error(ours: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    // NaN-propagating maxima: a NaN output gives a NaN error, which fails every `<=` bound.
    let diff = max_or_nan(ours.iter().zip(reference).map(|(a, b)| (a - b).abs()));
    let scale = max_or_nan(reference.iter().map(|b| b.abs()));
    if diff == 0.0 {
        0.0
    } else {
        diff / scale.max(f64::MIN_POSITIVE)
    }
}

/// A random message: the leader (with probability 1/4) or another agent.
struct Message {
    leader: bool,
    weight: f64,
    path: Vec<f64>,
    pseudo: Vec<f64>,
    relative: Vec<f64>,
}

macro_rules! equivalence_test {
    ($test:ident, $recovery:ident, $krate:ident, $scenario:literal, $seed:literal) => {
        #[test]
        fn $test() {
            use $krate as generated;
            let text = std::fs::read_to_string(repo().join($scenario)).expect("scenario");
            let scenario = Scenario::from_toml_str(&text).expect("valid scenario");
            let d = design(&scenario).expect("design");
            let n = generated::DIMENSION;
            let l = generated::STATES;
            assert_eq!((n, generated::AGENT_COUNT), (d.dimension, d.agents.len()));
            let mut rng = Rng::new($seed);
            let mut worst: f64 = 0.0;
            for agent in 1..=generated::AGENT_COUNT {
                let initial = CompensatorState {
                    eta: rng.vector(l, -1.0, 1.0),
                    zeta: rng.vector(n, -1.0, 1.0),
                    z: rng.vector(l, -1.0, 1.0),
                };
                let mut reference =
                    ReferenceController::new(&d, agent, &initial).expect("reference controller");
                let mut ours = generated::Controller::with_state(
                    agent,
                    initial.eta.clone().try_into().expect("η size"),
                    initial.zeta.clone().try_into().expect("ζ size"),
                    initial.z.clone().try_into().expect("z size"),
                )
                .expect("generated controller");
                for step in 0..STEPS {
                    let dt = STEP_SIZES[rng.range(0, STEP_SIZES.len())];
                    let velocity = rng.vector(n, -2.0, 2.0);
                    let messages: Vec<Message> = (0..rng.range(0, 5))
                        .map(|_| Message {
                            leader: rng.range(0, 4) == 0,
                            weight: rng.uniform(0.0, 1.0),
                            path: rng.vector(n, -3.0, 3.0),
                            pseudo: rng.vector(n, -3.0, 3.0),
                            relative: rng.vector(n, -3.0, 3.0),
                        })
                        .collect();
                    let reference_messages: Vec<Neighbour<'_>> = messages
                        .iter()
                        .map(|m| {
                            if m.leader {
                                Neighbour::Leader {
                                    weight: m.weight,
                                    path: &m.path,
                                }
                            } else {
                                Neighbour::Agent {
                                    weight: m.weight,
                                    path_estimate: &m.path,
                                    pseudo_position: &m.pseudo,
                                    relative_position: &m.relative,
                                }
                            }
                        })
                        .collect();
                    let vector = |v: &[f64]| -> generated::Vector { v.try_into().expect("n") };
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
                        .step(&velocity, &reference_messages, dt, &mut u_ref)
                        .expect("reference step");
                    let out = ours
                        .step(&vector(&velocity), &our_messages, dt)
                        .expect("generated step");
                    let state = reference.state();
                    let (eta, zeta, z) = ours.state();
                    let broadcast = reference.broadcast();
                    for (what, a, b) in [
                        ("u", &out.control[..], &u_ref[..]),
                        ("η", &eta[..], &state.eta[..]),
                        ("ζ", &zeta[..], &state.zeta[..]),
                        ("z", &z[..], &state.z[..]),
                        (
                            "r (broadcast)",
                            &out.broadcast.path_estimate[..],
                            &broadcast.path_estimate[..],
                        ),
                    ] {
                        let e = relative_error(a, b);
                        worst = worst.max(e);
                        assert!(
                            e <= TOLERANCE,
                            "{}: agent {agent}, step {step} (dt = {dt}): {what} differs by \
                             {e:e} relative\n  generated: {a:?}\n  reference: {b:?}",
                            $scenario
                        );
                    }
                }
            }
            eprintln!("{}: worst relative difference {worst:e}", $scenario);
        }

        #[test]
        fn $recovery() {
            use $krate as generated;
            let text = std::fs::read_to_string(repo().join($scenario)).expect("scenario");
            let scenario = Scenario::from_toml_str(&text).expect("valid scenario");
            let d = design(&scenario).expect("design");
            let n = generated::DIMENSION;
            let l = generated::STATES;
            let vector = |v: &[f64]| -> generated::Vector { v.try_into().expect("n") };
            let mut rng = Rng::new($seed + 100);
            for agent in 1..=generated::AGENT_COUNT {
                // Where a long run of path samples at f64::MAX used to lead: ê = ζ − r − r_f
                // overflows whatever the inputs.
                let mut ours = generated::Controller::with_state(
                    agent,
                    [f64::MAX; generated::STATES],
                    [-f64::MAX; generated::DIMENSION],
                    [0.0; generated::STATES],
                )
                .expect("a finite state");
                let stuck = ours.clone();
                let calm = [generated::Neighbour::Leader {
                    weight: 1.0,
                    path: [0.0; generated::DIMENSION],
                }];
                for _ in 0..3 {
                    assert_eq!(
                        ours.step(&[0.0; generated::DIMENSION], &calm, STEP_SIZES[0]),
                        Err(generated::StepError::NonFiniteResult)
                    );
                    assert_eq!(ours, stuck);
                }
                let initial = CompensatorState {
                    eta: rng.vector(l, -1.0, 1.0),
                    zeta: rng.vector(n, -1.0, 1.0),
                    z: rng.vector(l, -1.0, 1.0),
                };
                ours.reset(
                    initial.eta.clone().try_into().expect("η size"),
                    vector(&initial.zeta),
                    initial.z.clone().try_into().expect("z size"),
                )
                .expect("a finite state");
                let mut reference =
                    ReferenceController::new(&d, agent, &initial).expect("reference controller");
                // Issue 9's inputs are refused by the default limits, changing nothing.
                let before = ours.clone();
                let heavy = [generated::Neighbour::Leader {
                    weight: 1e300,
                    path: [0.0; generated::DIMENSION],
                }];
                let far = [generated::Neighbour::Leader {
                    weight: 1.0,
                    path: [f64::MAX; generated::DIMENSION],
                }];
                let still = [0.0; generated::DIMENSION];
                assert_eq!(
                    ours.step(&still, &heavy, STEP_SIZES[0]),
                    Err(generated::StepError::WeightAboveLimit { index: 0 })
                );
                assert_eq!(
                    ours.step(&still, &far, STEP_SIZES[0]),
                    Err(generated::StepError::PathAboveLimit { index: 0 })
                );
                assert_eq!(ours, before);
                for step in 0..100 {
                    let dt = STEP_SIZES[rng.range(0, STEP_SIZES.len())];
                    let velocity = rng.vector(n, -2.0, 2.0);
                    let path = rng.vector(n, -3.0, 3.0);
                    let weight = rng.uniform(0.0, 1.0);
                    let mut u_ref = vec![0.0; n];
                    reference
                        .step(
                            &velocity,
                            &[Neighbour::Leader {
                                weight,
                                path: &path,
                            }],
                            dt,
                            &mut u_ref,
                        )
                        .expect("reference step");
                    let message = generated::Neighbour::Leader {
                        weight,
                        path: vector(&path),
                    };
                    let out = ours
                        .step(&vector(&velocity), &[message], dt)
                        .expect("after the reset every valid step succeeds");
                    let state = reference.state();
                    let (eta, zeta, z) = ours.state();
                    for (what, a, b) in [
                        ("u", &out.control[..], &u_ref[..]),
                        ("η", &eta[..], &state.eta[..]),
                        ("ζ", &zeta[..], &state.zeta[..]),
                        ("z", &z[..], &state.z[..]),
                    ] {
                        let e = relative_error(a, b);
                        assert!(
                            e <= TOLERANCE,
                            "{}: agent {agent}, step {step} after the reset: {what} differs \
                             by {e:e} relative",
                            $scenario
                        );
                    }
                }
            }
        }
    };
}

equivalence_test!(
    paper_matches_the_reference,
    paper_recovers_by_reset_and_refuses_issue_9_inputs,
    coreg_controller_paper,
    "specs/paper.toml",
    1
);
equivalence_test!(
    comparative_matches_the_reference,
    comparative_recovers_by_reset_and_refuses_issue_9_inputs,
    coreg_controller_comparative,
    "specs/comparative.toml",
    2
);
equivalence_test!(
    n2m3_matches_the_reference,
    n2m3_recovers_by_reset_and_refuses_issue_9_inputs,
    coreg_controller_n2m3,
    "codegen/scenarios/n2m3.toml",
    3
);
equivalence_test!(
    paper_lmi_matches_the_reference,
    paper_lmi_recovers_by_reset_and_refuses_issue_9_inputs,
    coreg_controller_paper_lmi,
    "specs/paper-lmi.toml",
    4
);
