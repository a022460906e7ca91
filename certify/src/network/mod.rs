//! Network certification (docs/model.md §M3, §M8 and the error dynamics after eqs. 12 and 15).
//!
//! **Assumptions.** On the union of the schedule's subgraphs (for a periodic schedule,
//! the union over one period is the union over every window of one period):
//! - Assumption 1: every agent is reachable from the leader (node 0) along directed
//!   edges `from → to`;
//! - Assumption 2: every agent–agent link is undirected (in each subgraph, `a_ij = a_ji`
//!   among agents) and the agents-only union is connected.
//!
//! **Error dynamics.** Everything is `I_n ⊗ ·` over the axes, so one axis suffices: the
//! observer error `η̃_i = η_i − η_0` has `k = m+1` states per agent, the estimator error
//! `ζ̃ = ζ − p` one. With σ the subgraph active at the sample (a switch instant belongs
//! to the subgraph that starts there), `d_i = Σ_{j=0..N} a_ij` (leader included),
//! `d'_i = Σ_{j=1..N} a_ij` and π = e_1ᵀ:
//!
//! ```text
//! discrete law at step h (what the generated controllers execute, coreg_design::discrete):
//!   η̃_{i,k+1} = E(h) η̃_{i,k} + q_i Σ_{j≥1} a_ij π(η̃_j − η̃_i) − q_i a_i0 π η̃_i,
//!               q_i = observer_step_injection(ℓ, μ, d_i, h),  E(h) = e^{ξh}
//!   ζ̃_{k+1}   = (I − diag(g_i) L_σ) ζ̃_k,   g_i = estimator_step_gain(μ', d'_i, h)
//! continuous law (the h → 0 reference):
//!   η̃' = (I_N ⊗ ξ − μ H_σ ⊗ ℓπ) η̃,        ζ̃' = −μ' L_σ ζ̃
//! ```
//!
//! **Monodromy.** Over one period (K subgraphs × dwell τ) the discrete monodromy is
//! `Φ_h = S_K^q ⋯ S_1^q` with `q = τ/h`, which must be an integer (relative tolerance
//! [`NetworkOptions::commensurate_tolerance`], as the simulator's schedule): otherwise
//! the sampled schedule is aperiodic and the outcome is [`DiscreteOutcome::NotCommensurate`]
//! (a NOT CERTIFIED verdict, not an error). The continuous monodromy is
//! `Φ = e^{M_K τ} ⋯ e^{M_1 τ}`. A static network has one step, period h (discrete), or a
//! nominal period of 1 s (continuous). Rates are per second: `−ln ρ / T`.
//!
//! **Structure.** A subgraph couples only the agents of one of its components (the
//! leader is an input, its error being 0), so each transition `S_k^q` (or `e^{M_k τ}`) is
//! block-diagonal over the components of subgraph k: it is computed per component
//! (small dense blocks, binary powering) and stored sparse; Φ is a product of K sparse
//! matrices.
//!
//! **Radius.** For at most [`NetworkOptions::exact_max_states`] states the eigenvalues
//! of the dense Φ are computed ([`RadiusMethod::ExactDense`]). Otherwise a rigorous upper
//! bound is used ([`RadiusMethod::NormBound`]): `ρ(Φ) ≤ ‖Φ^p‖_∞^{1/p}` for every p, with
//! `Φ^p` formed by repeated squaring in sparse form while the bound improves and the
//! product fits [`NetworkOptions::max_nonzeros`] / [`NetworkOptions::max_work`]. Every
//! product carries a bound on its rounding error in ∞-norm (`γ_w ‖A‖‖B‖` per product,
//! propagated; `γ_w = w u/(1 − w u)`), added to `‖Φ^p‖` before the root, and norms and
//! roots are rounded up: the figure is an upper bound on the radius of the step matrices
//! as stored in f64 (the matrices the controllers apply; for the continuous reference
//! the per-component exponentials are taken as given). `Φ^p` is rescaled by exact
//! powers of two after each squaring, so it neither under- nor overflows. A lower bound
//! comes from the trace, `|tr Φ^p| ≤ n ρ^p`.
//!
//! **Consensus mode.** Every estimator step has unit row sums, so `Φ 1 = 1`. By Brauer's
//! theorem, for any v with `vᵀ1 = 1` the eigenvalues of `Φ − 1vᵀ` are `{0}` and the other
//! eigenvalues of Φ (with multiplicity); the disagreement radius ρ₂ is the radius of
//! `Φ − 1vᵀ` (exact: v = 1/N; bound: Brauer applied to `Φ^p`, v the mean row of `Φ^p`).
//! An agent never linked to anyone keeps a second eigenvalue 1, which this detects; in
//! addition the estimator claim fails by name when the agents' union is disconnected, and
//! the observer claim when agents are not reachable from the leader.
//!
//! **Margin.** A part is certified only with `ρ ≤ 1 − δ`, `δ = 1 − e^{−r_min T}`,
//! i.e. a certified rate of at least `r_min` ([`NetworkOptions::min_rate`]).

