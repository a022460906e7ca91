//! The hostile-scenario generator: deterministic mutations of the shipped scenario files,
//! each of which makes the scenario invalid by construction.
//!
//! Every mutation is applied to one place of a parsed TOML tree of a shipped spec and
//! names the field it breaks. The kinds are chosen so that no mutation can leave a valid
//! scenario behind: a value of the wrong type, a key the schema does not have, an array
//! where a table is expected, a non-finite or overflowing number, a vector one entry too
//! long, a duplicated edge, a required key removed, a syntax error. The corpus is a pure
//! function of the shipped specs and a fixed seed, so it is checked in
//! (`tests/hostile/corpus/`) and a test fails when it is stale.

use toml::{Table, Value};

/// The shipped scenarios the corpus mutates (relative to the repository root).
pub const BASES: [&str; 4] = [
    "specs/paper.toml",
    "specs/comparative.toml",
    "specs/n3m6.toml",
    "specs/n6m4.toml",
];

/// The number of cases kept (a seeded sample of every candidate mutation, every kind
/// represented).
pub const CORPUS_SIZE: usize = 600;

/// What a mutation does, and therefore what the toolkit must answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// A value replaced by one of another TOML type (string, boolean, table).
    WrongType,
    /// A key the schema does not define, added to a table.
    UnknownKey,
    /// A table replaced by an array of its values.
    TableAsArray,
    /// A number replaced by NaN or ±∞.
    NonFinite,
    /// A number replaced by ±1e308 (out of every supported range).
    Overflow,
    /// One entry appended to a vector of numbers of fixed length.
    ExtraEntry,
    /// The first edge of a subgraph listed twice.
    DuplicateEdge,
    /// A required key removed.
    MissingKey,
    /// A line that is not TOML.
    Syntax,
}

impl Kind {
    /// The file-name label of the kind.
    pub fn label(self) -> &'static str {
        match self {
            Kind::WrongType => "wrong-type",
            Kind::UnknownKey => "unknown-key",
            Kind::TableAsArray => "table-as-array",
            Kind::NonFinite => "non-finite",
            Kind::Overflow => "overflow",
            Kind::ExtraEntry => "extra-entry",
            Kind::DuplicateEdge => "duplicate-edge",
            Kind::MissingKey => "missing-key",
            Kind::Syntax => "syntax",
        }
    }
}

/// One hostile scenario.
#[derive(Debug, Clone)]
pub struct Case {
    /// The spec it mutates.
    pub base: &'static str,
    /// The kind of mutation.
    pub kind: Kind,
    /// The field it breaks, in the toolkit's path notation (`agents.nominal.g1`,
    /// `control.poles[3]`).
    pub field: String,
    /// The word the error message must contain (the broken key's own name, or the name
    /// of the key a mutation added).
    pub must_mention: String,
    /// One line saying what was done.
    pub what: String,
    /// The scenario text.
    pub text: String,
}

/// A step of a path into the tree.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

/// Keys without which a scenario is invalid (the validator reports them as required).
const REQUIRED: [&str; 8] = [
    "agents.count",
    "agents.dimension",
    "agents.nominal",
    "path.coefficients",
    "network.dwell",
    "control.sample_time",
    "observer.mu",
    "estimator.mu",
];

/// Every candidate mutation of every base, before sampling.
pub fn candidates(repo: &std::path::Path) -> Vec<Case> {
    let mut out = Vec::new();
    for base in BASES {
        let text = std::fs::read_to_string(repo.join(base))
            .unwrap_or_else(|e| panic!("cannot read {base}: {e}"));
        let tree: Table = toml::from_str(&text).unwrap_or_else(|e| panic!("{base}: {e}"));
        let mut places = Vec::new();
        walk(&Value::Table(tree.clone()), &mut Vec::new(), &mut places);
        for (path, value) in &places {
            mutations_at(base, &tree, path, value, &mut out);
        }
        for field in REQUIRED {
            let path: Vec<Step> = field.split('.').map(|k| Step::Key(k.into())).collect();
            let mut t = tree.clone();
            if get_mut(&mut t, &path).is_some() {
                remove(&mut t, &path);
                out.push(case(
                    base,
                    Kind::MissingKey,
                    &path,
                    last_key(&path),
                    format!("removed `{field}`"),
                    &t,
                ));
            }
        }
        out.push(Case {
            base,
            kind: Kind::Syntax,
            field: String::new(),
            must_mention: "line".into(),
            what: "inserted a line that is not TOML".into(),
            text: format!("{}\n[[[ not toml\n", text.trim_end()),
        });
    }
    out
}

/// The corpus: a seeded sample of [`CORPUS_SIZE`] candidates, taken round robin over the
/// kinds, in a fixed order.
pub fn corpus(repo: &std::path::Path) -> Vec<Case> {
    let mut all = candidates(repo);
    // Fisher–Yates with a fixed SplitMix64 stream: the corpus depends on nothing else.
    let mut state: u64 = 0x1477_2022_0c0e_9000;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for i in (1..all.len()).rev() {
        let j = (next() % (i as u64 + 1)) as usize;
        all.swap(i, j);
    }
    // Round robin over the kinds (in sampled order within each), so the rare kinds are
    // all kept and the common ones share what is left.
    let mut kinds: Vec<Kind> = all.iter().map(|c| c.kind).collect();
    kinds.sort();
    kinds.dedup();
    let mut groups: Vec<std::collections::VecDeque<Case>> = kinds
        .iter()
        .map(|k| all.iter().filter(|c| c.kind == *k).cloned().collect())
        .collect();
    let mut kept = Vec::new();
    while kept.len() < CORPUS_SIZE && groups.iter().any(|g| !g.is_empty()) {
        for g in &mut groups {
            if kept.len() < CORPUS_SIZE {
                if let Some(c) = g.pop_front() {
                    kept.push(c);
                }
            }
        }
    }
    kept
}

