//! The proposed scheme's sensors and network around per-agent controllers
//! ([`Distributed`]), and the seeded initial compensator states.
//!
//! **Sensors.** Agent i measures its own velocity and, for every agent j it hears in the
//! *current* subgraph, the relative position `p_j − p_i`. With noise enabled:
//! - velocity: the controller gets `v_i + n_vi`, entries of `n_vi` uniform in
//!   `[−n_V, n_V]`, drawn afresh each sample; it enters both the estimator (15) and the
//!   control law (27), as in the paper;
//! - relative position: docs/model.md §M10 writes the paper's model as an extra lumped term `μ' n_i`
//!   in the estimator. The controller interface takes one relative measurement per
//!   message, so the noise is put on each measurement instead: link (i, j) measures
//!   `p_j − p_i + n_ij`, entries uniform in `[−n_P, n_P]`, independent per link and
//!   sample. The estimator then sees `−μ' Σ_j a_ij n_ij`; with the single-edge
//!   subgraphs of the paper (in-degree ≤ 1) this is exactly the paper's `μ' n_i` with a
//!   uniform `n_i` (sign is immaterial for a symmetric distribution) while the agent has
//!   an agent neighbour, and zero while it has none. This is a modelling choice.
//!
//! **Network.** Each sample every agent first broadcasts `(r_j, ζ_j)` from its state at
//! `t_k`; then each agent steps on the messages of the active subgraph only: from agent
//! j its broadcast and the measured relative position, from the leader `r_0(t_k)`.
//!
//! **No allocation per sample.** Broadcasts and measurements live in preallocated
//! buffers (sparse: `N × max in-degree × n` relative positions, nothing N×N); each
//! thread's message list reuses one allocation across samples ([`recycle`]). Large
//! swarms (from [`PARALLEL_MIN_AGENTS`]) are stepped on scoped threads started each
//! sample ([`Distributed`]).

use crate::config::SimConfig;
use crate::controller::{AgentController, CompensatorState, Neighbour, ReferenceController};
use crate::error::SimError;
use crate::law::{SampleContext, SampledLaw};
use crate::rng::{streams, Rng};
use crate::schedule::Schedule;
use coreg_design::design::Design;

