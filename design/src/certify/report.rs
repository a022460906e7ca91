//! Rendering of a [`Certification`]: one JSON document and a Markdown report a reviewer
//! can read (verdict table first, then the figures behind each verdict).

use super::{Certification, Verdict};
use crate::linalg::to_rows;
use serde_json::{json, Value};
use std::fmt::Write as _;

impl Certification {
    /// The certification as one JSON document.
    pub fn to_json(&self) -> Value {
        json!({
            "scenario": self.scenario_name,
            "all_pass": self.all_pass(),
            "claims": self.claims.iter().map(|c| json!({
                "name": c.name, "test": c.test, "verdict": c.verdict.as_str(), "evidence": c.evidence,
            })).collect::<Vec<_>>(),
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
        }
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
        s += "| claim | verdict | test | evidence |\n|---|---|---|---|\n";
        for c in &self.claims {
            let mark = match c.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "**FAIL**",
                Verdict::NotCertified => "**NOT CERTIFIED**",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                c.name,
                mark,
                c.test,
                c.evidence.replace('|', "\\|")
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
