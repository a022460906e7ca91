//! Semantic validation of a parsed [`RawScenario`] into a [`Scenario`].
//!
//! Every check appends a [`Problem`] and carries on, so one run reports everything.
//! Values that are needed by later checks (n, N, m) fall back to `None` when invalid,
//! and the checks that depend on them are skipped rather than reporting noise.

use super::gain_methods;
use super::limits::{
    short, MAX_AGENTS, MAX_DIMENSION, MAX_DWELL, MAX_GAIN, MAX_GAIN_ENTRY, MAX_HORIZON,
    MAX_MINIMUM_RATE, MAX_MODEL_PARAMETER, MAX_NOISE, MAX_PATH_ORDER, MAX_PLANT_STEPS,
    MAX_PLANT_STEPS_PER_SAMPLE, MAX_POLE_MAGNITUDE, MAX_RATE_TIME_PRODUCT, MAX_SAMPLES,
    MAX_SAMPLE_TIME, MAX_STATE_MAGNITUDE, MAX_SUBGRAPHS, MIN_DWELL, MIN_INPUT_GAIN,
    MIN_SAMPLE_TIME,
};
use super::raw::{
    OneOrMany, RawAgents, RawBox, RawControl, RawEdge, RawLimits, RawNetwork, RawParameters,
    RawPole, RawScenario, RawSimulation,
};
use super::{
    AgentSpec, CertificationSpec, ControlSpec, ControllerLimits, Edge, GainDesign, Graph, Interval,
    Network, Problem, Scenario, ScenarioError, SimulationSpec, UncertaintyBox,
};
use crate::internal_model::AgentParameters;
use crate::linalg::Complex;
use crate::place::{conjugate_pairs, PlaceError};
use coreg_input::{out_of_range, Problems};
use faer::Mat;
use std::collections::HashMap;

/// The checks on top of the reader's [`Problems`].
trait Checks {
    fn positive(&mut self, field: &str, x: Option<f64>, hi: f64) -> Option<f64>;
    fn seconds(&mut self, field: &str, x: Option<f64>, lo: f64, hi: f64) -> Option<f64>;
    fn vectors(
        &mut self,
        field: &str,
        value: &Option<Vec<Vec<f64>>>,
        count: Option<usize>,
        len: Option<usize>,
        what: &str,
        bound: f64,
    ) -> Option<Vec<Vec<f64>>>;
}

impl Checks for Problems {
    /// A required number in `(0, hi]`.
    fn positive(&mut self, field: &str, x: Option<f64>, hi: f64) -> Option<f64> {
        let x = self.required(field, &x).copied()?;
        self.positive_up_to(field, x, hi)
    }

    /// A required duration in `[lo, hi]` seconds (`lo > 0`).
    fn seconds(&mut self, field: &str, x: Option<f64>, lo: f64, hi: f64) -> Option<f64> {
        let t = self.positive(field, x, hi)?;
        if t < lo {
            self.push(
                field,
                out_of_range(t, &format!("[{}, {}] s", short(lo), short(hi))),
            );
            return None;
        }
        Some(t)
    }

    /// A list of `count` vectors of length `len`, every entry finite with |x| ≤ `bound`.
    fn vectors(
        &mut self,
        field: &str,
        value: &Option<Vec<Vec<f64>>>,
        count: Option<usize>,
        len: Option<usize>,
        what: &str,
        bound: f64,
    ) -> Option<Vec<Vec<f64>>> {
        let rows = self.required(field, value)?;
        let mut ok = true;
        if let Some(count) = count {
            if rows.len() != count {
                self.push(
                    field,
                    format!(
                        "must list {count} {what}, one per agent, got {}",
                        rows.len()
                    ),
                );
                ok = false;
            }
        }
        for (i, row) in rows.iter().enumerate() {
            if let Some(len) = len {
                if row.len() != len {
                    self.push(
                        format!("{field}[{i}]"),
                        format!("must have n = {len} entries, got {}", row.len()),
                    );
                    ok = false;
                }
            }
            for (j, &x) in row.iter().enumerate() {
                ok &= self
                    .within(&format!("{field}[{i}][{j}]"), x, -bound, bound)
                    .is_some();
            }
        }
        ok.then(|| rows.clone())
    }
}

