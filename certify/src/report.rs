//! Rendering of a [`Certification`] for people: the verdicts as plain text and a Markdown
//! report a reviewer can read (verdict table first, then the figures behind each
//! verdict), and every claim's typed [`Evidence`] in words. This is the one module that
//! makes text of the certificate's figures. The JSON document is made from the same typed
//! data at the CLI boundary (`src/json.rs` of the `coreg` binary).

use super::deployed::SwarmFinding;
use super::evidence::{Evidence, QuadraticFinding, SampledFinding};
use super::network::{DiscreteOutcome, NetworkReport, PartCertificate, PartOutcome, RadiusMethod};
use super::summary::Deployment;
use super::{Certification, Verdict};
use std::fmt::Write as _;

impl Certification {
    /// The verdicts as plain text, two lines a claim (verdict and name, then the
    /// evidence) and a closing count: what `coreg certify` prints.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for claim in &self.claims {
            let _ = writeln!(s, "{:<14} {}", claim.verdict.as_str(), claim.name);
            let _ = writeln!(s, "{:<14} {}", "", claim.evidence.text());
            if let Some(fix) = &claim.fix {
                let _ = writeln!(s, "{:<14} what would fix it: {fix}", "");
            }
        }
        let _ = writeln!(s, "\n{}", deployment_text(&self.deployment));
        let failed = self
            .claims
            .iter()
            .filter(|x| x.verdict != Verdict::Pass)
            .count();
        let _ = writeln!(
            s,
            "\n{} of {} claims pass",
            self.claims.len() - failed,
            self.claims.len()
        );
        s
    }

    /// A Markdown report: verdict table, robustness figures, vertex table, network.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# Certification report: {}\n", self.scenario_name);
        let overall = if self.all_pass() {
            "every claim passes"
        } else {
            "some claims do not pass"
        };
        let _ = writeln!(s, "Overall: **{overall}**.\n");
        let _ = writeln!(s, "{}\n", deployment_text(&self.deployment));
        let p = &self.provenance;
        let _ = writeln!(
            s,
            "Certified: scenario `{}`{}, coreg {}, sample time h = {} s, μ = {}, μ' = {}, required minimum rate r_min = {} 1/s; {}.\n",
            self.scenario_name,
            p.scenario_hash
                .map_or(String::new(), |h| format!(" (FNV-1a 64 of the file 0x{h:016x})")),
            p.toolkit_version,
            self.sample_time,
            p.observer_mu,
            p.estimator_mu,
            p.minimum_rate,
            p.poles
                .iter()
                .map(|(agents, poles)| format!(
                    "agents {:?}: {}",
                    agents,
                    poles.as_ref().map_or("a given gain".to_owned(), |v| format!(
                        "poles {}",
                        v.iter()
                            .map(|(re, im)| if *im == 0.0 { format!("{re}") } else { format!("{re}{im:+}i") })
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                ))
                .collect::<Vec<_>>()
                .join("; ")
        );
        s += "What is certified: the continuous-time loop over W (the h → 0 idealization); each \
              agent's sampled-data loop at h for every w in W and every sampling interval ≤ h \
              (sufficient LMI) with the exact discrete map checked at ≥ 10⁴ points of W \
              (necessary); the observer and estimator error dynamics of the discrete law at h \
              (exact monodromy, margin δ); the network assumptions; and the whole swarm's \
              interconnected dynamics at checked points of the boxes (necessary only). See \
              docs/model.md §M8.\n\n";
        s += "| claim | verdict | test | evidence | what would fix it |\n|---|---|---|---|---|\n";
        for c in &self.claims {
            let mark = match c.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "**FAIL**",
                Verdict::NotCertified => "**NOT CERTIFIED**",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} |",
                c.name,
                mark,
                c.test,
                c.evidence.text().replace('|', "\\|"),
                c.fix.as_deref().unwrap_or("").replace('|', "\\|")
            );
        }
        for r in &self.robustness {
            let who = r
                .agents
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ");
            let _ = writeln!(s, "\n## Robustness over W, agents {who}\n");
            match &r.certificate {
                Some(c) => {
                    let _ = writeln!(
                        s,
                        "- certified decay rate α* = {:.6} 1/s (no common P can beat the worst vertex, {:.6} 1/s)",
                        c.decay_rate, r.rate_upper_bound
                    );
                    let _ = writeln!(
                        s,
                        "- independent f64 check of P: λ_min(P) = {:.4e}, max over vertices of λ_max(M_vᵀP + PM_v) = {:.4e}",
                        c.min_eig_p, c.max_vertex_eig
                    );
                }
                None => {
                    let _ = writeln!(s, "- no verified common Lyapunov matrix over W");
                }
            }
            let _ = writeln!(
                s,
                "- largest certified scale s* = {:.4} (quadratic stability of s·W), largest vertex-Hurwitz scale s_H = {:.4}; gap {:.4}",
                r.certified_scale,
                r.hurwitz_scale,
                r.hurwitz_scale - r.certified_scale
            );
            let _ = writeln!(s, "- SDPs solved: {}\n", r.sdp_solves);
            s += "| vertex | Δγ1 | Δγ2 | Δγ3 | spectral abscissa |\n|---|---|---|---|---|\n";
            for (k, v) in r.vertices.vertices.iter().enumerate() {
                let worst = if k == r.vertices.worst {
                    " (worst)"
                } else {
                    ""
                };
                let _ = writeln!(
                    s,
                    "| {k}{worst} | {} | {} | {} | {:.6} |",
                    v.w[0], v.w[1], v.w[2], v.spectral_abscissa
                );
            }
        }
        for r in &self.sampled {
            let _ = writeln!(
                s,
                "\n## Sampled-data loop at h = {} s, agent {}\n",
                self.sample_time, r.agent
            );
            let _ = writeln!(
                s,
                "- exact discrete map: max ρ(Γ(w, h)) = {:.6} over {} points (worst w = {:?})",
                r.necessary.worst_spectral_radius, r.necessary.points_checked, r.necessary.worst_w
            );
            let _ = writeln!(
                s,
                "- certified decay rate at h: {}",
                r.certificate_at_h
                    .as_ref()
                    .map_or("none".to_owned(), |c| format!("{:.4} 1/s", c.decay_rate))
            );
            let _ = writeln!(
                s,
                "- largest certified sample time h_max = {:.5} s; necessary bound h_nec = {:.5} s; tightness {:.3}; LMI solves {}",
                r.certified_h_max, r.necessary_bound, r.tightness, r.solves
            );
        }
        let n = &self.network;
        s += "\n## Network\n\n";
        let _ = writeln!(
            s,
            "- observer error monodromy: ρ = {:.6} per {:.4} s, rate {:.4} 1/s",
            n.observer.spectral_radius, n.observer.period, n.observer.rate_per_second
        );
        let _ = writeln!(
            s,
            "- pseudo-position disagreement monodromy (consensus mode excluded): ρ = {:.6} per {:.4} s, rate {:.4} 1/s",
            n.estimator.spectral_radius, n.estimator.period, n.estimator.rate_per_second
        );
        let _ = writeln!(
            s,
            "- agents' union components: {}",
            n.agent_components_text()
        );
        s
    }
}

