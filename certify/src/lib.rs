//! `coreg-certify`: what can be proved about a [`coreg_design::Design`] — the continuous
//! idealization and the deployed discrete controller at its sample time — over the
//! uncertainty box W and the scenario's switching network (docs/model.md §M8).
//!
//! This is the only crate of the workspace that solves SDPs: it alone depends on
//! `coreg-lapack` (Clarabel and the BLAS/LAPACK symbols Clarabel links against). It
//! reads no environment and prints nothing: solver choices are [`CertifyOptions`],
//! outcomes are types ([`Certification`], [`Claim`] with its [`ClaimKind`] and typed
//! [`evidence::Evidence`], [`Verdict`]), the text renderings (plain, Markdown, each
//! claim's evidence in words) are made from them by `report` alone, and the JSON
//! document by the CLI.
//!
//! Claims checked, each with a [`Verdict`]:
//! 1. nominal closed loop Hurwitz (per distinct agent design);
//! 2. every vertex of W Hurwitz ([`vertex`], necessary condition);
//! 3. a common quadratic Lyapunov function over W ([`lmi`], sufficient condition),
//!    found by Clarabel and verified independently in f64;
//! 4. Assumption 1 (every agent reachable from the leader in the union);
//! 5. Assumption 2 (agent links undirected, agents' union connected);
//! 6. observer error monodromy radius < 1 ([`network`]);
//! 7. estimator disagreement monodromy radius < 1 (consensus mode excluded);
//! 8. each agent design's sampled-data loop at the sample time h ([`sampled`]);
//! 9. the whole swarm's interconnected dynamics at h ([`swarm`], necessary check).
//!
//! Plus the figures a reviewer asks for: the certified decay rate α*, the largest
//! certified scale s* of W (common P with rate ≥ [`CertifyOptions::strictness`]), and
//! the largest scale s_H for which every vertex stays Hurwitz; `s* ≤ s_H` always, and
//! the gap is what quadratic stability costs.
//!
//! Verdicts: `Pass` (proved), `Fail` (refuted: an unstable vertex, a violated
//! assumption, a diverging monodromy), `NotCertified` (neither: e.g. the LMI is
//! infeasible although every vertex is Hurwitz, or the solver gave no verified answer).

pub mod barrier;
pub mod budget;
pub mod deployed;
pub mod evidence;
pub mod lmi;
pub mod network;
mod report;
pub mod sampled;
pub mod sdp;
pub mod summary;
pub mod swarm;
pub mod synthesis;
pub mod vertex;

use coreg_design::design::{AgentDesign, Design};
use coreg_design::linalg::EigenError;
use coreg_design::scenario::Network;
use deployed::SwarmFinding;
use evidence::{Evidence, QuadraticFinding, SampledFinding};
use lmi::{max_decay_rate, LmiOutcome, LyapunovCertificate};
use network::{certify_network_with, NetworkOptions, NetworkReport};
use sampled::{SampledLoopReport, SampledOptions};
use sdp::SolverOptions;
use swarm::SwarmOptions;
use vertex::{agent_vertices, largest_hurwitz_scale, vertex_closed_loops, AgentVertices};

/// Outcome of one claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Proved.
    Pass,
    /// Refuted.
    Fail,
    /// Neither proved nor refuted.
    NotCertified,
}

impl Verdict {
    /// `PASS`, `FAIL` or `NOT CERTIFIED`.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
            Verdict::NotCertified => "NOT CERTIFIED",
        }
    }
}

/// One checked claim.
#[derive(Debug, Clone, PartialEq)]
pub struct Claim {
    /// Which claim this is (and the agents it is about), for programs; `name` says the
    /// same for people.
    pub kind: ClaimKind,
    /// Short name of the claim.
    pub name: String,
    /// The test that decided it.
    pub test: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The figures that decided the verdict (margins, offending vertex or agent, solver
    /// status); [`Evidence::text`] says them in words.
    pub evidence: Evidence,
    /// For a claim that did not pass: what would fix it.
    pub fix: Option<String>,
}

/// Which claim a [`Claim`] is (docs/model.md §M8). The per-design claims name the agents
/// that share the design (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ClaimKind {
    /// The nominal closed loop `Ā° + B̄° K` is Hurwitz.
    NominalHurwitz {
        /// The agents sharing the design.
        agents: Vec<usize>,
    },
    /// Every vertex of W gives a Hurwitz closed loop (necessary, continuous time).
    VerticesHurwitz {
        /// The agents sharing the design.
        agents: Vec<usize>,
    },
    /// A common quadratic Lyapunov function over W (sufficient, continuous time).
    QuadraticStability {
        /// The agents sharing the design.
        agents: Vec<usize>,
    },
    /// The agents' sampled-data loop at the sample time h.
    SampledLoop {
        /// The agents sharing the design.
        agents: Vec<usize>,
    },
    /// Assumption 1: the leader reaches every agent in the union of the subgraphs.
    LeaderReachesEveryAgent,
    /// Assumption 2: agent links undirected, the agents' union connected.
    AgentLinksUndirectedAndConnected,
    /// The observer error converges at h (discrete monodromy, margin δ).
    ObserverConverges,
    /// The pseudo-position disagreement converges at h (discrete monodromy, margin δ).
    EstimatorConverges,
    /// The whole swarm's interconnected dynamics at h (necessary check).
    Swarm,
}

