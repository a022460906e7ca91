//! Tests of scenario parsing and validation: the shipped scenarios parse, each kind of
//! bad input gets its own message with its field path, and no input panics.

use super::*;
use proptest::prelude::*;

const PAPER: &str = include_str!("../../../specs/paper.toml");
const COMPARATIVE: &str = include_str!("../../../specs/comparative.toml");

fn problems(text: &str) -> Vec<Problem> {
    match Scenario::from_toml_str(text) {
        Err(ScenarioError::Invalid { problems }) => problems,
        other => panic!("expected validation problems, got {other:?}"),
    }
}

/// Replaces exactly one occurrence of `from` in the paper scenario.
fn paper_with(from: &str, to: &str) -> String {
    assert_eq!(PAPER.matches(from).count(), 1, "ambiguous edit {from:?}");
    PAPER.replace(from, to)
}

fn assert_problem(text: &str, field: &str, reason_part: &str) {
    let ps = problems(text);
    assert!(
        ps.iter()
            .any(|p| p.field == field && p.reason.contains(reason_part)),
        "expected `{field}: …{reason_part}…` among {ps:#?}"
    );
}

#[test]
fn paper_scenario_encodes_section_5() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    assert_eq!((s.agent_count(), s.dimension, s.order()), (4, 3, 1));
    assert_eq!(s.augmented_size(), 12);
    assert_eq!(s.agents[2].nominal.g2, -10.0);
    assert_eq!(s.agents[0].uncertainty.g2, Interval { lo: -2.0, hi: 2.0 });
    assert_eq!(s.path[1], vec![2.0, 4.0, 1.0]);
    let Network::Switching { subgraphs, dwell } = &s.network else {
        panic!("paper network switches")
    };
    assert_eq!((subgraphs.len(), *dwell), (6, 0.1));
    // G2 is the undirected link 1 — 2: two directed edges.
    assert_eq!(subgraphs[1].edges.len(), 2);
    let union = s.network.union();
    let (l, h) = union.laplacian_and_leader_matrix();
    // Agents' union is the cycle 1–2–3–4–1: every degree is 2; leader reaches 1 and 3.
    for i in 0..4 {
        assert_eq!(l[(i, i)], 2.0);
    }
    assert_eq!(
        (h[(0, 0)], h[(1, 1)], h[(2, 2)], h[(3, 3)]),
        (3.0, 2.0, 3.0, 2.0)
    );
    let GainDesign::Robust { poles } = &s.control.gain_design else {
        panic!("paper places poles robustly")
    };
    assert_eq!(poles.len(), 12);
    let sim = s.simulation.as_ref().unwrap();
    assert_eq!(sim.true_uncertainty.len(), 4);
    assert!(sim
        .true_uncertainty
        .iter()
        .all(|&w| s.agents[0].uncertainty.contains(w)));
    assert_eq!(s.network.active_index(0.05), 0);
    assert_eq!(s.network.active_index(0.65), 0);
    assert_eq!(s.network.active_index(0.55), 5);
}

#[test]
fn comparative_scenario_has_order_two() {
    let s = Scenario::from_toml_str(COMPARATIVE).unwrap();
    assert_eq!((s.order(), s.augmented_size()), (2, 15));
}

#[test]
fn zero_input_gain_is_not_controllable() {
    assert_problem(
        &paper_with("g3 = 8.0", "g3 = 0.0"),
        "agents.nominal.g3",
        "must be non-zero, the agent is not controllable",
    );
}

#[test]
fn per_agent_nominal_paths_are_indexed() {
    let text = paper_with(
        "nominal = { g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
        "nominal = [{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }, { g1 = 5.0, g2 = -10.0, g3 = 8.0 }, \
         { g1 = 5.0, g2 = -10.0, g3 = 0.0 }, { g1 = 5.0, g2 = -10.0, g3 = 8.0 }]",
    );
    assert_problem(&text, "agents.nominal[2].g3", "not controllable");
    let text = paper_with(
        "nominal = { g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
        "nominal = [{ g1 = 5.0, g2 = -10.0, g3 = 8.0 }]",
    );
    assert_problem(&text, "agents.nominal", "one entry per agent (4), got 1");
}

#[test]
fn wrong_lengths_are_reported_per_field() {
    assert_problem(
        &paper_with("[2.0, 4.0, 1.0]]", "[2.0, 4.0]]"),
        "path.coefficients[1]",
        "must have n = 3 entries, got 2",
    );
    assert_problem(
        &paper_with("[-5.0, 0.0, -3.0]]", "]"),
        "formation.offsets",
        "must list 4 offsets",
    );
    assert_problem(
        &paper_with("-10.0, -10.5]", "-10.0]"),
        "control.poles",
        "must list n(m+3) = 12 poles",
    );
}

