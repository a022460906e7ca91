//! Strict, typed reading of a TOML value tree with field paths, collecting problems.
//!
//! [`Problems`] is the one collector of everything wrong with user input: the structural
//! problems found while reading (a table expected and an array found, a string where a
//! number belongs, an unknown key) and the semantic ones the validators add (out of
//! range, inconsistent lengths). Reading never stops at the first problem, never panics,
//! and a field that already has a problem is not reported again as missing.
//!
//! The scenario reader and the simulator's `[experiments.*]` reader both use it, so every
//! message has the same shape: `agents.nominal.g1: expected a number, found the string "x"`.

use super::limits::{short, MAX_PROBLEMS};
use super::Problem;
use std::collections::HashSet;
use toml::{Table, Value};

/// Every problem found so far, with the field paths that have one.
#[derive(Debug, Default)]
pub struct Problems {
    list: Vec<Problem>,
    fields: HashSet<String>,
    unlisted: usize,
}

impl Problems {
    /// An empty collector.
    pub fn new() -> Self {
        Self::default()
    }

    /// Records a problem of `field`. Beyond [`MAX_PROBLEMS`] problems are only counted.
    pub fn push(&mut self, field: impl Into<String>, reason: impl Into<String>) {
        let field = field.into();
        if self.list.len() < MAX_PROBLEMS {
            self.fields.insert(field.clone());
            self.list.push(Problem {
                field,
                reason: reason.into(),
            });
        } else {
            self.fields.insert(field);
            self.unlisted += 1;
        }
    }

    /// How many problems were found (listed or only counted).
    pub fn len(&self) -> usize {
        self.list.len() + self.unlisted
    }

    /// Whether no problem was found.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Whether `field` or a field enclosing it (`agents` for `agents.nominal[2].g1`)
    /// already has a problem — then "is required" would be noise.
    pub fn reported(&self, field: &str) -> bool {
        let mut f = field;
        loop {
            if self.fields.contains(f) {
                return true;
            }
            match f.rfind(['.', '[']) {
                Some(i) => f = &f[..i],
                None => return false,
            }
        }
    }

