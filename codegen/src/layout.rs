//! Number literals and array constants laid out exactly as rustfmt (default
//! configuration, edition 2021) lays them out, so the generated code is `rustfmt --check`
//! clean without running rustfmt at generation time (no hidden tool dependency).
//!
//! Only the shapes codegen emits are covered: `pub const NAME: TYPE = EXPR;` items at
//! module level whose `EXPR` is a (possibly nested) array of literals. The rules
//! reproduced are rustfmt's:
//!
//! - `max_width = 100`, `tab_spaces = 4`, `array_width = 60` (60 % of max width, the
//!   "default" small heuristics), `short_array_element_width_threshold = 10`;
//! - an array is written on one line when none of its items spans lines and the items
//!   with their `", "` separators take at most `min(available − 2, 60)` columns;
//! - otherwise every item goes on its own line (block indent + 4, trailing comma),
//!   except when every item is a literal of at most 10 columns: then the items fill the
//!   lines ("mixed" layout), each line at most `100 − indent − 1` columns wide with its
//!   trailing comma (except that the last item's comma may reach column 100 while the
//!   list has not wrapped yet);
//! - an array with a single item that is itself an array is "overflowed": `[[…]]`;
//! - a right-hand side that does not fit on the `=` line but would fit on one line by
//!   itself moves to the next line, indented by 4.
//!
//! The unit tests check all of this against the real rustfmt over many random tables.

/// rustfmt's `max_width`.
const MAX_WIDTH: usize = 100;
/// rustfmt's `array_width` under the default small heuristics.
const ARRAY_WIDTH: usize = 60;
/// rustfmt's `short_array_element_width_threshold`.
const SHORT_ITEM: usize = 10;
/// rustfmt's `tab_spaces`.
const TAB: usize = 4;

/// A value of an array constant: a literal (already formatted) or an array of values.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// A literal, e.g. `-1.5` or `3`.
    Leaf(String),
    /// An array literal `[…]`.
    List(Vec<Node>),
}

impl Node {
    /// A one-level array of literals.
    pub fn row<I: IntoIterator<Item = String>>(items: I) -> Self {
        Node::List(items.into_iter().map(Node::Leaf).collect())
    }
}

/// The shortest literal that parses back to exactly `x`, always recognisable as an
/// `f64` literal (it has a `.` or an exponent), with the sign of `-0.0` kept.
///
/// Returns `None` for NaN and infinities, which have no literal.
pub fn f64_literal(x: f64) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    // `{:?}` is Rust's shortest round-trip representation; for finite values it always
    // contains `.` (`1.0`, `-0.0`, `0.1`) or an exponent (`1e-7`, `1e16`).
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) {
        Some(s)
    } else {
        Some(format!("{s}.0"))
    }
}

/// The shortest literal that parses back to exactly `x as f32` (`x` rounded to the
/// nearest `f32`), always recognisable as a floating-point literal (a `.` or an
/// exponent), with the sign of `-0.0` kept: the literal of a table entry in an `f32`
/// crate.
///
/// Returns `None` for NaN and infinities and for a finite `x` beyond the `f32` range
/// (which rounds to an infinity).
pub fn f32_literal(x: f64) -> Option<String> {
    // The cast rounds to nearest (ties to even); out of range it gives an infinity.
    let y = x as f32;
    if !y.is_finite() {
        return None;
    }
    let s = format!("{y:?}");
    if s.contains(['.', 'e', 'E']) {
        Some(s)
    } else {
        Some(format!("{s}.0"))
    }
}

/// [`truncated_literal`] for an `f32` constant: the decimal cut toward zero to
/// `significant` digits, then, if the nearest `f32` to that decimal is farther from zero
/// than the decimal's f64 value (the f64 crate's constant; it happens only within one
/// `f32` step), the next `f32` toward zero. So the recorded bound never exceeds, in
/// magnitude, the f64 crate's figure, which never exceeds the certified `x`. Returns
/// `None` for NaN, infinities and values beyond the `f32` range.
pub fn truncated_f32_literal(x: f64, significant: usize) -> Option<String> {
    let decimal = truncated_literal(x, significant)?;
    let wide: f64 = decimal.parse().ok()?;
    let mut y: f32 = decimal.parse().ok()?;
    if !y.is_finite() {
        return None;
    }
    if f64::from(y).abs() > wide.abs() {
        // One step toward zero: for a finite non-zero y the bit pattern minus one.
        y = f32::from_bits(y.to_bits() - 1);
    }
    let s = format!("{y:e}");
    let (mantissa, exponent) = s.split_once('e')?;
    let mantissa = if mantissa.contains('.') {
        mantissa.to_owned()
    } else {
        format!("{mantissa}.0")
    };
    Some(format!("{mantissa}e{exponent}"))
}

