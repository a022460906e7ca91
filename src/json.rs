//! The JSON documents of the command line (`design --json`, `design --out`,
//! `certify --json`), made here at the boundary from the library's typed results; the
//! library crates build no JSON.
//!
//! Layout of the design document: matrices are arrays of rows, poles are `[re, im]`
//! pairs. `agents` lists every agent's design (nominal model, augmented plant `Ā°, B̄°`,
//! gain `K = [K1 K2]` and its source, requested and achieved poles, pole error,
//! eigenvector condition). When every agent has the same design (one nominal model for
//! all, the common case) the document repeats it at the top level (`augmented_plant`,
//! `gain`, `requested_poles`, `achieved_poles`) for convenience; when the agents differ
//! these top-level keys are absent, so no reader takes agent 1's gain for everyone's.
//! `agents_identical` says which case holds.

use coreg_certify::deployed::SwarmFinding;
use coreg_certify::network::DiscreteOutcome;
use coreg_certify::Certification;
use coreg_design::design::{AgentDesign, Design};
use coreg_design::linalg::{to_rows, Complex};
use serde_json::{json, Value};

fn poles(poles: &[Complex]) -> Value {
    Value::Array(poles.iter().map(|z| json!([z.re, z.im])).collect())
}

fn agent(d: &AgentDesign) -> Value {
    json!({
        "agent": d.agent,
        "nominal": { "g1": d.nominal.g1, "g2": d.nominal.g2, "g3": d.nominal.g3 },
        "augmented_plant": { "A": to_rows(d.augmented_a.as_ref()), "B": to_rows(d.augmented_b.as_ref()) },
        "gain": {
            "K": to_rows(d.gain.as_ref()),
            "K1": to_rows(d.state_gain().as_ref()),
            "K2": to_rows(d.compensator_gain().as_ref()),
            "source": d.gain_source.as_str(),
        },
        "requested_poles": d.requested_poles.as_deref().map(poles),
        "achieved_poles": poles(&d.achieved_poles),
        "max_relative_pole_error": d.max_relative_pole_error,
        "eigenvector_condition": d.eigenvector_condition,
        "synthesis": d.synthesis.map(|f| json!({
            "box_scale": f.box_scale,
            "decay_rate": f.decay_rate,
            "gain_norm": f.gain_norm,
            "peak_input_per_unit_error": f.peak_input_per_unit_error,
            "solves": f.solves,
        })),
    })
}

/// The per-agent keys repeated at the top level when all agents share one design.
const SHARED_AGENT_KEYS: [&str; 4] = [
    "augmented_plant",
    "gain",
    "requested_poles",
    "achieved_poles",
];

/// The design as one JSON document (layout in the module doc).
pub fn design_document(d: &Design) -> Value {
    let agents: Vec<Value> = d.agents.iter().map(agent).collect();
    let identical = agents.windows(2).all(|w| {
        SHARED_AGENT_KEYS
            .iter()
            .chain(&["nominal"])
            .all(|k| w[0][k] == w[1][k])
    });
    let mut doc = json!({
        "scenario": d.scenario_name,
        "dimension": d.dimension,
        "order": d.order,
        "agent_count": d.agents.len(),
        "exosystem": {
            "xi": to_rows(d.exosystem.xi.as_ref()),
            "pi": to_rows(d.exosystem.pi.as_ref()),
            "leader_initial_state": d.exosystem.initial_state,
        },
        "chi": to_rows(d.chi.as_ref()),
        "riccati_residual": d.riccati_residual,
        "observer_gain": to_rows(d.observer_gain.as_ref()),
        "observer_mu": d.observer_mu,
        "estimator_mu": d.estimator_mu,
        "sample_time": d.sample_time,
        "internal_model": {
            "G1": to_rows(d.internal_model.g1.as_ref()),
            "G2": to_rows(d.internal_model.g2.as_ref()),
        },
        "offsets": d.offsets,
        "agents_identical": identical,
    });
    if let (true, Some(first), Some(object)) = (identical, agents.first(), doc.as_object_mut()) {
        for key in SHARED_AGENT_KEYS {
            object.insert(key.into(), first[key].clone());
        }
    }
    if let Some(object) = doc.as_object_mut() {
        object.insert("agents".into(), Value::Array(agents));
    }
    doc
}