#[test]
fn non_finite_numbers_are_rejected() {
    assert_problem(
        &paper_with("g1 = 5.0", "g1 = nan"),
        "agents.nominal.g1",
        "finite",
    );
    assert_problem(
        &paper_with("[0.0, 0.0, 5.0]", "[0.0, inf, 5.0]"),
        "formation.offsets[1][1]",
        "finite",
    );
    assert_problem(
        &paper_with("mu = 10.0\n\n[estimator]", "mu = inf\n\n[estimator]"),
        "observer.mu",
        "finite",
    );
}

#[test]
fn uncertainty_intervals_must_be_nonempty_and_contain_zero() {
    assert_problem(
        &paper_with("g2 = [-2.0, 2.0]", "g2 = [2.0, -2.0]"),
        "agents.uncertainty.g2",
        "is empty",
    );
    assert_problem(
        &paper_with("g3 = [-1.0, 1.0]", "g3 = [0.5, 1.0]"),
        "agents.uncertainty.g3",
        "must contain 0",
    );
    assert_problem(
        &paper_with("g1 = [-1.0, 1.0]", "g1 = [-1.0]"),
        "agents.uncertainty.g1",
        "interval [lo, hi]",
    );
}

#[test]
fn poles_must_be_stable_and_paired() {
    assert_problem(
        &paper_with("-5.0, -5.5,", "0.0, -5.5,"),
        "control.poles[0]",
        "strictly in the left half plane",
    );
    assert_problem(
        &paper_with("-5.0, -5.5,", "{ re = -5.0, im = 1.0 }, -5.5,"),
        "control.poles",
        "no conjugate partner",
    );
    let paired = paper_with(
        "-5.0, -5.5,",
        "{ re = -5.0, im = 1.0 }, { re = -5.0, im = -1.0 },",
    );
    Scenario::from_toml_str(&paired).unwrap();
}

#[test]
fn network_problems_are_named() {
    assert_problem(
        &paper_with("1 — 4.\ndwell = 0.1", "1 — 4.\ndwell = 0.0"),
        "network.dwell",
        "positive",
    );
    assert_problem(
        &paper_with("{ between = [3, 4] }", "{ between = [3, 7] }"),
        "network.subgraphs[3].edges[0].between[1]",
        "unknown node 7",
    );
    assert_problem(
        &paper_with("{ from = 0, to = 3 }", "{ from = 3, to = 0 }"),
        "network.subgraphs[4].edges[0].to",
        "the leader never receives",
    );
    assert_problem(
        &paper_with("{ from = 0, to = 3 }", "{ from = 2, to = 2 }"),
        "network.subgraphs[4].edges[0]",
        "self-loop",
    );
    assert_problem(
        &paper_with("{ from = 0, to = 3 }", "{ from = 0 }"),
        "network.subgraphs[4].edges[0]",
        "must be either",
    );
}

#[test]
fn every_problem_is_reported_at_once() {
    let text = paper_with("g3 = 8.0", "g3 = 0.0")
        .replace("dwell = 0.1", "dwell = -1.0")
        .replace("sample_time = 0.001", "sample_time = 0.0");
    let ps = problems(&text);
    let fields: Vec<&str> = ps.iter().map(|p| p.field.as_str()).collect();
    for f in ["agents.nominal.g3", "network.dwell", "control.sample_time"] {
        assert!(fields.contains(&f), "{f} missing from {fields:?}");
    }
    let shown = ScenarioError::Invalid { problems: ps }.to_string();
    assert!(shown.contains("agents.nominal.g3: must be non-zero"));
}

#[test]
fn given_gain_must_have_the_augmented_shape() {
    let k = "gain = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]";
    let text = PAPER.replace("placement = \"robust\"\n", "").replace(
        "poles = [-5.0, -5.5, -6.0, -6.5, -7.0, -7.5, -8.0, -8.5, -9.0, -9.5, -10.0, -10.5]",
        k,
    );
    assert_problem(&text, "control.gain[0]", "must have n = 12 entries");
}

