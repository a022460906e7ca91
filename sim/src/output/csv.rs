//! A run's trace as CSV: one header row (the [`crate::trace::Layout`] column names),
//! then one row per recorded instant. Numbers use Rust's shortest round-trip form;
//! quantities a law does not have are `NaN`.

use crate::trace::Trace;
use std::fmt::Write as _;

/// The CSV text of `trace`.
pub fn to_csv(trace: &Trace) -> String {
    let headers = trace.layout().headers();
    let mut s = String::with_capacity(trace.rows() * headers.len() * 12 + 256);
    s.push_str(&headers.join(","));
    s.push('\n');
    for r in 0..trace.rows() {
        for (k, x) in trace.row(r).iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(s, "{x}");
        }
        s.push('\n');
    }
    s
}
