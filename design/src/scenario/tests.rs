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
fn syntax_errors_are_parse_errors_and_unknown_keys_are_problems() {
    assert!(matches!(
        Scenario::from_toml_str("name = "),
        Err(ScenarioError::Parse { .. })
    ));
    assert_problem(
        &paper_with("[observer]", "[observer]\nmuu = 1.0"),
        "observer.muu",
        "unknown key (expected one of mu)",
    );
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

/// A number slot: `clean` ones are in the usual ranges, others may be anything.
fn number(clean: bool) -> BoxedStrategy<String> {
    if clean {
        (-20.0f64..20.0).prop_map(|x| format!("{x:?}")).boxed()
    } else {
        prop_oneof![
            (-20.0f64..20.0).prop_map(|x| format!("{x:?}")),
            Just("0.0".to_string()),
            Just("nan".to_string()),
            Just("-inf".to_string()),
            Just("1e308".to_string()),
            Just("\"x\"".to_string()),
            Just("[1.0]".to_string()),
            (-3i64..9).prop_map(|k| k.to_string()),
        ]
        .boxed()
    }
}

/// A number in `[lo, hi)` when clean, any number slot otherwise.
fn number_in(clean: bool, lo: f64, hi: f64) -> BoxedStrategy<String> {
    if clean {
        (lo..hi).prop_map(|x| format!("{x:?}")).boxed()
    } else {
        number(false)
    }
}

/// `len` entries when clean; a length near `len` otherwise.
fn length(clean: bool, len: usize) -> BoxedStrategy<usize> {
    if clean {
        Just(len).boxed()
    } else {
        (0..len + 2).boxed()
    }
}

fn vector(clean: bool, len: usize) -> BoxedStrategy<String> {
    length(clean, len)
        .prop_flat_map(move |l| proptest::collection::vec(number(clean), l))
        .prop_map(|v| format!("[{}]", v.join(", ")))
        .boxed()
}

fn vectors(clean: bool, rows: usize, len: usize) -> BoxedStrategy<String> {
    length(clean, rows)
        .prop_flat_map(move |r| proptest::collection::vec(vector(clean, len), r))
        .prop_map(|v| format!("[{}]", v.join(", ")))
        .boxed()
}

/// An uncertainty interval: containing 0 when clean.
fn interval_text(clean: bool) -> BoxedStrategy<String> {
    if clean {
        (0.0f64..2.0, 0.0f64..2.0)
            .prop_map(|(a, b)| format!("[{:?}, {b:?}]", -a))
            .boxed()
    } else {
        vector(false, 2)
    }
}

/// A scenario text built around the paper's layout: `clean` cases are valid by
/// construction (shapes consistent, numbers in range), the others are mutated anywhere.
fn scenario_text() -> impl Strategy<Value = (bool, String)> {
    (any::<bool>(), 1usize..5, 1usize..4, 0usize..3).prop_flat_map(|(clean, count, n, m)| {
        let size = n * (m + 3);
        let poles = if clean {
            proptest::collection::vec((-20.0f64..-0.1).prop_map(|x| format!("{x:?}")), size)
                .prop_map(|v| format!("[{}]", v.join(", ")))
                .boxed()
        } else {
            vector(false, size)
        };
        (
            Just(clean),
            if clean { Just(count as i64).boxed() } else { (-1i64..6).boxed() },
            if clean { Just(n as i64).boxed() } else { (-1i64..5).boxed() },
            (
                number(clean),
                number(clean),
                number_in(clean, 0.5, 10.0),
            ),
            proptest::collection::vec(interval_text(clean), 3),
            vectors(clean, m + 1, n),
            vectors(clean, count, n),
            number_in(clean, 0.01, 1.0),
            if clean { Just((0i64, 1i64)).boxed() } else { (-1i64..7, -1i64..7).boxed() },
            number_in(clean, 0.1, 20.0),
            poles,
            (number_in(clean, 1e-4, 1e-2), vectors(clean, count, n)),
        )
            .prop_map(
                move |(
                    clean,
                    count_text,
                    dimension,
                    g,
                    w,
                    coefficients,
                    offsets,
                    dwell,
                    edge,
                    mu,
                    poles,
                    (sample_time, positions),
                )| {
                    // The second subgraph links agents 1 and 2 (or repeats the leader's link
                    // to agent 1 in a one-agent swarm, a different graph: fine).
                    let second = if clean && count < 2 {
                        "{ from = 0, to = 1 }".to_string()
                    } else if clean {
                        "{ between = [1, 2] }".to_string()
                    } else {
                        format!("{{ between = [{}, {}] }}", edge.0, edge.1)
                    };
                    let text = format!(
                        "name = \"fuzz\"\n[agents]\ncount = {count_text}\ndimension = {dimension}\n\
                         nominal = {{ g1 = {}, g2 = {}, g3 = {} }}\n\
                         uncertainty = {{ g1 = {}, g2 = {}, g3 = {} }}\n\
                         [path]\ncoefficients = {coefficients}\n[formation]\noffsets = {offsets}\n\
                         [network]\ndwell = {dwell}\n[[network.subgraphs]]\nedges = [{{ from = {}, to = {} }}]\n\
                         [[network.subgraphs]]\nedges = [{second}]\n\
                         [observer]\nmu = {mu}\n[estimator]\nmu = {mu}\n\
                         [control]\npoles = {poles}\nsample_time = {sample_time}\n\
                         [simulation]\nhorizon = 1.0\ninitial_positions = {positions}\ninitial_velocities = {positions}\n",
                        g.0,
                        g.1,
                        g.2,
                        w[0],
                        w[1],
                        w[2],
                        edge.0,
                        if clean { 1 } else { edge.1 },
                    );
                    (clean, text)
                },
            )
    })
}

/// Random values in every slot of a paper-like scenario never panic the validator;
/// every clean (valid by construction) case is accepted, and whenever the validator
/// accepts, the invariants of `Scenario` hold.
///
/// The accepted count is asserted so that the invariant checks cannot pass vacuously:
/// half of the 256 cases are clean (a fair coin), so the accepted count is at least the
/// clean count, Binomial(256, 1/2) with mean 128 and standard deviation 8; 64 is eight
/// standard deviations below (and the seed is fixed).
#[test]
fn validator_never_panics_on_mutated_scenarios() {
    use proptest::test_runner::{Config, RngSeed, TestRunner};
    const CASES: u32 = 256;
    let mut runner = TestRunner::new(Config {
        cases: CASES,
        rng_seed: RngSeed::Fixed(1477),
        failure_persistence: None,
        ..Config::default()
    });
    let accepted = std::cell::Cell::new(0usize);
    runner
        .run(&scenario_text(), |(clean, text)| {
            match Scenario::from_toml_str(&text) {
                Ok(s) => {
                    accepted.set(accepted.get() + 1);
                    prop_assert!(s.dimension >= 1 && !s.agents.is_empty());
                    prop_assert!(s.path.iter().all(|a| a.len() == s.dimension));
                    prop_assert!(s
                        .agents
                        .iter()
                        .all(|a| a.nominal.g3 != 0.0 && a.nominal.g3.is_finite()));
                    prop_assert!(s.offsets.len() == s.agents.len());
                    prop_assert!(s.control.sample_time > 0.0);
                }
                Err(e) => prop_assert!(!clean, "a clean case was rejected: {e}\n{text}"),
            }
            Ok(())
        })
        .unwrap();
    assert!(
        accepted.get() >= 64,
        "only {} of {CASES} generated scenarios validated",
        accepted.get()
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(1477), ..ProptestConfig::default() })]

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
    assert_problem(
        &with("minimum_rat = 1.0"),
        "certification.minimum_rat",
        "unknown key (expected one of minimum_rate)",
    );
}