fn index_field(base: &str, many: bool, i: usize) -> String {
    if many {
        format!("{base}[{i}]")
    } else {
        base.to_string()
    }
}

/// Expands `OneOrMany` to one entry per agent, reporting a count mismatch.
fn per_agent<'a, T>(
    p: &mut Problems,
    field: &str,
    value: &'a OneOrMany<T>,
    agents: Option<usize>,
) -> Option<(Vec<&'a T>, bool)> {
    match value {
        OneOrMany::One(v) => Some((vec![v; agents.unwrap_or(1)], false)),
        OneOrMany::Many(vs) => {
            if let Some(n) = agents {
                if vs.len() != n {
                    p.push(
                        field,
                        format!("must give one entry per agent ({n}), got {}", vs.len()),
                    );
                    return None;
                }
            }
            Some((vs.iter().collect(), true))
        }
    }
}

/// Checks each agent's entry with `check`; an entry shared by every agent (`!many`) is
/// checked once, so its problems are reported once.
fn each_agent<T: Clone, R>(
    p: &mut Problems,
    field: &str,
    entries: &[&R],
    many: bool,
    check: fn(&mut Problems, &str, &R) -> Option<T>,
) -> Vec<Option<T>> {
    match (many, entries.first()) {
        (false, Some(first)) => vec![check(p, field, first); entries.len()],
        _ => entries
            .iter()
            .enumerate()
            .map(|(i, r)| check(p, &index_field(field, many, i), r))
            .collect(),
    }
}

fn parameters(p: &mut Problems, field: &str, raw: &RawParameters) -> Option<AgentParameters> {
    let mut get = |name: &str, v: &Option<f64>| {
        let f = format!("{field}.{name}");
        let x = *p.required(&f, v)?;
        p.within(&f, x, -MAX_MODEL_PARAMETER, MAX_MODEL_PARAMETER)
    };
    let (g1, g2, g3) = (get("g1", &raw.g1), get("g2", &raw.g2), get("g3", &raw.g3));
    if g3 == Some(0.0) {
        p.push(
            format!("{field}.g3"),
            "must be non-zero, the agent is not controllable",
        );
        return None;
    }
    if g3.is_some_and(|g3| g3.abs() < MIN_INPUT_GAIN) {
        p.push(
            format!("{field}.g3"),
            format!(
                "is too small: |γ3| = {} is below {}, the agent is numerically uncontrollable \
                 (supported |γ3| range [{}, {}])",
                short(g3.unwrap_or_default().abs()),
                short(MIN_INPUT_GAIN),
                short(MIN_INPUT_GAIN),
                short(MAX_MODEL_PARAMETER)
            ),
        );
        return None;
    }
    Some(AgentParameters {
        g1: g1?,
        g2: g2?,
        g3: g3?,
    })
}

fn interval(p: &mut Problems, field: &str, raw: &Option<Vec<f64>>) -> Option<Interval> {
    let v = p.required(field, raw)?;
    if v.len() != 2 {
        p.push(
            field,
            format!("must be an interval [lo, hi], got {} numbers", v.len()),
        );
        return None;
    }
    let bound = MAX_MODEL_PARAMETER;
    let lo = p.within(&format!("{field}[0]"), v[0], -bound, bound);
    let hi = p.within(&format!("{field}[1]"), v[1], -bound, bound);
    let (lo, hi) = (lo?, hi?);
    if lo > hi {
        p.push(
            field,
            format!("is empty: lo = {} > hi = {}", short(lo), short(hi)),
        );
        return None;
    }
    if !(lo <= 0.0 && 0.0 <= hi) {
        p.push(
            field,
            format!(
                "must contain 0 (the nominal point), got [{}, {}]",
                short(lo),
                short(hi)
            ),
        );
        return None;
    }
    Some(Interval { lo, hi })
}

fn uncertainty_box(p: &mut Problems, field: &str, raw: &RawBox) -> Option<UncertaintyBox> {
    let g1 = interval(p, &format!("{field}.g1"), &raw.g1);
    let g2 = interval(p, &format!("{field}.g2"), &raw.g2);
    let g3 = interval(p, &format!("{field}.g3"), &raw.g3);
    Some(UncertaintyBox {
        g1: g1?,
        g2: g2?,
        g3: g3?,
    })
}