impl ClaimKind {
    /// A stable identifier (`nominal_hurwitz`, `vertices_hurwitz`, `quadratic_stability`,
    /// `sampled_loop`, `assumption_1`, `assumption_2`, `observer`, `estimator`, `swarm`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Self::NominalHurwitz { .. } => "nominal_hurwitz",
            Self::VerticesHurwitz { .. } => "vertices_hurwitz",
            Self::QuadraticStability { .. } => "quadratic_stability",
            Self::SampledLoop { .. } => "sampled_loop",
            Self::LeaderReachesEveryAgent => "assumption_1",
            Self::AgentLinksUndirectedAndConnected => "assumption_2",
            Self::ObserverConverges => "observer",
            Self::EstimatorConverges => "estimator",
            Self::Swarm => "swarm",
        }
    }

    /// The agents a per-design claim is about (empty for the network and swarm claims).
    pub fn agents(&self) -> &[usize] {
        match self {
            Self::NominalHurwitz { agents }
            | Self::VerticesHurwitz { agents }
            | Self::QuadraticStability { agents }
            | Self::SampledLoop { agents } => agents,
            _ => &[],
        }
    }
}

/// Tuning of the searches.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifyOptions {
    /// A box counts as certified when a verified common P proves a decay rate of at
    /// least this (1/s); keeps the certificate strict and numerically meaningful.
    pub strictness: f64,
    /// Relative tolerance of the α* bisection.
    pub rate_tolerance: f64,
    /// Relative tolerance of the s_H search and of the cheap fixed-P scale checks.
    pub scale_tolerance: f64,
    /// Relative tolerance of the SDP bisection for s* (each step is one SDP solve).
    pub certified_scale_tolerance: f64,
    /// Upper limit of the scale searches.
    pub max_scale: f64,
    /// Scan points of the s_H search before bisection.
    pub scale_grid: usize,
    /// The slowest rate (1/s) a convergence claim may certify and still pass (the
    /// scenario's `certification.minimum_rate`).
    pub minimum_rate: f64,
    /// The sample time to certify the deployed controller at (`None`: the design's).
    pub sample_time: Option<f64>,
    /// Tuning of the sampled-data loop certificate (by default h_max to 5 % of the
    /// necessary bound — each bisection step is an LMI solve — and the LMI solved for
    /// loops of at most 18 states; larger designs get the necessary check only and the
    /// claim NOT CERTIFIED).
    pub sampled: SampledOptions,
    /// Tuning of the swarm check.
    pub swarm: SwarmOptions,
    /// How the common-Lyapunov LMIs are solved (backend, progress trace).
    pub solver: SolverOptions,
}

impl Default for CertifyOptions {
    fn default() -> Self {
        Self {
            strictness: 1e-4,
            rate_tolerance: 1e-3,
            scale_tolerance: 1e-3,
            certified_scale_tolerance: 1e-2,
            max_scale: 100.0,
            scale_grid: 64,
            minimum_rate: coreg_design::scenario::CertificationSpec::DEFAULT_MINIMUM_RATE,
            sample_time: None,
            sampled: SampledOptions {
                h_tolerance: 0.05,
                max_lmi_states: 18,
                ..SampledOptions::default()
            },
            swarm: SwarmOptions::default(),
            solver: SolverOptions::default(),
        }
    }
}