/// The headline: what is concluded about the deployed controller at its sample time.
fn deployment_text(d: &Deployment) -> String {
    let mut s = format!(
        "Deployed controller at h = {} s: {}.",
        d.sample_time,
        if d.sample_time_certified {
            "CERTIFIED"
        } else {
            "NOT CERTIFIED"
        }
    );
    match d.certified_sample_time_max {
        Some((h, part)) => {
            let _ = write!(
                s,
                " Largest certified sample time h_max = {h:.5} s (limited by the {}).",
                part.as_str()
            );
        }
        None => s.push_str(" No sample time is certified."),
    }
    if let Some((h, part)) = d.necessary_sample_time_bound {
        let _ = write!(
            s,
            " Necessary bound: the {} is unstable beyond h ≈ {h:.5} s.",
            part.as_str()
        );
    }
    if let Some(t) = d.tightness() {
        let _ = write!(s, " Tightness h_max / bound = {t:.2}.");
    }
    match d.predicted_rate {
        Some((r, part)) => {
            let _ = write!(
                s,
                " Predicted convergence rate at h: {r:.4} 1/s (set by the {}).",
                part.as_str()
            );
        }
        None => s.push_str(" No convergence rate is certified at h."),
    }
    s
}

fn fmt_w(w: [f64; 3]) -> String {
    format!("(Δγ1, Δγ2, Δγ3) = ({}, {}, {})", w[0], w[1], w[2])
}