/// `(count, dimension, agents)`.
fn agents(
    p: &mut Problems,
    raw: &Option<RawAgents>,
) -> (Option<usize>, Option<usize>, Option<Vec<AgentSpec>>) {
    let Some(raw) = p.required("agents", raw) else {
        return (None, None, None);
    };
    let count = p
        .required("agents.count", &raw.count)
        .copied()
        .and_then(|c| p.integer_within("agents.count", c, 1, MAX_AGENTS))
        .map(|c| c as usize);
    let dimension = p
        .required("agents.dimension", &raw.dimension)
        .copied()
        .and_then(|n| p.integer_within("agents.dimension", n, 1, MAX_DIMENSION))
        .map(|n| n as usize);
    let nominal = p
        .required("agents.nominal", &raw.nominal)
        .and_then(|v| per_agent(p, "agents.nominal", v, count))
        .map(|(vs, many)| each_agent(p, "agents.nominal", &vs, many, parameters));
    let uncertainty = p
        .required("agents.uncertainty", &raw.uncertainty)
        .and_then(|v| per_agent(p, "agents.uncertainty", v, count))
        .map(|(vs, many)| each_agent(p, "agents.uncertainty", &vs, many, uncertainty_box));
    let specs = match (count, nominal, uncertainty) {
        (Some(_), Some(nom), Some(unc)) => nom
            .into_iter()
            .zip(unc)
            .map(|(n, u)| {
                Some(AgentSpec {
                    nominal: n?,
                    uncertainty: u?,
                })
            })
            .collect::<Option<Vec<_>>>(),
        _ => None,
    };
    (count, dimension, specs)
}

fn node(p: &mut Problems, field: &str, x: i64, agents: Option<usize>) -> Option<usize> {
    if x < 0 {
        p.push(field, format!("must be a node number ≥ 0, got {x}"));
        return None;
    }
    if let Some(n) = agents {
        if x as usize > n {
            p.push(
                field,
                format!("names unknown node {x}: nodes are 0 (leader) and agents 1..={n}"),
            );
            return None;
        }
    }
    Some(x as usize)
}

/// Checks edge `k` of `field` and appends its directed edges to `out`; `false` if it
/// has a problem (reported). `duplicate(p, k, from, to)` reports a repeated link.
fn edge(
    p: &mut Problems,
    duplicate: &mut impl FnMut(&mut Problems, usize, usize, usize) -> bool,
    out: &mut Vec<Edge>,
    field: &str,
    k: usize,
    e: &RawEdge,
    agents: Option<usize>,
) -> bool {
    let f = format!("{field}[{k}]");
    let weight = match e.weight {
        None => Some(1.0),
        Some(w) => p.positive(&format!("{f}.weight"), Some(w), MAX_GAIN),
    };
    match (e.from, e.to, &e.between) {
        (Some(from), Some(to), None) => {
            let from = node(p, &format!("{f}.from"), from, agents);
            let to = node(p, &format!("{f}.to"), to, agents);
            if to == Some(0) {
                p.push(
                    format!("{f}.to"),
                    "points into node 0: the leader never receives",
                );
                return false;
            }
            if from.is_some() && from == to {
                p.push(f.as_str(), "is a self-loop");
                return false;
            }
            let (Some(from), Some(to), Some(weight)) = (from, to, weight) else {
                return false;
            };
            if duplicate(p, k, from, to) {
                return false;
            }
            out.push(Edge { from, to, weight });
            true
        }
        (None, None, Some(pair)) => {
            if pair.len() != 2 {
                p.push(
                    format!("{f}.between"),
                    format!("must name two agents, got {}", pair.len()),
                );
                return false;
            }
            let a = node(p, &format!("{f}.between[0]"), pair[0], agents);
            let b = node(p, &format!("{f}.between[1]"), pair[1], agents);
            if a == Some(0) || b == Some(0) {
                p.push(
                    format!("{f}.between"),
                    "links the leader (node 0) undirected: the leader never receives; \
                     use { from = 0, to = i }",
                );
                return false;
            }
            if a.is_some() && a == b {
                p.push(f.as_str(), "is a self-loop");
                return false;
            }
            let (Some(a), Some(b), Some(weight)) = (a, b, weight) else {
                return false;
            };
            // One problem per repeated edge: b → a is checked only if a → b is new.
            if duplicate(p, k, a, b) || duplicate(p, k, b, a) {
                return false;
            }
            out.push(Edge {
                from: a,
                to: b,
                weight,
            });
            out.push(Edge {
                from: b,
                to: a,
                weight,
            });
            true
        }
        _ => {
            p.push(
                f.as_str(),
                "must be either { from = j, to = i } or { between = [i, j] }",
            );
            false
        }
    }
}