// ---- issue 9: strict reading (types, tables, unknown keys), ranges, duplicate links ----

/// No message may be serde's untagged-enum fallback.
fn assert_no_serde_fallback(text: &str) {
    let shown = match Scenario::from_toml_str(text) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("expected an error"),
    };
    assert!(
        !shown.contains("did not match any variant"),
        "serde fallback message: {shown}"
    );
}

#[test]
fn an_array_where_a_table_belongs_is_an_error_naming_the_field() {
    let table = "[observer]\nmu = 10.0\n";
    for array in ["observer = [1.0]", "observer = [1.0, 2.0]"] {
        // Top-level keys go before the first table header.
        let text = format!("{array}\n{}", paper_with(table, ""));
        let ps = problems(&text);
        assert!(
            ps.iter().any(|p| p.field == "observer"
                && p.reason.starts_with("expected a table, found the array [1")),
            "{ps:#?}"
        );
        // The malformed table is not reported a second time as a missing `observer.mu`.
        assert!(!ps.iter().any(|p| p.field == "observer.mu"), "{ps:#?}");
    }
    let text = paper_with(
        "nominal = { g1 = 5.0, g2 = -10.0, g3 = 8.0 }",
        "nominal = [8.0, 5.0, -10.0]",
    );
    assert_problem(
        &text,
        "agents.nominal",
        "expected a table { g1, g2, g3 } (every agent) or an array of such tables \
         (one per agent), found the array [8, 5, -10]",
    );
}

