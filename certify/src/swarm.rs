//! The whole sampled-data interconnection at chosen true parameters: a *necessary* check.
//!
//! The certificate proves the parts of the sampled-data scheme separately — the observer
//! error ([`super::network`]), each agent's loop with the pseudo-position error as an
//! input, the estimator disagreement with the sampling residual as an input. The parts
//! are coupled through the sampling residual `δ_i = h v_i(t_k) − (p_i(t_{k+1}) − p_i(t_k))`:
//! the estimator integrates the *sampled* velocity, while the true intersample motion
//! depends on each agent's true γ. This module computes the exact linear sampled-data
//! dynamics of the entire swarm (every agent, its controller and the network) at chosen
//! true parameters over one period of the switching schedule, and checks its spectrum.
//! A point where the spectrum leaves the unit disc refutes convergence at that sample
//! time; all checked points passing is necessary, not sufficient, for the whole box.
//!
//! **Homogeneous dynamics.** The leader path is ≡ 0 and the formation offsets are 0
//! (both enter affinely and do not change the homogeneous part); the observer is exact
//! (`η_i = η_0 = 0`): its error is an exponentially decaying cascade input certified in
//! [`super::network`]. Agent `i` has true parameters `γ_i = γ°_i + w_i`, `w_i` in its box,
//! and the state
//!
//! ```text
//! X_i = col(p_i, v_i, z_i, ζ_i) ∈ R^{2n + n(m+1) + n}     (z_i: axis blocks of m+1 entries).
//! ```
//!
//! At the sample `t_k` let σ be the active subgraph, `a_ij` its weights (row i receives
//! from column j, index 0 the leader, [`Graph::adjacency`]) and `d'_i = Σ_{j≥1} a_ij`.
//! One step of [`coreg_design::discrete`] with `r_i = r_fi = 0` is
//!
//! ```text
//! u_i      = K1 col(ζ_i, v_i) + K2 z_i                                   (held over the step)
//! (p, v)_i ← exact ZOH over h of p' = v, v' = γ1 p + γ2 v + γ3 u         (per axis)
//! z_{i,a}  ← E(h) z_{i,a} + g(h) ζ_{i,a}                                 (ê_i = ζ_i)
//! ζ_i      ← ζ_i + h v_i + μ' φ(μ' d'_i, h) Σ_{j≥1} a_ij (ζ_j − ζ_i − (p_j − p_i))
//! ```
//!
//! with `E, g` from [`transition_matrices`] (`g` the last column of `F`) and
//! `μ' φ = estimator_step_gain(μ', d'_i, h)`. The plant's ZOH is the exponential of the
//! augmented 3×3 block `[[0, h, 0], [γ1 h, γ2 h, γ3 h], [0, 0, 0]]` ([`expm`]). All of
//! this is linear: `X_{k+1} = S_σ X_k`, `S_σ` of size `N (3n + n(m+1))` (60 for the
//! paper). Over one period of the schedule (K subgraphs, dwell τ, `q = τ/h` steps each;
//! τ/h must be an integer to within 1e-9 relative, else the outcome is
//! [`SwarmOutcome::NotCommensurate`]) the monodromy is
//!
//! ```text
//! Φ = S_{K−1}^q ⋯ S_1^q S_0^q,    T = K τ,
//! ```
//!
//! each power by repeated squaring. Step `k` of the period uses subgraph `⌊k/q⌋` (the
//! exact integer form of `⌊t_k/τ⌋ mod K`). A static network has `Φ = S`, `T = h`.
//!
//! **The consensus family (eigenvalue 1, multiplicity n).** For every `c ∈ R^n` the state
//!
//! ```text
//! p_i = −c,  v_i = 0,  ζ_i = 0 (so ζ_i − p_i = c for all i),
//! z_{i,a} = z0_{i,a} e_1  with  K2⁰ z0_i = (γ1_i/γ3_i) c
//! ```
//!
//! (`K2⁰` the n×n block of K2 on the first slot of each axis block) is an equilibrium of
//! every `S_σ`: ê_i = 0 and `E e_1 = e_1` keep z_i, the held input `u_i = K2⁰ z0_i`
//! cancels `γ1 p_i` exactly (`v' = 0`), and every estimator disagreement vanishes. These
//! n states span the right eigenspace `V` of Φ at 1 that the common pseudo-position offset
//! produces; it is built analytically ([`consensus_family`]). Convergence of the formation
//! means every *other* eigenvalue has modulus < 1. They are isolated by Brauer's
//! deflation: with `Q` an orthonormal basis of `V` (`Φ Q = Q`), the spectrum of
//! `Φ − Q Qᵀ` is that of Φ with the n eigenvalues 1 replaced by 0. Nothing else is
//! removed: if 1 had a larger algebraic multiplicity (a Jordan block on the family, or
//! another mode at 1) it would stay in the deflated spectrum and the point fails. The
//! deflation is exact for `Φ Q = Q`; in floating point the residual `‖Φ Q − Q‖_F` is
//! reported ([`SwarmCheck::consensus_residual`]) and bounds the perturbation applied.
//! The largest remaining modulus is ρ, the rate `−ln ρ / T` per second. For the paper
//! scenario a test confirms numerically that Φ has exactly n eigenvalues within 1e-6 of 1
//! (the family) and none other within 1e-3, at h = 0.05 and h = 0.001.
//!
//! **Points.** [`check_swarm`] evaluates deterministic points (see [`SwarmOptions`]): all
//! agents at the same vertex of their own box (8 points), every agent at an independent
//! random vertex, and independent random interior points, seeded. The worst point is
//! reported. [`swarm_sample_time_bound`] finds the largest sample time (from candidates
//! or `h = τ/q`) at which every checked point has ρ < 1: the necessary sample-time bound
//! of the whole interconnection.