/// A literal of `x` cut toward zero to `significant` significant digits (≥ 1), in
/// scientific form with a `.` in the mantissa (`4.46e-2`, `5.0e0`): for recording
/// certified figures on the safe side (a truncated bound is never larger than the
/// certified one) and identically on every machine whose figures agree to that many
/// digits. Returns `None` for NaN and infinities.
pub fn truncated_literal(x: f64, significant: usize) -> Option<String> {
    if !x.is_finite() {
        return None;
    }
    let s = format!("{x:e}");
    let (mantissa, exponent) = s.split_once('e')?;
    let (sign, digits) = match mantissa.strip_prefix('-') {
        Some(rest) => ("-", rest),
        None => ("", mantissa),
    };
    let all: String = digits.chars().filter(char::is_ascii_digit).collect();
    let keep: String = all.chars().take(significant.max(1)).collect();
    let (lead, rest) = keep.split_at(1);
    let rest = if rest.is_empty() { "0" } else { rest };
    Some(format!("{sign}{lead}.{rest}e{exponent}"))
}

fn width(s: &str) -> usize {
    s.chars().count()
}

fn newlines(s: &str) -> usize {
    s.matches('\n').count()
}

/// Lays out `node` as an expression whose first character sits `width` columns before
/// the end of the usable line, in a block indented by `indent` columns.
fn rewrite(node: &Node, indent: usize, avail: usize) -> String {
    match node {
        Node::Leaf(s) => s.clone(),
        Node::List(items) => rewrite_list(items, indent, avail),
    }
}

fn rewrite_list(items: &[Node], indent: usize, avail: usize) -> String {
    let pad = " ".repeat(indent);
    let nested_indent = indent + TAB;
    let nested_pad = " ".repeat(nested_indent);
    // Items of a block-indented list: one tab deeper, one column kept for the comma.
    let nested_avail = MAX_WIDTH.saturating_sub(nested_indent + 1);
    let one_line = avail.saturating_sub(2);
    if let [only] = items {
        if let Node::List(_) = only {
            // A single array item is combined with the brackets: `[[…]]`.
            return format!("[{}]", rewrite(only, indent, one_line));
        }
    }
    let rendered: Vec<String> = items
        .iter()
        .map(|item| rewrite(item, nested_indent, nested_avail))
        .collect();
    let single_line = rendered.iter().all(|s| !s.contains('\n'));
    let total: usize =
        rendered.iter().map(|s| width(s)).sum::<usize>() + 2 * rendered.len().saturating_sub(1);
    let limit = if items.len() == 1 {
        one_line
    } else {
        one_line.min(ARRAY_WIDTH)
    };
    if single_line && total <= limit {
        return format!("[{}]", rendered.join(", "));
    }
    let all_short_literals = items
        .iter()
        .zip(&rendered)
        .all(|(item, s)| matches!(item, Node::Leaf(_)) && width(s) <= SHORT_ITEM);
    let mut out = String::from("[");
    if all_short_literals && items.len() > 1 {
        let mut line = 0;
        let mut wrapped = false;
        for (k, s) in rendered.iter().enumerate() {
            // rustfmt counts the last item's trailing comma only once the list has
            // wrapped.
            let cost = width(s) + usize::from(k + 1 < rendered.len() || wrapped);
            if k == 0 {
                out.push('\n');
                out.push_str(&nested_pad);
            } else if line + 1 + cost > nested_avail {
                out.push('\n');
                out.push_str(&nested_pad);
                line = 0;
                wrapped = true;
            } else {
                out.push(' ');
                line += 1;
            }
            out.push_str(s);
            out.push(',');
            line += cost;
        }
    } else {
        for s in &rendered {
            out.push('\n');
            out.push_str(&nested_pad);
            out.push_str(s);
            out.push(',');
        }
    }
    out.push('\n');
    out.push_str(&pad);
    out.push(']');
    out
}