#[test]
fn wrong_types_name_the_field_and_what_was_expected() {
    let text = paper_with("g1 = 5.0", "g1 = \"x\"");
    assert_problem(
        &text,
        "agents.nominal.g1",
        "expected a number, found the string \"x\"",
    );
    assert_no_serde_fallback(&text);
    let text = paper_with("[-5.0, 0.0, -3.0]]", "[-5.0, true, -3.0]]");
    assert_problem(
        &text,
        "formation.offsets[3][1]",
        "expected a number, found the boolean true",
    );
    let text = paper_with("count = 4", "count = 4.5");
    assert_problem(
        &text,
        "agents.count",
        "expected an integer, found the number 4.5",
    );
    let text = paper_with("-5.0, -5.5,", "\"fast\", -5.5,");
    assert_problem(
        &text,
        "control.poles[0]",
        "expected a number (a real pole) or a table { re, im }, found the string \"fast\"",
    );
    assert_no_serde_fallback(&text);
    let text = paper_with("-5.0, -5.5,", "{ re = -5.0 }, -5.5,");
    assert_problem(&text, "control.poles[0].im", "is required");
}

#[test]
fn unknown_keys_list_the_expected_ones() {
    let text = paper_with("g3 = 8.0 }", "g3 = 8.0, g4 = 1.0 }");
    assert_problem(
        &text,
        "agents.nominal.g4",
        "unknown key (expected one of g1, g2, g3)",
    );
    assert_no_serde_fallback(&text);
    assert_problem(
        &paper_with("{ from = 0, to = 3 }", "{ from = 0, to = 3, wieght = 2.0 }"),
        "network.subgraphs[4].edges[0].wieght",
        "unknown key (expected one of from, to, between, weight)",
    );
    assert_problem(
        &format!("observerr = 1\n{PAPER}"),
        "observerr",
        "unknown key",
    );
}

#[test]
fn two_typos_in_one_file_are_both_reported() {
    let text = paper_with("g1 = 5.0", "g1 = \"x\"").replace("[observer]\nmu", "[observer]\nmuu");
    let ps = problems(&text);
    let fields: Vec<&str> = ps.iter().map(|p| p.field.as_str()).collect();
    assert!(fields.contains(&"agents.nominal.g1"), "{ps:#?}");
    assert!(fields.contains(&"observer.muu"), "{ps:#?}");
    // And the missing `observer.mu` (renamed by the typo) is reported too.
    assert!(fields.contains(&"observer.mu"), "{ps:#?}");
}