mod monodromy;
mod radius;
mod sparse;
#[cfg(test)]
mod tests;

use super::Verdict;
use coreg_design::design::Design;
use coreg_design::linalg::EigenError;
use coreg_design::scenario::{Graph, Network};
use monodromy::{period_monodromy, Law};
use radius::{radius, RadiusLimits};

/// How a spectral radius figure was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RadiusMethod {
    /// Eigenvalues of the dense monodromy (small sizes).
    ExactDense,
    /// The rigorous bound `(‖Φ^p‖_∞ + allowance)^{1/p}` at this power p.
    NormBound {
        /// The power p (a power of two).
        power: usize,
    },
}

/// A spectral radius: certified upper bound, lower bound, method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiusFigure {
    /// Upper bound on ρ (equal to the computed ρ for [`RadiusMethod::ExactDense`]).
    pub upper: f64,
    /// Lower bound on ρ (trace bound; the computed ρ when exact).
    pub lower: f64,
    /// How it was obtained.
    pub method: RadiusMethod,
    /// The rounding allowance added to the computed `‖Φ^p‖_∞` before the root, relative
    /// to it (0 when exact).
    pub allowance: f64,
}

/// One Floquet (monodromy) result.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// Spectral radius of the monodromy over one period (excluding the consensus mode
    /// for the estimator): exact, or a rigorous upper bound, see `radius.method`.
    pub spectral_radius: f64,
    /// The period, seconds.
    pub period: f64,
    /// Implied exponential convergence rate `−ln ρ / T`, 1/s (negative if diverging);
    /// a lower bound on the true rate when ρ is an upper bound.
    pub rate_per_second: f64,
    /// The radius with its bounds and method.
    pub radius: RadiusFigure,
}

impl Floquet {
    fn new(radius: RadiusFigure, period: f64) -> Self {
        Self {
            spectral_radius: radius.upper,
            period,
            rate_per_second: -radius.upper.ln() / period,
            radius,
        }
    }

    /// Whether the error dynamics contract over a period (`ρ < 1`).
    pub fn converges(&self) -> bool {
        self.spectral_radius < 1.0
    }
}

/// Which error dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// Observer error η̃ (m+1 states per agent and axis).
    Observer,
    /// Pseudo-position estimator disagreement ζ̃ (one state per agent and axis,
    /// consensus mode excluded).
    Estimator,
}

impl Part {
    /// `observer` or `estimator`.
    pub fn as_str(self) -> &'static str {
        match self {
            Part::Observer => "observer",
            Part::Estimator => "estimator",
        }
    }
}

/// Settings of the network certificate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NetworkOptions {
    /// Sample time h of the discrete law, seconds.
    pub sample_time: f64,
    /// Required minimum convergence rate r_min, 1/s (`δ = 1 − e^{−r_min T}`).
    pub min_rate: f64,
    /// Relative tolerance for `τ/h` to count as an integer.
    pub commensurate_tolerance: f64,
    /// Largest state count for which the dense eigenvalues are computed.
    pub exact_max_states: usize,
    /// Largest number of stored entries of `Φ^p` in the sparse bound.
    pub max_nonzeros: usize,
    /// Largest number of multiply-adds of one squaring in the sparse bound.
    pub max_work: usize,
    /// Largest power p of the sparse bound.
    pub max_power: usize,
}

impl NetworkOptions {
    /// Default minimum rate r_min, 1/s.
    pub const DEFAULT_MIN_RATE: f64 = 0.01;

