//! The comparison law (reference \[29\] of the paper, section 5.3.2): leader-following consensus
//! formation control with absolute positions, velocities and *exact* model parameters.
//!
//! The paper does not print \[29\]'s law; this is the standard second-order
//! leader-following consensus formation law it describes. Agent i, with its true
//! parameters `γ_i = γ°_i + Δγ_i` (known exactly to this law, unlike to the proposed
//! scheme), applies at each sample, from the state at `t_k` (held over the sample):
//!
//! ```text
//! u_i = (1/γ_i3) ( −γ_i1 p_i − γ_i2 v_i + r_0''
//!                  + Σ_{j=0..N} a_ij(t) [ k_p ((p_j − r_fj) − (p_i − r_fi)) + k_v (v_j − v_i) ] )
//! ```
//!
//! with the leader as node 0: `p_0 = r_0(t_k)`, `v_0 = r_0'(t_k)`, `r_f0 = 0`; every
//! agent knows the path acceleration `r_0''` (constant for the m = 2 path). Neighbours
//! are those of the *current* subgraph and send their absolute `p_j, v_j`. In exact
//! arithmetic the tracking error `ε_i = p_i − r_0 − r_fi` then obeys, per axis,
//! `ε'' = −k_p H_σ ε − k_v H_σ ε'`, so on a static graph with H positive stable it
//! converges for any `k_p, k_v > 0`; on the paper's switching graph, where each dwell
//! couples one pair and leaves the other agents open loop (`ε'' = 0`, drifting), nothing
//! guarantees convergence. [`error_monodromy_radius`] gives the exact Floquet answer for
//! a periodic schedule.
//!
//! **Continuous-time application.** The paper compares the two schemes "from the
//! perspective of a communication network exclusively", so by default this law is
//! applied in continuous time (re-evaluated at every RK4 stage, messages of the
//! sample's subgraph): its exact cancellation of `γ_i1 p_i + γ_i2 v_i` then holds
//! exactly, and what remains is the network's effect. Sampled with a zero-order hold at
//! 1 kHz ([`Baseline::sampled`], experiment `law = "baseline-sampled"`) the cancellation
//! leaves a residual acceleration of about `h/2 (γ_i1 v_i + γ_i2 v_i')` that differs
//! between agents (their true γ differ) and grows with the speed of the m = 2 path —
//! a sampling artefact, not a network one.
//!
//! **Gains** (defaults [`BaselineGains::default`]): `k_p = 1`, `k_v = 2`. On the
//! static union graph of the paper (cycle 1–2–3–4 plus leader links to 1 and 3,
//! `H = L + diag(1, 0, 1, 0)`, spectrum {0.438, 2, 3, 4.562}) the slowest error mode is
//! `s² + 2λ s + λ = 0` at λ = 0.438: poles −0.438 ± 0.496i, a rate of 0.44 1/s,
//! comparable to the proposed scheme's certified network rates (0.37–0.54 1/s); the
//! fastest mode (λ = 4.562: poles −0.54, −8.6) stays far from the 1 kHz sample rate.

use crate::error::SimError;
use crate::law::{SampleContext, SampledLaw};
use coreg_design::internal_model::AgentParameters;
use coreg_design::linalg::{eigenvalues, expm, EigenError};
use coreg_design::scenario::Network;
use faer::Mat;

/// Consensus gains of the comparison law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaselineGains {
    /// Position gain k_p > 0.
    pub kp: f64,
    /// Velocity gain k_v > 0.
    pub kv: f64,
}

impl Default for BaselineGains {
    fn default() -> Self {
        Self { kp: 1.0, kv: 2.0 }
    }
}

/// The comparison law for N agents (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Baseline {
    n: usize,
    params: Vec<AgentParameters>,
    offsets: Vec<f64>,
    gains: BaselineGains,
    continuous: bool,
}