/// `agent 3` or `agents 1, 2` (claim names and evidence).
pub(crate) fn agents_named(agents: &[usize]) -> String {
    format!(
        "agent{} {}",
        if agents.len() > 1 { "s" } else { "" },
        agents_text(agents)
    )
}

impl Evidence {
    /// The evidence in words, as `coreg certify` prints it and the reports show it.
    pub fn text(&self) -> String {
        match self {
            Evidence::NominalHurwitz { spectral_abscissa } => {
                format!("spectral abscissa {spectral_abscissa:.6}")
            }
            Evidence::VerticesHurwitz {
                worst_w,
                worst_vertex,
                spectral_abscissa,
                hurwitz_scale,
            } => format!(
                "worst vertex {} (#{worst_vertex}) with spectral abscissa {spectral_abscissa:.6}; all vertices Hurwitz up to s_H = {hurwitz_scale:.4}",
                fmt_w(*worst_w),
            ),
            Evidence::QuadraticStability {
                finding,
                certified_scale,
                hurwitz_scale,
            } => quadratic_text(finding, *certified_scale, *hurwitz_scale),
            Evidence::SampledLoop {
                necessary: n,
                certified_h_max,
                necessary_bound,
                tightness,
                at_h,
            } => {
                let necessary = format!(
                    "exact discrete map Γ(w, h): max ρ = {:.6} over {} points of W (8 vertices + seeded samples; worst {}{}), i.e. at best {:.4} 1/s",
                    n.worst_spectral_radius,
                    n.points_checked,
                    fmt_w(n.worst_w),
                    if n.worst_is_vertex { ", a vertex" } else { "" },
                    n.rate_per_second
                );
                let bounds = format!(
                    "largest certified sample time h_max = {certified_h_max:.5} s, necessary bound h_nec = {necessary_bound:.5} s (tightness {tightness:.2})"
                );
                let h = n.sample_time;
                match at_h {
                    SampledFinding::Refuted => format!("refuted: {necessary}; {bounds}"),
                    SampledFinding::Certified {
                        decay_rate,
                        found_by,
                        max_lmi_eig,
                        min_eig_p,
                    } => format!(
                        "certified for every w in W and every sampling interval ≤ {h} s: decay rate {decay_rate:.4} 1/s (LMI {}, independent f64 check: largest LMI eigenvalue {max_lmi_eig:.3e} < 0, λ_min(P) = {min_eig_p:.3e}); {necessary}; {bounds}",
                        found_by.found_by(),
                    ),
                    SampledFinding::BelowMinimum {
                        decay_rate,
                        minimum_rate,
                    } => format!(
                        "certified decay rate {decay_rate:.3e} 1/s is below the required minimum {minimum_rate} 1/s; {necessary}; {bounds}"
                    ),
                    SampledFinding::NotAttempted { max_lmi_states } => format!(
                        "the sampled-data LMI is not attempted for loops of more than {max_lmi_states} states (SampledOptions::max_lmi_states); {necessary}"
                    ),
                    SampledFinding::NoCertificate => {
                        format!("no verified LMI certificate at h; {necessary}; {bounds}")
                    }
                }
            }
            Evidence::LeaderReachesEveryAgent { unreachable } => {
                if unreachable.is_empty() {
                    "every agent is reachable".into()
                } else {
                    format!("not reachable from the leader: {}", agents_named(unreachable))
                }
            }
            Evidence::AgentLinksUndirectedAndConnected {
                directed_links,
                agent_components,
            } => {
                let mut why: Vec<String> = directed_links
                    .iter()
                    .map(|l| {
                        format!(
                            "subgraph {} has directed agent link {} → {} without its reverse",
                            l.subgraph + 1,
                            l.from,
                            l.to
                        )
                    })
                    .collect();
                if agent_components.len() != 1 {
                    why.push(format!(
                        "agents' union is disconnected: components {}",
                        components_text(agent_components)
                    ));
                }
                if why.is_empty() {
                    "holds".into()
                } else {
                    why.join("; ")
                }
            }
            Evidence::Convergence(part) => part.evidence(),
            Evidence::Swarm {
                finding,
                sample_time,
                minimum_rate,
            } => swarm_text(finding, *sample_time, *minimum_rate),
        }
    }
}

