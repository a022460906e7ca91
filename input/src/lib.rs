//! Strict, typed reading of a TOML value tree with field paths, collecting problems.
//!
//! This crate is how coreg reads user input. [`Problems`] is the one collector of
//! everything wrong with it: the structural problems found while reading (a table
//! expected and an array found, a string where a number belongs, an unknown key) and the
//! semantic ones the callers' validators add (out of range, inconsistent lengths).
//! Reading never stops at the first problem, never panics, and a field that already has
//! a problem is not reported again as missing.
//!
//! Two readers use it on the same scenario file: `coreg-design` reads the scenario
//! proper, `coreg-sim` its `[experiments.*]` tables; so every message has the same shape
//! (`agents.nominal.g1: expected a number, found the string "x"`) and neither crate's
//! public types carry TOML values for the other.

use std::collections::HashSet;
use std::fmt;
use toml::{Table, Value};

/// At most this many problems are listed; the rest are counted in one last problem, so
/// that a file with millions of bad entries still gets a readable, bounded message.
pub const MAX_PROBLEMS: usize = 100;

/// The field of the last problem of a list that was cut at [`MAX_PROBLEMS`].
pub const OVERFLOW_FIELD: &str = "(scenario)";

/// One problem found in the input: where (dotted field path) and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// Dotted path of the offending field, e.g. `agents.nominal.g3`.
    pub field: String,
    /// What is wrong, in words.
    pub reason: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