fn walk(value: &Value, path: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, Value)>) {
    if !path.is_empty() {
        out.push((path.clone(), value.clone()));
    }
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                path.push(Step::Key(k.clone()));
                walk(v, path, out);
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                path.push(Step::Index(i));
                walk(v, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn mutations_at(
    base: &'static str,
    tree: &Table,
    path: &[Step],
    value: &Value,
    out: &mut Vec<Case>,
) {
    let field = render(path);
    let name = last_key(path);
    let with = |replacement: Value| {
        let mut t = tree.clone();
        set(&mut t, path, replacement);
        t
    };
    match value {
        Value::Table(table) => {
            let mut t = tree.clone();
            if let Some(Value::Table(target)) = get_mut(&mut t, path) {
                target.insert("bogus_key".into(), Value::Integer(1));
            }
            out.push(case(
                base,
                Kind::UnknownKey,
                path,
                "bogus_key",
                format!("added `bogus_key` to `{field}`"),
                &t,
            ));
            let values: Vec<Value> = table.values().cloned().collect();
            out.push(case(
                base,
                Kind::TableAsArray,
                path,
                name,
                format!("`{field}` written as an array of its values"),
                &with(Value::Array(values)),
            ));
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by the string \"x\""),
                &with(Value::String("x".into())),
            ));
        }
        Value::Array(items) => {
            // Arrays of tables (subgraphs, edges) may legitimately grow; arrays of numbers
            // are vectors of a fixed length (n, N, m + 1, n(m + 3), 2, 3).
            if !items.is_empty() && items.iter().all(is_number) {
                let mut longer = items.clone();
                longer.push(Value::Float(0.0));
                out.push(case(
                    base,
                    Kind::ExtraEntry,
                    path,
                    name,
                    format!("one entry appended to `{field}`"),
                    &with(Value::Array(longer)),
                ));
            }
            if let Some(Step::Key(k)) = path.last() {
                if k == "edges" && !items.is_empty() {
                    let mut doubled = items.clone();
                    doubled.push(items[0].clone());
                    out.push(case(
                        base,
                        Kind::DuplicateEdge,
                        path,
                        "edge",
                        format!("the first edge of `{field}` listed twice"),
                        &with(Value::Array(doubled)),
                    ));
                }
            }
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by the boolean true"),
                &with(Value::Boolean(true)),
            ));
        }
        Value::Float(_) | Value::Integer(_) => {
            for (label, x) in [
                ("NaN", f64::NAN),
                ("+inf", f64::INFINITY),
                ("-inf", f64::NEG_INFINITY),
            ] {
                out.push(case(
                    base,
                    Kind::NonFinite,
                    path,
                    name,
                    format!("`{field}` = {label}"),
                    &with(Value::Float(x)),
                ));
            }
            for x in [1e308, -1e308] {
                out.push(case(
                    base,
                    Kind::Overflow,
                    path,
                    name,
                    format!("`{field}` = {x:e}"),
                    &with(Value::Float(x)),
                ));
            }
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by the string \"x\""),
                &with(Value::String("x".into())),
            ));
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by an empty table"),
                &with(Value::Table(Table::new())),
            ));
        }
        Value::String(_) => {
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by the number 7"),
                &with(Value::Integer(7)),
            ));
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by an array"),
                &with(Value::Array(vec![Value::Integer(1)])),
            ));
        }
        Value::Boolean(_) | Value::Datetime(_) => {
            out.push(case(
                base,
                Kind::WrongType,
                path,
                name,
                format!("`{field}` replaced by the string \"x\""),
                &with(Value::String("x".into())),
            ));
        }
    }
}

fn is_number(v: &Value) -> bool {
    matches!(v, Value::Float(_) | Value::Integer(_))
}

fn case(
    base: &'static str,
    kind: Kind,
    path: &[Step],
    must_mention: &str,
    what: String,
    tree: &Table,
) -> Case {
    Case {
        base,
        kind,
        field: render(path),
        must_mention: must_mention.to_string(),
        what,
        text: toml::to_string(tree).unwrap_or_else(|e| panic!("cannot serialize: {e}")),
    }
}

/// The last table key on the path (the name an error message must mention).
fn last_key(path: &[Step]) -> &str {
    path.iter()
        .rev()
        .find_map(|s| match s {
            Step::Key(k) => Some(k.as_str()),
            Step::Index(_) => None,
        })
        .unwrap_or("")
}

/// `agents.nominal.g1`, `control.poles[3]`.
fn render(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn get_mut<'a>(t: &'a mut Table, path: &[Step]) -> Option<&'a mut Value> {
    let (first, rest) = path.split_first()?;
    let Step::Key(k) = first else { return None };
    let mut v = t.get_mut(k)?;
    for step in rest {
        v = match (step, v) {
            (Step::Key(k), Value::Table(t)) => t.get_mut(k)?,
            (Step::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(v)
}

fn set(t: &mut Table, path: &[Step], value: Value) {
    if let Some(slot) = get_mut(t, path) {
        *slot = value;
    }
}

fn remove(t: &mut Table, path: &[Step]) {
    let Some((last, parent)) = path.split_last() else {
        return;
    };
    let Step::Key(k) = last else { return };
    if parent.is_empty() {
        t.remove(k);
    } else if let Some(Value::Table(p)) = get_mut(t, parent) {
        p.remove(k);
    }
}