fn quadratic_text(finding: &QuadraticFinding, certified_scale: f64, hurwitz_scale: f64) -> String {
    let why = match finding {
        QuadraticFinding::Certified {
            min_eig_p,
            max_vertex_eig,
            decay_rate,
            rate_upper_bound,
            found_by,
        } => {
            return format!(
                "common P verified in f64: λ_min(P) = {min_eig_p:.4e}, max_v λ_max(M_vᵀP + PM_v) = {max_vertex_eig:.4e}; \
                 certified decay rate α* = {decay_rate:.6} 1/s (vertex bound {rate_upper_bound:.6}); certified scale s* = {certified_scale:.4}, \
                 vertex-Hurwitz scale s_H = {hurwitz_scale:.4}; P {}",
                found_by.found_by()
            );
        }
        QuadraticFinding::Infeasible => {
            "no common quadratic Lyapunov function exists (Clarabel's infeasibility certificate)"
                .to_owned()
        }
        QuadraticFinding::VertexBound { abscissa } => {
            format!("a vertex has spectral abscissa {abscissa:.6e} ≥ −α: no certificate can exist")
        }
        QuadraticFinding::CheckFailed {
            min_eig_p,
            max_vertex_eig,
        } => format!(
            "the solver's answer failed the independent check: λ_min(P) = {min_eig_p:.3e}, \
             max_v λ_max = {max_vertex_eig:.3e}"
        ),
        QuadraticFinding::SolverFailed { status } => {
            format!("the SDP solver gave no answer ({status:?})")
        }
        QuadraticFinding::NoCertificate => "no certificate".into(),
    };
    format!("{why}; certified scale s* = {certified_scale:.4}, s_H = {hurwitz_scale:.4}")
}

fn swarm_text(finding: &SwarmFinding, h: f64, minimum_rate: f64) -> String {
    match finding {
        SwarmFinding::Checked(c) => {
            let text = format!(
                "max ρ = {:.6} per {:.4} s period over {} points (worst: agents at {}), rate {:.4} 1/s; {} consensus mode(s) excluded (residual {:.1e}); a check at these points, not a proof for all of W",
                c.worst_spectral_radius,
                c.period,
                c.points_checked,
                c.worst_point
                    .iter()
                    .map(|w| format!("({}, {}, {})", w[0], w[1], w[2]))
                    .collect::<Vec<_>>()
                    .join(" "),
                c.rate_per_second,
                c.consensus_modes,
                c.consensus_residual
            );
            if !c.converges() {
                format!("refuted: {text}")
            } else if c.rate_per_second < minimum_rate {
                format!("rate below the required minimum {minimum_rate} 1/s: {text}")
            } else {
                text
            }
        }
        SwarmFinding::NotCommensurate => format!(
            "the dwell is not a whole number of samples of {h} s: the sampled schedule has no period to check"
        ),
        SwarmFinding::NotApplicable(why) => format!("not applicable: {why}"),
    }
}

