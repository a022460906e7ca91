//! Robustness and network certification of a design (issue "certification").
//!
//! Claims checked, each with a [`Verdict`]:
//! 1. nominal closed loop Hurwitz (per distinct agent design);
//! 2. every vertex of W Hurwitz ([`vertex`], necessary condition);
//! 3. a common quadratic Lyapunov function over W ([`lmi`], sufficient condition),
//!    found by Clarabel and verified independently in f64;
//! 4. Assumption 1 (every agent reachable from the leader in the union);
//! 5. Assumption 2 (agent links undirected, agents' union connected);
//! 6. observer error monodromy radius < 1 ([`network`]);
//! 7. estimator disagreement monodromy radius < 1 (consensus mode excluded).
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
pub mod lmi;
pub mod network;
mod report;
pub mod sampled;
pub mod summary;
pub mod swarm;
pub mod vertex;

use crate::design::{AgentDesign, Design};
use crate::linalg::EigenError;
use crate::scenario::Network;
use lmi::{max_decay_rate, LmiOutcome, LyapunovCertificate};
use network::{certify_network, NetworkReport};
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
    /// Short name of the claim.
    pub name: String,
    /// The test that decided it.
    pub test: String,
    /// The verdict.
    pub verdict: Verdict,
    /// Evidence in words (margins, offending vertex or agent, solver status).
    pub evidence: String,
}

/// Tuning of the searches.
#[derive(Debug, Clone, Copy, PartialEq)]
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
            minimum_rate: crate::scenario::CertificationSpec::DEFAULT_MINIMUM_RATE,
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
    /// Per distinct agent design.
    pub robustness: Vec<AgentRobustness>,
    /// Network assumptions and Floquet radii.
    pub network: NetworkReport,
    /// Every claim with its verdict, in the order of the module docs.
    pub claims: Vec<Claim>,
    /// The conclusions about the deployed controller at its sample time.
    pub deployment: summary::Deployment,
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
}

/// The largest scale the scale at which γ3 could reach 0 (loss of control authority),
/// capped by `cap`: beyond it no gain can be robust.
fn scale_limit(agent: &AgentDesign, cap: f64) -> f64 {
    let g3 = agent.nominal.g3;
    let w = agent.uncertainty.g3;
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
    mut lo: f64,
    mut hi: f64,
    opts: &CertifyOptions,
) -> Result<f64, EigenError> {
    let nominal = vertex::closed_loop_at(design, agent, [0.0; 3]);
    let unit = vertex_closed_loops(design, agent, &agent.uncertainty);
    let predicted = lmi::fixed_p_scale(&nominal, &unit, p, opts.strictness)?;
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
            match lmi::common_lyapunov(&vs, opts.strictness)? {
                LmiOutcome::Certified(c) => (stretch(design, agent, &c.p, 0.0, hi, opts)?, c.p),
                _ => return Ok((0.0, solves)),
            }
        }
    };
    while hi - lo > opts.certified_scale_tolerance * hi.max(f64::MIN_POSITIVE) {
        let mid = 0.5 * (lo + hi);
        solves += 1;
        let vs = vertex_closed_loops(design, agent, &agent.uncertainty.scaled(mid));
        match lmi::common_lyapunov_quick(&vs, opts.strictness, Some(&hint))? {
            LmiOutcome::Certified(c) => {
                lo = stretch(design, agent, &c.p, mid, hi, opts)?;
                hint = c.p;
            }
            _ => hi = mid,
        }
    }
    Ok((lo, solves))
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
    let search = max_decay_rate(&vs, opts.strictness, opts.rate_tolerance)?;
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

fn claim(name: &str, test: &str, verdict: Verdict, evidence: String) -> Claim {
    Claim {
        name: name.into(),
        test: test.into(),
        verdict,
        evidence,
    }
}

fn fmt_w(w: [f64; 3]) -> String {
    format!("(Δγ1, Δγ2, Δγ3) = ({}, {}, {})", w[0], w[1], w[2])
}