    /// Defaults at the sample time `h`: r_min = 0.01 1/s, tolerance 1e-9, exact up to
    /// 400 states, at most 1.5e6 entries and 5e7 multiply-adds per squaring, p ≤ 2^20.
    pub fn at_sample_time(h: f64) -> Self {
        Self {
            sample_time: h,
            min_rate: Self::DEFAULT_MIN_RATE,
            commensurate_tolerance: 1e-9,
            exact_max_states: 400,
            max_nonzeros: 1_500_000,
            max_work: 50_000_000,
            max_power: 1 << 20,
        }
    }

    /// Defaults at the design's sample time.
    pub fn for_design(design: &Design) -> Self {
        Self::at_sample_time(design.sample_time)
    }

    fn limits(&self) -> RadiusLimits {
        RadiusLimits {
            exact_max_states: self.exact_max_states,
            max_nonzeros: self.max_nonzeros,
            max_work: self.max_work,
            max_power: self.max_power.max(1),
        }
    }
}

/// The discrete monodromy at one sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscreteFloquet {
    /// h, seconds.
    pub sample_time: f64,
    /// Samples per dwell, `q = τ/h` (1 for a static network).
    pub steps_per_dwell: usize,
    /// Radius, period `K q h` (h for a static network) and rate.
    pub floquet: Floquet,
}

/// The discrete monodromy, or why the sampled schedule has none.
#[derive(Debug, Clone, PartialEq)]
pub enum DiscreteOutcome {
    /// `τ/h` is an integer: the monodromy and its radius.
    Monodromy(DiscreteFloquet),
    /// `τ/h` is not an integer: the sampled schedule is aperiodic.
    NotCommensurate {
        /// Dwell τ, seconds.
        dwell: f64,
        /// Sample time h, seconds.
        sample_time: f64,
        /// `τ/h`.
        ratio: f64,
    },
    /// h is not a positive finite number.
    InvalidSampleTime {
        /// The sample time given.
        sample_time: f64,
    },
}

impl DiscreteOutcome {
    /// The monodromy result, if there is one.
    pub fn floquet(&self) -> Option<&DiscreteFloquet> {
        match self {
            DiscreteOutcome::Monodromy(f) => Some(f),
            _ => None,
        }
    }
}

/// The margin a radius must meet: `ρ ≤ 1 − δ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    /// r_min, 1/s.
    pub min_rate: f64,
    /// The period T it applies to, seconds.
    pub period: f64,
    /// `δ = 1 − e^{−r_min T}`.
    pub delta: f64,
}

impl Margin {
    /// The margin for rate `min_rate` over `period`.
    pub fn new(min_rate: f64, period: f64) -> Self {
        Self {
            min_rate,
            period,
            delta: -(-min_rate * period).exp_m1(),
        }
    }

    /// `1 − δ = e^{−r_min T}`, the largest admissible radius.
    pub fn max_radius(&self) -> f64 {
        (-self.min_rate * self.period).exp()
    }
}

/// Why a part passed or failed.
#[derive(Debug, Clone, PartialEq)]
pub enum PartOutcome {
    /// The certified radius meets the margin.
    Met,
    /// The certified radius (exact, or the upper bound) exceeds `1 − δ`: the certified
    /// rate is below r_min. `refuted` when the true radius provably exceeds `1 − δ`
    /// (exact computation, or the trace lower bound above it).
    BelowMinimum {
        /// Whether the failure is proved (not only unproved success).
        refuted: bool,
    },
    /// Observer: these agents (1-based) are not reachable from the leader.
    Unreachable {
        /// The agents.
        agents: Vec<usize>,
    },
    /// Estimator: the agents' union is disconnected (N > 1).
    Disconnected {
        /// Agents (1-based) forming a component of their own.
        isolated: Vec<usize>,
        /// All components (1-based, sorted).
        components: Vec<Vec<usize>>,
    },
    /// `τ/h` is not an integer, or h is invalid: no monodromy at h.
    NoMonodromy,
}

/// The certificate of one part (observer or estimator) at the options' sample time.
#[derive(Debug, Clone, PartialEq)]
pub struct PartCertificate {
    /// Which part.
    pub part: Part,
    /// The continuous-time reference monodromy.
    pub continuous: Floquet,
    /// The discrete monodromy at h.
    pub discrete: DiscreteOutcome,
    /// The margin over the discrete period (None without a monodromy).
    pub margin: Option<Margin>,
    /// The decision.
    pub outcome: PartOutcome,
}