fn edges(
    p: &mut Problems,
    field: &str,
    raw: &Option<Vec<RawEdge>>,
    agents: Option<usize>,
) -> Option<Graph> {
    let raw = p.required(field, raw)?;
    let mut out = Vec::new();
    let mut ok = true;
    // The first edge (index) giving each ordered link (from, to) of this graph.
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    let mut duplicate =
        |p: &mut Problems, k: usize, from: usize, to: usize| match seen.insert((from, to), k) {
            Some(first) => {
                seen.insert((from, to), first);
                p.push(
                    format!("{field}[{k}]"),
                    format!(
                        "duplicates the link {from} → {to} of {field}[{first}] in {}: each \
                     ordered pair may appear once per graph (give one edge with the summed weight)",
                        graph_name(field)
                    ),
                );
                true
            }
            None => false,
        };
    for (k, e) in raw.iter().enumerate() {
        ok &= edge(p, &mut duplicate, &mut out, field, k, e, agents);
    }
    match (ok, agents) {
        (true, Some(agents)) => Some(Graph { agents, edges: out }),
        _ => None,
    }
}

/// `subgraph 2` for `network.subgraphs[2].edges`, `the static network` for `network.edges`.
fn graph_name(field: &str) -> String {
    field
        .strip_prefix("network.subgraphs[")
        .and_then(|rest| rest.split(']').next())
        .map_or_else(
            || "the static network".to_string(),
            |k| format!("subgraph {k}"),
        )
}

fn network(p: &mut Problems, raw: &Option<RawNetwork>, agents: Option<usize>) -> Option<Network> {
    let raw = p.required("network", raw)?;
    match (&raw.subgraphs, &raw.edges) {
        (Some(subgraphs), None) => {
            let dwell = p.seconds("network.dwell", raw.dwell, MIN_DWELL, MAX_DWELL);
            if subgraphs.is_empty() {
                p.push("network.subgraphs", "must list at least one subgraph");
                return None;
            }
            if subgraphs.len() > MAX_SUBGRAPHS {
                p.push(
                    "network.subgraphs",
                    format!(
                        "lists {} subgraphs, at most {MAX_SUBGRAPHS} are supported",
                        subgraphs.len()
                    ),
                );
                return None;
            }
            let graphs: Vec<Option<Graph>> = subgraphs
                .iter()
                .enumerate()
                .map(|(k, s)| {
                    edges(
                        p,
                        &format!("network.subgraphs[{k}].edges"),
                        &s.edges,
                        agents,
                    )
                })
                .collect();
            let graphs = graphs.into_iter().collect::<Option<Vec<_>>>()?;
            Some(Network::Switching {
                subgraphs: graphs,
                dwell: dwell?,
            })
        }
        (None, Some(_)) => {
            if raw.dwell.is_some() {
                p.push(
                    "network.dwell",
                    "only applies to a switching network (network.subgraphs)",
                );
            }
            edges(p, "network.edges", &raw.edges, agents).map(Network::Static)
        }
        (Some(_), Some(_)) => {
            p.push(
                "network",
                "give either `subgraphs` (switching) or `edges` (static), not both",
            );
            None
        }
        (None, None) => {
            if !p.reported("network.subgraphs") && !p.reported("network.edges") {
                p.push(
                    "network",
                    "needs `subgraphs` + `dwell` (switching) or `edges` (static)",
                );
            }
            None
        }
    }
}