use coreg_design::design::{AgentDesign, Design};
use coreg_design::discrete::{estimator_step_gain, transition_matrices};
use coreg_design::linalg::{eigenvalues, expm, EigenError};
use coreg_design::rng::SplitMix64;
use coreg_design::scenario::{Graph, Network};
use faer::Mat;

/// Relative tolerance within which `τ/h` must be an integer.
pub const COMMENSURATE_TOLERANCE: f64 = 1e-9;

/// Which points of the agents' boxes [`check_swarm`] evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SwarmOptions {
    /// Total number of points (at least one is always checked). The first
    /// `min(points, 8)` put every agent at the same
    /// vertex of its box (vertex k in [`coreg_design::scenario::UncertaintyBox::vertices`]
    /// order); of the rest, `⌈r/2⌉` put each agent at an independent random vertex and
    /// `⌊r/2⌋` at an independent uniform interior point.
    pub points: usize,
    /// Seed of the random points (SplitMix64).
    pub seed: u64,
}

impl Default for SwarmOptions {
    /// 64 points (8 common vertices, 28 random vertices, 28 interior points), seed 1477.
    fn default() -> Self {
        Self {
            points: 64,
            seed: 1477,
        }
    }
}

/// Why the swarm check could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SwarmError {
    /// An eigenvalue iteration did not converge.
    #[error("swarm monodromy: {0}")]
    Eigen(#[from] EigenError),
    /// The sample time is not finite and positive.
    #[error("sample time must be finite and > 0, got {sample_time}")]
    InvalidSampleTime {
        /// The rejected sample time.
        sample_time: f64,
    },
    /// The point does not give one deviation per agent.
    #[error("a point needs one deviation per agent: {expected} agents, got {got}")]
    PointSize {
        /// Number of agents of the design.
        expected: usize,
        /// Number of deviations given.
        got: usize,
    },
    /// The network's subgraphs are not over the design's agents (or there are none).
    #[error("the network has {network} agents (or no subgraph), the design {design}")]
    NetworkSize {
        /// Agents of the network (0 when it has no subgraph).
        network: usize,
        /// Agents of the design.
        design: usize,
    },
    /// The agent cannot hold a common offset at rest (`γ3 = 0` with `γ1 ≠ 0`, or the
    /// first-slot block of K2 is singular), so the consensus family does not exist.
    #[error(
        "agent {agent}: no consensus equilibrium family at this point (γ3 = 0 or K2⁰ singular)"
    )]
    NoConsensusFamily {
        /// Agent number, 1-based.
        agent: usize,
    },
    /// `h = τ/q` scanning needs a dwell time, and a static network has none.
    #[error("scanning h = τ/q needs a switching network")]
    NoDwell,
    /// The swarm's dense monodromy would exceed the resource budget
    /// ([`super::budget::swarm_fits`]); the check is skipped.
    #[error("{0}")]
    TooLarge(super::budget::BudgetExceeded),
}

