//! The scenario file format, read strictly from the TOML value tree: every table must
//! be a table, every key known, every value of its type. Each structural problem is
//! recorded with its field path in [`Problems`] and reading carries on, so one run lists
//! every typo; the validator (`validate`) then checks ranges and consistency of what was
//! read. A field that could not be read is `None` here and marked as reported, so the
//! validator does not call it missing.

use coreg_input::{join, Problems};
use toml::{Table, Value};

/// Top level of a scenario TOML file.
#[derive(Debug, Clone, Default)]
pub(super) struct RawScenario {
    pub name: Option<String>,
    pub description: Option<String>,
    pub agents: Option<RawAgents>,
    pub path: Option<RawPath>,
    pub formation: Option<RawFormation>,
    pub network: Option<RawNetwork>,
    pub observer: Option<RawGain>,
    pub estimator: Option<RawGain>,
    pub control: Option<RawControl>,
    pub simulation: Option<RawSimulation>,
    pub certification: Option<RawCertification>,
}

/// `[agents]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawAgents {
    pub count: Option<i64>,
    pub dimension: Option<i64>,
    pub nominal: Option<OneOrMany<RawParameters>>,
    pub uncertainty: Option<OneOrMany<RawBox>>,
}

/// A value given once for every agent, or as an array with one entry per agent.
#[derive(Debug, Clone)]
pub(super) enum OneOrMany<T> {
    /// The same value for every agent.
    One(T),
    /// One value per agent.
    Many(Vec<T>),
}

/// `{ g1, g2, g3 }`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawParameters {
    pub g1: Option<f64>,
    pub g2: Option<f64>,
    pub g3: Option<f64>,
}

/// `{ g1 = [lo, hi], g2 = [lo, hi], g3 = [lo, hi] }`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawBox {
    pub g1: Option<Vec<f64>>,
    pub g2: Option<Vec<f64>>,
    pub g3: Option<Vec<f64>>,
}

/// `[path]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawPath {
    pub coefficients: Option<Vec<Vec<f64>>>,
}

/// `[formation]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawFormation {
    pub offsets: Option<Vec<Vec<f64>>>,
}

/// `[network]`: either `subgraphs` + `dwell` (switching) or `edges` (static).
#[derive(Debug, Clone, Default)]
pub(super) struct RawNetwork {
    pub dwell: Option<f64>,
    pub subgraphs: Option<Vec<RawSubgraph>>,
    pub edges: Option<Vec<RawEdge>>,
}

/// `[[network.subgraphs]]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawSubgraph {
    pub edges: Option<Vec<RawEdge>>,
}

/// An edge: `{ from = j, to = i }` (i receives from j) or `{ between = [i, j] }`
/// (undirected agent–agent link); optional `weight` (default 1).
#[derive(Debug, Clone, Default)]
pub(super) struct RawEdge {
    pub from: Option<i64>,
    pub to: Option<i64>,
    pub between: Option<Vec<i64>>,
    pub weight: Option<f64>,
}

/// `[observer]` / `[estimator]`: `{ mu = … }`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawGain {
    pub mu: Option<f64>,
}

/// A requested pole: a real number or `{ re, im }`.
#[derive(Debug, Clone, Copy)]
pub(super) enum RawPole {
    /// A real pole.
    Real(f64),
    /// A complex pole (its conjugate must be listed too).
    Complex {
        /// Real part.
        re: f64,
        /// Imaginary part.
        im: f64,
    },
}

/// `[control]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawControl {
    pub placement: Option<String>,
    pub poles: Option<Vec<RawPole>>,
    pub gain: Option<Vec<Vec<f64>>>,
    pub sample_time: Option<f64>,
    pub pole_tolerance: Option<f64>,
    pub limits: Option<RawLimits>,
    pub lqr: Option<RawLqr>,
    pub lmi: Option<RawLmi>,
}

/// A weight matrix: a list (its diagonal) or a list of rows (the full matrix).
#[derive(Debug, Clone)]
pub(super) enum RawWeight {
    /// The diagonal of a diagonal matrix.
    Diagonal(Vec<f64>),
    /// Every row.
    Full(Vec<Vec<f64>>),
}

/// `[control.lqr]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawLqr {
    pub q: Option<RawWeight>,
    pub r: Option<RawWeight>,
}

/// `[control.lmi]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawLmi {
    pub objective: Option<String>,
    pub decay_rate: Option<f64>,
    pub scale: Option<f64>,
    pub max_gain_norm: Option<f64>,
    pub max_input: Option<RawInputBound>,
    pub pole_disk: Option<RawDisk>,
    pub max_damping_angle: Option<f64>,
}