    /// Records "is required" for a missing `value`, unless the field already has a
    /// problem (it was present but malformed).
    pub fn required<'a, T>(&mut self, field: &str, value: &'a Option<T>) -> Option<&'a T> {
        if value.is_none() && !self.reported(field) {
            self.push(field, "is required");
        }
        value.as_ref()
    }

    /// The problems, in the order found; if some were only counted, a last problem on
    /// `(scenario)` says how many.
    pub fn into_vec(self) -> Vec<Problem> {
        let mut list = self.list;
        if self.unlisted > 0 {
            list.push(Problem {
                field: "(scenario)".into(),
                reason: format!(
                    "{} more problem(s) not listed (only the first {MAX_PROBLEMS} are)",
                    self.unlisted
                ),
            });
        }
        list
    }

    /// Records `field: expected {what}, found {value}`.
    pub fn expected(&mut self, field: &str, what: &str, value: &Value) {
        self.push(field, format!("expected {what}, found {}", describe(value)));
    }

    /// `value` as a table, or a problem.
    pub fn table<'a>(&mut self, field: &str, value: &'a Value) -> Option<&'a Table> {
        match value {
            Value::Table(t) => Some(t),
            other => {
                self.expected(field, "a table", other);
                None
            }
        }
    }

    /// Reports every key of `table` (at `field`) that is not in `known`.
    pub fn known_keys(&mut self, field: &str, table: &Table, known: &[&str]) {
        for key in table.keys() {
            if !known.contains(&key.as_str()) {
                self.push(
                    join(field, key),
                    format!("unknown key (expected one of {})", known.join(", ")),
                );
            }
        }
    }

    /// `value` as a number (a TOML float or integer), or a problem. Non-finite floats are
    /// returned; range checks are the caller's.
    pub fn number(&mut self, field: &str, value: &Value) -> Option<f64> {
        match value {
            Value::Float(x) => Some(*x),
            Value::Integer(i) => Some(*i as f64),
            other => {
                self.expected(field, "a number", other);
                None
            }
        }
    }

    /// `value` as an integer, or a problem.
    pub fn integer(&mut self, field: &str, value: &Value) -> Option<i64> {
        match value {
            Value::Integer(i) => Some(*i),
            other => {
                self.expected(field, "an integer", other);
                None
            }
        }
    }

    /// `value` as a string, or a problem.
    pub fn string<'a>(&mut self, field: &str, value: &'a Value) -> Option<&'a str> {
        match value {
            Value::String(s) => Some(s),
            other => {
                self.expected(field, "a string", other);
                None
            }
        }
    }

    /// `value` as an array, or a problem.
    pub fn array<'a>(&mut self, field: &str, value: &'a Value) -> Option<&'a [Value]> {
        match value {
            Value::Array(a) => Some(a),
            other => {
                self.expected(field, "an array", other);
                None
            }
        }
    }

    /// `value` as an array of numbers (`field[i]` named for a wrong element).
    pub fn numbers(&mut self, field: &str, value: &Value) -> Option<Vec<f64>> {
        let items = self.array(field, value)?;
        let read: Vec<Option<f64>> = items
            .iter()
            .enumerate()
            .map(|(i, v)| self.number(&format!("{field}[{i}]"), v))
            .collect();
        read.into_iter().collect()
    }

    /// `value` as an array of integers.
    pub fn integers(&mut self, field: &str, value: &Value) -> Option<Vec<i64>> {
        let items = self.array(field, value)?;
        let read: Vec<Option<i64>> = items
            .iter()
            .enumerate()
            .map(|(i, v)| self.integer(&format!("{field}[{i}]"), v))
            .collect();
        read.into_iter().collect()
    }

    /// `value` as an array of arrays of numbers (rows of vectors or of a matrix).
    pub fn number_rows(&mut self, field: &str, value: &Value) -> Option<Vec<Vec<f64>>> {
        let items = self.array(field, value)?;
        let read: Vec<Option<Vec<f64>>> = items
            .iter()
            .enumerate()
            .map(|(i, v)| self.numbers(&format!("{field}[{i}]"), v))
            .collect();
        read.into_iter().collect()
    }

    /// `x` if finite, else a problem.
    pub fn finite(&mut self, field: &str, x: f64) -> Option<f64> {
        if x.is_finite() {
            Some(x)
        } else {
            self.push(field, format!("must be a finite number, got {}", short(x)));
            None
        }
    }

    /// `x` if finite and within `[lo, hi]`, else a problem stating the supported range.
    pub fn within(&mut self, field: &str, x: f64, lo: f64, hi: f64) -> Option<f64> {
        let x = self.finite(field, x)?;
        if (lo..=hi).contains(&x) {
            Some(x)
        } else {
            self.push(
                field,
                out_of_range(x, &format!("[{}, {}]", short(lo), short(hi))),
            );
            None
        }
    }

    /// `x` if finite, positive and at most `hi`, else a problem.
    pub fn positive_up_to(&mut self, field: &str, x: f64, hi: f64) -> Option<f64> {
        let x = self.finite(field, x)?;
        if x <= 0.0 {
            self.push(field, format!("must be positive, got {}", short(x)));
            None
        } else if x > hi {
            self.push(field, out_of_range(x, &format!("(0, {}]", short(hi))));
            None
        } else {
            Some(x)
        }
    }

    /// `x` if finite, ≥ 0 and at most `hi`, else a problem.
    pub fn non_negative_up_to(&mut self, field: &str, x: f64, hi: f64) -> Option<f64> {
        let x = self.finite(field, x)?;
        if x < 0.0 {
            self.push(field, format!("must be ≥ 0, got {}", short(x)));
            None
        } else if x > hi {
            self.push(field, out_of_range(x, &format!("[0, {}]", short(hi))));
            None
        } else {
            Some(x)
        }
    }

    /// Integer `x` if within `[lo, hi]`, else a problem.
    pub fn integer_within(&mut self, field: &str, x: i64, lo: i64, hi: i64) -> Option<i64> {
        if (lo..=hi).contains(&x) {
            Some(x)
        } else {
            self.push(
                field,
                format!("is out of range: got {x}, supported range {lo}..={hi}"),
            );
            None
        }
    }
}

/// `is out of range: got 1e308, supported range [-1e6, 1e6]`.
pub fn out_of_range(x: f64, range: &str) -> String {
    format!("is out of range: got {}, supported range {range}", short(x))
}

/// `base.key` (or `key` at the top level).
pub fn join(base: &str, key: &str) -> String {
    if base.is_empty() {
        key.to_string()
    } else {
        format!("{base}.{key}")
    }
}

/// A TOML value in words for "found …": `the string "x"`, `the number 1e308`,
/// `the integer 3`, `the array [8, 5, -10]`, `a table`.
pub fn describe(value: &Value) -> String {
    match value {
        Value::String(s) => {
            let shown: String = s.chars().take(40).collect();
            let more = if s.chars().count() > 40 { "…" } else { "" };
            format!("the string {shown:?}{more}")
        }
        Value::Integer(i) => format!("the integer {i}"),
        Value::Float(x) => format!("the number {}", short(*x)),
        Value::Boolean(b) => format!("the boolean {b}"),
        Value::Datetime(d) => format!("the date-time {d}"),
        Value::Array(a) if a.is_empty() => "an empty array".into(),
        Value::Array(a) => {
            let scalar = |v: &Value| match v {
                Value::Integer(i) => Some(i.to_string()),
                Value::Float(x) => Some(short(*x)),
                Value::Boolean(b) => Some(b.to_string()),
                _ => None,
            };
            let items: Option<Vec<String>> = a.iter().map(scalar).collect();
            match items {
                Some(items) if items.len() <= 6 => format!("the array [{}]", items.join(", ")),
                _ => format!("an array of {} values", a.len()),
            }
        }
        Value::Table(_) => "a table".into(),
    }
}