/// Empties a message list and gives back its allocation with a new borrow lifetime.
///
/// `Vec<Neighbour<'a>>` and `Vec<Neighbour<'b>>` have the same layout, so the standard
/// library's in-place `collect` reuses the buffer: no allocation (checked by the
/// `no_alloc` test of this crate).
pub fn recycle<'a, 'b>(mut messages: Vec<Neighbour<'a>>) -> Vec<Neighbour<'b>> {
    messages.clear();
    messages
        .into_iter()
        .map(|_| unreachable!("the list was cleared"))
        .collect()
}

/// The seeded initial compensator states η_i(0), ζ_i(0), z_i(0) of every agent, entries
/// uniform in `config.controller_initial_range`; drawn agent by agent, η then ζ then z,
/// from the `INITIAL_STATES` stream of `config.seed` (so every controller
/// implementation starts from the same state).
pub fn initial_compensator_states(config: &SimConfig) -> Vec<CompensatorState> {
    let (n, m) = (config.dimension, config.order());
    let (lo, hi) = config.controller_initial_range;
    let mut rng = Rng::stream(config.seed, streams::INITIAL_STATES);
    (0..config.agents())
        .map(|_| {
            let mut draw = |len: usize| (0..len).map(|_| rng.uniform(lo, hi)).collect::<Vec<_>>();
            let eta = draw(n * (m + 1));
            let zeta = draw(n);
            let z = draw(n * (m + 1));
            CompensatorState { eta, zeta, z }
        })
        .collect()
}

/// One [`ReferenceController`] per agent, from the seeded initial states, sharing
/// their bit-identical tables ([`ReferenceController::share_tables`]).
///
/// # Errors
/// [`SimError::Config`] if the design does not match the config (agent count, n, m).
pub fn reference_controllers(
    design: &Design,
    config: &SimConfig,
) -> Result<Vec<ReferenceController>, SimError> {
    check_design(design, config)?;
    let mut controllers = initial_compensator_states(config)
        .iter()
        .enumerate()
        .map(|(i, s)| {
            ReferenceController::new(design, i + 1, s).ok_or_else(|| {
                SimError::config("design", format!("no controller for agent {}", i + 1))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    ReferenceController::share_tables(&mut controllers);
    Ok(controllers)
}

/// Checks that `design` fits `config` (same N, n, m).
///
/// # Errors
/// [`SimError::Config`] naming the mismatch.
pub fn check_design(design: &Design, config: &SimConfig) -> Result<(), SimError> {
    if design.agents.len() != config.agents()
        || design.dimension != config.dimension
        || design.order != config.order()
    {
        return Err(SimError::config(
            "design",
            format!(
                "design has N = {}, n = {}, m = {} but the simulation has N = {}, n = {}, m = {}",
                design.agents.len(),
                design.dimension,
                design.order,
                config.agents(),
                config.dimension,
                config.order()
            ),
        ));
    }
    Ok(())
}

/// Swarms of at least this many agents are stepped on several threads.
///
/// Starting and joining the threads costs about 0.3 ms per sample on a loaded 2-core
/// machine (measured: the 1000-agent, 10⁴-sample `large_swarm` run took 1.9 s of CPU
/// and wall on one thread, 3.5–3.9 s wall on two), while one agent's step costs
/// about 0.19 µs; a second thread saves `N × 0.19 µs / 2` per sample, which pays for
/// the 0.3 ms from N ≈ 3000. Below that, one thread is faster whenever the machine is
/// not idle, so parallel stepping starts at 4096 agents.
pub const PARALLEL_MIN_AGENTS: usize = 4096;

/// Largest number of threads the agents are stepped on.
pub const MAX_THREADS: usize = 8;

/// Per-agent controllers behind the proposed scheme's sensors and network.
///
/// **Parallel stepping.** Each sample, the noise of every agent is drawn first, agent
/// by agent in the order a sequential loop would draw it (so the random streams do not
/// depend on the thread count); then the agents step, on up to [`MAX_THREADS`] threads
/// for swarms of at least [`PARALLEL_MIN_AGENTS`] agents, each thread taking a
/// contiguous range of agents. An agent's step reads only the broadcasts of the
/// sample's start and its own buffers, so the results are bit-for-bit the same for any
/// thread count. If several agents reject the sample, the error names the first.
#[derive(Debug)]
pub struct Distributed<C> {
    n: usize,
    controllers: Vec<C>,
    /// Broadcast of agent j at `[2n j, 2n j + n)` (r_j) and `[2n j + n, 2n (j+1))` (ζ_j).
    broadcasts: Vec<f64>,
    /// Measured relative positions, `degree · n` per agent (n per incoming link).
    relative: Vec<f64>,
    /// Slots per agent in `relative` (the largest in-degree, at least 1).
    degree: usize,
    /// Measured velocities, n per agent.
    velocity: Vec<f64>,
    /// One reusable message list per thread.
    storage: Vec<Vec<Neighbour<'static>>>,
    velocity_noise: f64,
    relative_noise: f64,
    velocity_rng: Rng,
    relative_rng: Rng,
}

impl<C: AgentController> Distributed<C> {
    /// Wraps one controller per agent (agent 1 first) for runs of `config` on
    /// `schedule` (used to size the buffers).
    ///
    /// # Errors
    /// [`SimError::Config`] if the number of controllers is not N.
    pub fn new(
        controllers: Vec<C>,
        config: &SimConfig,
        schedule: &Schedule,
    ) -> Result<Self, SimError> {
        if controllers.len() != config.agents() {
            return Err(SimError::config(
                "controllers",
                format!(
                    "need one controller per agent ({}), got {}",
                    config.agents(),
                    controllers.len()
                ),
            ));
        }
        let n = config.dimension;
        let agents = controllers.len();
        let degree = schedule.max_in_degree().max(1);
        let threads = thread_count(agents);
        Ok(Self {
            n,
            broadcasts: vec![0.0; 2 * n * agents],
            relative: vec![0.0; n * degree * agents],
            degree,
            velocity: vec![0.0; n * agents],
            storage: (0..threads).map(|_| Vec::with_capacity(degree)).collect(),
            controllers,
            velocity_noise: config.velocity_noise,
            relative_noise: config.relative_position_noise,
            velocity_rng: Rng::stream(config.seed, streams::VELOCITY_NOISE),
            relative_rng: Rng::stream(config.seed, streams::RELATIVE_POSITION_NOISE),
        })
    }

    /// The same law stepped on `threads` threads (at least 1) whatever the swarm's size;
    /// the results do not depend on it (see the type's docs).
    pub fn with_threads(mut self, threads: usize) -> Self {
        let degree = self.degree;
        self.storage = (0..threads.max(1))
            .map(|_| Vec::with_capacity(degree))
            .collect();
        self
    }

    /// The controllers (agent 1 first).
    pub fn controllers(&self) -> &[C] {
        &self.controllers
    }

    fn refresh_broadcasts(&mut self) {
        let n = self.n;
        for (c, chunk) in self
            .controllers
            .iter()
            .zip(self.broadcasts.chunks_exact_mut(2 * n))
        {
            let (r, zeta) = chunk.split_at_mut(n);
            c.broadcast_into(r, zeta);
        }
    }

    /// The measured relative positions and velocities of every agent at this sample,
    /// noise drawn agent by agent (links in order, then the velocity).
    fn measure(&mut self, ctx: &SampleContext<'_>) {
        let (n, degree) = (self.n, self.degree);
        for i in 0..self.controllers.len() {
            let (sources, _) = ctx.graph.incoming(i + 1);
            let p_i = &ctx.positions[i * n..(i + 1) * n];
            let relative = &mut self.relative[i * degree * n..(i + 1) * degree * n];
            for (k, &j) in sources.iter().enumerate() {
                if j == 0 {
                    continue;
                }
                let p_j = &ctx.positions[(j - 1) * n..j * n];
                for a in 0..n {
                    let noise = if self.relative_noise > 0.0 {
                        self.relative_rng
                            .uniform(-self.relative_noise, self.relative_noise)
                    } else {
                        0.0
                    };
                    relative[k * n + a] = p_j[a] - p_i[a] + noise;
                }
            }
            for a in 0..n {
                let noise = if self.velocity_noise > 0.0 {
                    self.velocity_rng
                        .uniform(-self.velocity_noise, self.velocity_noise)
                } else {
                    0.0
                };
                self.velocity[i * n + a] = ctx.velocities[i * n + a] + noise;
            }
        }
    }
}

/// Threads used for a swarm of `agents` (see [`Distributed`]).
fn thread_count(agents: usize) -> usize {
    if agents < PARALLEL_MIN_AGENTS {
        return 1;
    }
    std::thread::available_parallelism()
        .map_or(1, usize::from)
        .clamp(1, MAX_THREADS)
}

/// What every agent's step reads: the sample's context, the broadcasts and the
/// measurements.
struct Shared<'s, 'c> {
    ctx: &'s SampleContext<'c>,
    n: usize,
    degree: usize,
    broadcasts: &'s [f64],
    relative: &'s [f64],
    velocity: &'s [f64],
}

/// Steps agents `first..first + controllers.len()` (0-based), writing their inputs
/// into `controls` (n per agent); stops at the first rejection.
fn step_agents<C: AgentController>(
    shared: &Shared<'_, '_>,
    first: usize,
    controllers: &mut [C],
    controls: &mut [f64],
    storage: &mut Vec<Neighbour<'static>>,
) -> Result<(), SimError> {
    let Shared {
        ctx,
        n,
        degree,
        broadcasts,
        relative,
        velocity,
    } = *shared;
    // One message list for the whole range (its allocation is kept in `storage`).
    let mut messages: Vec<Neighbour<'_>> = recycle(std::mem::take(storage));
    let mut outcome = Ok(());
    for (offset, (controller, control)) in controllers
        .iter_mut()
        .zip(controls.chunks_exact_mut(n))
        .enumerate()
    {
        let i = first + offset;
        let (sources, weights) = ctx.graph.incoming(i + 1);
        let relative = &relative[i * degree * n..(i + 1) * degree * n];
        messages.clear();
        for (k, (&j, &weight)) in sources.iter().zip(weights).enumerate() {
            messages.push(if j == 0 {
                Neighbour::Leader {
                    weight,
                    path: ctx.path,
                }
            } else {
                let b = &broadcasts[2 * n * (j - 1)..2 * n * j];
                Neighbour::Agent {
                    weight,
                    path_estimate: &b[..n],
                    pseudo_position: &b[n..],
                    relative_position: &relative[k * n..(k + 1) * n],
                }
            });
        }
        let result = controller.step(
            &velocity[i * n..(i + 1) * n],
            &messages,
            ctx.sample_time,
            control,
        );
        if let Err(e) = result {
            outcome = Err(SimError::Controller {
                agent: i + 1,
                time: ctx.time,
                reason: e.0,
            });
            break;
        }
    }
    *storage = recycle(messages);
    outcome
}

impl<C: AgentController> SampledLaw for Distributed<C> {
    fn has_estimates(&self) -> bool {
        true
    }

    fn estimates_into(&self, path_estimates: &mut [f64], pseudo_positions: &mut [f64]) {
        let n = self.n;
        for (j, c) in self.controllers.iter().enumerate() {
            c.broadcast_into(
                &mut path_estimates[j * n..(j + 1) * n],
                &mut pseudo_positions[j * n..(j + 1) * n],
            );
        }
    }

    fn sample(&mut self, ctx: &SampleContext<'_>, controls: &mut [f64]) -> Result<(), SimError> {
        self.refresh_broadcasts();
        self.measure(ctx);
        let Self {
            n,
            controllers,
            broadcasts,
            relative,
            degree,
            velocity,
            storage,
            ..
        } = self;
        let n = *n;
        let shared = Shared {
            ctx,
            n,
            degree: *degree,
            broadcasts,
            relative,
            velocity,
        };
        let threads = storage.len();
        if threads <= 1 {
            let Some(list) = storage.first_mut() else {
                return Ok(());
            };
            return step_agents(&shared, 0, controllers, controls, list);
        }
        let per_thread = controllers.len().div_ceil(threads).max(1);
        let results: Vec<Result<(), SimError>> = std::thread::scope(|scope| {
            let shared = &shared;
            let mut handles = Vec::with_capacity(threads);
            let mut work = controllers
                .chunks_mut(per_thread)
                .zip(controls.chunks_mut(per_thread * n))
                .zip(storage.iter_mut())
                .enumerate();
            // The calling thread takes the first range; the others get one thread each.
            let own = work.next();
            for (t, ((cs, us), list)) in work {
                handles
                    .push(scope.spawn(move || step_agents(shared, t * per_thread, cs, us, list)));
            }
            let mut results = Vec::with_capacity(threads);
            if let Some((_, ((cs, us), list))) = own {
                results.push(step_agents(shared, 0, cs, us, list));
            }
            for h in handles {
                results.push(h.join().unwrap_or_else(|_| {
                    Err(SimError::Controller {
                        agent: 0,
                        time: ctx.time,
                        reason: "a controller panicked".into(),
                    })
                }));
            }
            results
        });
        results.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{no_progress, simulate};
    use coreg_design::design::design;
    use coreg_design::scenario::Scenario;

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let scenario =
            Scenario::from_toml_str(include_str!("../../specs/paper.toml")).expect("paper");
        let design = design(&scenario).expect("design");
        let mut config = SimConfig::from_scenario(&scenario).expect("config");
        config.horizon = 0.5;
        config.velocity_noise = 0.01;
        config.relative_position_noise = 0.02;
        let schedule = Schedule::new(&config.network, config.sample_time);
        let run = |threads: usize| {
            let controllers = reference_controllers(&design, &config).expect("controllers");
            let mut law = Distributed::new(controllers, &config, &schedule)
                .expect("law")
                .with_threads(threads);
            simulate(&config, &mut law, &mut no_progress).expect("run")
        };
        let bits = |r: &crate::Run| -> Vec<u64> {
            (0..r.trace.rows())
                .flat_map(|i| {
                    r.trace
                        .row(i)
                        .iter()
                        .map(|x| x.to_bits())
                        .collect::<Vec<_>>()
                })
                .collect()
        };
        let one = bits(&run(1));
        for threads in [2, 3, 4] {
            assert_eq!(bits(&run(threads)), one, "{threads} threads");
        }
    }
}
