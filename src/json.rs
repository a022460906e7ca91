//! The JSON documents of the command line (`design --json`, `design --out`), made here at
//! the boundary from the library's typed results; the library crates build no JSON.
//!
//! Layout of the design document: matrices are arrays of rows, poles are `[re, im]`
//! pairs. `agents` lists every agent's design (nominal model, augmented plant `Ā°, B̄°`,
//! gain `K = [K1 K2]` and its source, requested and achieved poles, pole error,
//! eigenvector condition). When every agent has the same design (one nominal model for
//! all, the common case) the document repeats it at the top level (`augmented_plant`,
//! `gain`, `requested_poles`, `achieved_poles`) for convenience; when the agents differ
//! these top-level keys are absent, so no reader takes agent 1's gain for everyone's.
//! `agents_identical` says which case holds.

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
}
