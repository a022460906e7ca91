//! The deployed controller at its sample time: the sampled-data figures of every part
//! and of their interconnection, combined into the largest certified sample time, the
//! necessary bound and the predicted rate ([`super::summary::Deployment`]).
//!
//! Parts (docs/model.md §M8): each distinct agent design's sampled-data loop
//! ([`super::sampled`]: an LMI proving stability for every sampling interval ≤ h_max,
//! and the exact discrete map over W, whose failure refutes), the observer and the
//! estimator ([`super::network`]: exact discrete monodromies, at steps h that divide the
//! dwell), and the whole swarm ([`super::swarm`]: the exact interconnected dynamics at
//! checked points — necessary).
//!
//! **Certified h_max.** The largest h ≤ min over designs of the loop's certified h_max
//! at which the observer and estimator claims pass and the swarm check passes. On a
//! switching network only steps `h = τ/q` (q = 1, 2, …) are candidates — the network
//! certificate needs a dwell that is a whole number of samples — so the search walks q
//! upward from `⌈τ/h_loop⌉`. On a static network the loop's h_max is checked and, if a
//! network part fails there, bisected.
//!
//! **Necessary bound.** The smallest h known to fail: the loop's h_nec (bisected: some
//! checked point of W is not Schur just above it), or the smallest candidate step at
//! which the observer, estimator or swarm is refuted (exact spectra), whichever is
//! smaller. Beyond it the controller is known to fail somewhere; below it nothing is
//! refuted (but not everything is proved: that is h_max).

use super::network::{certify_part, NetworkOptions, Part as NetworkPart, PartOutcome};
use super::sampled::SampledLoopReport;
use super::summary::Part;
use super::swarm::{check_swarm, SwarmCheck, SwarmError, SwarmOptions, SwarmOutcome};
use coreg_design::design::Design;
use coreg_design::linalg::EigenError;
use coreg_design::scenario::Network;

/// The swarm check at one sample time, or why it could not run.
#[derive(Debug, Clone, PartialEq)]
pub enum SwarmFinding {
    /// Checked.
    Checked(SwarmCheck),
    /// The dwell is not a whole number of samples: no periodic monodromy.
    NotCommensurate,
    /// An agent has no consensus equilibrium family (γ3 = 0 with γ1 ≠ 0 at some point,
    /// or a singular internal-model gain block): the check does not apply.
    NotApplicable(String),
}

impl SwarmFinding {
    /// Whether every checked point contracts.
    pub fn converges(&self) -> bool {
        matches!(self, SwarmFinding::Checked(c) if c.converges())
    }

    /// Whether some checked point provably diverges (ρ ≥ 1).
    pub fn refuted(&self) -> bool {
        matches!(self, SwarmFinding::Checked(c) if !c.converges())
    }
}

/// The swarm check at `h`, errors other than eigenvalue failures turned into findings.
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn swarm_finding(
    design: &Design,
    network: &Network,
    h: f64,
    opts: &SwarmOptions,
) -> Result<SwarmFinding, EigenError> {
    match check_swarm(design, network, h, opts) {
        Ok(SwarmOutcome::Checked(c)) => Ok(SwarmFinding::Checked(c)),
        Ok(SwarmOutcome::NotCommensurate { .. }) => Ok(SwarmFinding::NotCommensurate),
        Err(SwarmError::Eigen(e)) => Err(e),
        Err(e) => Ok(SwarmFinding::NotApplicable(e.to_string())),
    }
}

/// Whether the observer, the estimator and the swarm all pass at `h`, and which part
/// fails first (with whether that failure is a refutation).
fn network_and_swarm_at(
    design: &Design,
    network: &Network,
    h: f64,
    net_opts: &NetworkOptions,
    swarm_opts: &SwarmOptions,
) -> Result<Option<(Part, bool)>, EigenError> {
    let opts = NetworkOptions {
        sample_time: h,
        ..*net_opts
    };
    for (part, which) in [
        (Part::Observer, NetworkPart::Observer),
        (Part::Estimator, NetworkPart::Estimator),
    ] {
        let c = certify_part(design, network, which, &opts)?;
        match c.outcome {
            PartOutcome::Met => {}
            PartOutcome::BelowMinimum { refuted } => return Ok(Some((part, refuted))),
            _ => return Ok(Some((part, false))),
        }
    }
    let s = swarm_finding(design, network, h, swarm_opts)?;
    if s.converges() {
        Ok(None)
    } else {
        Ok(Some((Part::Swarm, s.refuted())))
    }
}

/// The sample-time figures of the whole scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleTimeFigures {
    /// Largest certified h and its limiting part.
    pub certified_max: Option<(f64, Part)>,
    /// Smallest h known to fail and the part that fails there.
    pub necessary_bound: Option<(f64, Part)>,
    /// Candidate steps evaluated in the searches.
    pub candidates_checked: usize,
}