/// Robustness figures of one distinct agent design.
#[derive(Debug, Clone, PartialEq)]
pub struct AgentRobustness {
    /// Agents (1-based) sharing this design.
    pub agents: Vec<usize>,
    /// Vertex spectra over W.
    pub vertices: AgentVertices,
    /// The best verified common-Lyapunov certificate over W (max decay rate), if any.
    pub certificate: Option<LyapunovCertificate>,
    /// Why no certificate was found, when none was.
    pub certificate_failure: Option<LmiOutcome>,
    /// Upper bound on any common-P rate over W (`−` worst vertex abscissa).
    pub rate_upper_bound: f64,
    /// Largest s with `s·W` certified (common P, rate ≥ strictness).
    pub certified_scale: f64,
    /// Largest s with every vertex of `t·W` Hurwitz for all t ≤ s.
    pub hurwitz_scale: f64,
    /// Number of SDPs solved for this agent.
    pub sdp_solves: usize,
}

/// The full certification report.
#[derive(Debug, Clone, PartialEq)]
pub struct Certification {
    /// Scenario name.
    pub scenario_name: String,
    /// The sample time certified, seconds.
    pub sample_time: f64,
    /// Per distinct agent design: continuous-time robustness (the h → 0 idealization).
    pub robustness: Vec<AgentRobustness>,
    /// Per distinct agent design: the sampled-data loop at the sample time.
    pub sampled: Vec<SampledLoopReport>,
    /// Network assumptions and the observer and estimator monodromies.
    pub network: NetworkReport,
    /// The whole swarm at the sample time (necessary check).
    pub swarm: SwarmFinding,
    /// Every claim with its verdict, in the order of the module docs.
    pub claims: Vec<Claim>,
    /// The conclusions about the deployed controller at its sample time.
    pub deployment: summary::Deployment,
    /// What was certified: the design's parameters and the toolkit version.
    pub provenance: CertifiedDesign,
}

/// The agents of one distinct design and their requested poles as `(re, im)` (`None`
/// for a given gain).
pub type DesignPoles = (Vec<usize>, Option<Vec<(f64, f64)>>);

/// The design a certification is about, as its report records it.
#[derive(Debug, Clone, PartialEq)]
pub struct CertifiedDesign {
    /// Version of `coreg-certify` that certified it (the workspace version).
    pub toolkit_version: &'static str,
    /// Hash of the scenario file's bytes (FNV-1a 64), when the caller knows the file
    /// (the CLI sets it; this crate does no file I/O).
    pub scenario_hash: Option<u64>,
    /// Observer gain μ.
    pub observer_mu: f64,
    /// Estimator gain μ'.
    pub estimator_mu: f64,
    /// Per distinct agent design: its agents and requested closed-loop poles.
    pub poles: Vec<DesignPoles>,
    /// The minimum rate r_min the convergence claims required, 1/s.
    pub minimum_rate: f64,
}

impl Certification {
    /// Whether every claim passed.
    pub fn all_pass(&self) -> bool {
        self.claims.iter().all(|c| c.verdict == Verdict::Pass)
    }
}