/// The figures of one swarm check at one sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct SwarmCheck {
    /// Sample time h, seconds.
    pub sample_time: f64,
    /// Period T of the monodromy, seconds (`K τ`, or h for a static network).
    pub period: f64,
    /// Samples per period (`K τ/h`, or 1).
    pub steps_per_period: usize,
    /// Largest modulus of the monodromy spectrum over the checked points, the n
    /// consensus eigenvalues excluded (∞ if a monodromy overflowed).
    pub worst_spectral_radius: f64,
    /// `−ln ρ / T`, 1/s (negative if some point diverges).
    pub rate_per_second: f64,
    /// The per-agent deviations `w_i` at the worst point.
    pub worst_point: Vec<[f64; 3]>,
    /// Number of points checked.
    pub points_checked: usize,
    /// Number of eigenvalues excluded at every point (the consensus family, n).
    pub consensus_modes: usize,
    /// Largest `‖Φ Q − Q‖_F` over the points (Q the orthonormal consensus basis): how far
    /// from exact the deflation was.
    pub consensus_residual: f64,
}

impl SwarmCheck {
    /// Whether every checked point contracts (`ρ < 1`).
    pub fn converges(&self) -> bool {
        self.worst_spectral_radius < 1.0
    }
}

/// Result of [`check_swarm`].
#[derive(Debug, Clone, PartialEq)]
pub enum SwarmOutcome {
    /// The points were checked.
    Checked(SwarmCheck),
    /// The dwell time is not an integer multiple of the sample time (relative
    /// [`COMMENSURATE_TOLERANCE`]): the sampled schedule is not periodic with the
    /// switching period, and no monodromy over it exists.
    NotCommensurate {
        /// Dwell time τ, seconds.
        dwell: f64,
        /// Sample time h, seconds.
        sample_time: f64,
    },
}

/// The sample times [`swarm_sample_time_bound`] tries.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleTimeSearch {
    /// These sample times (non-finite or non-positive ones are ignored), tried largest
    /// first.
    Candidates(Vec<f64>),
    /// `h = τ/q` for `q = 1, 2, …, max_divisor` (switching networks only).
    DwellDivisors {
        /// Largest divisor q tried.
        max_divisor: usize,
    },
}

/// Result of [`swarm_sample_time_bound`].
#[derive(Debug, Clone, PartialEq)]
pub struct SwarmBound {
    /// The largest tried sample time at which every checked point has ρ < 1 (`None` if
    /// no tried sample time passed).
    pub sample_time: Option<f64>,
    /// The check at that sample time.
    pub check: Option<SwarmCheck>,
    /// The larger sample times tried, which failed, largest first.
    pub failed: Vec<SwarmCheck>,
    /// Candidates skipped because τ/h is not an integer.
    pub not_commensurate: Vec<f64>,
}

/// Per-agent constants of one step that do not depend on the subgraph.
struct AgentStep {
    /// ZOH transition of `(p, v)` per axis.
    ad: [[f64; 2]; 2],
    /// ZOH input response of `(p, v)` per axis.
    bd: [f64; 2],
}

/// Offsets of the parts of one agent's state block.
#[derive(Clone, Copy)]
struct Layout {
    n: usize,
    k: usize,
}

impl Layout {
    fn new(design: &Design) -> Self {
        Self {
            n: design.dimension,
            k: design.order + 1,
        }
    }
    /// Size of one agent's block, `3n + n(m+1)`.
    fn size(self) -> usize {
        3 * self.n + self.n * self.k
    }
    fn p(self, a: usize) -> usize {
        a
    }
    fn v(self, a: usize) -> usize {
        self.n + a
    }
    fn z(self, a: usize, r: usize) -> usize {
        2 * self.n + a * self.k + r
    }
    fn zeta(self, a: usize) -> usize {
        2 * self.n + self.n * self.k + a
    }
}

fn check_sample_time(h: f64) -> Result<(), SwarmError> {
    if h.is_finite() && h > 0.0 {
        Ok(())
    } else {
        Err(SwarmError::InvalidSampleTime { sample_time: h })
    }
}

fn check_point(design: &Design, w: &[[f64; 3]]) -> Result<(), SwarmError> {
    if w.len() == design.agents.len() {
        Ok(())
    } else {
        Err(SwarmError::PointSize {
            expected: design.agents.len(),
            got: w.len(),
        })
    }
}