#[test]
fn overflowing_values_are_out_of_range_with_the_range() {
    let text = paper_with("g1 = 5.0", "g1 = 1e308");
    assert_problem(
        &text,
        "agents.nominal.g1",
        "is out of range: got 1e308, supported range [-1e6, 1e6]",
    );
    let shown = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(!shown.contains("controllable"), "{shown}");
    // Short numbers everywhere, never a 309-digit decimal.
    assert!(shown.len() < 400, "{shown}");
    assert_problem(
        &paper_with("g3 = 8.0", "g3 = 1e-9"),
        "agents.nominal.g3",
        "is too small",
    );
    assert_problem(
        &paper_with("g2 = [-2.0, 2.0]", "g2 = [-2.0, 1e300]"),
        "agents.uncertainty.g2[1]",
        "supported range [-1e6, 1e6]",
    );
    assert_problem(
        &paper_with("[2.0, 4.0, 1.0]]", "[2.0, 4.0, 1e20]]"),
        "path.coefficients[1][2]",
        "got 1e20, supported range [-1e6, 1e6]",
    );
    assert_problem(
        &paper_with("-10.0, -10.5]", "-10.0, -1e7]"),
        "control.poles[11]",
        "|λ| = 1e7, supported |λ| ≤ 1e6",
    );
    assert_problem(
        &paper_with("mu = 10.0\n\n[estimator]", "mu = 1e9\n\n[estimator]"),
        "observer.mu",
        "supported range (0, 1e6]",
    );
    assert_problem(
        &paper_with("sample_time = 0.001", "sample_time = 1e-9"),
        "control.sample_time",
        "got 1e-9, supported range [1e-6, 10] s",
    );
    assert_problem(
        &paper_with("count = 4", "count = 1000000"),
        "agents.count",
        "got 1000000, supported range 1..=10000",
    );
    assert_problem(
        &paper_with("dimension = 3", "dimension = 1000"),
        "agents.dimension",
        "supported range 1..=100",
    );
    assert_problem(
        &paper_with("velocity_noise = 0.0", "velocity_noise = 1e10"),
        "simulation.velocity_noise",
        "supported range [0, 1e6]",
    );
}

#[test]
fn a_huge_dwell_is_out_of_range() {
    assert_problem(
        &paper_with("1 — 4.\ndwell = 0.1", "1 — 4.\ndwell = 1e300"),
        "network.dwell",
        "is out of range: got 1e300, supported range (0, 1e4]",
    );
    assert_problem(
        &paper_with("1 — 4.\ndwell = 0.1", "1 — 4.\ndwell = 1e-9"),
        "network.dwell",
        "supported range [1e-6, 1e4] s",
    );
}

#[test]
fn run_sizes_are_bounded() {
    assert_problem(
        &paper_with("horizon = 30.0", "horizon = 1e6"),
        "simulation.horizon",
        "got 1e6, supported range (0, 1e5]",
    );
    // 1e5 s at h = 1 ms is 1e8 samples: the largest supported run.
    Scenario::from_toml_str(&paper_with("horizon = 30.0", "horizon = 1e5")).unwrap();
    assert_problem(
        &paper_with("sample_time = 0.001", "sample_time = 0.0001")
            .replace("horizon = 30.0", "horizon = 1e5"),
        "simulation.horizon",
        "needs 1e9 samples of h = 0.0001 s, at most 1e8 are supported",
    );
    assert_problem(
        &paper_with(
            "plant_steps_per_sample = 1",
            "plant_steps_per_sample = 100000",
        ),
        "simulation.plant_steps_per_sample",
        "got 100000, supported range 1..=1000",
    );
    assert_problem(
        &paper_with(
            "plant_steps_per_sample = 1",
            "plant_steps_per_sample = 1000",
        )
        .replace("horizon = 30.0", "horizon = 3000.0"),
        "simulation.plant_steps_per_sample",
        "makes 3e9 plant steps (3e6 samples × 1000), at most 1e9 are supported",
    );
}

#[test]
fn a_sample_time_too_long_for_the_model_rates_is_rejected() {
    // ρ = 1 + |γ1| + 1 + |γ2| + 2 = 1e5 + 14 with γ1 = 1e5: ρ·h = 100.014 at h = 1 ms.
    assert_problem(
        &paper_with("g1 = 5.0", "g1 = 1e5"),
        "control.sample_time",
        "ρ·h = 100.014 exceeds 100",
    );
    Scenario::from_toml_str(&paper_with("g1 = 5.0", "g1 = 9e4")).unwrap();
}