/// A number in short form for messages: the shortest round-trip decimal for ordinary
/// magnitudes 1e-4 ≤ |x| < 1e3 (`0.1`, `-10`, `100.014`); otherwise whichever of the
/// shortest round-trip decimal and exponent forms is shorter, the decimal on a tie
/// (`12345.5`, `1e4`, `3e6`, `1e308`, `2.5e-9`); and `NaN`, `inf`, `-inf`.
pub fn short(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    // `{}` and `{:e}` on f64 both print the shortest digits that round-trip.
    let decimal = format!("{x}");
    let a = x.abs();
    if a == 0.0 || (1e-4..1e3).contains(&a) {
        return decimal;
    }
    let exponent = format!("{x:e}");
    if exponent.len() < decimal.len() {
        exponent
    } else {
        decimal
    }
}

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
    /// [`OVERFLOW_FIELD`] says how many.
    pub fn into_vec(self) -> Vec<Problem> {
        let mut list = self.list;
        if self.unlisted > 0 {
            list.push(overflow(self.unlisted));
        }
        list
    }

    /// Continues a finished list (as [`Problems::into_vec`] made it, e.g. by another
    /// reader of the same file): its problems are listed again and an overflow count in
    /// it is carried on, so the result of reading on is one list under one limit.
    pub fn resume(list: Vec<Problem>) -> Self {
        let mut p = Self::new();
        for problem in list {
            match overflow_count(&problem) {
                Some(count) => p.unlisted += count,
                None => p.push(problem.field, problem.reason),
            }
        }
        p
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

/// The last problem of a list cut at [`MAX_PROBLEMS`].
fn overflow(unlisted: usize) -> Problem {
    Problem {
        field: OVERFLOW_FIELD.into(),
        reason: format!(
            "{unlisted} more problem(s) not listed (only the first {MAX_PROBLEMS} are)"
        ),
    }
}

/// How many problems `problem` counts, if it is the overflow problem [`overflow`] makes.
fn overflow_count(problem: &Problem) -> Option<usize> {
    if problem.field != OVERFLOW_FIELD {
        return None;
    }
    let (count, rest) = problem.reason.split_once(' ')?;
    rest.starts_with("more problem(s) not listed")
        .then(|| count.parse().ok())
        .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers() {
        assert_eq!(short(1e308), "1e308");
        assert_eq!(short(-1e-9), "-1e-9");
        assert_eq!(short(2.5e-9), "2.5e-9");
        assert_eq!(short(0.1), "0.1");
        assert_eq!(short(-10.0), "-10");
        assert_eq!(short(12345.5), "12345.5");
        assert_eq!(short(1e4), "1e4");
        assert_eq!(short(100.014), "100.014");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(f64::NAN), "NaN");
        assert_eq!(short(f64::INFINITY), "inf");
        assert_eq!(short(f64::NEG_INFINITY), "-inf");
        assert_eq!(short(f64::MAX), "1.7976931348623157e308");
    }

    fn many(prefix: &str, count: usize) -> Problems {
        let mut p = Problems::new();
        for i in 0..count {
            p.push(format!("{prefix}{i}"), "is wrong");
        }
        p
    }

    /// A list cut at the limit lists the first MAX_PROBLEMS and counts the rest.
    #[test]
    fn the_list_is_cut_at_the_limit_and_counts_the_rest() {
        let list = many("a", MAX_PROBLEMS + 7).into_vec();
        assert_eq!(list.len(), MAX_PROBLEMS + 1);
        assert_eq!(
            list[MAX_PROBLEMS - 1].field,
            format!("a{}", MAX_PROBLEMS - 1)
        );
        assert_eq!(list[MAX_PROBLEMS].field, OVERFLOW_FIELD);
        assert_eq!(overflow_count(&list[MAX_PROBLEMS]), Some(7));
        assert_eq!(many("a", MAX_PROBLEMS).into_vec().len(), MAX_PROBLEMS);
    }

    /// Resuming a list and reading on gives the list one reader would have made.
    #[test]
    fn resuming_a_list_is_reading_on() {
        for (first, then) in [(3, 4), (MAX_PROBLEMS - 2, 5), (MAX_PROBLEMS + 3, 9), (0, 0)] {
            let mut one = many("a", first);
            for i in 0..then {
                one.push(format!("b{i}"), "is wrong");
            }
            let mut resumed = Problems::resume(many("a", first).into_vec());
            for i in 0..then {
                resumed.push(format!("b{i}"), "is wrong");
            }
            assert_eq!(resumed.len(), first + then);
            assert_eq!(resumed.into_vec(), one.into_vec(), "{first} then {then}");
        }
    }

    /// Only the overflow problem's own shape is read as a count.
    #[test]
    fn only_the_overflow_problem_counts() {
        let p = |field: &str, reason: &str| Problem {
            field: field.into(),
            reason: reason.into(),
        };
        assert_eq!(
            overflow_count(&p(OVERFLOW_FIELD, "internal validation inconsistency")),
            None
        );
        assert_eq!(
            overflow_count(&p("a", "3 more problem(s) not listed")),
            None
        );
        assert_eq!(overflow_count(&overflow(12)), Some(12));
        let resumed =
            Problems::resume(vec![p(OVERFLOW_FIELD, "internal validation inconsistency")]);
        assert_eq!(resumed.len(), 1);
    }

    #[test]
    fn a_field_with_a_problem_is_not_also_required() {
        let mut p = Problems::new();
        p.push("agents.nominal", "expected a table, found the integer 3");
        assert!(p.reported("agents.nominal.g1"));
        assert!(p.reported("agents.nominal[2].g1"));
        assert!(!p.reported("agents.box"));
        assert!(p.required::<f64>("agents.nominal.g1", &None).is_none());
        assert_eq!(p.len(), 1);
        assert!(p.required::<f64>("path", &None).is_none());
        assert_eq!(p.into_vec()[1].to_string(), "path: is required");
    }

    #[test]
    fn values_are_described_in_words() {
        let v = |text: &str| -> Value { text.parse::<Table>().unwrap()["x"].clone() };
        assert_eq!(describe(&v("x = \"abc\"")), "the string \"abc\"");
        assert_eq!(describe(&v("x = 3")), "the integer 3");
        assert_eq!(describe(&v("x = 1e308")), "the number 1e308");
        assert_eq!(describe(&v("x = [8, 5, -10]")), "the array [8, 5, -10]");
        assert_eq!(
            describe(&v("x = [1, 2, 3, 4, 5, 6, 7]")),
            "an array of 7 values"
        );
        assert_eq!(describe(&v("x = []")), "an empty array");
        assert_eq!(describe(&v("x = {a = 1}")), "a table");
    }
}