#[test]
fn syntax_and_unknown_keys_are_parse_errors() {
    assert!(matches!(
        Scenario::from_toml_str("name = "),
        Err(ScenarioError::Parse { .. })
    ));
    let e =
        Scenario::from_toml_str(&paper_with("[observer]", "[observer]\nmuu = 1.0")).unwrap_err();
    assert!(e.to_string().contains("muu"), "{e}");
}

#[test]
fn empty_document_lists_required_sections() {
    let ps = problems("");
    let fields: Vec<&str> = ps.iter().map(|p| p.field.as_str()).collect();
    for f in [
        "name",
        "agents",
        "path",
        "formation",
        "network",
        "observer.mu",
        "control",
    ] {
        assert!(fields.contains(&f), "{f} missing from {fields:?}");
    }
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-20.0f64..20.0).prop_map(|x| format!("{x:?}")),
        Just("0.0".to_string()),
        Just("nan".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        (-3i64..9).prop_map(|k| k.to_string()),
    ]
}

fn vector(max_len: usize) -> impl Strategy<Value = String> {
    proptest::collection::vec(number(), 0..max_len).prop_map(|v| format!("[{}]", v.join(", ")))
}

fn vectors(max_rows: usize, max_len: usize) -> impl Strategy<Value = String> {
    proptest::collection::vec(vector(max_len), 0..max_rows)
        .prop_map(|v| format!("[{}]", v.join(", ")))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(1477), ..ProptestConfig::default() })]

    /// Random values in every numeric slot of the paper scenario never panic the
    /// validator; whenever it accepts, the invariants of `Scenario` hold.
    #[test]
    fn validator_never_panics_on_mutated_scenarios(
        count in -1i64..6, dimension in -1i64..5,
        g in proptest::collection::vec(number(), 3),
        w in proptest::collection::vec(vector(3), 3),
        coefficients in vectors(5, 4),
        offsets in vectors(6, 4),
        dwell in number(),
        edge in (-1i64..7, -1i64..7),
        mu in number(),
        poles in vector(16),
        sample_time in number(),
        positions in vectors(6, 4),
    ) {
        let text = format!(
            "name = \"fuzz\"\n[agents]\ncount = {count}\ndimension = {dimension}\n\
             nominal = {{ g1 = {}, g2 = {}, g3 = {} }}\n\
             uncertainty = {{ g1 = {}, g2 = {}, g3 = {} }}\n\
             [path]\ncoefficients = {coefficients}\n[formation]\noffsets = {offsets}\n\
             [network]\ndwell = {dwell}\n[[network.subgraphs]]\nedges = [{{ from = {}, to = {} }}]\n\
             [[network.subgraphs]]\nedges = [{{ between = [{}, {}] }}]\n\
             [observer]\nmu = {mu}\n[estimator]\nmu = {mu}\n\
             [control]\npoles = {poles}\nsample_time = {sample_time}\n\
             [simulation]\nhorizon = 1.0\ninitial_positions = {positions}\ninitial_velocities = {positions}\n",
            g[0], g[1], g[2], w[0], w[1], w[2], edge.0, edge.1, edge.0, edge.1,
        );
        if let Ok(s) = Scenario::from_toml_str(&text) {
            prop_assert!(s.dimension >= 1 && !s.agents.is_empty());
            prop_assert!(s.path.iter().all(|a| a.len() == s.dimension));
            prop_assert!(s.agents.iter().all(|a| a.nominal.g3 != 0.0 && a.nominal.g3.is_finite()));
            prop_assert!(s.offsets.len() == s.agents.len());
            prop_assert!(s.control.sample_time > 0.0);
        }
    }

    /// Arbitrary text never panics either.
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let _ = Scenario::from_toml_str(&text);
    }
}

#[test]
fn certification_requirements_default_and_are_validated() {
    let s = Scenario::from_toml_str(PAPER).unwrap();
    assert_eq!(
        s.certification.minimum_rate,
        CertificationSpec::DEFAULT_MINIMUM_RATE
    );
    let with = |table: &str| format!("{PAPER}\n[certification]\n{table}\n");
    let s = Scenario::from_toml_str(&with("minimum_rate = 0.25")).unwrap();
    assert_eq!(s.certification.minimum_rate, 0.25);
    assert_problem(
        &with("minimum_rate = -1.0"),
        "certification.minimum_rate",
        "must be positive",
    );
    assert_problem(
        &with("minimum_rate = nan"),
        "certification.minimum_rate",
        "finite",
    );
    assert!(matches!(
        Scenario::from_toml_str(&with("minimum_rat = 1.0")),
        Err(ScenarioError::Parse { .. })
    ));
}