/// Largest number of dwell divisions q tried (`h = τ/q`).
const MAX_DIVISIONS: usize = 100_000;
/// Candidate steps above the loop's h_max checked for a refutation.
const REFUTE_SCAN: usize = 4;
/// Candidate steps at and below the loop's h_max tried for a certificate.
const CERTIFY_SCAN: usize = 16;

/// The certified h_max and the necessary bound of the scheme (module docs), given each
/// design's loop report.
///
/// # Errors
/// [`EigenError`] if an eigenvalue iteration fails.
pub fn sample_time_figures(
    design: &Design,
    network: &Network,
    loops: &[SampledLoopReport],
    net_opts: &NetworkOptions,
    swarm_opts: &SwarmOptions,
) -> Result<SampleTimeFigures, EigenError> {
    let loop_max = loops
        .iter()
        .map(|r| r.certified_h_max)
        .fold(f64::INFINITY, f64::min);
    let loop_nec = loops
        .iter()
        .map(|r| r.necessary_bound)
        .fold(f64::INFINITY, f64::min);
    let mut checked = 0;
    let mut certified_max = None;
    let mut necessary_bound =
        (loop_nec.is_finite() && loop_nec > 0.0).then_some((loop_nec, Part::AgentLoop));
    let refute = |h: f64, part: Part, nb: &mut Option<(f64, Part)>| {
        if nb.is_none_or(|(b, _)| h < b) {
            *nb = Some((h, part));
        }
    };
    match network {
        Network::Switching { dwell, .. } => {
            let dwell = *dwell;
            // q0: the first division whose step τ/q0 is within the loop's h_max.
            let q0 = (loop_max > 0.0 && loop_max.is_finite())
                .then(|| (dwell / loop_max * (1.0 - 1e-12)).ceil().max(1.0) as usize)
                .filter(|&q| q <= MAX_DIVISIONS);
            // Refutations just above the loop's bound (the REFUTE_SCAN steps below it).
            let above_end = q0.unwrap_or(MAX_DIVISIONS + 1).min(MAX_DIVISIONS + 1);
            for q in above_end.saturating_sub(REFUTE_SCAN).max(1)..above_end {
                let h = dwell / q as f64;
                if necessary_bound.is_some_and(|(b, _)| h >= b) {
                    continue;
                }
                checked += 1;
                if let Some((part, true)) =
                    network_and_swarm_at(design, network, h, net_opts, swarm_opts)?
                {
                    refute(h, part, &mut necessary_bound);
                }
            }
            if let Some(q0) = q0 {
                let mut limited_by = Part::AgentLoop;
                for q in q0..(q0 + CERTIFY_SCAN).min(MAX_DIVISIONS + 1) {
                    let h = dwell / q as f64;
                    checked += 1;
                    match network_and_swarm_at(design, network, h, net_opts, swarm_opts)? {
                        None => {
                            certified_max = Some((h, limited_by));
                            break;
                        }
                        Some((part, refuted)) => {
                            if refuted {
                                refute(h, part, &mut necessary_bound);
                            }
                            limited_by = part;
                        }
                    }
                }
            }
        }
        Network::Static(_) => {
            if loop_max > 0.0 && loop_max.is_finite() {
                checked += 1;
                match network_and_swarm_at(design, network, loop_max, net_opts, swarm_opts)? {
                    None => certified_max = Some((loop_max, Part::AgentLoop)),
                    Some((part, refuted)) => {
                        if refuted {
                            refute(loop_max, part, &mut necessary_bound);
                        }
                        // The part that fails at the bracket's upper end `hi`: what limits
                        // the certified step, and what a refutation there names.
                        let (mut lo, mut hi, mut limited_by) = (0.0, loop_max, part);
                        for _ in 0..40 {
                            let mid = 0.5 * (lo + hi);
                            checked += 1;
                            match network_and_swarm_at(design, network, mid, net_opts, swarm_opts)?
                            {
                                None => lo = mid,
                                Some((failing, refuted)) => {
                                    if refuted {
                                        refute(mid, failing, &mut necessary_bound);
                                    }
                                    (hi, limited_by) = (mid, failing);
                                }
                            }
                            if hi - lo <= 1e-3 * hi {
                                break;
                            }
                        }
                        if lo > 0.0 {
                            certified_max = Some((lo, limited_by));
                        }
                    }
                }
            }
        }
    }
    Ok(SampleTimeFigures {
        certified_max,
        necessary_bound,
        candidates_checked: checked,
    })
}

#[cfg(test)]
mod tests;
