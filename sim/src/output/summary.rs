//! The Markdown summary table of a batch of runs (and its plain-text twin for the
//! terminal).

use crate::engine::Run;
use std::fmt::Write as _;

/// One summarised run: its name, law, network and the run itself.
#[derive(Debug, Clone, Copy)]
pub struct Entry<'a> {
    /// Experiment name.
    pub name: &'a str,
    /// Law name.
    pub law: &'a str,
    /// Network in words.
    pub network: &'a str,
    /// The paper's figures it mirrors.
    pub figures: &'a str,
    /// The run.
    pub run: &'a Run,
}

fn num(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{x:.3e}")
    }
}

fn vector(v: &[f64]) -> String {
    if v.iter().any(|x| x.is_nan()) {
        return "—".into();
    }
    format!(
        "({})",
        v.iter()
            .map(|x| format!("{x:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

/// The Markdown summary: one row per run with each metric's final value and its worst
/// value over the last second, the common vectors c and e_c, and the wall time.
pub fn markdown(entries: &[Entry<'_>]) -> String {
    let mut s = String::from(
        "| experiment | figures | law | network | horizon (s) | observer error | spread of ζ − p | spread of e | formation error | max |e_i| | c (final) | e_c (final) | wall (ms) |\n\
         | --- | --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: |\n",
    );
    for e in entries {
        let m = &e.run.summary;
        let show = |x: &crate::metrics::MetricSummary| {
            if x.final_value.is_nan() {
                "—".to_string()
            } else {
                format!("{} (≤ {})", num(x.final_value), num(x.worst_last_second))
            }
        };
        let cell = |k: usize| m.metrics.get(k).map(show).unwrap_or_default();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} | {} | {:.1} |",
            e.name,
            e.figures,
            e.law,
            e.network,
            m.horizon,
            cell(0),
            cell(1),
            cell(2),
            cell(3),
            show(&m.tracking_error),
            vector(&m.common_offset),
            vector(&m.common_error),
            e.run.wall_time.as_secs_f64() * 1e3
        );
    }
    s.push_str(
        "\nMetric cells: final value (≤ worst value over the last second). Norms are Euclidean; \
         spreads are the largest pairwise distance across agents.\n",
    );
    s
}

/// A compact plain-text table for the terminal.
pub fn plain(entries: &[Entry<'_>]) -> String {
    let mut s = format!(
        "{:<26} {:<16} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        "experiment", "law", "observer", "ζ−p sprd", "e spread", "formation", "max|e_i|", "wall ms"
    );
    for e in entries {
        let m = &e.run.summary;
        let f = |k: usize| m.metrics.get(k).map_or("—".into(), |x| num(x.final_value));
        let _ = writeln!(
            s,
            "{:<26} {:<16} {:>10} {:>10} {:>10} {:>10} {:>10} {:>8.1}",
            e.name,
            e.law,
            f(0),
            f(1),
            f(2),
            f(3),
            num(m.tracking_error.final_value),
            e.run.wall_time.as_secs_f64() * 1e3
        );
    }
    s
}