/// `max_input = { bound, initial_error }`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawInputBound {
    pub bound: Option<f64>,
    pub initial_error: Option<f64>,
}

/// `pole_disk = { center, radius }`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawDisk {
    pub center: Option<f64>,
    pub radius: Option<f64>,
}

/// `[control.limits]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawLimits {
    pub max_link_weight: Option<f64>,
    pub max_path_magnitude: Option<f64>,
    pub input_saturation: Option<f64>,
}

/// `[certification]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawCertification {
    pub minimum_rate: Option<f64>,
}

/// `[simulation]`.
#[derive(Debug, Clone, Default)]
pub(super) struct RawSimulation {
    pub horizon: Option<f64>,
    pub plant_steps_per_sample: Option<i64>,
    pub seed: Option<i64>,
    pub initial_positions: Option<Vec<Vec<f64>>>,
    pub initial_velocities: Option<Vec<Vec<f64>>>,
    pub controller_initial_range: Option<Vec<f64>>,
    pub true_uncertainty: Option<Vec<Vec<f64>>>,
    pub velocity_noise: Option<f64>,
    pub relative_position_noise: Option<f64>,
}

/// One table being read: its path and its entries.
struct At<'a> {
    path: &'a str,
    table: &'a Table,
}

impl<'a> At<'a> {
    /// Reads `key` with `read` (given the key's field path), if present.
    fn get<T>(
        &self,
        p: &mut Problems,
        key: &str,
        read: impl FnOnce(&mut Problems, &str, &'a Value) -> Option<T>,
    ) -> Option<T> {
        let value = self.table.get(key)?;
        read(p, &join(self.path, key), value)
    }

    fn number(&self, p: &mut Problems, key: &str) -> Option<f64> {
        self.get(p, key, |p, f, v| p.number(f, v))
    }

    fn integer(&self, p: &mut Problems, key: &str) -> Option<i64> {
        self.get(p, key, |p, f, v| p.integer(f, v))
    }

    fn string(&self, p: &mut Problems, key: &str) -> Option<String> {
        self.get(p, key, |p, f, v| p.string(f, v).map(str::to_owned))
    }

    fn numbers(&self, p: &mut Problems, key: &str) -> Option<Vec<f64>> {
        self.get(p, key, |p, f, v| p.numbers(f, v))
    }

    fn rows(&self, p: &mut Problems, key: &str) -> Option<Vec<Vec<f64>>> {
        self.get(p, key, |p, f, v| p.number_rows(f, v))
    }

    /// A sub-table read by `read`.
    fn table<T>(
        &self,
        p: &mut Problems,
        key: &str,
        read: impl FnOnce(&mut Problems, At<'_>) -> T,
    ) -> Option<T> {
        self.get(p, key, |p, f, v| {
            let table = p.table(f, v)?;
            Some(read(p, At { path: f, table }))
        })
    }
}

/// Reports every key of `at` that is not in `known`.
fn keys(p: &mut Problems, at: &At<'_>, known: &[&str]) {
    p.known_keys(at.path, at.table, known);
}

/// Reads a whole scenario from its TOML root table.
pub(super) fn read(p: &mut Problems, root: &Table) -> RawScenario {
    let at = At {
        path: "",
        table: root,
    };
    keys(
        p,
        &at,
        &[
            "name",
            "description",
            "agents",
            "path",
            "formation",
            "network",
            "observer",
            "estimator",
            "control",
            "simulation",
            "certification",
            // The simulator's `[experiments.*]` tables: read and checked by coreg-sim
            // (`experiment::read_scenario`), not here.
            "experiments",
        ],
    );
    RawScenario {
        name: at.string(p, "name"),
        description: at.string(p, "description"),
        agents: at.table(p, "agents", agents),
        path: at.table(p, "path", |p, at| {
            keys(p, &at, &["coefficients"]);
            RawPath {
                coefficients: at.rows(p, "coefficients"),
            }
        }),
        formation: at.table(p, "formation", |p, at| {
            keys(p, &at, &["offsets"]);
            RawFormation {
                offsets: at.rows(p, "offsets"),
            }
        }),
        network: at.table(p, "network", network),
        observer: at.table(p, "observer", gain),
        estimator: at.table(p, "estimator", gain),
        control: at.table(p, "control", control),
        simulation: at.table(p, "simulation", simulation),
        certification: at.table(p, "certification", |p, at| {
            keys(p, &at, &["minimum_rate"]);
            RawCertification {
                minimum_rate: at.number(p, "minimum_rate"),
            }
        }),
    }
}

fn agents(p: &mut Problems, at: At<'_>) -> RawAgents {
    keys(p, &at, &["count", "dimension", "nominal", "uncertainty"]);
    RawAgents {
        count: at.integer(p, "count"),
        dimension: at.integer(p, "dimension"),
        nominal: at.get(p, "nominal", |p, f, v| {
            one_or_many(p, f, v, "{ g1, g2, g3 }", parameters)
        }),
        uncertainty: at.get(p, "uncertainty", |p, f, v| {
            one_or_many(
                p,
                f,
                v,
                "{ g1 = [lo, hi], g2 = …, g3 = … }",
                uncertainty_box,
            )
        }),
    }
}

/// A table for every agent, or an array of tables with one per agent.
fn one_or_many<T>(
    p: &mut Problems,
    field: &str,
    value: &Value,
    shape: &str,
    read: fn(&mut Problems, At<'_>) -> T,
) -> Option<OneOrMany<T>> {
    let what = format!("a table {shape} (every agent) or an array of such tables (one per agent)");
    match value {
        Value::Table(table) => Some(OneOrMany::One(read(p, At { path: field, table }))),
        Value::Array(items) => {
            let tables: Option<Vec<&Table>> = items.iter().map(Value::as_table).collect();
            let Some(tables) = tables else {
                p.expected(field, &what, value);
                return None;
            };
            Some(OneOrMany::Many(
                tables
                    .into_iter()
                    .enumerate()
                    .map(|(i, table)| {
                        let path = format!("{field}[{i}]");
                        read(p, At { path: &path, table })
                    })
                    .collect(),
            ))
        }
        other => {
            p.expected(field, &what, other);
            None
        }
    }
}

fn parameters(p: &mut Problems, at: At<'_>) -> RawParameters {
    keys(p, &at, &["g1", "g2", "g3"]);
    RawParameters {
        g1: at.number(p, "g1"),
        g2: at.number(p, "g2"),
        g3: at.number(p, "g3"),
    }
}

fn uncertainty_box(p: &mut Problems, at: At<'_>) -> RawBox {
    keys(p, &at, &["g1", "g2", "g3"]);
    RawBox {
        g1: at.numbers(p, "g1"),
        g2: at.numbers(p, "g2"),
        g3: at.numbers(p, "g3"),
    }
}

fn network(p: &mut Problems, at: At<'_>) -> RawNetwork {
    keys(p, &at, &["dwell", "subgraphs", "edges"]);
    RawNetwork {
        dwell: at.number(p, "dwell"),
        subgraphs: at.get(p, "subgraphs", |p, f, v| {
            let items = p.array(f, v)?;
            let read: Vec<Option<RawSubgraph>> = items
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    let path = format!("{f}[{k}]");
                    let table = p.table(&path, v)?;
                    let at = At { path: &path, table };
                    keys(p, &at, &["edges"]);
                    Some(RawSubgraph {
                        edges: at.get(p, "edges", edge_list),
                    })
                })
                .collect();
            read.into_iter().collect()
        }),
        edges: at.get(p, "edges", edge_list),
    }
}

fn edge_list(p: &mut Problems, field: &str, value: &Value) -> Option<Vec<RawEdge>> {
    let items = p.array(field, value)?;
    let read: Vec<Option<RawEdge>> = items
        .iter()
        .enumerate()
        .map(|(k, v)| {
            let path = format!("{field}[{k}]");
            let table = p.table(&path, v)?;
            let at = At { path: &path, table };
            keys(p, &at, &["from", "to", "between", "weight"]);
            Some(RawEdge {
                from: at.integer(p, "from"),
                to: at.integer(p, "to"),
                between: at.get(p, "between", |p, f, v| p.integers(f, v)),
                weight: at.number(p, "weight"),
            })
        })
        .collect();
    // One malformed edge drops the list (its problems are reported); a partial graph
    // would only produce follow-up noise.
    read.into_iter().collect()
}

fn gain(p: &mut Problems, at: At<'_>) -> RawGain {
    keys(p, &at, &["mu"]);
    RawGain {
        mu: at.number(p, "mu"),
    }
}

fn pole(p: &mut Problems, field: &str, value: &Value) -> Option<RawPole> {
    match value {
        Value::Float(_) | Value::Integer(_) => p.number(field, value).map(RawPole::Real),
        Value::Table(table) => {
            let at = At { path: field, table };
            keys(p, &at, &["re", "im"]);
            let re = at.number(p, "re");
            let im = at.number(p, "im");
            let re = p.required(&join(field, "re"), &re).copied();
            let im = p.required(&join(field, "im"), &im).copied();
            Some(RawPole::Complex { re: re?, im: im? })
        }
        other => {
            p.expected(field, "a number (a real pole) or a table { re, im }", other);
            None
        }
    }
}

fn control(p: &mut Problems, at: At<'_>) -> RawControl {
    keys(
        p,
        &at,
        &[
            "placement",
            "poles",
            "gain",
            "sample_time",
            "pole_tolerance",
            "limits",
            "lqr",
            "lmi",
        ],
    );
    RawControl {
        placement: at.string(p, "placement"),
        poles: at.get(p, "poles", |p, f, v| {
            let items = p.array(f, v)?;
            let read: Vec<Option<RawPole>> = items
                .iter()
                .enumerate()
                .map(|(k, v)| pole(p, &format!("{f}[{k}]"), v))
                .collect();
            read.into_iter().collect()
        }),
        gain: at.rows(p, "gain"),
        sample_time: at.number(p, "sample_time"),
        pole_tolerance: at.number(p, "pole_tolerance"),
        limits: at.table(p, "limits", |p, at| {
            keys(
                p,
                &at,
                &["max_link_weight", "max_path_magnitude", "input_saturation"],
            );
            RawLimits {
                max_link_weight: at.number(p, "max_link_weight"),
                max_path_magnitude: at.number(p, "max_path_magnitude"),
                input_saturation: at.number(p, "input_saturation"),
            }
        }),
        lqr: at.table(p, "lqr", |p, at| {
            keys(p, &at, &["q", "r"]);
            RawLqr {
                q: at.get(p, "q", weight),
                r: at.get(p, "r", weight),
            }
        }),
        lmi: at.table(p, "lmi", |p, at| {
            keys(
                p,
                &at,
                &[
                    "objective",
                    "decay_rate",
                    "scale",
                    "max_gain_norm",
                    "max_input",
                    "pole_disk",
                    "max_damping_angle",
                ],
            );
            RawLmi {
                objective: at.string(p, "objective"),
                decay_rate: at.number(p, "decay_rate"),
                scale: at.number(p, "scale"),
                max_gain_norm: at.number(p, "max_gain_norm"),
                max_input: at.table(p, "max_input", |p, at| {
                    keys(p, &at, &["bound", "initial_error"]);
                    RawInputBound {
                        bound: at.number(p, "bound"),
                        initial_error: at.number(p, "initial_error"),
                    }
                }),
                pole_disk: at.table(p, "pole_disk", |p, at| {
                    keys(p, &at, &["center", "radius"]);
                    RawDisk {
                        center: at.number(p, "center"),
                        radius: at.number(p, "radius"),
                    }
                }),
                max_damping_angle: at.number(p, "max_damping_angle"),
            }
        }),
    }
}

/// A weight matrix: an array of numbers (the diagonal) or an array of rows.
fn weight(p: &mut Problems, field: &str, value: &Value) -> Option<RawWeight> {
    let items = p.array(field, value)?;
    if matches!(items.first(), Some(Value::Array(_))) {
        p.number_rows(field, value).map(RawWeight::Full)
    } else {
        p.numbers(field, value).map(RawWeight::Diagonal)
    }
}

fn simulation(p: &mut Problems, at: At<'_>) -> RawSimulation {
    keys(
        p,
        &at,
        &[
            "horizon",
            "plant_steps_per_sample",
            "seed",
            "initial_positions",
            "initial_velocities",
            "controller_initial_range",
            "true_uncertainty",
            "velocity_noise",
            "relative_position_noise",
        ],
    );
    RawSimulation {
        horizon: at.number(p, "horizon"),
        plant_steps_per_sample: at.integer(p, "plant_steps_per_sample"),
        seed: at.integer(p, "seed"),
        initial_positions: at.rows(p, "initial_positions"),
        initial_velocities: at.rows(p, "initial_velocities"),
        controller_initial_range: at.numbers(p, "controller_initial_range"),
        true_uncertainty: at.rows(p, "true_uncertainty"),
        velocity_noise: at.number(p, "velocity_noise"),
        relative_position_noise: at.number(p, "relative_position_noise"),
    }
}