fn agents_text(a: &[usize]) -> String {
    a.iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn components_text(c: &[Vec<usize>]) -> String {
    c.iter()
        .map(|c| format!("{{{}}}", agents_text(c)))
        .collect::<Vec<_>>()
        .join(" ")
}

impl NetworkReport {
    /// The agents' union components as text, e.g. `{1, 2} {3, 4}`.
    pub fn agent_components_text(&self) -> String {
        components_text(&self.agent_components)
    }
}

impl RadiusMethod {
    /// Words for evidence text.
    fn describe(&self) -> String {
        match self {
            RadiusMethod::ExactDense => "exact dense eigenvalues".into(),
            RadiusMethod::NormBound { power } => {
                format!("rigorous bound ‖Φ^{power}‖_∞^(1/{power}) (sparse)")
            }
        }
    }
}

impl PartCertificate {
    /// The evidence in words: ρ (and how it was obtained), δ, rate, period, offending
    /// agents, the continuous reference.
    pub fn evidence(&self) -> String {
        let mut parts = Vec::new();
        match &self.outcome {
            PartOutcome::Unreachable { agents } => parts.push(format!(
                "agent(s) {} not reachable from the leader: their observer error cannot decay",
                agents_text(agents)
            )),
            PartOutcome::Disconnected {
                isolated,
                components,
            } => {
                let who = if isolated.is_empty() {
                    String::new()
                } else {
                    format!("agent(s) {} isolated; ", agents_text(isolated))
                };
                parts.push(format!(
                    "{who}agents' union is disconnected (components {}): separate components never agree",
                    components_text(components)
                ));
            }
            _ => {}
        }
        match &self.discrete {
            DiscreteOutcome::Monodromy(d) => {
                let f = &d.floquet;
                let bound = match f.radius.method {
                    RadiusMethod::ExactDense => "ρ =",
                    RadiusMethod::NormBound { .. } => "ρ ≤",
                };
                let mut s = format!(
                    "discrete law at h = {} s ({} samples per dwell): {bound} {:.6} per {:.4} s period ({}",
                    d.sample_time,
                    d.steps_per_dwell,
                    f.spectral_radius,
                    f.period,
                    f.radius.method.describe()
                );
                if let RadiusMethod::NormBound { .. } = f.radius.method {
                    s.push_str(&format!(
                        ", relative rounding allowance {:.1e} added; trace lower bound ρ ≥ {:.6}",
                        f.radius.allowance, f.radius.lower
                    ));
                }
                s.push_str(&format!("), certified rate {:.4} 1/s", f.rate_per_second));
                if let Some(m) = &self.margin {
                    s.push_str(&format!(
                        "; required ρ ≤ 1 − δ = {:.6} (δ = {:.3e} from r_min = {} 1/s)",
                        m.max_radius(),
                        m.delta,
                        m.min_rate
                    ));
                }
                parts.push(s);
                if let PartOutcome::BelowMinimum { refuted } = self.outcome {
                    parts.push(format!(
                        "certified rate {:.3e} 1/s is below the required minimum {} 1/s{}",
                        f.rate_per_second,
                        self.margin.map_or(0.0, |m| m.min_rate),
                        if refuted {
                            " (proved: the radius itself exceeds 1 − δ)"
                        } else {
                            " (no proof of the required rate)"
                        }
                    ));
                }
            }
            DiscreteOutcome::NotCommensurate {
                dwell,
                sample_time,
                ratio,
            } => parts.push(format!(
                "dwell τ = {dwell} s is not a whole number of samples h = {sample_time} s \
                 (τ/h = {ratio}): the sampled schedule is aperiodic, no monodromy"
            )),
            DiscreteOutcome::InvalidSampleTime { sample_time } => parts.push(format!(
                "sample time {sample_time} s is not positive and finite"
            )),
        }
        let c = &self.continuous;
        parts.push(format!(
            "continuous-time reference ρ {} {:.6} per {:.4} s, rate {:.4} 1/s",
            if c.radius.method == RadiusMethod::ExactDense {
                "="
            } else {
                "≤"
            },
            c.spectral_radius,
            c.period,
            c.rate_per_second
        ));
        parts.join("; ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn swarm_check(rho: f64, rate: f64) -> crate::swarm::SwarmCheck {
        crate::swarm::SwarmCheck {
            sample_time: 0.001,
            period: 0.6,
            steps_per_period: 600,
            worst_spectral_radius: rho,
            rate_per_second: rate,
            worst_point: vec![[1.0, -2.0, 0.5]],
            points_checked: 64,
            consensus_modes: 3,
            consensus_residual: 3e-13,
        }
    }

    /// The swarm check's three verdicts read differently: refuted (ρ ≥ 1), below the
    /// required rate, and a pass; the figures are spelled out in each.
    #[test]
    fn the_swarm_evidence_says_which_verdict_it_supports() {
        let figures = "max ρ = 0.900000 per 0.6000 s period over 64 points (worst: agents at \
                       (1, -2, 0.5)), rate 0.1756 1/s; 3 consensus mode(s) excluded (residual \
                       3.0e-13); a check at these points, not a proof for all of W";
        let pass = SwarmFinding::Checked(swarm_check(0.9, 0.1756));
        assert_eq!(swarm_text(&pass, 0.001, 0.01), figures);
        assert_eq!(
            swarm_text(&pass, 0.001, 0.5),
            format!("rate below the required minimum 0.5 1/s: {figures}")
        );
        // At the required rate exactly the check passes (`<`, not `≤`).
        assert_eq!(swarm_text(&pass, 0.001, 0.1756), figures);
        let refuted = SwarmFinding::Checked(swarm_check(1.0, -0.0));
        assert!(swarm_text(&refuted, 0.001, 0.01).starts_with("refuted: max ρ = 1.000000"));
    }

    #[test]
    fn radius_methods_are_named() {
        assert_eq!(
            RadiusMethod::ExactDense.describe(),
            "exact dense eigenvalues"
        );
        assert_eq!(
            RadiusMethod::NormBound { power: 8 }.describe(),
            "rigorous bound ‖Φ^8‖_∞^(1/8) (sparse)"
        );
    }

    #[test]
    fn agent_lists_and_components_are_spelled_out() {
        assert_eq!(agents_named(&[3]), "agent 3");
        assert_eq!(agents_named(&[3, 4]), "agents 3, 4");
        assert_eq!(components_text(&[vec![1, 2], vec![3]]), "{1, 2} {3}");
        assert_eq!(fmt_w([1.0, -2.5, 0.0]), "(Δγ1, Δγ2, Δγ3) = (1, -2.5, 0)");
    }

    /// The typed evidence of each finding reads as its own sentence.
    #[test]
    fn every_quadratic_finding_has_its_own_words() {
        let text = |f| quadratic_text(&f, 0.5, 1.25);
        assert_eq!(
            text(QuadraticFinding::Infeasible),
            "no common quadratic Lyapunov function exists (Clarabel's infeasibility certificate); certified scale s* = 0.5000, s_H = 1.2500"
        );
        assert!(text(QuadraticFinding::VertexBound { abscissa: 0.25 })
            .starts_with("a vertex has spectral abscissa 2.500000e-1 ≥ −α"));
        assert!(text(QuadraticFinding::CheckFailed {
            min_eig_p: -1.0,
            max_vertex_eig: 2.0
        })
        .contains("λ_min(P) = -1.000e0"));
        assert!(text(QuadraticFinding::NoCertificate).starts_with("no certificate;"));
    }
}