fn poles(p: &mut Problems, raw: &[RawPole], expected: Option<usize>) -> Option<Vec<Complex>> {
    let mut out = Vec::with_capacity(raw.len());
    let mut ok = true;
    for (k, pole) in raw.iter().enumerate() {
        let f = format!("control.poles[{k}]");
        let (re, im) = match *pole {
            RawPole::Real(re) => (re, 0.0),
            RawPole::Complex { re, im } => (re, im),
        };
        if !(re.is_finite() && im.is_finite()) {
            p.push(
                f,
                format!("must be finite, got {} + {}i", short(re), short(im)),
            );
            ok = false;
            continue;
        }
        if re >= 0.0 {
            p.push(
                f,
                format!(
                    "must lie strictly in the left half plane, got real part {}",
                    short(re)
                ),
            );
            ok = false;
            continue;
        }
        let magnitude = re.hypot(im);
        if magnitude > MAX_POLE_MAGNITUDE {
            p.push(
                f,
                format!(
                    "is out of range: |λ| = {}, supported |λ| ≤ {}",
                    short(magnitude),
                    short(MAX_POLE_MAGNITUDE)
                ),
            );
            ok = false;
            continue;
        }
        out.push(Complex::new(re, im));
    }
    if let Some(expected) = expected {
        if raw.len() != expected {
            p.push(
                "control.poles",
                format!(
                    "must list n(m+3) = {expected} poles (the augmented plant's size), got {}",
                    raw.len()
                ),
            );
            ok = false;
        }
    }
    // Conjugate pairing by the placement's own rule, so that a pole list that validates
    // is one the placement accepts (one implementation, one tolerance).
    if let Err(PlaceError::NotConjugateClosed { pole: z }) = conjugate_pairs(&out) {
        p.push(
            "control.poles",
            format!(
                "complex pole {} + {}i has no conjugate partner {} + {}i: \
                 complex poles must come in conjugate pairs",
                short(z.re),
                short(z.im),
                short(z.re),
                short(-z.im)
            ),
        );
        ok = false;
    }
    ok.then_some(out)
}

fn control(
    p: &mut Problems,
    raw: &Option<RawControl>,
    n: Option<usize>,
    m: Option<usize>,
) -> Option<ControlSpec> {
    let raw = p.required("control", raw)?;
    let sample_time = p.seconds(
        "control.sample_time",
        raw.sample_time,
        MIN_SAMPLE_TIME,
        MAX_SAMPLE_TIME,
    );
    let size = n.zip(m).map(|(n, m)| n * (m + 3));
    let given: Vec<&str> = [
        (raw.poles.is_some(), "`poles`"),
        (raw.gain.is_some(), "`gain`"),
        (raw.lqr.is_some(), "`[control.lqr]`"),
        (raw.lmi.is_some(), "`[control.lmi]`"),
    ]
    .iter()
    .filter_map(|&(present, name)| present.then_some(name))
    .collect();
    if given.len() > 1 {
        p.push(
            "control",
            format!(
                "give exactly one way to obtain K — `poles` (placement), `gain` (a given K), \
                 `[control.lqr]` or `[control.lmi]` — got {}",
                given.join(" and ")
            ),
        );
    }
    if raw.poles.is_none() {
        if let Some(pl) = &raw.placement {
            p.push(
                "control.placement",
                format!("applies only to placed `poles` (got {pl:?}); remove it"),
            );
        }
    }
    let design = match (&raw.poles, &raw.gain, &raw.lqr, &raw.lmi) {
        _ if given.len() > 1 => None,
        (None, None, None, None) => {
            if ![
                "control.poles",
                "control.gain",
                "control.lqr",
                "control.lmi",
            ]
            .iter()
            .any(|f| p.reported(f))
            {
                p.push(
                    "control",
                    "needs `poles` (to place), `gain` (a given K), `[control.lqr]` or \
                     `[control.lmi]`",
                );
            }
            None
        }
        (Some(raw_poles), ..) => {
            let poles = poles(p, raw_poles, size);
            match raw.placement.as_deref().unwrap_or("robust") {
                "robust" => poles.map(|poles| GainDesign::Robust { poles }),
                "per-axis" => poles.map(|poles| GainDesign::PerAxis { poles }),
                other => {
                    p.push(
                        "control.placement",
                        format!("must be \"robust\" or \"per-axis\", got {other:?}"),
                    );
                    None
                }
            }
        }
        (None, Some(rows), ..) => {
            let k = p.vectors(
                "control.gain",
                &Some(rows.clone()),
                n,
                size,
                "rows",
                MAX_GAIN_ENTRY,
            );
            match k {
                Some(rows) if !rows.is_empty() => {
                    let cols = rows[0].len();
                    Some(GainDesign::Given {
                        gain: Mat::from_fn(rows.len(), cols, |i, j| rows[i][j]),
                    })
                }
                _ => None,
            }
        }
        (None, None, Some(lqr), _) => gain_methods::lqr(p, lqr, size, n),
        (None, None, None, Some(lmi)) => gain_methods::lmi(p, lmi).map(GainDesign::Lmi),
    };
    let pole_tolerance = match raw.pole_tolerance {
        None => Some(ControlSpec::DEFAULT_POLE_TOLERANCE),
        Some(t) => p
            .positive("control.pole_tolerance", Some(t), f64::MAX)
            .and_then(|t| {
                if t < 1.0 {
                    Some(t)
                } else {
                    p.push(
                        "control.pole_tolerance",
                        format!("must be below 1 (a relative error), got {}", short(t)),
                    );
                    None
                }
            }),
    };
    let limits = limits(p, raw.limits.as_ref());
    Some(ControlSpec {
        gain_design: design?,
        sample_time: sample_time?,
        pole_tolerance: pole_tolerance?,
        limits: limits?,
    })
}

