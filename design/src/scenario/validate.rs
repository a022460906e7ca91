//! Semantic validation of a parsed [`RawScenario`] into a [`Scenario`].
//!
//! Every check appends a [`Problem`] and carries on, so one run reports everything.
//! Values that are needed by later checks (n, N, m) fall back to `None` when invalid,
//! and the checks that depend on them are skipped rather than reporting noise.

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
use faer::Mat;

/// Largest accepted agent count (guards allocations against absurd input).
const MAX_AGENTS: i64 = 10_000;
/// Largest accepted position dimension.
const MAX_DIMENSION: i64 = 1_000;

/// Relative tolerance used to pair a complex pole with its conjugate.
const CONJUGATE_TOLERANCE: f64 = 1e-12;

#[derive(Default)]
struct Problems(Vec<Problem>);

impl Problems {
    fn push(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        self.0.push(Problem {
            field: field.into(),
            reason: reason.into(),
        });
    }

    fn required<'a, T>(&mut self, field: &str, value: &'a Option<T>) -> Option<&'a T> {
        if value.is_none() {
            self.push(field, "is required");
        }
        value.as_ref()
    }

    fn finite(&mut self, field: &str, x: f64) -> Option<f64> {
        if x.is_finite() {
            Some(x)
        } else {
            self.push(field, format!("must be a finite number, got {x}"));
            None
        }
    }

    fn positive(&mut self, field: &str, x: Option<f64>) -> Option<f64> {
        let x = self.required(field, &x).copied()?;
        let x = self.finite(field, x)?;
        if x > 0.0 {
            Some(x)
        } else {
            self.push(field, format!("must be positive, got {x}"));
            None
        }
    }

    /// A list of `count` vectors of length `len`, all finite.
    fn vectors(
        &mut self,
        field: &str,
        value: &Option<Vec<Vec<f64>>>,
        count: Option<usize>,
        len: Option<usize>,
        what: &str,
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
                ok &= self.finite(&format!("{field}[{i}][{j}]"), x).is_some();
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

fn parameters(p: &mut Problems, field: &str, raw: &RawParameters) -> Option<AgentParameters> {
    let mut get = |name: &str, v: &Option<f64>| {
        let f = format!("{field}.{name}");
        let x = *p.required(&f, v)?;
        p.finite(&f, x)
    };
    let (g1, g2, g3) = (get("g1", &raw.g1), get("g2", &raw.g2), get("g3", &raw.g3));
    if g3 == Some(0.0) {
        p.push(
            format!("{field}.g3"),
            "must be non-zero, the agent is not controllable",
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
    let lo = p.finite(&format!("{field}[0]"), v[0]);
    let hi = p.finite(&format!("{field}[1]"), v[1]);
    let (lo, hi) = (lo?, hi?);
    if lo > hi {
        p.push(field, format!("is empty: lo = {lo} > hi = {hi}"));
        return None;
    }
    if !(lo <= 0.0 && 0.0 <= hi) {
        p.push(
            field,
            format!("must contain 0 (the nominal point), got [{lo}, {hi}]"),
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
    let count = match p.required("agents.count", &raw.count) {
        Some(&c) if (1..=MAX_AGENTS).contains(&c) => Some(c as usize),
        Some(&c) if c > MAX_AGENTS => {
            p.push(
                "agents.count",
                format!("must be at most {MAX_AGENTS}, got {c}"),
            );
            None
        }
        Some(&c) => {
            p.push("agents.count", format!("must be at least 1, got {c}"));
            None
        }
        None => None,
    };
    let dimension = match p.required("agents.dimension", &raw.dimension) {
        Some(&n) if (1..=MAX_DIMENSION).contains(&n) => Some(n as usize),
        Some(&n) if n > MAX_DIMENSION => {
            p.push(
                "agents.dimension",
                format!("must be at most {MAX_DIMENSION}, got {n}"),
            );
            None
        }
        Some(&n) => {
            p.push(
                "agents.dimension",
                format!("must be at least 1 (the position dimension n), got {n}"),
            );
            None
        }
        None => None,
    };
    let nominal = p
        .required("agents.nominal", &raw.nominal)
        .and_then(|v| per_agent(p, "agents.nominal", v, count))
        .map(|(vs, many)| {
            vs.iter()
                .enumerate()
                .map(|(i, r)| parameters(p, &index_field("agents.nominal", many, i), r))
                .collect::<Vec<_>>()
        });
    let uncertainty = p
        .required("agents.uncertainty", &raw.uncertainty)
        .and_then(|v| per_agent(p, "agents.uncertainty", v, count))
        .map(|(vs, many)| {
            vs.iter()
                .enumerate()
                .map(|(i, r)| uncertainty_box(p, &index_field("agents.uncertainty", many, i), r))
                .collect::<Vec<_>>()
        });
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

fn edges(
    p: &mut Problems,
    field: &str,
    raw: &Option<Vec<RawEdge>>,
    agents: Option<usize>,
) -> Option<Graph> {
    let raw = p.required(field, raw)?;
    let mut out = Vec::new();
    let mut ok = true;
    for (k, e) in raw.iter().enumerate() {
        let f = format!("{field}[{k}]");
        let weight = match e.weight {
            None => Some(1.0),
            Some(w) => p.positive(&format!("{f}.weight"), Some(w)),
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
                    ok = false;
                } else if from.is_some() && from == to {
                    p.push(f.as_str(), "is a self-loop");
                    ok = false;
                }
                match (from, to, weight) {
                    (Some(from), Some(to), Some(weight)) if ok => {
                        out.push(Edge { from, to, weight })
                    }
                    _ => ok = false,
                }
            }
            (None, None, Some(pair)) => {
                if pair.len() != 2 {
                    p.push(
                        format!("{f}.between"),
                        format!("must name two agents, got {}", pair.len()),
                    );
                    ok = false;
                    continue;
                }
                let a = node(p, &format!("{f}.between[0]"), pair[0], agents);
                let b = node(p, &format!("{f}.between[1]"), pair[1], agents);
                if a == Some(0) || b == Some(0) {
                    p.push(
                        format!("{f}.between"),
                        "links the leader (node 0) undirected: the leader never receives; \
                         use { from = 0, to = i }",
                    );
                    ok = false;
                } else if a.is_some() && a == b {
                    p.push(f.as_str(), "is a self-loop");
                    ok = false;
                }
                match (a, b, weight) {
                    (Some(a), Some(b), Some(weight)) if ok => {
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
                    }
                    _ => ok = false,
                }
            }
            _ => {
                p.push(
                    f.as_str(),
                    "must be either { from = j, to = i } or { between = [i, j] }",
                );
                ok = false;
            }
        }
    }
    match (ok, agents) {
        (true, Some(agents)) => Some(Graph { agents, edges: out }),
        _ => None,
    }
}

fn network(p: &mut Problems, raw: &Option<RawNetwork>, agents: Option<usize>) -> Option<Network> {
    let raw = p.required("network", raw)?;
    match (&raw.subgraphs, &raw.edges) {
        (Some(subgraphs), None) => {
            let dwell = p.positive("network.dwell", raw.dwell);
            if subgraphs.is_empty() {
                p.push("network.subgraphs", "must list at least one subgraph");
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
            p.push(
                "network",
                "needs `subgraphs` + `dwell` (switching) or `edges` (static)",
            );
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
            p.push(f, format!("must be finite, got {re} + {im}i"));
            ok = false;
            continue;
        }
        if re >= 0.0 {
            p.push(
                f,
                format!("must lie strictly in the left half plane, got real part {re}"),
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
    // Conjugate pairing: every pole with im ≠ 0 needs a distinct partner with the
    // conjugate value (matched greedily, multiplicities respected).
    let mut used = vec![false; out.len()];
    for i in 0..out.len() {
        if out[i].im == 0.0 || used[i] {
            continue;
        }
        let z = out[i];
        let tol = CONJUGATE_TOLERANCE * z.norm();
        let partner = (0..out.len()).find(|&j| {
            j != i && !used[j] && (out[j].re - z.re).abs() <= tol && (out[j].im + z.im).abs() <= tol
        });
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
            }
            None => {
                p.push(
                    "control.poles",
                    format!(
                        "complex pole {} {:+}i has no conjugate partner {} {:+}i: \
                         complex poles must come in conjugate pairs",
                        z.re, z.im, z.re, -z.im
                    ),
                );
                ok = false;
                used[i] = true;
            }
        }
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
    let sample_time = p.positive("control.sample_time", raw.sample_time);
    let size = n.zip(m).map(|(n, m)| n * (m + 3));
    let design = match (&raw.poles, &raw.gain) {
        (Some(_), Some(_)) => {
            p.push(
                "control",
                "give either `poles` (to place) or `gain` (a given K), not both",
            );
            None
        }
        (None, None) => {
            p.push("control", "needs `poles` (to place) or `gain` (a given K)");
            None
        }
        (Some(raw_poles), None) => {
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
        (None, Some(rows)) => {
            if let Some(pl) = &raw.placement {
                p.push(
                    "control.placement",
                    format!("does not apply to a given gain (got {pl:?}); remove it"),
                );
            }
            let k = p.vectors("control.gain", &Some(rows.clone()), n, size, "rows");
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
    };
    let pole_tolerance = match raw.pole_tolerance {
        None => Some(ControlSpec::DEFAULT_POLE_TOLERANCE),
        Some(t) => p.positive("control.pole_tolerance", Some(t)).and_then(|t| {
            if t < 1.0 {
                Some(t)
            } else {
                p.push(
                    "control.pole_tolerance",
                    format!("must be below 1 (a relative error), got {t}"),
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
            let v = p.positive(field, Some(x));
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

fn simulation(
    p: &mut Problems,
    raw: &RawSimulation,
    count: Option<usize>,
    n: Option<usize>,
) -> Option<SimulationSpec> {
    let horizon = p.positive("simulation.horizon", raw.horizon);
    let steps = match raw.plant_steps_per_sample {
        None => Some(1),
        Some(k) if k >= 1 => Some(k as usize),
        Some(k) => {
            p.push(
                "simulation.plant_steps_per_sample",
                format!("must be at least 1, got {k}"),
            );
            None
        }
    };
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
    );
    let velocities = p.vectors(
        "simulation.initial_velocities",
        &raw.initial_velocities,
        count,
        n,
        "velocities",
    );
    let range = match &raw.controller_initial_range {
        None => Some((0.0, 0.0)),
        Some(r) if r.len() == 2 && r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] => {
            Some((r[0], r[1]))
        }
        Some(r) => {
            p.push(
                "simulation.controller_initial_range",
                format!("must be a finite interval [lo, hi] with lo ≤ hi, got {r:?}"),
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
            )
            .map(|rows| rows.iter().map(|r| [r[0], r[1], r[2]]).collect()),
    };
    let mut noise = |field: &str, v: Option<f64>| match v {
        None => Some(0.0),
        Some(x) if x.is_finite() && x >= 0.0 => Some(x),
        Some(x) => {
            p.push(field, format!("must be a finite amplitude ≥ 0, got {x}"));
            None
        }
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

/// Validates a parsed scenario, collecting every problem.
pub(super) fn validate(raw: RawScenario) -> Result<Scenario, ScenarioError> {
    let mut p = Problems::default();
    let name = match &raw.name {
        Some(s) if !s.trim().is_empty() => Some(s.clone()),
        Some(_) => {
            p.push("name", "must not be empty");
            None
        }
        None => {
            p.push("name", "is required");
            None
        }
    };
    let (count, n, agents) = agents(&mut p, &raw.agents);
    let path = raw.path.as_ref().and_then(|path| {
        let coefficients = p.vectors("path.coefficients", &path.coefficients, None, n, "");
        if coefficients.as_ref().is_some_and(Vec::is_empty) {
            p.push(
                "path.coefficients",
                "must list at least a_0 (the path order m is the count minus one)",
            );
            return None;
        }
        coefficients
    });
    if raw.path.is_none() {
        p.push("path", "is required");
    }
    let m = path.as_ref().map(|c| c.len() - 1);
    let offsets = match &raw.formation {
        Some(f) => p.vectors("formation.offsets", &f.offsets, count, n, "offsets"),
        None => {
            p.push("formation", "is required");
            None
        }
    };
    let network = network(&mut p, &raw.network, count);
    let observer_mu = p.positive("observer.mu", raw.observer.as_ref().and_then(|g| g.mu));
    let estimator_mu = p.positive("estimator.mu", raw.estimator.as_ref().and_then(|g| g.mu));
    let control = control(&mut p, &raw.control, n, m);
    let simulation = raw
        .simulation
        .as_ref()
        .map(|s| simulation(&mut p, s, count, n));
    let certification = match raw.certification.as_ref().and_then(|c| c.minimum_rate) {
        None => Some(CertificationSpec::default()),
        Some(r) => p
            .positive("certification.minimum_rate", Some(r))
            .map(|minimum_rate| CertificationSpec { minimum_rate }),
    };
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid { problems: p.0 });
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
        experiments: raw.experiments.unwrap_or_default(),
    })
}
