//! Rendering of a [`Certification`] for people: the verdicts as plain text and a Markdown
//! report a reviewer can read (verdict table first, then the figures behind each
//! verdict). The JSON document is made from the same typed data at the CLI boundary
//! (`src/json.rs` of the `coreg` binary).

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