fn check_network(design: &Design, network: &Network) -> Result<(), SwarmError> {
    let subgraphs = network.subgraphs();
    let agents = design.agents.len();
    if subgraphs.is_empty() || subgraphs.iter().any(|g| g.agents != agents) {
        return Err(SwarmError::NetworkSize {
            network: subgraphs.first().map_or(0, |g| g.agents),
            design: agents,
        });
    }
    Ok(())
}

/// Exact ZOH of `p' = v, v' = γ1 p + γ2 v + γ3 u` over h.
fn agent_step(agent: &AgentDesign, w: [f64; 3], h: f64) -> AgentStep {
    let g = agent.nominal.perturbed(w);
    let big = Mat::from_fn(3, 3, |i, j| match (i, j) {
        (0, 1) => h,
        (1, 0) => g.g1 * h,
        (1, 1) => g.g2 * h,
        (1, 2) => g.g3 * h,
        _ => 0.0,
    });
    let e = expm(big.as_ref());
    AgentStep {
        ad: [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]],
        bd: [e[(0, 2)], e[(1, 2)]],
    }
}

/// The one-step matrix `S_σ` of the whole swarm (module docs) for the subgraph `graph`,
/// the per-agent deviations `w` (agent 1 first) and the sample time `h`.
///
/// Agent i's block starts at `i·(3n + n(m+1))` and holds `p, v, z, ζ` in that order
/// (z as n axis blocks of m+1 entries).
///
/// # Errors
/// [`SwarmError::InvalidSampleTime`], [`SwarmError::PointSize`] or
/// [`SwarmError::NetworkSize`] for inputs that do not fit the design.
pub fn swarm_step_matrix(
    design: &Design,
    graph: &Graph,
    w: &[[f64; 3]],
    h: f64,
) -> Result<Mat<f64>, SwarmError> {
    check_sample_time(h)?;
    check_point(design, w)?;
    if graph.agents != design.agents.len() {
        return Err(SwarmError::NetworkSize {
            network: graph.agents,
            design: design.agents.len(),
        });
    }
    let steps: Vec<AgentStep> = design
        .agents
        .iter()
        .zip(w)
        .map(|(a, &wi)| agent_step(a, wi, h))
        .collect();
    Ok(step_matrix(design, graph, &steps, h))
}

fn step_matrix(design: &Design, graph: &Graph, steps: &[AgentStep], h: f64) -> Mat<f64> {
    let lay = Layout::new(design);
    let (n, k, s) = (lay.n, lay.k, lay.size());
    let agents = design.agents.len();
    let (e, f) = transition_matrices(design.order, h);
    let adj = graph.adjacency();
    let mut out = Mat::<f64>::zeros(agents * s, agents * s);
    for (i, (agent, st)) in design.agents.iter().zip(steps).enumerate() {
        let o = i * s;
        let k1 = agent.state_gain();
        let k2 = agent.compensator_gain();
        // u_a as a row over the agent's own block: K1 col(ζ, v) + K2 z.
        let u_row = |a: usize, col: &mut Vec<(usize, f64)>| {
            col.clear();
            for b in 0..n {
                col.push((lay.zeta(b), k1[(a, b)]));
                col.push((lay.v(b), k1[(a, n + b)]));
            }
            for b in 0..n {
                for r in 0..k {
                    col.push((lay.z(b, r), k2[(a, b * k + r)]));
                }
            }
        };
        let mut u = Vec::with_capacity(2 * n + n * k);
        for a in 0..n {
            u_row(a, &mut u);
            for (row, x) in [(lay.p(a), 0usize), (lay.v(a), 1usize)] {
                out[(o + row, o + lay.p(a))] += st.ad[x][0];
                out[(o + row, o + lay.v(a))] += st.ad[x][1];
                for &(c, kc) in &u {
                    out[(o + row, o + c)] += st.bd[x] * kc;
                }
            }
            for r in 0..k {
                for c in r..k {
                    out[(o + lay.z(a, r), o + lay.z(a, c))] = e[r][c];
                }
                out[(o + lay.z(a, r), o + lay.zeta(a))] += f[r][k - 1];
            }
        }
        let degree: f64 = (1..=agents)
            .filter(|&j| j != i + 1)
            .map(|j| adj[(i + 1, j)])
            .sum();
        let gain = estimator_step_gain(design.estimator_mu, degree, h);
        for a in 0..n {
            let row = o + lay.zeta(a);
            out[(row, row)] += 1.0 - gain * degree;
            out[(row, o + lay.v(a))] += h;
            out[(row, o + lay.p(a))] += gain * degree;
            for j in (0..agents).filter(|&j| j != i) {
                let aij = adj[(i + 1, j + 1)];
                if aij != 0.0 {
                    out[(row, j * s + lay.zeta(a))] += gain * aij;
                    out[(row, j * s + lay.p(a))] -= gain * aij;
                }
            }
        }
    }
    out
}