impl PartCertificate {
    /// Pass (margin met), Fail (below the minimum rate, unreachable or disconnected
    /// agents), NotCertified (no discrete monodromy at h).
    ///
    /// The claim is "the error converges at a *certified* rate ≥ r_min", so a radius
    /// bound above `1 − δ` fails it even when the true radius is not proved to exceed
    /// `1 − δ` ([`PartOutcome::BelowMinimum`] with `refuted == false`, e.g. the
    /// 1,000-agent ring, whose ρ ≈ 1 − 1e-6 no affordable power p can certify); a caller
    /// wanting the strict refuted/unproved distinction reads `refuted`.
    pub fn verdict(&self) -> Verdict {
        match self.outcome {
            PartOutcome::Met => Verdict::Pass,
            PartOutcome::NoMonodromy => Verdict::NotCertified,
            _ => Verdict::Fail,
        }
    }
}

/// A directed agent–agent link whose reverse is missing or has another weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectedLink {
    /// Subgraph index (0-based).
    pub subgraph: usize,
    /// Sending agent.
    pub from: usize,
    /// Receiving agent.
    pub to: usize,
}

/// Everything certified about the network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkReport {
    /// Agents (1-based) not reachable from the leader in the union (Assumption 1).
    pub unreachable_agents: Vec<usize>,
    /// Agent–agent links that are not undirected (Assumption 2).
    pub directed_links: Vec<DirectedLink>,
    /// Connected components of the agents-only union (Assumption 2 needs exactly one).
    pub agent_components: Vec<Vec<usize>>,
    /// Observer error monodromy, continuous-time reference (per axis, N(m+1) states).
    pub observer: Floquet,
    /// Estimator disagreement monodromy, continuous-time reference (per axis, N states,
    /// consensus mode excluded).
    pub estimator: Floquet,
    /// The options the discrete certificates were computed with.
    pub options: NetworkOptions,
    /// Observer: discrete monodromy at h, margin and decision.
    pub observer_certificate: PartCertificate,
    /// Estimator: discrete monodromy at h, margin and decision.
    pub estimator_certificate: PartCertificate,
}

impl NetworkReport {
    /// Assumption 1 holds.
    pub fn assumption_1(&self) -> bool {
        self.unreachable_agents.is_empty()
    }

    /// Assumption 2 holds.
    pub fn assumption_2(&self) -> bool {
        self.directed_links.is_empty() && self.agent_components.len() == 1
    }
}

/// Agents not reachable from node 0 along directed edges of `g`.
pub fn unreachable_from_leader(g: &Graph) -> Vec<usize> {
    let mut seen = vec![false; g.agents + 1];
    seen[0] = true;
    let mut stack = vec![0usize];
    while let Some(u) = stack.pop() {
        for e in g.edges.iter().filter(|e| e.from == u) {
            if !seen[e.to] {
                seen[e.to] = true;
                stack.push(e.to);
            }
        }
    }
    (1..=g.agents).filter(|&i| !seen[i]).collect()
}

/// Agent–agent links of `g` without an equal-weight reverse link.
pub fn directed_links(subgraph: usize, g: &Graph) -> Vec<DirectedLink> {
    let adj = g.adjacency();
    let mut out = Vec::new();
    for i in 1..=g.agents {
        for j in 1..=g.agents {
            if i != j && adj[(i, j)] != 0.0 && adj[(i, j)] != adj[(j, i)] {
                out.push(DirectedLink {
                    subgraph,
                    from: j,
                    to: i,
                });
            }
        }
    }
    out
}

/// Connected components (1-based agents, sorted) of the agents-only part of `g`,
/// links taken without direction.
pub fn agent_components(g: &Graph) -> Vec<Vec<usize>> {
    let n = g.agents;
    let mut parent: Vec<usize> = (0..=n).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        let mut y = x;
        while p[y] != r {
            let next = p[y];
            p[y] = r;
            y = next;
        }
        r
    }
    for e in g.edges.iter().filter(|e| e.from != 0) {
        let (a, b) = (find(&mut parent, e.from), find(&mut parent, e.to));
        parent[a.max(b)] = a.min(b);
    }
    let mut comps: Vec<Vec<usize>> = Vec::new();
    let mut root_index = vec![usize::MAX; n + 1];
    for i in 1..=n {
        let r = find(&mut parent, i);
        if root_index[r] == usize::MAX {
            root_index[r] = comps.len();
            comps.push(Vec::new());
        }
        comps[root_index[r]].push(i);
    }
    comps
}

