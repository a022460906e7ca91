//! The checked-in generated controller crates behind the simulator's
//! [`AgentController`] interface, so the verification runs drive the code a vehicle
//! would run, not a model of it.
//!
//! [`generated_adapter!`] wraps one crate's `Controller`: it converts the simulator's
//! borrowed messages into the crate's fixed-size ones (into a buffer reused across
//! samples) and maps a rejected step to [`StepRejected`]. For an `f32` crate every value
//! crossing the interface is rounded to the nearest `f32` on the way in (as a firmware's
//! sensors deliver them) and widened exactly on the way out; the simulated plant stays f64.

use coreg_sim::controller::{AgentController, CompensatorState, Neighbour, StepRejected};
use coreg_sim::distributed::initial_compensator_states;
use coreg_sim::SimConfig;

/// Defines `$adapter`, an [`AgentController`] over `$krate::Controller`.
macro_rules! generated_adapter {
    ($adapter:ident, $krate:ident) => {
        /// One agent's generated controller behind the simulator interface.
        pub struct $adapter {
            inner: $krate::Controller,
            messages: Vec<$krate::Neighbour>,
        }

        impl $adapter {
            /// One controller per agent of `config`, from the same seeded initial
            /// compensator states the reference controllers get.
            pub fn for_config(config: &SimConfig) -> Vec<Self> {
                Self::with_states(config, initial_compensator_states(config))
            }

            /// One controller per agent of `config`, agent i starting from
            /// `states[i − 1]` (as a firmware starts `Controller::with_state`).
            pub fn with_states(config: &SimConfig, states: Vec<CompensatorState>) -> Vec<Self> {
                assert_eq!(
                    (config.agents(), config.dimension, config.order()),
                    ($krate::AGENT_COUNT, $krate::DIMENSION, $krate::ORDER),
                    "the simulation does not match crate {}",
                    stringify!($krate)
                );
                assert_eq!(states.len(), config.agents(), "one initial state per agent");
                states
                    .into_iter()
                    .enumerate()
                    .map(|(i, s)| Self {
                        inner: $krate::Controller::with_state(
                            i + 1,
                            to_array(&s.eta),
                            to_array(&s.zeta),
                            to_array(&s.z),
                        )
                        .expect("finite initial state of a known agent"),
                        messages: Vec::new(),
                    })
                    .collect()
            }
        }

        impl AgentController for $adapter {
            fn broadcast_into(&self, path_estimate: &mut [f64], pseudo_position: &mut [f64]) {
                let b = self.inner.broadcast();
                widen_into(&b.path_estimate, path_estimate);
                widen_into(&b.pseudo_position, pseudo_position);
            }

            fn state(&self) -> CompensatorState {
                let (eta, zeta, z) = self.inner.state();
                CompensatorState {
                    eta: widen(eta),
                    zeta: widen(zeta),
                    z: widen(z),
                }
            }

            fn step(
                &mut self,
                velocity: &[f64],
                neighbours: &[Neighbour<'_>],
                dt: f64,
                control: &mut [f64],
            ) -> Result<(), StepRejected> {
                self.messages.clear();
                for m in neighbours {
                    self.messages.push(match *m {
                        Neighbour::Leader { weight, path } => $krate::Neighbour::Leader {
                            weight: Float::from_f64(weight),
                            path: to_array(path),
                        },
                        Neighbour::Agent {
                            weight,
                            path_estimate,
                            pseudo_position,
                            relative_position,
                        } => $krate::Neighbour::Agent {
                            weight: Float::from_f64(weight),
                            path_estimate: to_array(path_estimate),
                            pseudo_position: to_array(pseudo_position),
                            relative_position: to_array(relative_position),
                        },
                    });
                }
                let out = self
                    .inner
                    .step(&to_array(velocity), &self.messages, Float::from_f64(dt))
                    .map_err(|e| StepRejected(format!("{e:?}")))?;
                widen_into(&out.control, control);
                Ok(())
            }
        }
    };
}

/// The floating-point type of a generated crate, as the adapter converts it.
trait Float: Copy {
    /// The nearest value of the type (the identity for f64).
    fn from_f64(x: f64) -> Self;
    /// The exact f64 value.
    fn to_f64(self) -> f64;
}

impl Float for f64 {
    fn from_f64(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
}

impl Float for f32 {
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
}

/// A fixed-size copy of a slice the simulator sized from the same design, in the
/// crate's type.
fn to_array<T: Float, const K: usize>(v: &[f64]) -> [T; K] {
    assert_eq!(v.len(), K, "expected {K} entries, got {}", v.len());
    core::array::from_fn(|k| T::from_f64(v[k]))
}

/// The crate's values as f64 (exact).
fn widen<T: Float>(v: &[T]) -> Vec<f64> {
    v.iter().map(|x| x.to_f64()).collect()
}

/// The crate's values written into the simulator's buffer (exact).
fn widen_into<T: Float>(v: &[T], out: &mut [f64]) {
    assert_eq!(v.len(), out.len(), "buffer sized from the same design");
    for (o, x) in out.iter_mut().zip(v) {
        *o = x.to_f64();
    }
}

generated_adapter!(Paper, coreg_controller_paper);
generated_adapter!(Comparative, coreg_controller_comparative);
generated_adapter!(N2m3, coreg_controller_n2m3);
generated_adapter!(PaperLmi, coreg_controller_paper_lmi);
generated_adapter!(PaperF32, coreg_controller_paper_f32);
generated_adapter!(ComparativeF32, coreg_controller_comparative_f32);
generated_adapter!(N2m3F32, coreg_controller_n2m3_f32);
