//! Rendering of a [`Certification`]: one JSON document and a Markdown report a reviewer
//! can read (verdict table first, then the figures behind each verdict).

use super::deployed::SwarmFinding;
use super::network::DiscreteOutcome;
use super::summary::Deployment;
use super::{Certification, Verdict};
use coreg_design::linalg::to_rows;
use serde_json::{json, Value};
use std::fmt::Write as _;

impl Certification {
    /// The certification as one JSON document.
    pub fn to_json(&self) -> Value {
        let d = &self.deployment;
        let p = &self.provenance;
        json!({
            "scenario": self.scenario_name,
            "provenance": {
                "toolkit_version": p.toolkit_version,
                "scenario_hash": p.scenario_hash.map(|h| format!("0x{h:016x}")),
                "observer_mu": p.observer_mu,
                "estimator_mu": p.estimator_mu,
                "sample_time": self.sample_time,
                "minimum_rate": p.minimum_rate,
                "poles": p.poles.iter().map(|(agents, poles)| json!({
                    "agents": agents,
                    "requested_poles": poles.as_ref().map(|v| v.iter().map(|(re, im)| [*re, *im]).collect::<Vec<_>>()),
                })).collect::<Vec<_>>(),
            },
            "sample_time": self.sample_time,
            "all_pass": self.all_pass(),
            "deployment": {
                "sample_time": d.sample_time,
                "sample_time_certified": d.sample_time_certified,
                "certified_sample_time_max": d.certified_sample_time_max.map(|x| x.0),
                "certified_sample_time_max_limited_by": d.certified_sample_time_max.map(|x| x.1.as_str()),
                "necessary_sample_time_bound": d.necessary_sample_time_bound.map(|x| x.0),
                "necessary_sample_time_bound_part": d.necessary_sample_time_bound.map(|x| x.1.as_str()),
                "tightness": d.tightness(),
                "predicted_rate": d.predicted_rate.map(|x| x.0),
                "predicted_rate_part": d.predicted_rate.map(|x| x.1.as_str()),
                "failed_claims": d.failed_claims,
            },
            "claims": self.claims.iter().map(|c| json!({
                "name": c.name, "test": c.test, "verdict": c.verdict.as_str(), "evidence": c.evidence,
                "fix": c.fix,
            })).collect::<Vec<_>>(),
            "sampled_loops": self.sampled.iter().map(|r| json!({
                "agent": r.agent,
                "necessary_worst_spectral_radius": r.necessary.worst_spectral_radius,
                "necessary_worst_w": r.necessary.worst_w,
                "necessary_points": r.necessary.points_checked,
                "necessary_bound": r.necessary_bound,
                "certified_sample_time_max": r.certified_h_max,
                "tightness": r.tightness,
                "certified_rate_at_h": r.certificate_at_h.as_ref().map(|c| c.decay_rate),
                "lmi_solves": r.solves,
            })).collect::<Vec<_>>(),
            "swarm": match &self.swarm {
                SwarmFinding::Checked(c) => json!({
                    "worst_spectral_radius": c.worst_spectral_radius,
                    "period": c.period,
                    "rate_per_second": c.rate_per_second,
                    "points_checked": c.points_checked,
                    "worst_point": c.worst_point,
                }),
                SwarmFinding::NotCommensurate => json!("dwell not a whole number of samples"),
                SwarmFinding::NotApplicable(why) => json!(why),
            },
            "robustness": self.robustness.iter().map(|r| json!({
                "agents": r.agents,
                "vertices": r.vertices.vertices.iter().map(|v| json!({
                    "w": v.w,
                    "spectral_abscissa": v.spectral_abscissa,
                    "eigenvalues": v.eigenvalues.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
                })).collect::<Vec<_>>(),
                "worst_vertex": r.vertices.worst,
                "all_vertices_hurwitz": r.vertices.all_hurwitz(),
                "certified_decay_rate": r.certificate.as_ref().map(|c| c.decay_rate),
                "decay_rate_upper_bound": r.rate_upper_bound,
                "lyapunov_matrix": r.certificate.as_ref().map(|c| to_rows(c.p.as_ref())),
                "lyapunov_min_eig": r.certificate.as_ref().map(|c| c.min_eig_p),
                "lyapunov_max_vertex_eig": r.certificate.as_ref().map(|c| c.max_vertex_eig),
                "certified_scale": r.certified_scale,
                "hurwitz_scale": r.hurwitz_scale,
                "sdp_solves": r.sdp_solves,
            })).collect::<Vec<_>>(),
            "network": {
                "unreachable_agents": self.network.unreachable_agents,
                "directed_links": self.network.directed_links.iter().map(|l| json!({
                    "subgraph": l.subgraph + 1, "from": l.from, "to": l.to,
                })).collect::<Vec<_>>(),
                "agent_components": self.network.agent_components,
                "observer_floquet": {
                    "spectral_radius": self.network.observer.spectral_radius,
                    "period": self.network.observer.period,
                    "rate_per_second": self.network.observer.rate_per_second,
                },
                "estimator_floquet": {
                    "spectral_radius": self.network.estimator.spectral_radius,
                    "period": self.network.estimator.period,
                    "rate_per_second": self.network.estimator.rate_per_second,
                },
                "observer_discrete": discrete_json(&self.network.observer_certificate.discrete),
                "estimator_discrete": discrete_json(&self.network.estimator_certificate.discrete),
            },
        })
    }

    /// The verdicts as plain text, two lines a claim (verdict and name, then the
    /// evidence) and a closing count: what `coreg certify` prints.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        for claim in &self.claims {
            let _ = writeln!(s, "{:<14} {}", claim.verdict.as_str(), claim.name);
            let _ = writeln!(s, "{:<14} {}", "", claim.evidence);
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
                c.evidence.replace('|', "\\|"),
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

fn discrete_json(d: &DiscreteOutcome) -> Value {
    match d {
        DiscreteOutcome::Monodromy(m) => json!({
            "sample_time": m.sample_time,
            "steps_per_dwell": m.steps_per_dwell,
            "spectral_radius": m.floquet.spectral_radius,
            "period": m.floquet.period,
            "rate_per_second": m.floquet.rate_per_second,
        }),
        other => json!(format!("{other:?}")),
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