/// The `certify --json` document of one configuration: provenance, the deployment's
/// conclusions, every claim (verdict, evidence, fix), and the figures behind them
/// (sampled loops, swarm, per-design robustness with the Lyapunov matrix, network).
pub fn certification_document(c: &Certification) -> Value {
    let d = &c.deployment;
    let p = &c.provenance;
    json!({
        "scenario": c.scenario_name,
        "provenance": {
            "toolkit_version": p.toolkit_version,
            "scenario_hash": p.scenario_hash.map(|h| format!("0x{h:016x}")),
            "observer_mu": p.observer_mu,
            "estimator_mu": p.estimator_mu,
            "sample_time": c.sample_time,
            "minimum_rate": p.minimum_rate,
            "poles": p.poles.iter().map(|(agents, poles)| json!({
                "agents": agents,
                "requested_poles": poles.as_ref().map(|v| v.iter().map(|(re, im)| [*re, *im]).collect::<Vec<_>>()),
            })).collect::<Vec<_>>(),
        },
        "sample_time": c.sample_time,
        "all_pass": c.all_pass(),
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
        "claims": c.claims.iter().map(|c| json!({
            "kind": c.kind.as_str(), "agents": c.kind.agents(), "name": c.name, "test": c.test, "verdict": c.verdict.as_str(), "evidence": c.evidence.text(),
            "finding": c.evidence.finding(), "fix": c.fix,
        })).collect::<Vec<_>>(),
        "sampled_loops": c.sampled.iter().map(|r| json!({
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
        "swarm": match &c.swarm {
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
        "robustness": c.robustness.iter().map(|r| json!({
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
            "unreachable_agents": c.network.unreachable_agents,
            "directed_links": c.network.directed_links.iter().map(|l| json!({
                "subgraph": l.subgraph + 1, "from": l.from, "to": l.to,
            })).collect::<Vec<_>>(),
            "agent_components": c.network.agent_components,
            "observer_floquet": {
                "spectral_radius": c.network.observer.spectral_radius,
                "period": c.network.observer.period,
                "rate_per_second": c.network.observer.rate_per_second,
            },
            "estimator_floquet": {
                "spectral_radius": c.network.estimator.spectral_radius,
                "period": c.network.estimator.period,
                "rate_per_second": c.network.estimator.rate_per_second,
            },
            "observer_discrete": discrete_json(&c.network.observer_certificate.discrete),
            "estimator_discrete": discrete_json(&c.network.estimator_certificate.discrete),
        },
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use coreg_design::design::design;
    use coreg_design::scenario::Scenario;

    const PAPER: &str = include_str!("../specs/paper.toml");

    #[test]
    fn a_shared_design_is_documented_once_per_agent_and_at_the_top() {
        let d = design(&Scenario::from_toml_str(PAPER).unwrap()).unwrap();
        let j = design_document(&d);
        for key in [
            "chi",
            "observer_gain",
            "internal_model",
            "riccati_residual",
            "agents",
        ] {
            assert!(!j[key].is_null(), "missing {key}");
        }
        assert_eq!(j["agents_identical"], true);
        assert_eq!(j["agents"].as_array().map(Vec::len), Some(4));
        for key in SHARED_AGENT_KEYS {
            assert_eq!(j[key], j["agents"][3][key], "{key}");
        }
        // Shapes: n inputs, n(m + 3) augmented states, K1 acting on col(ζ, v) (2n).
        let (n, states) = (d.dimension, d.dimension * (d.order + 3));
        assert_eq!(j["gain"]["K"].as_array().unwrap().len(), n);
        assert_eq!(j["gain"]["K"][0].as_array().unwrap().len(), states);
        assert_eq!(j["gain"]["K1"][0].as_array().unwrap().len(), 2 * n);
        assert_eq!(j["augmented_plant"]["A"].as_array().unwrap().len(), states);
        assert_eq!(
            j["internal_model"]["G2"].as_array().unwrap().len(),
            d.internal_model.g2.nrows()
        );
        assert_eq!(j["achieved_poles"][0].as_array().unwrap().len(), 2);
        // The gain is the design's, entry for entry.
        let k = &d.agents[0].gain;
        let (r, c) = (k.nrows() - 1, k.ncols() - 1);
        assert_eq!(j["gain"]["K"][r][c].as_f64(), Some(k[(r, c)]));
    }

    #[test]
    fn agents_with_different_models_get_no_top_level_gain() {
        let text = PAPER.replace(
            "nominal = { g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
            "nominal = [{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }, { g1 = 5.0, g2 = -10.0, g3 = 8.0 }, \
             { g1 = 5.0, g2 = -10.0, g3 = 8.0 }, { g1 = 4.0, g2 = -9.0, g3 = 7.0 }]",
        );
        assert_ne!(text, PAPER, "the nominal line of specs/paper.toml moved");
        let d = design(&Scenario::from_toml_str(&text).unwrap()).unwrap();
        let j = design_document(&d);
        assert_eq!(j["agents_identical"], false);
        for key in SHARED_AGENT_KEYS {
            assert!(j.get(key).is_none(), "{key} must not stand for every agent");
        }
        assert_ne!(j["agents"][0]["gain"], j["agents"][3]["gain"]);
        assert_eq!(j["agents"][3]["nominal"]["g3"], 7.0);
    }

    #[test]
    fn the_certification_document_carries_the_typed_conclusions() {
        let scenario = Scenario::from_toml_str(PAPER).unwrap();
        let d = design(&scenario).unwrap();
        // Coarse searches: this checks the document, not the figures' precision.
        let defaults = coreg_certify::CertifyOptions::default();
        let opts = coreg_certify::CertifyOptions {
            rate_tolerance: 0.05,
            scale_tolerance: 0.5,
            max_scale: 2.0,
            scale_grid: 4,
            sampled: coreg_certify::sampled::SampledOptions {
                h_tolerance: 0.5,
                ..defaults.sampled
            },
            ..defaults
        };
        let c = coreg_certify::certify(&d, &scenario.network, &opts).unwrap();
        let j = certification_document(&c);
        assert_eq!(j["scenario"], c.scenario_name.as_str());
        assert_eq!(j["all_pass"], c.all_pass());
        assert_eq!(j["sample_time"], 0.001);
        assert_eq!(j["provenance"]["sample_time"], 0.001);
        assert_eq!(
            j["deployment"]["sample_time_certified"],
            c.deployment.sample_time_certified
        );
        let claims = j["claims"].as_array().unwrap();
        assert_eq!(claims.len(), c.claims.len());
        for (doc, claim) in claims.iter().zip(&c.claims) {
            assert_eq!(doc["name"], claim.name.as_str());
            assert_eq!(doc["verdict"], claim.verdict.as_str());
            assert_eq!(doc["kind"], claim.kind.as_str());
            assert_eq!(doc["agents"], serde_json::json!(claim.kind.agents()));
            assert_eq!(doc["evidence"], claim.evidence.text());
            assert_eq!(doc["finding"], serde_json::json!(claim.evidence.finding()));
        }
        let findings: Vec<&Value> = claims.iter().map(|c| &c["finding"]).collect();
        // Nominal, vertices, LMI, sampled loop, A1, A2, observer, estimator, swarm.
        assert_eq!(
            findings,
            [
                &Value::Null,
                &Value::Null,
                &json!("certified"),
                &json!("certified"),
                &Value::Null,
                &Value::Null,
                &Value::Null,
                &Value::Null,
                &json!("checked")
            ]
        );
        let r = &c.robustness[0];
        let robust = &j["robustness"][0];
        assert_eq!(robust["certified_scale"], r.certified_scale);
        assert_eq!(robust["vertices"].as_array().map(Vec::len), Some(8));
        let k = d.agents[0].augmented_a.nrows();
        assert_eq!(robust["lyapunov_matrix"].as_array().map(Vec::len), Some(k));
        assert_eq!(
            j["network"]["observer_floquet"]["spectral_radius"],
            c.network.observer.spectral_radius
        );
        assert!(j["network"]["observer_discrete"]["steps_per_dwell"].is_u64());
    }
}