/// A one-agent, n = 1 scenario with a path of order `m` (m+1 coefficients).
fn order_m(m: usize) -> String {
    let coefficients = vec!["[1.0]"; m + 1].join(", ");
    let poles: Vec<String> = (0..m + 3)
        .map(|k| format!("{:?}", -1.0 - k as f64))
        .collect();
    format!(
        "name = \"m\"\n[agents]\ncount = 1\ndimension = 1\n\
         nominal = {{ g1 = 0.0, g2 = 0.0, g3 = 1.0 }}\n\
         uncertainty = {{ g1 = [0.0, 0.0], g2 = [0.0, 0.0], g3 = [0.0, 0.0] }}\n\
         [path]\ncoefficients = [{coefficients}]\n[formation]\noffsets = [[0.0]]\n\
         [network]\nedges = [{{ from = 0, to = 1 }}]\n\
         [observer]\nmu = 1.0\n[estimator]\nmu = 1.0\n\
         [control]\npoles = [{}]\nsample_time = 0.01\n",
        poles.join(", ")
    )
}

#[test]
fn the_path_order_is_bounded_above_twelve() {
    use super::limits::MAX_PATH_ORDER;
    const { assert!(MAX_PATH_ORDER >= 12) };
    for m in [0, 12, MAX_PATH_ORDER] {
        let s = Scenario::from_toml_str(&order_m(m)).unwrap();
        assert_eq!(s.order(), m);
    }
    assert_problem(
        &order_m(59),
        "path.coefficients",
        "lists 60 coefficients (path order m = 59), the supported path orders are m = 0..=24",
    );
}

#[test]
fn duplicate_links_in_one_subgraph_are_errors() {
    assert_problem(
        &paper_with(
            "edges = [{ from = 0, to = 1 }]",
            "edges = [{ from = 0, to = 1 }, { from = 0, to = 1, weight = 2.0 }]",
        ),
        "network.subgraphs[0].edges[1]",
        "duplicates the link 0 → 1 of network.subgraphs[0].edges[0] in subgraph 0",
    );
    // An undirected link repeats each direction: one problem per repeated edge.
    let text = paper_with(
        "edges = [{ between = [2, 3] }]",
        "edges = [{ between = [2, 3] }, { from = 3, to = 2 }, { between = [3, 2] }]",
    );
    let ps = problems(&text);
    let dup: Vec<&Problem> = ps
        .iter()
        .filter(|p| p.reason.starts_with("duplicates"))
        .collect();
    assert_eq!(dup.len(), 2, "{ps:#?}");
    assert_eq!(dup[0].field, "network.subgraphs[2].edges[1]");
    assert!(dup[0]
        .reason
        .contains("the link 3 → 2 of network.subgraphs[2].edges[0] in subgraph 2"));
    assert_eq!(dup[1].field, "network.subgraphs[2].edges[2]");
    // The same link in two different subgraphs is fine (the paper's G1 and a copy).
    Scenario::from_toml_str(&paper_with(
        "edges = [{ from = 0, to = 3 }]",
        "edges = [{ from = 0, to = 3 }, { from = 0, to = 1 }]",
    ))
    .unwrap();
}

#[test]
fn millions_of_bad_entries_give_a_bounded_list() {
    use super::limits::MAX_PROBLEMS;
    let edges = vec!["{ from = 0, to = 1 }"; 2000].join(", ");
    let text = paper_with(
        "edges = [{ from = 0, to = 1 }]",
        &format!("edges = [{edges}]"),
    );
    let ps = problems(&text);
    assert_eq!(ps.len(), MAX_PROBLEMS + 1);
    assert_eq!(ps[MAX_PROBLEMS].field, "(scenario)");
    assert!(ps[MAX_PROBLEMS]
        .reason
        .starts_with("1899 more problem(s) not listed"));
}

/// `[experiments]` belongs to the simulator (coreg-sim reads and checks it): the scenario
/// reader accepts the key and reads nothing from it.
#[test]
fn experiments_are_left_to_the_simulator() {
    let plain = Scenario::from_toml_str(PAPER).unwrap();
    let with = Scenario::from_toml_str(&format!("{PAPER}\n[experiments]\nloose = 3\n")).unwrap();
    assert_eq!(with, plain);
}