impl Baseline {
    /// The law for agents with *true* parameters `params` and offsets `offsets`.
    ///
    /// # Errors
    /// [`SimError::Config`] for non-positive gains, a zero γ_i3, or offsets of the wrong
    /// shape.
    pub fn new(
        n: usize,
        params: Vec<AgentParameters>,
        offsets: &[Vec<f64>],
        gains: BaselineGains,
    ) -> Result<Self, SimError> {
        if !(gains.kp.is_finite() && gains.kp > 0.0 && gains.kv.is_finite() && gains.kv > 0.0) {
            return Err(SimError::config(
                "baseline gains",
                format!(
                    "k_p and k_v must be positive, got {} and {}",
                    gains.kp, gains.kv
                ),
            ));
        }
        if let Some(i) = params.iter().position(|g| g.g3 == 0.0) {
            return Err(SimError::config(
                format!("simulation.true_uncertainty[{i}]"),
                "γ3 = 0: the agent has no control authority",
            ));
        }
        if offsets.len() != params.len() || offsets.iter().any(|o| o.len() != n) {
            return Err(SimError::config(
                "formation.offsets",
                "one offset of length n per agent",
            ));
        }
        Ok(Self {
            n,
            params,
            offsets: offsets.iter().flatten().copied().collect(),
            gains,
            continuous: true,
        })
    }

    /// The same law sampled with zero-order hold at the controller sample time instead
    /// of applied in continuous time (see the module docs for why that is not the
    /// default).
    pub fn sampled(mut self) -> Self {
        self.continuous = false;
        self
    }
}

impl SampledLaw for Baseline {
    fn has_estimates(&self) -> bool {
        false
    }

    fn estimates_into(&self, _: &mut [f64], _: &mut [f64]) {}

    fn continuous_feedback(&self) -> bool {
        self.continuous
    }

    fn sample(&mut self, ctx: &SampleContext<'_>, controls: &mut [f64]) -> Result<(), SimError> {
        let n = self.n;
        let BaselineGains { kp, kv } = self.gains;
        for (i, g) in self.params.iter().enumerate() {
            let (sources, weights) = ctx.graph.incoming(i + 1);
            for a in 0..n {
                let k = i * n + a;
                let (p, v) = (ctx.positions[k], ctx.velocities[k]);
                let mut acc = ctx.path_acceleration[a];
                for (&j, &w) in sources.iter().zip(weights) {
                    let (pj, vj, fj) = if j == 0 {
                        (ctx.path[a], ctx.path_velocity[a], 0.0)
                    } else {
                        let kj = (j - 1) * n + a;
                        (ctx.positions[kj], ctx.velocities[kj], self.offsets[kj])
                    };
                    acc += w * (kp * ((pj - fj) - (p - self.offsets[k])) + kv * (vj - v));
                }
                controls[k] = (acc - g.g1 * p - g.g2 * v) / g.g3;
            }
        }
        Ok(())
    }
}

/// Spectral radius of the comparison law's error monodromy over one period of a
/// periodic schedule (continuous-time error dynamics `ε'' = −k_p H_σ ε − k_v H_σ ε'`
/// per axis, 2N states; a static network is taken over 1 s). Below 1 the tracking
/// errors converge, above 1 they grow.
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration fails.
pub fn error_monodromy_radius(
    network: &Network,
    gains: BaselineGains,
) -> Result<(f64, f64), EigenError> {
    let (graphs, dwell) = match network {
        Network::Static(g) => (std::slice::from_ref(g), 1.0),
        Network::Switching { subgraphs, dwell } => (subgraphs.as_slice(), *dwell),
    };
    let agents = graphs.first().map_or(0, |g| g.agents);
    let size = 2 * agents;
    let mut phi = Mat::<f64>::identity(size, size);
    for g in graphs {
        let (_, h) = g.laplacian_and_leader_matrix();
        let m = Mat::from_fn(size, size, |r, c| match (r < agents, c < agents) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(c - agents == r)),
            (false, true) => -gains.kp * h[(r - agents, c)] * dwell,
            (false, false) => -gains.kv * h[(r - agents, c - agents)] * dwell,
        });
        let m = Mat::from_fn(size, size, |r, c| {
            if r < agents && c >= agents {
                m[(r, c)] * dwell
            } else {
                m[(r, c)]
            }
        });
        phi = expm(m.as_ref()) * &phi;
    }
    let rho = crate::metrics::max_or_nan(eigenvalues(phi.as_ref())?.iter().map(|z| z.norm()));
    Ok((rho, dwell * graphs.len() as f64))
}