/// The subgraphs of one period and the dwell (None for a static network).
fn schedule(network: &Network) -> (Vec<&Graph>, Option<f64>) {
    match network {
        Network::Static(g) => (vec![g], None),
        Network::Switching { subgraphs, dwell } => (subgraphs.iter().collect(), Some(*dwell)),
    }
}

/// Continuous-time monodromy radius of `part` (per axis; the estimator's consensus mode
/// excluded by Brauer's theorem, module docs), with the radius method chosen by `opts`.
///
/// # Errors
/// [`EigenError`] if a dense eigenvalue iteration fails.
pub fn continuous_floquet(
    design: &Design,
    network: &Network,
    part: Part,
    opts: &NetworkOptions,
) -> Result<Floquet, EigenError> {
    let (graphs, dwell) = schedule(network);
    let duration = dwell.unwrap_or(1.0);
    let phi = period_monodromy(design, &graphs, part, Law::Continuous { duration });
    let r = radius(&phi, part == Part::Estimator, &opts.limits())?;
    Ok(Floquet::new(r, duration * graphs.len() as f64))
}

/// Observer error monodromy radius, continuous-time (per axis).
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration fails.
pub fn observer_floquet(design: &Design, network: &Network) -> Result<Floquet, EigenError> {
    continuous_floquet(
        design,
        network,
        Part::Observer,
        &NetworkOptions::for_design(design),
    )
}

/// Estimator disagreement monodromy radius, continuous-time (per axis, consensus mode
/// excluded by Brauer's theorem: an agent never linked to anyone gives ρ = 1).
///
/// # Errors
/// [`EigenError`] if the eigenvalue iteration fails.
pub fn estimator_floquet(design: &Design, network: &Network) -> Result<Floquet, EigenError> {
    continuous_floquet(
        design,
        network,
        Part::Estimator,
        &NetworkOptions::for_design(design),
    )
}

/// Samples per dwell, or why there is no whole number of them: `τ/h` must be within
/// `tol · τ/h` of a whole number `q ≥ 1`, and `q` below `usize::MAX` (more samples than a
/// `usize` counts are not commensurate, not saturated).
fn steps_per_dwell(dwell: f64, h: f64, tol: f64) -> Result<usize, DiscreteOutcome> {
    if !(h.is_finite() && h > 0.0) {
        return Err(DiscreteOutcome::InvalidSampleTime { sample_time: h });
    }
    let ratio = dwell / h;
    let q = ratio.round();
    if ratio.is_finite() && q >= 1.0 && (ratio - q).abs() <= tol * ratio && q < usize::MAX as f64 {
        Ok(q as usize)
    } else {
        Err(DiscreteOutcome::NotCommensurate {
            dwell,
            sample_time: h,
            ratio,
        })
    }
}

/// The discrete monodromy of `part` at `opts.sample_time` (module docs): its radius
/// (exact or rigorous upper bound), or [`DiscreteOutcome::NotCommensurate`] /
/// [`DiscreteOutcome::InvalidSampleTime`] when there is none.
///
/// # Errors
/// [`EigenError`] if a dense eigenvalue iteration fails.
pub fn discrete_floquet(
    design: &Design,
    network: &Network,
    part: Part,
    opts: &NetworkOptions,
) -> Result<DiscreteOutcome, EigenError> {
    let (graphs, dwell) = schedule(network);
    let h = opts.sample_time;
    let steps = match dwell {
        None if h.is_finite() && h > 0.0 => 1,
        None => return Ok(DiscreteOutcome::InvalidSampleTime { sample_time: h }),
        Some(tau) => match steps_per_dwell(tau, h, opts.commensurate_tolerance) {
            Ok(q) => q,
            Err(outcome) => return Ok(outcome),
        },
    };
    let phi = period_monodromy(design, &graphs, part, Law::Discrete { h, steps });
    let r = radius(&phi, part == Part::Estimator, &opts.limits())?;
    let period = graphs.len() as f64 * steps as f64 * h;
    Ok(DiscreteOutcome::Monodromy(DiscreteFloquet {
        sample_time: h,
        steps_per_dwell: steps,
        floquet: Floquet::new(r, period),
    }))
}