/// A text above the supported size is refused before it is parsed (a 44 MB file of
/// duplicate edges needed 4 GB to parse).
#[test]
fn a_scenario_text_above_the_size_limit_is_refused_unparsed() {
    let mut text = String::from(PAPER);
    text.push('\n');
    while text.len() <= super::limits::MAX_SCENARIO_BYTES {
        text.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    let err = Scenario::from_toml_str(&text).unwrap_err();
    assert!(
        matches!(err, ScenarioError::TooLarge { bytes } if bytes == text.len()),
        "{err}"
    );
    assert!(err.to_string().contains("8388608"), "{err}");
    // The limit itself is accepted (the same file, cut to exactly the limit).
    let mut at_limit = String::from(PAPER);
    at_limit.push('\n');
    while at_limit.len() < super::limits::MAX_SCENARIO_BYTES {
        at_limit.push('#');
    }
    at_limit.truncate(super::limits::MAX_SCENARIO_BYTES);
    assert!(Scenario::from_toml_str(&at_limit).is_ok());
}

/// A link-weight bound for the generated controller below the scenario's own heaviest
/// link is refused (every step on that link would be refused); at the weight it is fine.
#[test]
fn a_link_weight_bound_below_the_networks_own_links_is_refused() {
    let with_bound = |bound: &str| {
        paper_with(
            "edges = [{ between = [1, 2] }]",
            "edges = [{ between = [1, 2], weight = 2.5 }]",
        )
        .replace(
            "sample_time = 0.001",
            &format!("sample_time = 0.001\n[control.limits]\nmax_link_weight = {bound}"),
        )
    };
    let err = Scenario::from_toml_str(&with_bound("2.0")).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("control.limits.max_link_weight") && text.contains("2.5"),
        "{text}"
    );
    let ok = Scenario::from_toml_str(&with_bound("2.5")).expect("at the heaviest link");
    assert_eq!(ok.control.limits.max_link_weight, Some(2.5));
}

/// The paper scenario with `[control]` holding only the sample time and `extra`.
fn paper_control(extra: &str) -> String {
    let start = PAPER.find("[control]").unwrap();
    let end = start + PAPER[start..].find("\n[simulation]").unwrap();
    format!(
        "{}[control]\nsample_time = 0.001\n{extra}\n{}",
        &PAPER[..start],
        &PAPER[end..]
    )
}

#[test]
fn lmi_synthesis_settings_are_read_with_their_defaults() {
    let s = Scenario::from_toml_str(&paper_control(
        "[control.lmi]\nobjective = \"rate\"\nmax_gain_norm = 50\n\
         pole_disk = { center = -10, radius = 9 }\nmax_damping_angle = 45",
    ))
    .unwrap();
    let GainDesign::Lmi(spec) = s.control.gain_design else {
        panic!("{:?}", s.control.gain_design)
    };
    assert_eq!(spec.objective, LmiObjective::FastestDecay { scale: 1.0 });
    assert_eq!(spec.max_gain_norm, Some(50.0));
    assert_eq!(
        spec.pole_disk,
        Some(PoleDisk {
            center: -10.0,
            radius: 9.0
        })
    );
    assert_eq!(spec.max_damping_angle, Some(std::f64::consts::FRAC_PI_4));
    // The objective defaults to "scale".
    let s = Scenario::from_toml_str(&paper_control("[control.lmi]\ndecay_rate = 0.5")).unwrap();
    assert!(matches!(
        s.control.gain_design,
        GainDesign::Lmi(LmiSynthesisSpec {
            objective: LmiObjective::LargestBox { decay_rate: 0.5 },
            max_gain_norm: None,
            max_input: None,
            pole_disk: None,
            max_damping_angle: None,
        })
    ));
    let s = Scenario::from_toml_str(&paper_control(
        "[control.lmi]\nobjective = \"rate\"\nmax_input = { bound = 30, initial_error = 0.5 }",
    ))
    .unwrap();
    let GainDesign::Lmi(spec) = s.control.gain_design else {
        panic!("{:?}", s.control.gain_design)
    };
    assert_eq!(
        spec.max_input,
        Some(InputBound {
            bound: 30.0,
            initial_error: 0.5
        })
    );
}