/// Why certification could not run to the end.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CertifyError {
    /// An eigenvalue iteration did not converge.
    #[error("certification: {0}")]
    Eigen(#[from] EigenError),
    /// A part of the certificate would need more memory or work than the budget allows
    /// (checked from the sizes before anything large is allocated).
    #[error("certification refused: {0}")]
    Budget(#[from] budget::BudgetExceeded),
}

/// The distinct agent designs of `design`, each with the agents (1-based) that share it,
/// in the order of their first agent. Agents with the same nominal parameters, box and
/// gain have the same closed loops, so one certificate serves them all.
pub(crate) fn design_groups(design: &Design) -> Vec<(&AgentDesign, Vec<usize>)> {
    let mut groups: Vec<(&AgentDesign, Vec<usize>)> = Vec::new();
    for a in &design.agents {
        match groups.iter_mut().find(|(g, _)| {
            g.nominal == a.nominal && g.uncertainty == a.uncertainty && g.gain == a.gain
        }) {
            Some((_, members)) => members.push(a.agent),
            None => groups.push((a, vec![a.agent])),
        }
    }
    groups
}

/// The box scale at which γ3 could reach 0 (loss of control authority),
/// capped by `cap`: beyond it no gain can be robust.
fn scale_limit(agent: &AgentDesign, cap: f64) -> f64 {
    input_gain_scale_limit(agent.nominal.g3, agent.uncertainty.g3, cap)
}

/// The box scale s at which `γ3° + s·Δγ3` can reach 0 over the interval `w` of Δγ3,
/// capped by `cap` (`cap` if it never can).
pub(crate) fn input_gain_scale_limit(
    g3: f64,
    w: coreg_design::scenario::Interval,
    cap: f64,
) -> f64 {
    let toward_zero = if g3 > 0.0 { -w.lo } else { w.hi };
    if toward_zero > 0.0 {
        (g3.abs() / toward_zero).min(cap)
    } else {
        cap
    }
}

/// Whether the fixed matrix `p` certifies `s·W` with rate ≥ `strictness` (eigenvalues only).
fn p_certifies(
    design: &Design,
    agent: &AgentDesign,
    s: f64,
    p: &faer::Mat<f64>,
    strictness: f64,
) -> Result<bool, EigenError> {
    let vs = vertex_closed_loops(design, agent, &agent.uncertainty.scaled(s));
    let (min_eig, max_vertex, rate) = lmi::verify_certificate(&vs, p)?;
    Ok(min_eig > 0.0 && max_vertex < 0.0 && rate >= strictness)
}

/// The largest scale in `[lo, hi]` that the fixed `p` still certifies, given that it
/// certifies `lo`. A P that certifies `s·W` certifies every smaller box (they are nested
/// and the vertex LMIs extend to the convex hull). The limit is first predicted exactly
/// by [`lmi::fixed_p_scale`] (a generalized eigenvalue per vertex) and the prediction,
/// shrunk by half the scale tolerance, is checked on the actual vertex matrices; only if
/// that check fails does a bisection on the fixed `p` decide.
fn stretch(
    design: &Design,
    agent: &AgentDesign,
    p: &faer::Mat<f64>,
    lo: f64,
    hi: f64,
    opts: &CertifyOptions,
) -> Result<f64, EigenError> {
    let nominal = vertex::closed_loop_at(design, agent, [0.0; 3]);
    let unit = vertex_closed_loops(design, agent, &agent.uncertainty);
    let predicted = lmi::fixed_p_scale(&nominal, &unit, p, opts.strictness)?;
    stretch_from_prediction(design, agent, p, predicted, lo, hi, opts)
}

/// [`stretch`]'s search given the predicted limit `predicted` of `p`: the prediction
/// shrunk by half the scale tolerance (capped at `hi`) if `p` certifies it and it is not
/// below `lo`; else `hi` if `p` certifies it; else a bisection on `[lo, hi]` to
/// `hi − lo ≤ tol·hi`, returning its certified end. The bisection is the safety net for
/// a prediction the eigenvalue check refutes.
fn stretch_from_prediction(
    design: &Design,
    agent: &AgentDesign,
    p: &faer::Mat<f64>,
    predicted: f64,
    mut lo: f64,
    mut hi: f64,
    opts: &CertifyOptions,
) -> Result<f64, EigenError> {
    let candidate = (predicted * (1.0 - 0.5 * opts.scale_tolerance)).min(hi);
    if candidate >= lo && p_certifies(design, agent, candidate, p, opts.strictness)? {
        return Ok(candidate);
    }
    if p_certifies(design, agent, hi, p, opts.strictness)? {
        return Ok(hi);
    }
    while hi - lo > opts.scale_tolerance * hi.max(f64::MIN_POSITIVE) {
        let mid = 0.5 * (lo + hi);
        if p_certifies(design, agent, mid, p, opts.strictness)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}

/// s*: the largest s with `s·W` certified (common P, rate ≥ strictness), searched on
/// `[0, hi]`. SDP feasibility is monotone in s for the same nesting reason as in
/// [`stretch`], so bisection is valid; after every feasible solve the lower end jumps to
/// the largest scale the returned P itself certifies (cheap eigenvalue checks).
/// `known` is a certificate already found for scale `known_scale`. Returns (s*, SDPs).
fn largest_certified_scale(
    design: &Design,
    agent: &AgentDesign,
    mut hi: f64,
    known: Option<(&faer::Mat<f64>, f64)>,
    opts: &CertifyOptions,
) -> Result<(f64, usize), EigenError> {
    let mut solves = 0;
    let (mut lo, mut hint) = match known {
        Some((p, s)) if s <= hi => (stretch(design, agent, p, s, hi, opts)?, p.clone()),
        _ => {
            solves += 1;
            let vs = vertex_closed_loops(design, agent, &agent.uncertainty.scaled(0.0));
            match lmi::common_lyapunov_with(&vs, opts.strictness, None, &opts.solver)? {
                LmiOutcome::Certified(c) => (stretch(design, agent, &c.p, 0.0, hi, opts)?, c.p),
                _ => return Ok((0.0, solves)),
            }
        }
    };
    while hi - lo > opts.certified_scale_tolerance * hi.max(f64::MIN_POSITIVE) {
        let mid = 0.5 * (lo + hi);
        solves += 1;
        let vs = vertex_closed_loops(design, agent, &agent.uncertainty.scaled(mid));
        match lmi::common_lyapunov_quick(&vs, opts.strictness, Some(&hint), &opts.solver)? {
            LmiOutcome::Certified(c) => {
                lo = stretch(design, agent, &c.p, mid, hi, opts)?;
                hint = c.p;
            }
            _ => hi = mid,
        }
    }
    Ok((lo, solves))
}

/// The continuous-time robustness figures of one agent design alone (α*, s*, s_H and the
/// vertex spectra), as [`certify`] reports them in [`Certification::robustness`].
///
/// # Errors
/// [`EigenError`] if an eigenvalue computation fails.
pub fn agent_robustness(
    design: &Design,
    agent: &AgentDesign,
    opts: &CertifyOptions,
) -> Result<AgentRobustness, EigenError> {
    robustness(design, agent, vec![agent.agent], opts)
}

fn robustness(
    design: &Design,
    agent: &AgentDesign,
    agents: Vec<usize>,
    opts: &CertifyOptions,
) -> Result<AgentRobustness, EigenError> {
    let vertices = agent_vertices(design, agent, 1.0)?;
    let limit = scale_limit(agent, opts.max_scale);
    let hurwitz_scale =
        largest_hurwitz_scale(design, agent, limit, opts.scale_grid, opts.scale_tolerance)?;
    let vs = vertex_closed_loops(design, agent, &agent.uncertainty);
    let search = max_decay_rate(&vs, opts.strictness, opts.rate_tolerance, &opts.solver)?;
    let known = search.best.as_ref().map(|c| (&c.p, 1.0));
    let (certified_scale, scale_solves) =
        largest_certified_scale(design, agent, hurwitz_scale, known, opts)?;
    Ok(AgentRobustness {
        agents,
        vertices,
        certificate: search.best,
        certificate_failure: search.failure,
        rate_upper_bound: search.upper_bound,
        certified_scale,
        hurwitz_scale,
        sdp_solves: search.solves + scale_solves,
    })
}

fn claim(kind: ClaimKind, name: &str, test: &str, verdict: Verdict, evidence: Evidence) -> Claim {
    Claim {
        kind,
        name: name.into(),
        test: test.into(),
        verdict,
        evidence,
        fix: None,
    }
}

impl Claim {
    fn with_fix(mut self, fix: impl Into<String>) -> Self {
        if self.verdict != Verdict::Pass {
            self.fix = Some(fix.into());
        }
        self
    }
}

/// What fixes a failed claim about the deployed controller at h: first of all a sample
/// time the whole scheme is certified at, when there is a smaller one; then `rest`.
fn fix_at_h(times: &deployed::SampleTimeFigures, h: f64, rest: &str) -> String {
    match times.certified_max {
        Some((h_max, part)) if h_max < h => format!(
            "lower the sample time to at most {h_max} s (the largest certified step that divides the dwell; limited by the {}); otherwise: {rest}",
            part.as_str()
        ),
        _ => rest.to_owned(),
    }
}

/// The sampled-data claim of one agent design at h.
fn sampled_claim(
    r: &SampledLoopReport,
    agents: &[usize],
    h: f64,
    opts: &CertifyOptions,
    times: &deployed::SampleTimeFigures,
) -> Claim {
    let n = &r.necessary;
    let name = format!(
        "sampled-data loop at h = {h} s ({})",
        report::agents_named(agents)
    );
    let test = "input-delay Lyapunov–Krasovskii LMI at the vertices of W (every sampling interval ≤ h), verified in f64; exact discrete map at ≥ 10⁴ points of W";
    let (verdict, at_h) = if !n.all_schur() {
        (Verdict::Fail, SampledFinding::Refuted)
    } else {
        match &r.certificate_at_h {
            Some(c) if c.decay_rate >= opts.minimum_rate => (
                Verdict::Pass,
                SampledFinding::Certified {
                    decay_rate: c.decay_rate,
                    found_by: c.solver,
                    max_lmi_eig: c.margins.max_lmi_eig,
                    min_eig_p: c.margins.min_eig_p,
                },
            ),
            Some(c) => (
                Verdict::Fail,
                SampledFinding::BelowMinimum {
                    decay_rate: c.decay_rate,
                    minimum_rate: opts.minimum_rate,
                },
            ),
            None if r.solves == 0 && r.certified_h_max == 0.0 => (
                Verdict::NotCertified,
                SampledFinding::NotAttempted {
                    max_lmi_states: opts.sampled.max_lmi_states,
                },
            ),
            None => (Verdict::NotCertified, SampledFinding::NoCertificate),
        }
    };
    let evidence = Evidence::SampledLoop {
        necessary: n.clone(),
        certified_h_max: r.certified_h_max,
        necessary_bound: r.necessary_bound,
        tightness: r.tightness,
        at_h,
    };
    let fix = if r.certified_h_max > 0.0 {
        format!(
            "the loop alone is certified up to {:.5} s; use slower poles for a larger step",
            r.certified_h_max
        )
    } else {
        "use slower poles or a smaller uncertainty box; no sample time is certified for this gain"
            .to_owned()
    };
    let kind = ClaimKind::SampledLoop {
        agents: agents.to_vec(),
    };
    claim(kind, &name, test, verdict, evidence).with_fix(fix_at_h(times, h, &fix))
}

/// The swarm-interconnection claim at h.
fn swarm_claim(
    s: &SwarmFinding,
    h: f64,
    opts: &CertifyOptions,
    times: &deployed::SampleTimeFigures,
) -> Claim {
    let name = format!("swarm interconnection at h = {h} s (necessary check)");
    let test = "exact linear dynamics of all agents, controllers and the network over one period, at checked points of the agents' boxes (consensus offset excluded)";
    let verdict = match s {
        SwarmFinding::Checked(c) if c.converges() && c.rate_per_second >= opts.minimum_rate => {
            Verdict::Pass
        }
        SwarmFinding::Checked(_) => Verdict::Fail,
        SwarmFinding::NotCommensurate | SwarmFinding::NotApplicable(_) => Verdict::NotCertified,
    };
    let evidence = Evidence::Swarm {
        finding: s.clone(),
        sample_time: h,
        minimum_rate: opts.minimum_rate,
    };
    claim(ClaimKind::Swarm, &name, test, verdict, evidence).with_fix(fix_at_h(
        times,
        h,
        "use slower poles or a larger μ' (the estimator coupling)",
    ))
}

/// Certifies a design over its scenario's uncertainty boxes and network, for the
/// continuous-time idealization and for the deployed discrete controller at the sample
/// time `opts.sample_time` (default: the design's).
///
/// # Errors
/// [`CertifyError::Eigen`] when an eigenvalue iteration fails;
/// [`CertifyError::Budget`] (before any part runs) when a part would need more than
/// [`budget::MEMORY_LIMIT_BYTES`] or [`budget::WORK_LIMIT_FLOPS`]. Every verdict,
/// including solver trouble and a swarm check too large to run, is reported in the
/// claims.
pub fn certify(
    design: &Design,
    network: &Network,
    opts: &CertifyOptions,
) -> Result<Certification, CertifyError> {
    budget::check(&budget::CertifySizes::of(
        design,
        network,
        &opts.sampled,
        &opts.swarm,
    ))?;
    let h = opts.sample_time.unwrap_or(design.sample_time);
    let groups = design_groups(design);
    let mut robust = Vec::with_capacity(groups.len());
    for (a, members) in &groups {
        robust.push(robustness(design, a, members.clone(), opts)?);
    }
    let net_opts = NetworkOptions {
        min_rate: opts.minimum_rate,
        ..NetworkOptions::at_sample_time(h)
    };
    let net = certify_network_with(design, network, &net_opts)?;
    let swarm = deployed::swarm_finding(design, network, h, &opts.swarm)?;
    // The slowest rate of the parts other than the agent loops: a loop rate above it
    // cannot change the predicted rate, so one LMI solve at it suffices.
    let target = other_part_rates(&net, &swarm)
        .iter()
        .filter_map(|(r, _)| *r)
        .fold(None, |acc: Option<f64>, r| {
            Some(acc.map_or(r, |a| a.min(r)))
        });
    let heads: Vec<&AgentDesign> = groups.iter().map(|(a, _)| *a).collect();
    let loops = heads
        .iter()
        .map(|a| sampled::certify_sampled_loop(design, a, h, target, &opts.sampled))
        .collect::<Result<Vec<_>, _>>()?;
    let times = deployed::sample_time_figures(design, network, &loops, &net_opts, &opts.swarm)?;

    let mut claims = Vec::new();
    for ((a, _), r) in groups.iter().zip(&robust) {
        let who = report::agents_named(&r.agents);
        let alpha0 = a.nominal_spectral_abscissa();
        claims.push(
            claim(
                ClaimKind::NominalHurwitz {
                    agents: r.agents.clone(),
                },
                &format!("nominal closed loop Hurwitz ({who})"),
                "eigenvalues of Ā° + B̄° K",
                if alpha0 < 0.0 {
                    Verdict::Pass
                } else {
                    Verdict::Fail
                },
                Evidence::NominalHurwitz {
                    spectral_abscissa: alpha0,
                },
            )
            .with_fix("choose poles with negative real parts (the design did not place them)"),
        );
        let worst = r.vertices.worst_vertex();
        claims.push(
            claim(
                ClaimKind::VerticesHurwitz {
                    agents: r.agents.clone(),
                },
                &format!("continuous time: all vertices of W Hurwitz ({who})"),
                "eigenvalues of Ā(w) + B̄(w) K at the 8 vertices",
                if r.vertices.all_hurwitz() {
                    Verdict::Pass
                } else {
                    Verdict::Fail
                },
                Evidence::VerticesHurwitz {
                    worst_w: worst.w,
                    worst_vertex: r.vertices.worst,
                    spectral_abscissa: worst.spectral_abscissa,
                    hurwitz_scale: r.hurwitz_scale,
                },
            )
            .with_fix(format!(
                "shrink W to at most s_H·W = {:.4}·W, or redesign the gain",
                r.hurwitz_scale
            )),
        );
        let finding = match (&r.certificate, &r.certificate_failure) {
            (Some(c), _) => QuadraticFinding::Certified {
                min_eig_p: c.min_eig_p,
                max_vertex_eig: c.max_vertex_eig,
                decay_rate: c.decay_rate,
                rate_upper_bound: r.rate_upper_bound,
                found_by: c.solver_status,
            },
            (None, Some(LmiOutcome::Infeasible { .. })) => QuadraticFinding::Infeasible,
            (None, Some(LmiOutcome::VertexBound { abscissa })) => QuadraticFinding::VertexBound {
                abscissa: *abscissa,
            },
            (
                None,
                Some(LmiOutcome::CheckFailed {
                    min_eig_p,
                    max_vertex_eig,
                    ..
                }),
            ) => QuadraticFinding::CheckFailed {
                min_eig_p: *min_eig_p,
                max_vertex_eig: *max_vertex_eig,
            },
            (None, Some(LmiOutcome::SolverFailed { status })) => {
                QuadraticFinding::SolverFailed { status: *status }
            }
            (None, _) => QuadraticFinding::NoCertificate,
        };
        let verdict = match finding {
            QuadraticFinding::Certified { .. } => Verdict::Pass,
            _ if r.vertices.all_hurwitz() => Verdict::NotCertified,
            _ => Verdict::Fail,
        };
        let evidence = Evidence::QuadraticStability {
            finding,
            certified_scale: r.certified_scale,
            hurwitz_scale: r.hurwitz_scale,
        };
        claims.push(
            claim(
                ClaimKind::QuadraticStability {
                    agents: r.agents.clone(),
                },
                &format!("continuous time: quadratic stability over W ({who})"),
                "common-Lyapunov LMI + independent f64 check (the h → 0 idealization)",
                verdict,
                evidence,
            )
            .with_fix(format!(
                "shrink W to s*·W = {:.4}·W, or redesign the gain",
                r.certified_scale
            )),
        );
    }
    for ((_, members), r) in groups.iter().zip(&loops) {
        claims.push(sampled_claim(r, members, h, opts, &times));
    }
    claims.push(
        claim(
            ClaimKind::LeaderReachesEveryAgent,
            "Assumption 1: leader reaches every agent",
            "reachability from node 0 in the union of the subgraphs",
            if net.assumption_1() {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            Evidence::LeaderReachesEveryAgent {
                unreachable: net.unreachable_agents.clone(),
            },
        )
        .with_fix("add a link from the leader or from a reachable agent to each unreachable agent"),
    );
    let a2 = Evidence::AgentLinksUndirectedAndConnected {
        directed_links: net.directed_links.clone(),
        agent_components: net.agent_components.clone(),
    };
    let a2_holds = net.assumption_2();
    claims.push(
        claim(
            ClaimKind::AgentLinksUndirectedAndConnected,
            "Assumption 2: agent links undirected, agents' union connected",
            "symmetry of agent–agent weights per subgraph; connectivity of the union",
            if a2_holds {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            a2,
        )
        .with_fix("make every agent link two-way and connect the agents' union"),
    );
    claims.push(
        claim(
            ClaimKind::ObserverConverges,
            &format!("observer error converges at h = {h} s"),
            "spectral radius of the discrete error monodromy over one period ≤ 1 − δ",
            net.observer_certificate.verdict(),
            Evidence::Convergence(net.observer_certificate.clone()),
        )
        .with_fix(fix_at_h(
            &times,
            h,
            "raise μ, shorten the dwell, add leader links, or lower the sample time",
        )),
    );
    claims.push(
        claim(
            ClaimKind::EstimatorConverges,
            &format!("pseudo-position disagreement converges at h = {h} s"),
            "spectral radius of the discrete disagreement monodromy (consensus mode deflated) ≤ 1 − δ",
            net.estimator_certificate.verdict(),
            Evidence::Convergence(net.estimator_certificate.clone()),
        )
        .with_fix(fix_at_h(
            &times,
            h,
            "connect every agent to another one, raise μ', or shorten the dwell",
        )),
    );
    claims.push(swarm_claim(&swarm, h, opts, &times));

    let deployment = deployment_summary(h, &claims, &loops, &net, &swarm, &times);
    let provenance = CertifiedDesign {
        toolkit_version: env!("CARGO_PKG_VERSION"),
        scenario_hash: None,
        observer_mu: design.observer_mu,
        estimator_mu: design.estimator_mu,
        poles: groups
            .iter()
            .map(|(a, members)| {
                (
                    members.clone(),
                    a.requested_poles
                        .as_ref()
                        .map(|p| p.iter().map(|z| (z.re, z.im)).collect()),
                )
            })
            .collect(),
        minimum_rate: opts.minimum_rate,
    };
    Ok(Certification {
        scenario_name: design.scenario_name.clone(),
        sample_time: h,
        robustness: robust,
        sampled: loops,
        network: net,
        swarm,
        claims,
        deployment,
        provenance,
    })
}

/// The certified rates at h of the observer, the estimator and the swarm (`None`: that
/// part has no positive rate — no monodromy, or no convergence).
fn other_part_rates(
    net: &NetworkReport,
    swarm: &SwarmFinding,
) -> [(Option<f64>, summary::Part); 3] {
    let discrete = |c: &network::PartCertificate| {
        c.discrete
            .floquet()
            .map(|d| d.floquet.rate_per_second)
            .filter(|r| *r > 0.0)
    };
    [
        (discrete(&net.observer_certificate), summary::Part::Observer),
        (
            discrete(&net.estimator_certificate),
            summary::Part::Estimator,
        ),
        (
            match swarm {
                SwarmFinding::Checked(c) if c.converges() => Some(c.rate_per_second),
                _ => None,
            },
            summary::Part::Swarm,
        ),
    ]
}

/// The typed conclusions ([`summary::Deployment`]).
fn deployment_summary(
    h: f64,
    claims: &[Claim],
    loops: &[SampledLoopReport],
    net: &NetworkReport,
    swarm: &SwarmFinding,
    times: &deployed::SampleTimeFigures,
) -> summary::Deployment {
    let mut rates: Vec<(f64, summary::Part)> = Vec::new();
    let mut complete = true;
    for (rate, part) in other_part_rates(net, swarm) {
        match rate {
            Some(r) => rates.push((r, part)),
            None => complete = false,
        }
    }
    // The loops last: their rate is certified at the slowest other part's rate when it
    // can be, and a tie is named after that part.
    for r in loops {
        match &r.certificate_at_h {
            Some(c) => rates.push((c.decay_rate, summary::Part::AgentLoop)),
            None => complete = false,
        }
    }
    let predicted_rate = if complete {
        rates.into_iter().min_by(|a, b| a.0.total_cmp(&b.0))
    } else {
        None
    };
    summary::Deployment {
        sample_time: h,
        sample_time_certified: claims.iter().all(|c| c.verdict == Verdict::Pass),
        certified_sample_time_max: times.certified_max,
        necessary_sample_time_bound: times.necessary_bound,
        predicted_rate,
        failed_claims: claims
            .iter()
            .filter(|c| c.verdict != Verdict::Pass)
            .map(|c| c.name.clone())
            .collect(),
    }
}

#[cfg(test)]
mod tests;