fn limits(p: &mut Problems, raw: Option<&RawLimits>) -> Option<ControllerLimits> {
    let Some(raw) = raw else {
        return Some(ControllerLimits::default());
    };
    let mut ok = true;
    let mut bound = |field: &str, x: Option<f64>| match x {
        None => None,
        Some(x) => {
            let v = p.positive(field, Some(x), f64::MAX);
            ok &= v.is_some();
            v
        }
    };
    let limits = ControllerLimits {
        max_link_weight: bound("control.limits.max_link_weight", raw.max_link_weight),
        max_path_magnitude: bound("control.limits.max_path_magnitude", raw.max_path_magnitude),
        input_saturation: bound("control.limits.input_saturation", raw.input_saturation),
    };
    ok.then_some(limits)
}

/// `control.limits.max_link_weight` below the heaviest link of the scenario's own network
/// would make the generated controller refuse every step on that link.
fn link_weight_bound(p: &mut Problems, network: &Network, control: &ControlSpec) {
    let Some(bound) = control.limits.max_link_weight else {
        return;
    };
    let heaviest = network.heaviest_link();
    if heaviest > bound {
        p.push(
            "control.limits.max_link_weight",
            format!(
                "is {}, below the heaviest link of the scenario's network (weight {}): the \
                 generated controller would refuse every step on that link",
                short(bound),
                short(heaviest)
            ),
        );
    }
}

fn simulation(
    p: &mut Problems,
    raw: &RawSimulation,
    count: Option<usize>,
    n: Option<usize>,
    sample_time: Option<f64>,
) -> Option<SimulationSpec> {
    let horizon = p.positive("simulation.horizon", raw.horizon, MAX_HORIZON);
    let steps = match raw.plant_steps_per_sample {
        None => Some(1),
        Some(k) => p
            .integer_within(
                "simulation.plant_steps_per_sample",
                k,
                1,
                MAX_PLANT_STEPS_PER_SAMPLE,
            )
            .map(|k| k as usize),
    };
    if let (Some(horizon), Some(h), Some(steps)) = (horizon, sample_time, steps) {
        run_size(p, "simulation", horizon, h, steps);
    }
    let seed = match raw.seed {
        None => Some(0),
        Some(s) if s >= 0 => Some(s as u64),
        Some(s) => {
            p.push("simulation.seed", format!("must be ≥ 0, got {s}"));
            None
        }
    };
    let positions = p.vectors(
        "simulation.initial_positions",
        &raw.initial_positions,
        count,
        n,
        "positions",
        MAX_STATE_MAGNITUDE,
    );
    let velocities = p.vectors(
        "simulation.initial_velocities",
        &raw.initial_velocities,
        count,
        n,
        "velocities",
        MAX_STATE_MAGNITUDE,
    );
    let range = match &raw.controller_initial_range {
        None => Some((0.0, 0.0)),
        Some(r) if r.len() == 2 => {
            let field = "simulation.controller_initial_range";
            let b = MAX_STATE_MAGNITUDE;
            let lo = p.within(&format!("{field}[0]"), r[0], -b, b);
            let hi = p.within(&format!("{field}[1]"), r[1], -b, b);
            match (lo, hi) {
                (Some(lo), Some(hi)) if lo <= hi => Some((lo, hi)),
                (Some(lo), Some(hi)) => {
                    p.push(
                        field,
                        format!("is empty: lo = {} > hi = {}", short(lo), short(hi)),
                    );
                    None
                }
                _ => None,
            }
        }
        Some(r) => {
            p.push(
                "simulation.controller_initial_range",
                format!("must be an interval [lo, hi], got {} numbers", r.len()),
            );
            None
        }
    };
    let truth = match &raw.true_uncertainty {
        None => count.map(|c| vec![[0.0; 3]; c]),
        Some(_) => p
            .vectors(
                "simulation.true_uncertainty",
                &raw.true_uncertainty,
                count,
                Some(3),
                "deviations (Δγ1, Δγ2, Δγ3)",
                MAX_MODEL_PARAMETER,
            )
            .map(|rows| rows.iter().map(|r| [r[0], r[1], r[2]]).collect()),
    };
    let mut noise = |field: &str, v: Option<f64>| match v {
        None => Some(0.0),
        Some(x) => p.non_negative_up_to(field, x, MAX_NOISE),
    };
    let velocity_noise = noise("simulation.velocity_noise", raw.velocity_noise);
    let relative_position_noise = noise(
        "simulation.relative_position_noise",
        raw.relative_position_noise,
    );
    Some(SimulationSpec {
        horizon: horizon?,
        plant_steps_per_sample: steps?,
        seed: seed?,
        initial_positions: positions?,
        initial_velocities: velocities?,
        controller_initial_range: range?,
        true_uncertainty: truth?,
        velocity_noise: velocity_noise?,
        relative_position_noise: relative_position_noise?,
    })
}

