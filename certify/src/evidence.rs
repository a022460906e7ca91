//! The typed evidence behind each claim's verdict: the figures the deciding test
//! produced, for programs to read. The report module renders them in words
//! ([`Evidence::text`]); no other module makes evidence text.

use crate::deployed::SwarmFinding;
use crate::network::{DirectedLink, PartCertificate};
use crate::sampled::NecessaryCheck;
use crate::sdp::SdpStatus;

/// What decided a [`crate::Claim`], one variant per kind of claim
/// ([`crate::ClaimKind`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Evidence {
    /// The nominal closed loop `Ā° + B̄° K` (Hurwitz iff the abscissa is negative).
    NominalHurwitz {
        /// Its spectral abscissa `max Re λ`, 1/s.
        spectral_abscissa: f64,
    },
    /// The eight vertices of W.
    VerticesHurwitz {
        /// The deviation `(Δγ1, Δγ2, Δγ3)` of the worst vertex.
        worst_w: [f64; 3],
        /// Its index among the eight (the order of `vertex::box_vertices`).
        worst_vertex: usize,
        /// Its spectral abscissa, 1/s.
        spectral_abscissa: f64,
        /// s_H: every vertex of `t·W` is Hurwitz for all `t ≤ s_H`.
        hurwitz_scale: f64,
    },
    /// The common-Lyapunov LMI over W.
    QuadraticStability {
        /// The certificate found, or why there is none.
        finding: QuadraticFinding,
        /// s*: the largest certified scale of W.
        certified_scale: f64,
        /// s_H (see [`Evidence::VerticesHurwitz`]).
        hurwitz_scale: f64,
    },
    /// One agent design's sampled-data loop at the sample time h.
    SampledLoop {
        /// The exact discrete map at the checked points of W (necessary).
        necessary: NecessaryCheck,
        /// The certified h_max of the loop alone, seconds (0: none).
        certified_h_max: f64,
        /// h_nec: beyond it some vertex's discrete map is not Schur, seconds.
        necessary_bound: f64,
        /// `h_max / h_nec`.
        tightness: f64,
        /// What the sufficient LMI gave at h.
        at_h: SampledFinding,
    },
    /// Assumption 1: reachability from the leader.
    LeaderReachesEveryAgent {
        /// The agents (1-based) the leader does not reach.
        unreachable: Vec<usize>,
    },
    /// Assumption 2: undirected agent links, connected union.
    AgentLinksUndirectedAndConnected {
        /// Agent links without an equal-weight reverse.
        directed_links: Vec<DirectedLink>,
        /// Connected components of the agents' union (one when it holds).
        agent_components: Vec<Vec<usize>>,
    },
    /// The observer or estimator error dynamics at h.
    Convergence(PartCertificate),
    /// The whole swarm's interconnected dynamics at h.
    Swarm {
        /// The check, or why it could not run.
        finding: SwarmFinding,
        /// The sample time h checked, seconds.
        sample_time: f64,
        /// The required minimum rate it was held to, 1/s.
        minimum_rate: f64,
    },
}

/// The outcome of the common-Lyapunov search over W.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum QuadraticFinding {
    /// A common P, verified in f64.
    Certified {
        /// `λ_min(P)` (> 0).
        min_eig_p: f64,
        /// `max_v λ_max(M_vᵀP + PM_v)` (< 0).
        max_vertex_eig: f64,
        /// α*: the decay rate P proves, 1/s.
        decay_rate: f64,
        /// No common P can prove more than this (the worst vertex's `−abscissa`), 1/s.
        rate_upper_bound: f64,
        /// How P was found.
        found_by: SdpStatus,
    },
    /// Clarabel's infeasibility certificate: no common quadratic Lyapunov function.
    Infeasible,
    /// A vertex has spectral abscissa `≥ −α`: no certificate can exist.
    VertexBound {
        /// That abscissa, 1/s.
        abscissa: f64,
    },
    /// The solver's P failed the independent f64 check.
    CheckFailed {
        /// `λ_min(P)`.
        min_eig_p: f64,
        /// `max_v λ_max(M_vᵀP + PM_v)`.
        max_vertex_eig: f64,
    },
    /// The SDP solver gave no answer.
    SolverFailed {
        /// Its status.
        status: SdpStatus,
    },
    /// No certificate and no more specific reason.
    NoCertificate,
}

/// What the sampled-data LMI gave at the sample time h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SampledFinding {
    /// Some checked point of W is not Schur stable at h: refuted, no LMI needed.
    Refuted,
    /// Certified for every w in W and every sampling interval ≤ h.
    Certified {
        /// The decay rate proved, 1/s.
        decay_rate: f64,
        /// How the certificate was found.
        found_by: SdpStatus,
        /// The independent check's largest LMI eigenvalue (< 0).
        max_lmi_eig: f64,
        /// The independent check's `λ_min(P)`.
        min_eig_p: f64,
    },
    /// Certified, but at a rate below the required minimum.
    BelowMinimum {
        /// The decay rate proved, 1/s.
        decay_rate: f64,
        /// The required minimum, 1/s.
        minimum_rate: f64,
    },
    /// The loop has more states than the LMI is attempted for.
    NotAttempted {
        /// The limit (`SampledOptions::max_lmi_states`).
        max_lmi_states: usize,
    },
    /// No verified LMI certificate at h.
    NoCertificate,
}

impl Evidence {
    /// A stable identifier of what the deciding test found, for the claims whose verdict
    /// has several possible reasons: the common-Lyapunov search (`certified`,
    /// `infeasible`, `vertex_bound`, `check_failed`, `solver_failed`, `no_certificate`),
    /// the sampled-data LMI (`refuted`, `certified`, `below_minimum`, `not_attempted`,
    /// `no_certificate`) and the swarm check (`checked`, `not_commensurate`,
    /// `not_applicable`); `None` for the others, whose verdict says it all.
    pub fn finding(&self) -> Option<&'static str> {
        Some(match self {
            Evidence::QuadraticStability { finding, .. } => match finding {
                QuadraticFinding::Certified { .. } => "certified",
                QuadraticFinding::Infeasible => "infeasible",
                QuadraticFinding::VertexBound { .. } => "vertex_bound",
                QuadraticFinding::CheckFailed { .. } => "check_failed",
                QuadraticFinding::SolverFailed { .. } => "solver_failed",
                QuadraticFinding::NoCertificate => "no_certificate",
            },
            Evidence::SampledLoop { at_h, .. } => match at_h {
                SampledFinding::Refuted => "refuted",
                SampledFinding::Certified { .. } => "certified",
                SampledFinding::BelowMinimum { .. } => "below_minimum",
                SampledFinding::NotAttempted { .. } => "not_attempted",
                SampledFinding::NoCertificate => "no_certificate",
            },
            Evidence::Swarm { finding, .. } => match finding {
                SwarmFinding::Checked(_) => "checked",
                SwarmFinding::NotCommensurate => "not_commensurate",
                SwarmFinding::NotApplicable(_) => "not_applicable",
            },
            _ => return None,
        })
    }
}
