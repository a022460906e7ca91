//! The convergence metrics of a run, per recorded row and summarised.
//!
//! With `e_i = p_i − r_0 − r_fi` (eq. 4) and norms Euclidean:
//! - observer error: `max_i |r_i − r_0|` (eq. 12 converged when 0);
//! - spread of `ζ_i − p_i`: `max_{i,j} |(ζ_i − p_i) − (ζ_j − p_j)|`, with the common
//!   value `c = mean_i (ζ_i − p_i)` (eq. 15: `ζ_i − p_i → c`);
//! - spread of `e_i`: `max_{i,j} |e_i − e_j|`, with `e_c = mean_i e_i` (Theorem 1:
//!   `e_i → −c`);
//! - formation error: `max_{i,j} |(p_i − p_j) − (r_fi − r_fj)|`. It equals the spread of
//!   `e_i` in exact arithmetic (`e_i − e_j` is the same vector); it is computed
//!   independently, from the positions and offsets alone, as a cross-check;
//! - tracking error `max_i |e_i|`: the comparison law's objective (→ 0); the proposed
//!   scheme only promises `e_i → −c`, so for it this tends to |c|.
//!
//! [`Summary`] holds, per metric, the final value, the worst value over the last second
//! and the peak; [`envelope_decay_rate`] measures an exponential decay rate from the
//! recorded series robustly against the oscillation of a switching schedule.

use crate::trace::{Layout, Trace};