/// The structural reason `part` cannot converge, if any (module docs).
fn structural(part: Part, union: &Graph) -> Option<PartOutcome> {
    match part {
        Part::Observer => {
            let agents = unreachable_from_leader(union);
            (!agents.is_empty()).then_some(PartOutcome::Unreachable { agents })
        }
        Part::Estimator => {
            let components = agent_components(union);
            (components.len() > 1).then(|| PartOutcome::Disconnected {
                isolated: components
                    .iter()
                    .filter(|c| c.len() == 1)
                    .map(|c| c[0])
                    .collect(),
                components,
            })
        }
    }
}

/// Decides one part from its discrete outcome (module docs, **Margin**).
fn decide(
    part: Part,
    union: &Graph,
    discrete: &DiscreteOutcome,
    min_rate: f64,
) -> (Option<Margin>, PartOutcome) {
    let Some(d) = discrete.floquet() else {
        return (None, PartOutcome::NoMonodromy);
    };
    let margin = Margin::new(min_rate, d.floquet.period);
    if let Some(s) = structural(part, union) {
        return (Some(margin), s);
    }
    let r = &d.floquet.radius;
    let limit = margin.max_radius();
    let outcome = if r.upper <= limit {
        PartOutcome::Met
    } else {
        PartOutcome::BelowMinimum {
            refuted: r.lower > limit,
        }
    };
    (Some(margin), outcome)
}

/// The certificate of one part: continuous reference, discrete monodromy at
/// `opts.sample_time`, margin and decision.
///
/// # Errors
/// [`EigenError`] if a dense eigenvalue iteration fails.
pub fn certify_part(
    design: &Design,
    network: &Network,
    part: Part,
    opts: &NetworkOptions,
) -> Result<PartCertificate, EigenError> {
    let continuous = continuous_floquet(design, network, part, opts)?;
    let discrete = discrete_floquet(design, network, part, opts)?;
    let (margin, outcome) = decide(part, &network.union(), &discrete, opts.min_rate);
    Ok(PartCertificate {
        part,
        continuous,
        discrete,
        margin,
        outcome,
    })
}

/// Checks Assumptions 1 and 2 and computes both Floquet radii, continuous and discrete
/// at the design's sample time, with the default options ([`NetworkOptions::for_design`]).
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn certify_network(design: &Design, network: &Network) -> Result<NetworkReport, EigenError> {
    certify_network_with(design, network, &NetworkOptions::for_design(design))
}

/// [`certify_network`] with explicit options (sample time, r_min, limits).
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn certify_network_with(
    design: &Design,
    network: &Network,
    opts: &NetworkOptions,
) -> Result<NetworkReport, EigenError> {
    let union = network.union();
    let observer_certificate = certify_part(design, network, Part::Observer, opts)?;
    let estimator_certificate = certify_part(design, network, Part::Estimator, opts)?;
    Ok(NetworkReport {
        unreachable_agents: unreachable_from_leader(&union),
        directed_links: network
            .subgraphs()
            .iter()
            .enumerate()
            .flat_map(|(k, g)| directed_links(k, g))
            .collect(),
        agent_components: agent_components(&union),
        observer: observer_certificate.continuous.clone(),
        estimator: estimator_certificate.continuous.clone(),
        options: *opts,
        observer_certificate,
        estimator_certificate,
    })
}

/// One sample time of the scan in [`network_sample_time_bound`].
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTimeCandidate {
    /// h, seconds.
    pub sample_time: f64,
    /// Observer discrete radius figure and decision.
    pub observer: (RadiusFigure, PartOutcome),
    /// Estimator discrete radius figure and decision.
    pub estimator: (RadiusFigure, PartOutcome),
}

impl SampleTimeCandidate {
    /// Whether both parts meet the margin.
    pub fn passes(&self) -> bool {
        self.observer.1 == PartOutcome::Met && self.estimator.1 == PartOutcome::Met
    }

    /// The parts that do not meet the margin.
    pub fn failing_parts(&self) -> Vec<Part> {
        let mut v = Vec::new();
        if self.observer.1 != PartOutcome::Met {
            v.push(Part::Observer);
        }
        if self.estimator.1 != PartOutcome::Met {
            v.push(Part::Estimator);
        }
        v
    }
}

/// What limits the network's sample time.
#[derive(Debug, Clone, PartialEq)]
pub enum SampleTimeLimit {
    /// The largest candidate (the cap) passes.
    Cap,
    /// The next larger candidate fails in these parts.
    Parts(Vec<Part>),
    /// No candidate passes (the parts failing at the smallest one).
    NothingPasses(Vec<Part>),
}