#[test]
fn bad_lmi_synthesis_settings_name_their_field() {
    let cases = [
        (
            "objective = \"fast\"",
            "control.lmi.objective",
            "\"scale\" or \"rate\"",
        ),
        (
            "objective = \"scale\"",
            "control.lmi.decay_rate",
            "is required",
        ),
        ("decay_rate = -1", "control.lmi.decay_rate", "≥ 0"),
        (
            "decay_rate = 1\nscale = 2",
            "control.lmi.scale",
            "does not apply",
        ),
        (
            "objective = \"rate\"",
            "control.lmi",
            "needs `max_gain_norm`, `max_input` or `pole_disk`",
        ),
        (
            "objective = \"rate\"\nmax_gain_norm = 9\ndecay_rate = 1",
            "control.lmi.decay_rate",
            "does not apply",
        ),
        (
            "objective = \"rate\"\nmax_gain_norm = 9\nscale = 0",
            "control.lmi.scale",
            "positive",
        ),
        (
            "decay_rate = 1\nmax_gain_norm = -3",
            "control.lmi.max_gain_norm",
            "positive",
        ),
        (
            "decay_rate = 1\nmax_input = { bound = 5 }",
            "control.lmi.max_input.initial_error",
            "is required",
        ),
        (
            "decay_rate = 1\nmax_input = { bound = 0, initial_error = 1 }",
            "control.lmi.max_input.bound",
            "positive",
        ),
        (
            "decay_rate = 1\nmax_input = { bound = 1, initial_error = 1, peak = 2 }",
            "control.lmi.max_input.peak",
            "unknown",
        ),
        (
            "decay_rate = 1\npole_disk = { center = 1, radius = 2 }",
            "control.lmi.pole_disk.center",
            "negative",
        ),
        (
            "decay_rate = 1\npole_disk = { center = -1 }",
            "control.lmi.pole_disk.radius",
            "required",
        ),
        (
            "decay_rate = 5\npole_disk = { center = -2, radius = 1 }",
            "control.lmi.pole_disk",
            "right of −decay_rate",
        ),
        (
            "decay_rate = 1\nmax_damping_angle = 90",
            "control.lmi.max_damping_angle",
            "(0, 90)",
        ),
        (
            "decay_rate = 1\ngain_bound = 3",
            "control.lmi.gain_bound",
            "unknown",
        ),
    ];
    for (table, field, reason) in cases {
        assert_problem(
            &paper_control(&format!("[control.lmi]\n{table}")),
            field,
            reason,
        );
    }
    // One way to obtain K.
    assert_problem(
        &paper_control("gain = [[1]]\n[control.lmi]\ndecay_rate = 1"),
        "control",
        "`gain` and `[control.lmi]`",
    );
    assert_problem(&paper_control(""), "control", "needs `poles`");
    assert_problem(
        &paper_control("placement = \"robust\"\n[control.lmi]\ndecay_rate = 1"),
        "control.placement",
        "applies only to placed `poles`",
    );
}

#[test]
fn samples_per_dwell_are_whole_numbers_within_the_tolerance() {
    let switching = |dwell: f64| Network::Switching {
        subgraphs: vec![Graph {
            agents: 1,
            edges: Vec::new(),
        }],
        dwell,
    };
    // 0.3 / 0.1 = 2.9999999999999996 is 3; 0.1 / 0.001 = 100.00000000000001 is 100.
    assert_eq!(switching(0.3).samples_per_dwell(0.1), Some(3));
    assert_eq!(switching(0.1).samples_per_dwell(0.001), Some(100));
    assert_eq!(switching(0.1).samples_per_dwell(0.1), Some(1));
    // Within the relative tolerance, and just outside it.
    let h = 0.001;
    assert_eq!(
        switching(100.0 * h * (1.0 + 0.5 * Network::DWELL_TOLERANCE)).samples_per_dwell(h),
        Some(100)
    );
    assert_eq!(
        switching(100.0 * h * (1.0 + 4.0 * Network::DWELL_TOLERANCE)).samples_per_dwell(h),
        None
    );
    // Not whole, shorter than a sample, no sample time, or a static network.
    assert_eq!(switching(0.1005).samples_per_dwell(0.001), None);
    assert_eq!(switching(0.0005).samples_per_dwell(0.001), None);
    assert_eq!(switching(0.1).samples_per_dwell(0.0), None);
    assert_eq!(switching(0.1).samples_per_dwell(f64::NAN), None);
    let fixed = Network::Static(Graph {
        agents: 1,
        edges: Vec::new(),
    });
    assert_eq!(fixed.samples_per_dwell(0.001), None);
}