/// Fills the metric columns of `row` from the state columns already in it, given the
/// offsets (agent-major, N·n).
pub fn fill_metrics(layout: &Layout, offsets: &[f64], row: &mut [f64]) {
    let (n, agents) = (layout.n, layout.agents);
    let inv = 1.0 / agents as f64;
    let dist = |row: &[f64], f: &dyn Fn(&[f64], usize, usize) -> f64, i: usize, j: usize| {
        (0..n)
            .map(|a| (f(row, i, a) - f(row, j, a)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let error = |row: &[f64], i: usize, a: usize| {
        row[layout.position(i, a)] - row[layout.path(a)] - offsets[i * n + a]
    };
    let formation =
        |row: &[f64], i: usize, a: usize| row[layout.position(i, a)] - offsets[i * n + a];
    let mut e_spread: f64 = 0.0;
    let mut f_err: f64 = 0.0;
    let mut e_max: f64 = 0.0;
    for i in 0..agents {
        e_max = e_max.max((0..n).map(|a| error(row, i, a).powi(2)).sum::<f64>().sqrt());
        for j in i + 1..agents {
            e_spread = e_spread.max(dist(row, &error, i, j));
            f_err = f_err.max(dist(row, &formation, i, j));
        }
    }
    for a in 0..n {
        let mean = (0..agents).map(|i| error(row, i, a)).sum::<f64>() * inv;
        row[layout.common_error(a)] = mean;
    }
    row[Layout::ERROR_SPREAD] = e_spread;
    row[Layout::FORMATION_ERROR] = f_err;
    row[Layout::TRACKING_ERROR] = e_max;
    if layout.estimates {
        let tilde = |row: &[f64], i: usize, a: usize| {
            row[layout.pseudo_position(i, a).unwrap_or(0)] - row[layout.position(i, a)]
        };
        let obs = |row: &[f64], i: usize| {
            (0..n)
                .map(|a| {
                    (row[layout.path_estimate(i, a).unwrap_or(0)] - row[layout.path(a)]).powi(2)
                })
                .sum::<f64>()
                .sqrt()
        };
        let mut z_spread: f64 = 0.0;
        let mut o_err: f64 = 0.0;
        for i in 0..agents {
            o_err = o_err.max(obs(row, i));
            for j in i + 1..agents {
                z_spread = z_spread.max(dist(row, &tilde, i, j));
            }
        }
        for a in 0..n {
            row[layout.common_offset(a)] = (0..agents).map(|i| tilde(row, i, a)).sum::<f64>() * inv;
        }
        row[Layout::OBSERVER_ERROR] = o_err;
        row[Layout::ZETA_SPREAD] = z_spread;
    } else {
        row[Layout::OBSERVER_ERROR] = f64::NAN;
        row[Layout::ZETA_SPREAD] = f64::NAN;
        for a in 0..n {
            row[layout.common_offset(a)] = f64::NAN;
        }
    }
}

/// The metrics by name, with their columns.
pub const METRICS: [(&str, usize); 4] = [
    ("observer error", Layout::OBSERVER_ERROR),
    ("spread of ζ − p", Layout::ZETA_SPREAD),
    ("spread of e", Layout::ERROR_SPREAD),
    ("formation error", Layout::FORMATION_ERROR),
];

/// Final, worst-over-the-last-second and peak value of one metric.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricSummary {
    /// Metric name (see [`METRICS`]).
    pub name: &'static str,
    /// Value at the last recorded row (NaN if not available for this law).
    pub final_value: f64,
    /// Largest value over the last second of the run.
    pub worst_last_second: f64,
    /// Largest value over the whole run.
    pub peak: f64,
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Per metric, in the order of [`METRICS`].
    pub metrics: Vec<MetricSummary>,
    /// The absolute tracking error `max_i |e_i|` (not a convergence metric of the
    /// proposed scheme, see the module docs).
    pub tracking_error: MetricSummary,
    /// Final common offset `c` (NaN without estimates).
    pub common_offset: Vec<f64>,
    /// Final common tracking error `e_c`.
    pub common_error: Vec<f64>,
    /// Simulated time, seconds.
    pub horizon: f64,
}

impl Summary {
    /// Summarises `trace`.
    pub fn of(trace: &Trace) -> Self {
        let layout = *trace.layout();
        let times = trace.times();
        let end = times.last().copied().unwrap_or(0.0);
        let summarise = |name: &'static str, c: usize| {
            let values = trace.column_vec(c);
            let max = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::NAN, f64::max);
            MetricSummary {
                name,
                final_value: values.last().copied().unwrap_or(f64::NAN),
                worst_last_second: max(&mut times
                    .iter()
                    .zip(&values)
                    .filter(|(t, _)| **t >= end - 1.0 - 1e-9)
                    .map(|(_, v)| *v)),
                peak: max(&mut values.iter().copied()),
            }
        };
        let metrics = METRICS
            .iter()
            .map(|&(name, c)| summarise(name, c))
            .collect();
        let tracking_error = summarise("tracking error", Layout::TRACKING_ERROR);
        let last = trace.last();
        let pick = |f: &dyn Fn(usize) -> usize| -> Vec<f64> {
            (0..layout.n)
                .map(|a| last.map_or(f64::NAN, |r| r[f(a)]))
                .collect()
        };
        Self {
            metrics,
            tracking_error,
            common_offset: pick(&|a| layout.common_offset(a)),
            common_error: pick(&|a| layout.common_error(a)),
            horizon: end,
        }
    }

    /// The summary of metric `name`, if it exists.
    pub fn metric(&self, name: &str) -> Option<&MetricSummary> {
        self.metrics.iter().find(|m| m.name == name)
    }
}

/// Exponential decay rate of column `column` between times `t1 < t2`, from envelopes:
/// `ln(max over [t1 − w, t1] / max over [t2 − w, t2]) / (t2 − t1)`, w = `window`.
///
/// Taking window maxima (w at least one period of the switching schedule) makes the
/// estimate insensitive to the periodic ripple of the error. Returns NaN if a window is
/// empty or a maximum is not positive.
pub fn envelope_decay_rate(trace: &Trace, column: usize, t1: f64, t2: f64, window: f64) -> f64 {
    let times = trace.times();
    let values = trace.column_vec(column);
    let peak = |t: f64| {
        times
            .iter()
            .zip(&values)
            .filter(|(s, _)| **s >= t - window - 1e-9 && **s <= t + 1e-9)
            .map(|(_, v)| *v)
            .fold(f64::NAN, f64::max)
    };
    let (a, b) = (peak(t1), peak(t2));
    if a > 0.0 && b > 0.0 {
        (a / b).ln() / (t2 - t1)
    } else {
        f64::NAN
    }
}