/// The largest sample time at which both network parts meet the margin.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTimeBound {
    /// The cap: the dwell (switching) or the given cap (static), seconds.
    pub cap: f64,
    /// The largest passing candidate, if any.
    pub largest: Option<SampleTimeCandidate>,
    /// The next larger candidate (failing), if any.
    pub next_larger: Option<SampleTimeCandidate>,
    /// What limits it.
    pub limited_by: SampleTimeLimit,
    /// Candidates evaluated.
    pub candidates_checked: usize,
}

/// Scans `h = c/q`, `q = 1, 2, …, max_divisions` (c the dwell of a switching network,
/// capped by `cap`: only `τ/q ≤ cap` are tried; for a static network c = `cap`) and
/// returns the largest h at which both discrete monodromies meet the margin of `opts`
/// (`opts.sample_time` is ignored), with the part that fails at the next larger h. The
/// estimator step is stable for every h by construction (unit row sums, non-negative
/// entries); the observer is not. Every candidate has `τ/h` integer.
///
/// # Errors
/// [`EigenError`] if a dense eigenvalue iteration fails.
pub fn network_sample_time_bound(
    design: &Design,
    network: &Network,
    opts: &NetworkOptions,
    cap: f64,
    max_divisions: usize,
) -> Result<SampleTimeBound, EigenError> {
    let (_, dwell) = schedule(network);
    let base = dwell.unwrap_or(cap);
    let union = network.union();
    let mut checked = 0;
    let mut previous: Option<SampleTimeCandidate> = None;
    let effective_cap = dwell.map_or(cap, |t| t.min(cap));
    for q in 1..=max_divisions.max(1) {
        let h = base / q as f64;
        if h > effective_cap * (1.0 + opts.commensurate_tolerance) {
            continue;
        }
        let o = NetworkOptions {
            sample_time: h,
            ..*opts
        };
        let eval = |part: Part| -> Result<Option<(RadiusFigure, PartOutcome)>, EigenError> {
            let d = discrete_floquet(design, network, part, &o)?;
            let (_, outcome) = decide(part, &union, &d, o.min_rate);
            Ok(d.floquet().map(|f| (f.floquet.radius, outcome)))
        };
        let (Some(observer), Some(estimator)) = (eval(Part::Observer)?, eval(Part::Estimator)?)
        else {
            continue;
        };
        checked += 1;
        let candidate = SampleTimeCandidate {
            sample_time: h,
            observer,
            estimator,
        };
        if candidate.passes() {
            let limited_by = match &previous {
                None => SampleTimeLimit::Cap,
                Some(p) => SampleTimeLimit::Parts(p.failing_parts()),
            };
            return Ok(SampleTimeBound {
                cap: effective_cap,
                largest: Some(candidate),
                next_larger: previous,
                limited_by,
                candidates_checked: checked,
            });
        }
        previous = Some(candidate);
    }
    let failing = previous.as_ref().map_or(Vec::new(), |p| p.failing_parts());
    Ok(SampleTimeBound {
        cap: effective_cap,
        largest: None,
        next_larger: previous,
        limited_by: SampleTimeLimit::NothingPasses(failing),
        candidates_checked: checked,
    })
}

/// The ring 1 — 2 — … — N — 1 with its edges in three sets of disjoint pairs (edge
/// (i, i+1) in set (i−1) mod 3 for i < N, the closing edge (N, 1) in set 1), leader → 1
/// in set 0, unit weights, dwell τ: every subgraph disconnected, the union a ring. The
/// large-swarm case of the tests, bench and `examples/ring_certify.rs`.
pub fn ring_network(n: usize, dwell: f64) -> Network {
    use coreg_design::scenario::Edge;
    let mut sets = vec![
        Graph {
            agents: n,
            edges: vec![Edge {
                from: 0,
                to: 1,
                weight: 1.0,
            }],
        },
        Graph {
            agents: n,
            edges: Vec::new(),
        },
        Graph {
            agents: n,
            edges: Vec::new(),
        },
    ];
    for i in 1..=n {
        let (a, b, set) = if i < n {
            (i, i + 1, (i - 1) % 3)
        } else {
            (n, 1, 1)
        };
        for (from, to) in [(a, b), (b, a)] {
            sets[set].edges.push(Edge {
                from,
                to,
                weight: 1.0,
            });
        }
    }
    Network::Switching {
        subgraphs: sets,
        dwell,
    }
}
