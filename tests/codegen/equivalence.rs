//! The compiled example crates step exactly like the reference implementation of the
//! discrete law, `coreg_sim::controller::ReferenceController`, which works on the dense
//! design matrices with a Padé matrix exponential instead of the generated polynomials.
//!
//! For every agent of each example, from a random initial state, 300 steps with random
//! velocities, random neighbour sets (0 to 4 messages, leader or agent, random weights)
//! and a step `dt` drawn from four values: the control and the whole state
//! `(η, ζ, z)` agree to 1e-12 relative (max-norm of the difference over max-norm of the
//! reference) at every step; the two controllers are never resynchronised.

use super::support::{repo, Rng};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use coreg_sim::controller::{AgentController, CompensatorState, Neighbour, ReferenceController};

const TOLERANCE: f64 = 1e-12;
const STEPS: usize = 300;
const STEP_SIZES: [f64; 4] = [1e-3, 2.5e-3, 5e-3, 1e-2];

/// Max-norm relative difference of `ours` from `reference`.
fn relative_error(ours: &[f64], reference: &[f64]) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let diff = ours
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let scale = reference.iter().map(|b| b.abs()).fold(0.0, f64::max);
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
    ($test:ident, $krate:ident, $scenario:literal, $seed:literal) => {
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
    };
}

equivalence_test!(
    paper_matches_the_reference,
    coreg_controller_paper,
    "specs/paper.toml",
    1
);
equivalence_test!(
    comparative_matches_the_reference,
    coreg_controller_comparative,
    "specs/comparative.toml",
    2
);
equivalence_test!(
    n2m3_matches_the_reference,
    coreg_controller_n2m3,
    "codegen/scenarios/n2m3.toml",
    3
);
