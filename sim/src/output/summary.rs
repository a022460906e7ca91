//! The Markdown summary table of a batch of runs (and its plain-text twin for the
//! terminal).

use crate::engine::Run;
use crate::metrics::{measured_decay_rate, peak_input, settling_time, METRICS};
use crate::trace::Layout;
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
    /// The convergence rate (1/s) the certificate of the run's configuration predicts
    /// (`None` when the run's law is not the deployed one or it is not certified).
    pub certified_rate: Option<f64>,
    /// The envelope window of the measured rates (s): one period of the run's schedule.
    pub period: f64,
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
    s.push_str(&rates_markdown(entries));
    s
}

/// The fraction of the initial formation error the settling time is measured to.
pub const SETTLING_FRACTION: f64 = 0.02;

fn rate(x: f64) -> String {
    if x.is_nan() {
        "—".into()
    } else {
        format!("{x:.3}")
    }
}

/// The second table: per run the certified rate, each metric's measured decay rate, the
/// settling time of the formation error and each agent's peak input.
fn rates_markdown(entries: &[Entry<'_>]) -> String {
    let mut s = String::from(
        "\n| experiment | certified rate (1/s) | measured: observer error | spread of ζ − p | spread of e | formation error | settling time (s) | peak \\|u_i\\| per agent |\n\
         | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n",
    );
    for e in entries {
        let trace = &e.run.trace;
        let measured: Vec<String> = METRICS
            .iter()
            .map(|&(_, c)| rate(measured_decay_rate(trace, c, e.period)))
            .collect();
        let settling = settling_time(trace, Layout::FORMATION_ERROR, SETTLING_FRACTION);
        let peaks: Vec<String> = peak_input(trace).iter().map(|u| num(*u)).collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            e.name,
            e.certified_rate.map_or("—".into(), rate),
            measured[0],
            measured[1],
            measured[2],
            measured[3],
            if settling.is_nan() {
                "not settled".into()
            } else {
                format!("{settling:.2}")
            },
            peaks.join(", ")
        );
    }
    let _ = write!(
        s,
        "\nMeasured rates: exponential decay of each metric's envelope (maxima over one schedule \
         period) from 10⁻¹ of its peak down to 10⁻⁵ of it or 10 × its final floor, whichever is \
         higher; — when the metric is not recorded for the law or decays less than that. The \
         certified rate is the slowest part's at the sample time (`coreg certify`); the measured \
         rates should be about that or faster (the observer's and estimator's certified rates are \
         their exact asymptotic rates, so a finite-window fit can read a few per cent either \
         side). Settling time: from when the formation error stays \
         within {} % of its initial value. Peak |u_i|: over the recorded rows.\n",
        SETTLING_FRACTION * 100.0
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Summary;
    use crate::trace::Trace;
    use std::time::Duration;

    /// A run whose four metrics decay at 1, 2, 3 and 4 1/s from 1 over 20 s, whose agent 1
    /// has input 3 at t = 0 and agent 2 input −7 at t = 1.
    fn synthetic_run() -> Run {
        let layout = Layout {
            n: 1,
            agents: 2,
            estimates: true,
        };
        let mut trace = Trace::with_capacity(layout, 2001);
        for r in 0..=2000 {
            let t = r as f64 * 0.01;
            let row = trace.push_row();
            row[Layout::TIME] = t;
            for (k, &(_, c)) in METRICS.iter().enumerate() {
                row[c] = (-(k as f64 + 1.0) * t).exp();
            }
            row[layout.control(0, 0)] = if r == 0 { 3.0 } else { 0.0 };
            row[layout.control(1, 0)] = if r == 100 { -7.0 } else { 0.0 };
        }
        let summary = Summary::of(&trace);
        Run {
            name: "synthetic".into(),
            trace,
            summary,
            samples: 2000,
            wall_time: Duration::ZERO,
        }
    }

    #[test]
    fn the_rates_table_shows_certified_and_measured_rates_settling_and_peak_inputs() {
        let run = synthetic_run();
        let entry = |certified_rate| Entry {
            name: "synthetic",
            law: "test",
            network: "none",
            figures: "",
            run: &run,
            certified_rate,
            period: 0.1,
        };
        let text = markdown(&[entry(Some(0.5)), entry(None)]);
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("| synthetic |"))
            .collect();
        assert_eq!(rows.len(), 4, "two entries in each table:\n{text}");
        let cells: Vec<&str> = rows[2].split('|').map(str::trim).collect();
        // | name | certified | four measured rates | settling | peaks |
        assert_eq!(cells[2], "0.500");
        for (k, cell) in cells[3..7].iter().enumerate() {
            let measured: f64 = cell.parse().expect("a measured rate");
            let exact = k as f64 + 1.0;
            // The envelope over one period lags a pure exponential by at most one period:
            // its fitted rate is exact (the same shift at both ends of the fit).
            assert!((measured - exact).abs() <= 1e-3, "metric {k}: {measured}");
        }
        // The formation error (the fourth metric, e^{−4t}) stays within 2 % from
        // ln(50)/4 s on, to the row spacing of 0.01 s.
        let settling: f64 = cells[7].parse().expect("a settling time");
        assert!((settling - (50f64).ln() / 4.0).abs() <= 0.01, "{settling}");
        assert_eq!(cells[8], format!("{}, {}", num(3.0), num(7.0)));
        let uncertified: Vec<&str> = rows[3].split('|').map(str::trim).collect();
        assert_eq!(uncertified[2], "—");
    }
}
