//! The C99 back end's formatting (`coreg codegen --lang c`): number literals with the
//! type's suffix, nested brace initializers for the const tables, and string literals
//! that any C99 compiler reads the same way. Formatting only, as the rest of codegen: the
//! numbers are the tables' ([`crate::Precision::literal`]).

use crate::layout::Node;
use crate::Precision;

/// The C literal of `x` in `precision`: the shortest round-trip literal of the Rust back
/// end (it always has a `.` or an exponent, so it is a C floating constant), with the
/// suffix `f` for `float`. `None` where [`Precision::literal`] has none.
pub fn c_literal(x: f64, precision: Precision) -> Option<String> {
    precision
        .literal(x)
        .map(|text| with_suffix(text, precision))
}

/// A literal of the Rust back end (`1.5`, `1e-7`) as a C constant of `precision`: the
/// suffix `f` for `float`, none for `double`.
pub fn with_suffix(text: String, precision: Precision) -> String {
    match precision {
        Precision::F64 => text,
        Precision::F32 => format!("{text}f"),
    }
}

/// `node` as a C initializer: `{ a, b }` for a row, nested rows one per line, indented
/// by 4 per level below `indent`.
pub fn c_initializer(node: &Node, indent: usize) -> String {
    match node {
        Node::Leaf(text) => text.clone(),
        Node::List(items) if items.iter().all(|i| matches!(i, Node::Leaf(_))) => {
            let parts: Vec<String> = items.iter().map(|i| c_initializer(i, 0)).collect();
            format!("{{ {} }}", parts.join(", "))
        }
        Node::List(items) => {
            let pad = " ".repeat(indent + 4);
            let inner: Vec<String> = items
                .iter()
                .map(|i| format!("{pad}{}", c_initializer(i, indent + 4)))
                .collect();
            format!("{{\n{},\n{}}}", inner.join(",\n"), " ".repeat(indent))
        }
    }
}

/// A C string literal of `s`: printable ASCII as is (`"` and `\` escaped), every other
/// byte of its UTF-8 encoding as a three-digit octal escape (never read as part of a
/// longer escape, unlike `\x`).
pub fn c_string(s: &str) -> String {
    let mut out = String::from("\"");
    for byte in s.bytes() {
        match byte {
            b'"' => out.push_str("\\\""),
            b'\\' => out.push_str("\\\\"),
            // `?` is escaped too, so no trigraph (`??=`) can form.
            b'?' => out.push_str("\\?"),
            0x20..=0x7e => out.push(char::from(byte)),
            _ => out.push_str(&format!("\\{byte:03o}")),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_carry_the_type_suffix() {
        assert_eq!(c_literal(0.1, Precision::F64).as_deref(), Some("0.1"));
        assert_eq!(c_literal(0.1, Precision::F32).as_deref(), Some("0.1f"));
        assert_eq!(c_literal(1e-7, Precision::F32).as_deref(), Some("1e-7f"));
        assert_eq!(c_literal(2.0, Precision::F32).as_deref(), Some("2.0f"));
        assert_eq!(c_literal(-0.0, Precision::F64).as_deref(), Some("-0.0"));
        assert_eq!(c_literal(f64::NAN, Precision::F64), None);
        assert_eq!(c_literal(1e39, Precision::F32), None);
    }

    #[test]
    fn initializers_nest_braces() {
        let row = Node::row(["1.0".to_owned(), "2.0".to_owned()]);
        assert_eq!(c_initializer(&row, 0), "{ 1.0, 2.0 }");
        let matrix = Node::List(vec![row.clone(), row]);
        assert_eq!(
            c_initializer(&matrix, 0),
            "{\n    { 1.0, 2.0 },\n    { 1.0, 2.0 },\n}"
        );
        let cube = Node::List(vec![matrix]);
        assert_eq!(
            c_initializer(&cube, 0),
            "{\n    {\n        { 1.0, 2.0 },\n        { 1.0, 2.0 },\n    },\n}"
        );
    }

    #[test]
    fn strings_are_escaped_for_c() {
        assert_eq!(c_string("paper"), "\"paper\"");
        assert_eq!(c_string("a\"b\\c"), "\"a\\\"b\\\\c\"");
        assert_eq!(c_string("γ"), "\"\\316\\263\"");
        assert_eq!(c_string("??="), "\"\\?\\?=\"");
        assert_eq!(c_string("tab\there"), "\"tab\\011here\"");
    }
}