/// `a^q` by repeated squaring (`q ≥ 1`).
fn power(a: &Mat<f64>, mut q: usize) -> Mat<f64> {
    let mut base = a.clone();
    let mut acc: Option<Mat<f64>> = None;
    loop {
        if q & 1 == 1 {
            acc = Some(match acc {
                None => base.clone(),
                Some(x) => &base * &x,
            });
        }
        q >>= 1;
        if q == 0 {
            break;
        }
        base = &base * &base;
    }
    acc.unwrap_or_else(|| Mat::identity(a.nrows(), a.ncols()))
}

/// The schedule at h: the subgraphs of one period, steps per subgraph and the period;
/// `None` if τ/h is not an integer.
fn schedule(network: &Network, h: f64) -> Option<(Vec<&Graph>, usize, f64)> {
    match network {
        Network::Static(g) => Some((vec![g], 1, h)),
        Network::Switching { subgraphs, dwell } => {
            let q = dwell / h;
            let qr = q.round();
            if !(qr >= 1.0 && (q - qr).abs() <= COMMENSURATE_TOLERANCE * qr) {
                return None;
            }
            // qr is a finite integer ≥ 1 here; f64 → usize saturates for huge values.
            Some((
                subgraphs.iter().collect(),
                qr as usize,
                dwell * subgraphs.len() as f64,
            ))
        }
    }
}

/// The period monodromy `Φ` of the whole swarm at the deviations `w` and sample time
/// `h` (module docs); `None` if the dwell time is not an integer multiple of h.
///
/// # Errors
/// [`SwarmError::InvalidSampleTime`], [`SwarmError::PointSize`] or
/// [`SwarmError::NetworkSize`] for inputs that do not fit the design.
pub fn swarm_monodromy(
    design: &Design,
    network: &Network,
    w: &[[f64; 3]],
    h: f64,
) -> Result<Option<Mat<f64>>, SwarmError> {
    check_sample_time(h)?;
    check_point(design, w)?;
    check_network(design, network)?;
    let Some((graphs, q, _)) = schedule(network, h) else {
        return Ok(None);
    };
    Ok(Some(monodromy(design, &graphs, q, w, h)))
}

fn monodromy(design: &Design, graphs: &[&Graph], q: usize, w: &[[f64; 3]], h: f64) -> Mat<f64> {
    let steps: Vec<AgentStep> = design
        .agents
        .iter()
        .zip(w)
        .map(|(a, &wi)| agent_step(a, wi, h))
        .collect();
    let mut phi: Option<Mat<f64>> = None;
    for g in graphs {
        let block = power(&step_matrix(design, g, &steps, h), q);
        phi = Some(match phi {
            None => block,
            Some(p) => &block * &p,
        });
    }
    let size = design.agents.len() * Layout::new(design).size();
    phi.unwrap_or_else(|| Mat::identity(size, size))
}