/// Certifies a design over its scenario's uncertainty boxes and network.
///
/// # Errors
/// [`CertifyError`] only when an eigenvalue iteration fails; every verdict, including
/// solver trouble, is reported in the claims.
pub fn certify(
    design: &Design,
    network: &Network,
    opts: &CertifyOptions,
) -> Result<Certification, CertifyError> {
    // Distinct agent designs (same nominal, box and gain → same closed loops).
    let mut groups: Vec<(&AgentDesign, Vec<usize>)> = Vec::new();
    for a in &design.agents {
        match groups.iter_mut().find(|(g, _)| {
            g.nominal == a.nominal && g.uncertainty == a.uncertainty && g.gain == a.gain
        }) {
            Some((_, members)) => members.push(a.agent),
            None => groups.push((a, vec![a.agent])),
        }
    }
    let mut robust = Vec::with_capacity(groups.len());
    for (a, members) in &groups {
        robust.push(robustness(design, a, members.clone(), opts)?);
    }
    let net = certify_network(design, network)?;
    let mut claims = Vec::new();
    for ((a, _), r) in groups.iter().zip(&robust) {
        let who = format!(
            "agent{} {}",
            if r.agents.len() > 1 { "s" } else { "" },
            r.agents
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        );
        let alpha0 = a.nominal_spectral_abscissa();
        claims.push(claim(
            &format!("nominal closed loop Hurwitz ({who})"),
            "eigenvalues of Ā° + B̄° K",
            if alpha0 < 0.0 {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            format!("spectral abscissa {alpha0:.6}"),
        ));
        let worst = r.vertices.worst_vertex();
        claims.push(claim(
            &format!("all vertices of W Hurwitz ({who})"),
            "eigenvalues of Ā(w) + B̄(w) K at the 8 vertices",
            if r.vertices.all_hurwitz() { Verdict::Pass } else { Verdict::Fail },
            format!(
                "worst vertex {} (#{}) with spectral abscissa {:.6}; all vertices Hurwitz up to s_H = {:.4}",
                fmt_w(worst.w),
                r.vertices.worst,
                worst.spectral_abscissa,
                r.hurwitz_scale
            ),
        ));
        let (verdict, evidence) = match (&r.certificate, &r.certificate_failure) {
            (Some(c), _) => (
                Verdict::Pass,
                format!(
                    "common P verified in f64: λ_min(P) = {:.4e}, max_v λ_max(M_vᵀP + PM_v) = {:.4e}; \
                     certified decay rate α* = {:.6} 1/s (vertex bound {:.6}); certified scale s* = {:.4}, \
                     vertex-Hurwitz scale s_H = {:.4}; solver {}",
                    c.min_eig_p,
                    c.max_vertex_eig,
                    c.decay_rate,
                    r.rate_upper_bound,
                    r.certified_scale,
                    r.hurwitz_scale,
                    c.solver_status
                ),
            ),
            (None, failure) => {
                let why = match failure {
                    Some(LmiOutcome::Infeasible { status }) => {
                        format!("no common quadratic Lyapunov function exists ({status})")
                    }
                    Some(LmiOutcome::CheckFailed {
                        status,
                        min_eig_p,
                        max_vertex_eig,
                    }) => format!(
                        "solver said {status} but the independent check failed: λ_min(P) = {min_eig_p:.3e}, \
                         max_v λ_max = {max_vertex_eig:.3e}"
                    ),
                    Some(LmiOutcome::SolverFailed { status }) => {
                        format!("solver gave no answer: {status}")
                    }
                    _ => "no certificate".into(),
                };
                let verdict = if r.vertices.all_hurwitz() {
                    Verdict::NotCertified
                } else {
                    Verdict::Fail
                };
                (
                    verdict,
                    format!("{why}; certified scale s* = {:.4}, s_H = {:.4}", r.certified_scale, r.hurwitz_scale),
                )
            }
        };
        claims.push(claim(
            &format!("quadratic stability over W ({who})"),
            "common-Lyapunov LMI (Clarabel) + independent f64 check",
            verdict,
            evidence,
        ));
    }
    claims.push(claim(
        "Assumption 1: leader reaches every agent",
        "reachability from node 0 in the union of the subgraphs",
        if net.assumption_1() {
            Verdict::Pass
        } else {
            Verdict::Fail
        },
        if net.assumption_1() {
            "every agent is reachable".into()
        } else {
            format!(
                "not reachable from the leader: agent(s) {}",
                net.unreachable_agents
                    .iter()
                    .map(usize::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
    ));
    let a2 = {
        let mut why = Vec::new();
        for l in &net.directed_links {
            why.push(format!(
                "subgraph {} has directed agent link {} → {} without its reverse",
                l.subgraph + 1,
                l.from,
                l.to
            ));
        }
        if net.agent_components.len() != 1 {
            why.push(format!(
                "agents' union is disconnected: components {}",
                net.agent_components_text()
            ));
        }
        why
    };
    claims.push(claim(
        "Assumption 2: agent links undirected, agents' union connected",
        "symmetry of agent–agent weights per subgraph; connectivity of the union",
        if a2.is_empty() {
            Verdict::Pass
        } else {
            Verdict::Fail
        },
        if a2.is_empty() {
            "holds".into()
        } else {
            a2.join("; ")
        },
    ));
    for (name, f) in [
        ("observer error converges", &net.observer),
        ("pseudo-position disagreement converges", &net.estimator),
    ] {
        claims.push(claim(
            name,
            "spectral radius of the monodromy over one period",
            if f.converges() {
                Verdict::Pass
            } else {
                Verdict::Fail
            },
            format!(
                "ρ = {:.6} per {:.4} s period, rate {:.4} 1/s",
                f.spectral_radius, f.period, f.rate_per_second
            ),
        ));
    }
    let deployment = summary::Deployment {
        sample_time: design.sample_time,
        sample_time_certified: claims.iter().all(|c| c.verdict == Verdict::Pass),
        certified_sample_time_max: None,
        necessary_sample_time_bound: None,
        predicted_rate: None,
        failed_claims: claims
            .iter()
            .filter(|c| c.verdict != Verdict::Pass)
            .map(|c| c.name.clone())
            .collect(),
    };
    Ok(Certification {
        scenario_name: design.scenario_name.clone(),
        robustness: robust,
        network: net,
        claims,
        deployment,
    })
}

#[cfg(test)]
mod tests;