/// The size checks of a run of `horizon` seconds at sample time `h` with `steps` plant
/// steps per sample: at most [`MAX_SAMPLES`] samples and [`MAX_PLANT_STEPS`] plant steps.
/// Problems are reported on `{table}.horizon` / `{table}.plant_steps_per_sample`.
pub fn run_size(p: &mut Problems, table: &str, horizon: f64, h: f64, steps: usize) {
    let samples = (horizon / h).ceil();
    if samples > MAX_SAMPLES {
        p.push(
            format!("{table}.horizon"),
            format!(
                "needs {} samples of h = {} s, at most {} are supported (horizon ≤ {} s at this h)",
                short(samples),
                short(h),
                short(MAX_SAMPLES),
                short(MAX_SAMPLES * h)
            ),
        );
    } else if samples * steps as f64 > MAX_PLANT_STEPS {
        p.push(
            format!("{table}.plant_steps_per_sample"),
            format!(
                "makes {} plant steps ({} samples × {steps}), at most {} are supported",
                short(samples * steps as f64),
                short(samples),
                short(MAX_PLANT_STEPS)
            ),
        );
    }
}

/// The fastest rate of the loop against the sample time: ρ·h ≤ [`MAX_RATE_TIME_PRODUCT`]
/// with ρ the largest row-sum norm 1 + |γ1| + |γ2| of an agent matrix over its box W and
/// the largest requested |pole|. Reported on `control.sample_time`.
fn rate_time(p: &mut Problems, agents: &[AgentSpec], control: &ControlSpec) {
    let extreme = |i: Interval| i.lo.abs().max(i.hi.abs());
    let plant = agents
        .iter()
        .map(|a| {
            1.0 + a.nominal.g1.abs()
                + extreme(a.uncertainty.g1)
                + a.nominal.g2.abs()
                + extreme(a.uncertainty.g2)
        })
        .fold(0.0, f64::max);
    let poles = match &control.gain_design {
        GainDesign::Robust { poles } | GainDesign::PerAxis { poles } => {
            poles.iter().map(|z| z.norm()).fold(0.0, f64::max)
        }
        GainDesign::Lmi(spec) => spec.pole_disk.map_or(0.0, |d| d.center.abs() + d.radius),
        GainDesign::Given { .. } | GainDesign::Lqr { .. } => 0.0,
    };
    let rate = plant.max(poles);
    let h = control.sample_time;
    if rate * h > MAX_RATE_TIME_PRODUCT {
        p.push(
            "control.sample_time",
            format!(
                "is too long for the loop's fastest rate ρ = {} 1/s (plant over W and poles): \
                 ρ·h = {} exceeds {}; the supported sample times are h ≤ {} s here",
                short(rate),
                short(rate * h),
                short(MAX_RATE_TIME_PRODUCT),
                short(MAX_RATE_TIME_PRODUCT / rate)
            ),
        );
    }
}