/// Solves the n×n system `m x = b` by Gaussian elimination with partial pivoting;
/// `None` if a pivot is below `n·ε·max|m|` (numerically singular) or the result is not
/// finite.
fn solve_small(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    let scale = m.iter().flatten().fold(0.0f64, |acc, x| acc.max(x.abs()));
    let tiny = n as f64 * f64::EPSILON * scale;
    for col in 0..n {
        let piv = (col..n).max_by(|&x, &y| m[x][col].abs().total_cmp(&m[y][col].abs()))?;
        let pivot = m[piv][col].abs();
        if pivot.is_nan() || pivot <= tiny {
            return None;
        }
        m.swap(col, piv);
        b.swap(col, piv);
        let (upper, lower) = m.split_at_mut(col + 1);
        let pivot_row = &upper[col];
        let b_col = b[col];
        for (row, br) in lower.iter_mut().zip(&mut b[col + 1..]) {
            let factor = row[col] / pivot_row[col];
            for (x, y) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= factor * y;
            }
            *br -= factor * b_col;
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let acc: f64 = (r + 1..n).map(|c| m[r][c] * x[c]).sum();
        x[r] = (b[r] - acc) / m[r][r];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The consensus family at the deviations `w` (module docs): the `N(3n + n(m+1)) × n`
/// matrix whose column `a` is the equilibrium with common pseudo-position offset
/// `c = e_a` (`p_i = −e_a`, `v_i = 0`, `ζ_i = 0`, `z_i` holding the input that cancels
/// `γ1_i p_i`).
///
/// # Errors
/// [`SwarmError::PointSize`] for a wrong number of deviations;
/// [`SwarmError::NoConsensusFamily`] if an agent cannot hold the offset at rest.
pub fn consensus_family(design: &Design, w: &[[f64; 3]]) -> Result<Mat<f64>, SwarmError> {
    check_point(design, w)?;
    let lay = Layout::new(design);
    let (n, k, s) = (lay.n, lay.k, lay.size());
    let agents = design.agents.len();
    let mut v = Mat::<f64>::zeros(agents * s, n);
    for (i, (agent, &wi)) in design.agents.iter().zip(w).enumerate() {
        let g = agent.nominal.perturbed(wi);
        let k2 = agent.compensator_gain();
        let k2_first: Vec<Vec<f64>> = (0..n)
            .map(|a| (0..n).map(|b| k2[(a, b * k)]).collect())
            .collect();
        for c in 0..n {
            let o = i * s;
            v[(o + lay.p(c), c)] = -1.0;
            if g.g1 == 0.0 {
                continue;
            }
            let ratio = g.g1 / g.g3;
            if !ratio.is_finite() {
                return Err(SwarmError::NoConsensusFamily { agent: agent.agent });
            }
            let rhs: Vec<f64> = (0..n).map(|a| if a == c { ratio } else { 0.0 }).collect();
            let z0 = solve_small(k2_first.clone(), rhs)
                .ok_or(SwarmError::NoConsensusFamily { agent: agent.agent })?;
            for (b, zb) in z0.into_iter().enumerate() {
                v[(o + lay.z(b, 0), c)] = zb;
            }
        }
    }
    Ok(v)
}

/// Orthonormal basis of the columns of `v` (modified Gram–Schmidt, twice).
fn orthonormalize(v: &Mat<f64>) -> Mat<f64> {
    let mut q = v.clone();
    for c in 0..q.ncols() {
        for _ in 0..2 {
            for p in 0..c {
                let dot: f64 = (0..q.nrows()).map(|r| q[(r, p)] * q[(r, c)]).sum();
                for r in 0..q.nrows() {
                    q[(r, c)] -= dot * q[(r, p)];
                }
            }
        }
        let norm = (0..q.nrows())
            .map(|r| q[(r, c)] * q[(r, c)])
            .sum::<f64>()
            .sqrt();
        if norm > 0.0 {
            for r in 0..q.nrows() {
                q[(r, c)] /= norm;
            }
        }
    }
    q
}

/// ρ (consensus modes excluded) and the deflation residual of one monodromy.
fn deflated_radius(phi: &Mat<f64>, family: &Mat<f64>) -> Result<(f64, f64), EigenError> {
    if !phi.as_ref().is_all_finite() {
        return Ok((f64::INFINITY, f64::INFINITY));
    }
    let q = orthonormalize(family);
    let phi_q = phi * &q;
    let residual = (&phi_q - &q).norm_l2();
    let deflated = phi - &q * q.transpose();
    let rho = eigenvalues(deflated.as_ref())?
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    Ok((if rho.is_nan() { f64::INFINITY } else { rho }, residual))
}

/// The points [`check_swarm`] evaluates, in order (see [`SwarmOptions`]).
pub fn swarm_points(design: &Design, opts: &SwarmOptions) -> Vec<Vec<[f64; 3]>> {
    let mut rng = SplitMix64(opts.seed);
    let total = opts.points.max(1);
    let common = total.min(8);
    let rest = total - common;
    let random_vertices = rest.div_ceil(2);
    let mut points: Vec<Vec<[f64; 3]>> = (0..common)
        .map(|v| {
            design
                .agents
                .iter()
                .map(|a| a.uncertainty.vertices()[v])
                .collect()
        })
        .collect();
    for _ in 0..random_vertices {
        points.push(
            design
                .agents
                .iter()
                .map(|a| a.uncertainty.vertices()[(rng.next_u64() >> 61) as usize])
                .collect(),
        );
    }
    for _ in 0..rest - random_vertices {
        points.push(
            design
                .agents
                .iter()
                .map(|a| {
                    let iv = a.uncertainty.intervals();
                    std::array::from_fn(|j| iv[j].lo + (iv[j].hi - iv[j].lo) * rng.uniform())
                })
                .collect(),
        );
    }
    points
}

/// Checks the whole swarm at sample time `h` over the points of `opts` (module docs).
///
/// # Errors
/// [`SwarmError`] for a sample time that is not finite and positive, a network that does
/// not fit the design, an agent without a consensus family, or a failed eigenvalue
/// iteration. A diverging point is a result (`ρ ≥ 1`), not an error.
pub fn check_swarm(
    design: &Design,
    network: &Network,
    h: f64,
    opts: &SwarmOptions,
) -> Result<SwarmOutcome, SwarmError> {
    check_sample_time(h)?;
    check_network(design, network)?;
    super::budget::swarm_fits(&super::budget::CertifySizes::of(
        design,
        network,
        &super::sampled::SampledOptions::default(),
        opts,
    ))
    .map_err(SwarmError::TooLarge)?;
    let Some((graphs, q, period)) = schedule(network, h) else {
        let dwell = match network {
            Network::Switching { dwell, .. } => *dwell,
            Network::Static(_) => h,
        };
        return Ok(SwarmOutcome::NotCommensurate {
            dwell,
            sample_time: h,
        });
    };
    let mut worst = f64::NEG_INFINITY;
    let mut worst_point = Vec::new();
    let mut residual = 0.0f64;
    let points = swarm_points(design, opts);
    for w in &points {
        let phi = monodromy(design, &graphs, q, w, h);
        let family = consensus_family(design, w)?;
        let (rho, res) = deflated_radius(&phi, &family)?;
        residual = residual.max(res);
        if rho > worst {
            worst = rho;
            worst_point = w.clone();
        }
    }
    Ok(SwarmOutcome::Checked(SwarmCheck {
        sample_time: h,
        period,
        steps_per_period: q.saturating_mul(graphs.len()),
        worst_spectral_radius: worst.max(0.0),
        rate_per_second: -worst.max(0.0).ln() / period,
        worst_point,
        points_checked: points.len(),
        consensus_modes: design.dimension,
        consensus_residual: residual,
    }))
}

/// The largest sample time of `search` at which every point of `opts` has ρ < 1: the
/// necessary sample-time bound of the whole interconnection (module docs). Candidates
/// are tried largest first and the search stops at the first that passes; stability in h
/// need not be monotone, so smaller sample times are not claimed.
///
/// # Errors
/// As [`check_swarm`]; [`SwarmError::NoDwell`] for [`SampleTimeSearch::DwellDivisors`]
/// on a static network.
pub fn swarm_sample_time_bound(
    design: &Design,
    network: &Network,
    search: &SampleTimeSearch,
    opts: &SwarmOptions,
) -> Result<SwarmBound, SwarmError> {
    let candidates: Vec<f64> = match search {
        SampleTimeSearch::Candidates(list) => {
            let mut c: Vec<f64> = list
                .iter()
                .copied()
                .filter(|h| h.is_finite() && *h > 0.0)
                .collect();
            c.sort_by(|a, b| b.total_cmp(a));
            c.dedup();
            c
        }
        SampleTimeSearch::DwellDivisors { max_divisor } => match network {
            Network::Switching { dwell, .. } => {
                (1..=*max_divisor).map(|q| dwell / q as f64).collect()
            }
            Network::Static(_) => return Err(SwarmError::NoDwell),
        },
    };
    let mut bound = SwarmBound {
        sample_time: None,
        check: None,
        failed: Vec::new(),
        not_commensurate: Vec::new(),
    };
    for h in candidates {
        match check_swarm(design, network, h, opts)? {
            SwarmOutcome::NotCommensurate { .. } => bound.not_commensurate.push(h),
            SwarmOutcome::Checked(c) if c.converges() => {
                bound.sample_time = Some(h);
                bound.check = Some(c);
                break;
            }
            SwarmOutcome::Checked(c) => bound.failed.push(c),
        }
    }
    Ok(bound)
}

#[cfg(test)]
mod tests;