/// A module-level item `DECL = VALUE;`, e.g. `decl = "pub const X: [f64; 2]"`, laid out
/// as rustfmt would (no trailing newline).
pub fn const_item(decl: &str, value: &Node) -> String {
    let lhs = format!("{decl} =");
    // The item's shape minus the `;`, then minus `lhs ` on the first line.
    let shape = MAX_WIDTH - 1;
    let same_avail = shape.saturating_sub(width(&lhs) + 1);
    let same = rewrite(value, 0, same_avail);
    if !same.contains('\n') && width(&same) <= same_avail {
        return format!("{lhs} {same};");
    }
    let next = rewrite(value, TAB, shape - TAB);
    if !next.contains('\n') || newlines(&same) > newlines(&next) + 1 {
        format!("{lhs}\n{}{next};", " ".repeat(TAB))
    } else {
        format!("{lhs} {same};")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write as _;
    use std::process::{Command, Stdio};

    /// The workspace's seeded stream, with the layout cases drawn from it.
    struct Rng(coreg_design::rng::SplitMix64);
    impl Rng {
        fn seeded(seed: u64) -> Self {
            Self(coreg_design::rng::SplitMix64(seed))
        }
        fn next(&mut self) -> u64 {
            self.0.next_u64()
        }
        fn below(&mut self, n: usize) -> usize {
            self.0.below(n)
        }
        /// A float literal of varied length: 0.0, short, long, exponent forms
        /// (only short ones, of at most 10 columns, when `short`).
        fn literal(&mut self, short: bool) -> String {
            let mantissa = (self.next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let x = match if short { self.below(2) } else { self.below(6) } {
                0 => 0.0,
                1 => (mantissa * 40.0).round() / 2.0,
                2 => mantissa * 1e3,
                3 => mantissa * 1e-7,
                4 => -0.0,
                _ => mantissa * 1e18,
            };
            f64_literal(x).unwrap_or_default()
        }
        fn node(&mut self, depth: usize) -> Node {
            let len = 1 + self.below(if depth == 0 { 40 } else { 6 });
            if depth == 0 {
                let short = self.below(2) == 0;
                Node::row((0..len).map(|_| self.literal(short)))
            } else {
                Node::List((0..len).map(|_| self.node(depth - 1)).collect())
            }
        }
    }

    fn rustfmt(source: &str) -> String {
        let mut child = Command::new("rustfmt")
            .args(["--edition", "2021", "--emit", "stdout"])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("rustfmt is part of the toolchain");
        child
            .stdin
            .take()
            .expect("piped")
            .write_all(source.as_bytes())
            .expect("write to rustfmt");
        let out = child.wait_with_output().expect("rustfmt runs");
        assert!(out.status.success(), "rustfmt failed on:\n{source}");
        String::from_utf8(out.stdout).expect("utf-8")
    }

    #[test]
    fn truncated_literals_cut_toward_zero() {
        assert_eq!(truncated_literal(0.046_399, 3).as_deref(), Some("4.63e-2"));
        assert_eq!(truncated_literal(5.0, 3).as_deref(), Some("5.0e0"));
        assert_eq!(truncated_literal(-3.3699, 2).as_deref(), Some("-3.3e0"));
        assert_eq!(truncated_literal(123_456.0, 4).as_deref(), Some("1.234e5"));
        assert_eq!(truncated_literal(f64::NAN, 3), None);
        // Never above the value for positive figures, and a valid f64 literal.
        for &x in &[0.075_123, 1e-9, 3.0, 0.5, 9.999_999] {
            let t = truncated_literal(x, 3).unwrap();
            let back: f64 = t.parse().unwrap();
            assert!(back <= x && back > x * (1.0 - 1e-2), "{x} -> {t}");
        }
    }

    #[test]
    fn f32_literals_are_the_nearest_f32_and_round_trip() {
        let mut rng = Rng::seeded(24);
        let specials = [0.0, -0.0, 0.1, 1.0 / 3.0, 1e-7, 5e-324, f64::from(f32::MAX)];
        for x in specials
            .into_iter()
            .chain((0..10_000).map(|_| f64::from_bits(rng.next()) % 1e30))
        {
            let Some(s) = f32_literal(x) else {
                assert!(!x.is_finite(), "{x} has no f32 literal");
                continue;
            };
            assert!(s.contains(['.', 'e']), "{s} is not a float literal");
            // The literal is exactly the cast: round to nearest, ties to even.
            assert_eq!(
                s.parse::<f32>().map(f32::to_bits),
                Ok((x as f32).to_bits()),
                "{s}"
            );
            // Nearest: no other f32 is closer to x.
            let y = f64::from(x as f32);
            for neighbour in [
                f32::from_bits((x as f32).to_bits().wrapping_add(1)),
                f32::from_bits((x as f32).to_bits().wrapping_sub(1)),
            ] {
                if neighbour.is_finite() {
                    assert!((f64::from(neighbour) - x).abs() >= (y - x).abs(), "{x}");
                }
            }
        }
        assert_eq!(f32_literal(0.1).as_deref(), Some("0.1"));
        assert_eq!(f32_literal(-0.0).as_deref(), Some("-0.0"));
        assert_eq!(f32_literal(2.0).as_deref(), Some("2.0"));
        // Beyond the f32 range (the cast gives an infinity) there is no literal.
        assert_eq!(f32_literal(1e39), None);
        assert_eq!(f32_literal(-f64::MAX), None);
        assert_eq!(f32_literal(f64::NAN), None);
    }

    #[test]
    fn truncated_f32_literals_never_exceed_the_f64_figure() {
        // 0.0333 is not an f32: its nearest f32 is above it, so one step toward zero.
        assert_eq!(
            truncated_f32_literal(0.033_34, 3).as_deref(),
            Some("3.3299997e-2")
        );
        assert_eq!(truncated_f32_literal(0.5, 3).as_deref(), Some("5.0e-1"));
        assert_eq!(
            truncated_f32_literal(-0.033_34, 3).as_deref(),
            Some("-3.3299997e-2")
        );
        assert_eq!(truncated_f32_literal(f64::NAN, 3), None);
        assert_eq!(truncated_f32_literal(1e39, 3), None);
        let mut rng = Rng::seeded(7);
        for _ in 0..10_000 {
            let x = (f64::from_bits(rng.next()) % 1e30).abs();
            if !x.is_finite() || x < 1e-30 {
                continue;
            }
            let wide: f64 = truncated_literal(x, 3).unwrap().parse().unwrap();
            let t = truncated_f32_literal(x, 3).unwrap();
            let narrow = f64::from(t.parse::<f32>().unwrap());
            assert!(narrow <= wide && wide <= x, "{x}: {t} against {wide}");
            // At most one f32 step below the decimal.
            assert!(
                wide - narrow <= 2.0 * f64::from(f32::EPSILON) * wide,
                "{x}: {t}"
            );
        }
    }

    #[test]
    fn literals_round_trip_exactly() {
        let mut rng = Rng::seeded(1477);
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e16,
            1e-7,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ];
        for x in specials
            .into_iter()
            .chain((0..10_000).map(|_| f64::from_bits(rng.next())))
        {
            let Some(s) = f64_literal(x) else {
                assert!(!x.is_finite());
                continue;
            };
            assert!(s.contains(['.', 'e']), "{s} is not a float literal");
            assert_eq!(s.parse::<f64>().map(f64::to_bits), Ok(x.to_bits()), "{s}");
        }
        assert_eq!(f64_literal(f64::NAN), None);
        assert_eq!(f64_literal(f64::INFINITY), None);
        assert_eq!(f64_literal(-0.0).as_deref(), Some("-0.0"));
    }

    #[test]
    fn layout_matches_rustfmt() {
        let mut rng = Rng::seeded(1477);
        let mut source = String::new();
        for k in 0..3000 {
            let depth = rng.below(3);
            let name_len = 1 + rng.below(40);
            let name: String = "X".repeat(name_len);
            let decl = format!("pub const {name}{k}: [f64; {}]", rng.below(50));
            source.push_str(&const_item(&decl, &rng.node(depth)));
            source.push('\n');
        }
        let formatted = rustfmt(&source);
        if formatted != source {
            let first = source
                .lines()
                .zip(formatted.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            let context = |s: &str| {
                s.lines()
                    .skip(first.saturating_sub(8))
                    .take(16)
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            panic!(
                "layout differs from rustfmt at line {first}:\nours:\n{}\nrustfmt:\n{}",
                context(&source),
                context(&formatted)
            );
        }
    }
}