/// Validates a read scenario (`p` holds the reader's structural problems), collecting
/// every problem.
pub(super) fn validate(raw: RawScenario, mut p: Problems) -> Result<Scenario, ScenarioError> {
    let p = &mut p;
    let name = match p.required("name", &raw.name) {
        Some(s) if !s.trim().is_empty() => Some(s.clone()),
        Some(_) => {
            p.push("name", "must not be empty");
            None
        }
        None => None,
    };
    let (count, n, agents) = agents(p, &raw.agents);
    let path = p.required("path", &raw.path).and_then(|path| {
        let coefficients = p.vectors(
            "path.coefficients",
            &path.coefficients,
            None,
            n,
            "",
            MAX_STATE_MAGNITUDE,
        );
        match coefficients.as_ref().map(Vec::len) {
            Some(0) => {
                p.push(
                    "path.coefficients",
                    "must list at least a_0 (the path order m is the count minus one)",
                );
                None
            }
            Some(len) if len - 1 > MAX_PATH_ORDER => {
                p.push(
                    "path.coefficients",
                    format!(
                        "lists {len} coefficients (path order m = {}), the supported path \
                         orders are m = 0..={MAX_PATH_ORDER}",
                        len - 1
                    ),
                );
                None
            }
            _ => coefficients,
        }
    });
    let m = path.as_ref().map(|c| c.len() - 1);
    let offsets = p.required("formation", &raw.formation).and_then(|f| {
        p.vectors(
            "formation.offsets",
            &f.offsets,
            count,
            n,
            "offsets",
            MAX_STATE_MAGNITUDE,
        )
    });
    let network = network(p, &raw.network, count);
    let mu = |p: &mut Problems, field: &str, gain: &Option<super::raw::RawGain>| {
        let table = field.split('.').next().unwrap_or(field);
        if gain.is_none() && p.reported(table) {
            return None;
        }
        p.positive(field, gain.as_ref().and_then(|g| g.mu), MAX_GAIN)
    };
    let observer_mu = mu(p, "observer.mu", &raw.observer);
    let estimator_mu = mu(p, "estimator.mu", &raw.estimator);
    let control = control(p, &raw.control, n, m);
    if let (Some(agents), Some(control)) = (&agents, &control) {
        rate_time(p, agents, control);
    }
    if let (Some(network), Some(control)) = (&network, &control) {
        link_weight_bound(p, network, control);
    }
    let sample_time = control.as_ref().map(|c| c.sample_time);
    let simulation = raw
        .simulation
        .as_ref()
        .map(|s| simulation(p, s, count, n, sample_time));
    let certification = match raw.certification.as_ref().and_then(|c| c.minimum_rate) {
        None => Some(CertificationSpec::default()),
        Some(r) => p
            .positive("certification.minimum_rate", Some(r), MAX_MINIMUM_RATE)
            .map(|minimum_rate| CertificationSpec { minimum_rate }),
    };
    if !p.is_empty() {
        return Err(ScenarioError::Invalid {
            problems: std::mem::take(p).into_vec(),
        });
    }
    let internal = || ScenarioError::Invalid {
        problems: vec![Problem {
            field: "(scenario)".into(),
            reason: "internal validation inconsistency; please report this scenario".into(),
        }],
    };
    Ok(Scenario {
        name: name.ok_or_else(internal)?,
        description: raw.description.unwrap_or_default(),
        dimension: n.ok_or_else(internal)?,
        agents: agents.ok_or_else(internal)?,
        path: path.ok_or_else(internal)?,
        offsets: offsets.ok_or_else(internal)?,
        network: network.ok_or_else(internal)?,
        observer_mu: observer_mu.ok_or_else(internal)?,
        estimator_mu: estimator_mu.ok_or_else(internal)?,
        control: control.ok_or_else(internal)?,
        simulation: match simulation {
            None => None,
            Some(s) => Some(s.ok_or_else(internal)?),
        },
        certification: certification.ok_or_else(internal)?,
    })
}
