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

/// Reusable buffers of [`fill_metrics_with`]: N points of n coordinates, their distances
/// from a centre, and an ordering.
#[derive(Debug, Clone, Default)]
pub struct MetricsScratch {
    points: Vec<f64>,
    radii: Vec<f64>,
    order: Vec<usize>,
}

/// Relative slack of the pruning bound of [`diameter`]: the computed distance of two
/// points exceeds the true one, and the computed distances from the centre fall short
/// of theirs, by at most (n/2 + 2) units of rounding (2.2e-16) each, so a pair whose
/// computed bound `(r_i + r_j)(1 + 1e-9)` is below the best distance found cannot beat
/// it for any n up to 10⁶.
const PRUNE_SLACK: f64 = 1e-9;

/// The largest of `values`, or NaN if there are none or any of them is NaN.
///
/// `f64::max` returns its other operand when one is NaN, so a fold with it lets a NaN
/// sample drop silently out of a worst case; every maximum this crate reports over a
/// trace goes through this function instead.
pub fn max_or_nan(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut best: Option<f64> = None;
    for v in values {
        if v.is_nan() {
            return f64::NAN;
        }
        best = Some(best.map_or(v, |b| b.max(v)));
    }
    best.unwrap_or(f64::NAN)
}

/// Euclidean distance of points `i` and `j` (n coordinates each) of `points`, summed
/// over the axes in order — the same expression for every pair and both orders.
fn distance(points: &[f64], n: usize, i: usize, j: usize) -> f64 {
    (0..n)
        .map(|a| (points[i * n + a] - points[j * n + a]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// `max_{i<j} |x_i − x_j|` over the `points` (N × n, agent-major), exactly as the
/// full pairwise scan computes it (0 for fewer than two points).
///
/// Pairs are visited by decreasing distance from the centre c of the bounding box and
/// skipped once `|x_i − c| + |x_j − c|` (an upper bound of their distance, the
/// triangle inequality) is below the best distance found, with the slack of
/// [`PRUNE_SLACK`]. A skipped pair cannot change the maximum, so the result is the full
/// scan's to the bit (the maximum of a set does not depend on the visiting order);
/// for a converging swarm almost every pair is skipped. Non-finite coordinates fall
/// back to the full scan.
fn diameter(points: &[f64], n: usize, radii: &mut Vec<f64>, order: &mut Vec<usize>) -> f64 {
    let agents = points.len().checked_div(n).unwrap_or(0);
    let full = || {
        // One agent (no pair) has diameter 0; a NaN distance makes the diameter NaN.
        max_or_nan(
            (0..agents)
                .flat_map(|i| (i + 1..agents).map(move |j| (i, j)))
                .map(|(i, j)| distance(points, n, i, j))
                .chain(std::iter::once(0.0)),
        )
    };
    if !points.iter().all(|x| x.is_finite()) {
        return full();
    }
    radii.clear();
    order.clear();
    let centre = |a: usize| {
        let (lo, hi) = (0..agents).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
            let x = points[i * n + a];
            (lo.min(x), hi.max(x))
        });
        0.5 * lo + 0.5 * hi
    };
    let mut c = [0.0f64; 8];
    if n > c.len() {
        return full();
    }
    for a in 0..n {
        c[a] = centre(a);
    }
    for i in 0..agents {
        let r = (0..n)
            .map(|a| (points[i * n + a] - c[a]).powi(2))
            .sum::<f64>()
            .sqrt();
        radii.push(r);
        order.push(i);
    }
    if !radii.iter().all(|r| r.is_finite()) {
        return full();
    }
    order.sort_unstable_by(|&x, &y| radii[y].total_cmp(&radii[x]));
    let bound = |x: usize, y: usize| (radii[x] + radii[y]) * (1.0 + PRUNE_SLACK);
    let mut best: f64 = 0.0;
    for p in 0..agents {
        let i = order[p];
        if p + 1 < agents && bound(i, order[p + 1]) < best {
            break;
        }
        for &j in &order[p + 1..] {
            if bound(i, j) < best {
                break;
            }
            best = best.max(distance(points, n, i, j));
        }
    }
    best
}

/// Fills the metric columns of `row` from the state columns already in it, given the
/// offsets (agent-major, N·n). Allocates its scratch; the engine uses
/// [`fill_metrics_with`].
pub fn fill_metrics(layout: &Layout, offsets: &[f64], row: &mut [f64]) {
    fill_metrics_with(layout, offsets, row, &mut MetricsScratch::default());
}

/// [`fill_metrics`] with reusable buffers (no allocation once they have grown to N·n).
///
/// The spreads are maxima over all pairs of agents, computed by [`diameter`]: the same
/// values as the full O(N²) scan, in far fewer distance evaluations for a swarm that
/// is converging.
pub fn fill_metrics_with(
    layout: &Layout,
    offsets: &[f64],
    row: &mut [f64],
    scratch: &mut MetricsScratch,
) {
    let (n, agents) = (layout.n, layout.agents);
    let inv = 1.0 / agents as f64;
    let error = |row: &[f64], i: usize, a: usize| {
        row[layout.position(i, a)] - row[layout.path(a)] - offsets[i * n + a]
    };
    let formation =
        |row: &[f64], i: usize, a: usize| row[layout.position(i, a)] - offsets[i * n + a];
    let MetricsScratch {
        points,
        radii,
        order,
    } = scratch;
    let mut spread = |f: &dyn Fn(&[f64], usize, usize) -> f64, row: &[f64]| {
        points.clear();
        for i in 0..agents {
            for a in 0..n {
                points.push(f(row, i, a));
            }
        }
        diameter(points, n, radii, order)
    };
    let e_spread = spread(&error, row);
    let f_err = spread(&formation, row);
    let mut e_max: f64 = 0.0;
    for i in 0..agents {
        e_max = e_max.max((0..n).map(|a| error(row, i, a).powi(2)).sum::<f64>().sqrt());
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
        let z_spread = spread(&tilde, row);
        let mut o_err: f64 = 0.0;
        for i in 0..agents {
            o_err = o_err.max(obs(row, i));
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
            let max = |it: &mut dyn Iterator<Item = f64>| max_or_nan(it);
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
        max_or_nan(
            times
                .iter()
                .zip(&values)
                .filter(|(s, _)| **s >= t - window - 1e-9 && **s <= t + 1e-9)
                .map(|(_, v)| *v),
        )
    };
    log_decay_rate(peak(t1), peak(t2), t2 - t1)
}

/// `ln(a / b) / dt`, the exponential rate that takes `a` to `b` in `dt`; NaN unless both
/// are positive.
fn log_decay_rate(a: f64, b: f64, dt: f64) -> f64 {
    if a > 0.0 && b > 0.0 {
        (a / b).ln() / dt
    } else {
        f64::NAN
    }
}

/// The envelope of `values` over trailing windows: entry k is the largest value at times
/// in `[t_k − window, t_k]` (NaN if one of them is NaN).
fn trailing_envelope(times: &[f64], values: &[f64], window: f64) -> Vec<f64> {
    let mut start = 0;
    (0..values.len())
        .map(|k| {
            while times[start] < times[k] - window - 1e-9 {
                start += 1;
            }
            max_or_nan(values[start..=k].iter().copied())
        })
        .collect()
}

/// The measured exponential decay rate (1/s) of column `column`, over its transient: from
/// the first time after its peak that its envelope (trailing maxima over `window`, at
/// least one period of the switching schedule) falls to 10⁻¹ of the peak, to the first time it falls to
/// `max(10⁻⁵ × peak, 10 × floor)`, with `floor` the envelope at the end of the run (the
/// sampling or noise floor the metric settles at). So the rate is that of the decay, not
/// of the floor, and comparable with a certified rate.
///
/// A metric that never falls to 10⁻¹ of its peak gets the rate of its envelope from one
/// window after the start to the end (negative when it grows). NaN if the column has a
/// NaN, no positive value, or too few rows for a window.
pub fn measured_decay_rate(trace: &Trace, column: usize, window: f64) -> f64 {
    let times = trace.times();
    let values = trace.column_vec(column);
    if values.iter().any(|v| v.is_nan()) || times.len() < 2 {
        return f64::NAN;
    }
    let envelope = trailing_envelope(&times, &values, window);
    let peak = max_or_nan(values.iter().copied());
    let floor = envelope.last().copied().unwrap_or(f64::NAN);
    if peak <= 0.0 {
        return f64::NAN;
    }
    let peak_at = values.iter().position(|v| *v == peak).unwrap_or(0);
    let rate = |a: usize, b: usize| {
        if b > a {
            log_decay_rate(envelope[a], envelope[b], times[b] - times[a])
        } else {
            f64::NAN
        }
    };
    let upper = 0.1 * peak;
    let lower = (1e-5 * peak).max(10.0 * floor);
    let first_at_or_below =
        |level: f64, from: usize| (from..envelope.len()).find(|&k| envelope[k] <= level);
    match first_at_or_below(upper, peak_at) {
        Some(a) if lower < upper => first_at_or_below(lower, a).map_or(f64::NAN, |b| rate(a, b)),
        Some(_) => f64::NAN,
        None => {
            let after_one_window = times.iter().position(|t| *t >= times[0] + window);
            after_one_window.map_or(f64::NAN, |a| rate(a, envelope.len() - 1))
        }
    }
}

/// The settling time (s) of column `column` to `fraction` of its initial value: the first
/// recorded time from which every later value is at most `fraction × value(0)`. Zero if
/// the column never exceeds it; NaN if the last value still does (not settled within
/// the run), if the column has a NaN, or if its initial value is not positive.
pub fn settling_time(trace: &Trace, column: usize, fraction: f64) -> f64 {
    let times = trace.times();
    let values = trace.column_vec(column);
    let Some(&initial) = values.first() else {
        return f64::NAN;
    };
    if initial <= 0.0 || values.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let level = fraction * initial;
    match values.iter().rposition(|v| *v > level) {
        None => times[0],
        Some(k) if k + 1 < values.len() => times[k + 1],
        Some(_) => f64::NAN,
    }
}

/// The largest input magnitude `|u_i|` (Euclidean, over the recorded rows) of each agent.
/// NaN for an agent whose input was NaN in some row.
pub fn peak_input(trace: &Trace) -> Vec<f64> {
    let l = *trace.layout();
    (0..l.agents)
        .map(|i| {
            max_or_nan((0..trace.rows()).map(|r| {
                let row = trace.row(r);
                (0..l.n)
                    .map(|a| row[l.control(i, a)].powi(2))
                    .sum::<f64>()
                    .sqrt()
            }))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The full O(N²) scan the pruned [`diameter`] must reproduce to the bit.
    fn full_scan(points: &[f64], n: usize) -> f64 {
        let agents = points.len() / n;
        let mut best: f64 = 0.0;
        for i in 0..agents {
            for j in i + 1..agents {
                let d = distance(points, n, i, j);
                if d.is_nan() {
                    return f64::NAN;
                }
                best = best.max(d);
            }
        }
        best
    }

    #[test]
    fn max_or_nan_never_drops_a_nan() {
        assert_eq!(max_or_nan([1.0, 3.0, 2.0]), 3.0);
        assert_eq!(max_or_nan([-5.0]), -5.0);
        assert!(max_or_nan([1.0, f64::NAN, 2.0]).is_nan());
        assert!(max_or_nan([f64::NAN, 1.0]).is_nan());
        assert!(max_or_nan(std::iter::empty()).is_nan());
        assert_eq!(max_or_nan([1.0, f64::INFINITY]), f64::INFINITY);
        // A NaN row in a trace makes its worst value NaN, not the finite rows' maximum.
        let layout = Layout {
            n: 1,
            agents: 2,
            estimates: false,
        };
        let mut trace = Trace::with_capacity(layout, 2);
        trace.push_row()[Layout::TIME] = 0.0;
        let row = trace.push_row();
        row[Layout::TIME] = 0.5;
        row[Layout::ERROR_SPREAD] = f64::NAN;
        let s = Summary::of(&trace);
        let spread = s.metric("spread of e").expect("metric");
        assert!(spread.worst_last_second.is_nan() && spread.peak.is_nan());
    }

    #[test]
    fn pruned_diameter_is_the_full_scan_to_the_bit() {
        let mut rng = Rng::new(7);
        let (mut radii, mut order) = (Vec::new(), Vec::new());
        for case in 0..200 {
            let n = 1 + case % 4;
            let agents = case % 37;
            // Clustered (a converging swarm), spread, and with duplicate points.
            let scale = [1e-9, 1.0, 1e6][case % 3];
            let points: Vec<f64> = (0..agents * n)
                .map(|q| {
                    if case % 5 == 0 && q >= n {
                        0.25
                    } else {
                        3.0 + scale * rng.uniform(-1.0, 1.0)
                    }
                })
                .collect();
            let fast = diameter(&points, n, &mut radii, &mut order);
            assert_eq!(
                fast.to_bits(),
                full_scan(&points, n).to_bits(),
                "case {case}"
            );
        }
    }

    #[test]
    fn non_finite_points_fall_back_to_the_full_scan() {
        let points = [0.0, f64::INFINITY, 1.0, 2.0];
        let (mut radii, mut order) = (Vec::new(), Vec::new());
        let fast = diameter(&points, 1, &mut radii, &mut order);
        assert_eq!(fast.to_bits(), full_scan(&points, 1).to_bits());
    }

    /// A trace of one metric column (the formation error) with the given samples.
    fn metric_trace(times: &[f64], values: &[f64]) -> Trace {
        let layout = Layout {
            n: 1,
            agents: 2,
            estimates: false,
        };
        let mut trace = Trace::with_capacity(layout, times.len());
        for (t, v) in times.iter().zip(values) {
            let row = trace.push_row();
            row[Layout::TIME] = *t;
            row[Layout::FORMATION_ERROR] = *v;
        }
        trace
    }

    /// An exponential with a periodic ripple and a floor: the measured rate is the
    /// exponential's (the envelope removes the ripple, the lower level stops above the
    /// floor) — to the envelope's resolution, one sample in the rate's logarithm.
    #[test]
    fn the_measured_rate_is_the_decay_not_the_ripple_or_the_floor() {
        let (rate, period, dt) = (0.8, 0.6, 0.01);
        let times: Vec<f64> = (0..=4000).map(|k| k as f64 * dt).collect();
        let values: Vec<f64> = times
            .iter()
            .map(|t| {
                5.0 * (-rate * t).exp() * (1.5 + (std::f64::consts::TAU * t / period).sin()) + 1e-9
            })
            .collect();
        let trace = metric_trace(&times, &values);
        let measured = measured_decay_rate(&trace, Layout::FORMATION_ERROR, period);
        // The envelope over one period is e^{−rate·t}·g(t mod period) with g periodic
        // and ln g varying by at most rate·period (where in the window the ripple's
        // maximum falls). Between the two levels (10⁻¹ and 10⁻⁵ of the peak) lie at least
        // (ln 10⁴ − rate·period)/rate seconds, so the measured rate is off by at most
        // rate·period over that.
        let span = ((1e4f64).ln() - rate * period) / rate;
        assert!(
            (measured - rate).abs() <= rate * period / span,
            "measured {measured} vs {rate}"
        );
        // The same without the floor and with a faster rate: the rate follows the data.
        let fast: Vec<f64> = times.iter().map(|t| (-2.0 * t).exp()).collect();
        let m = measured_decay_rate(&metric_trace(&times, &fast), Layout::FORMATION_ERROR, 0.1);
        assert!((m - 2.0).abs() <= 1e-9, "{m}");
    }

    #[test]
    fn a_growing_metric_has_a_negative_rate_and_a_nan_one_none() {
        let times: Vec<f64> = (0..=100).map(|k| k as f64 * 0.1).collect();
        let growing: Vec<f64> = times.iter().map(|t| (0.5 * t).exp()).collect();
        let m = measured_decay_rate(
            &metric_trace(&times, &growing),
            Layout::FORMATION_ERROR,
            1.0,
        );
        assert!((m + 0.5).abs() <= 1e-9, "{m}");
        let mut broken = growing.clone();
        broken[50] = f64::NAN;
        assert!(
            measured_decay_rate(&metric_trace(&times, &broken), Layout::FORMATION_ERROR, 1.0)
                .is_nan()
        );
        assert!(measured_decay_rate(
            &metric_trace(&times, &vec![0.0; 101]),
            Layout::FORMATION_ERROR,
            1.0
        )
        .is_nan());
    }

    #[test]
    fn settling_time_is_the_last_exit_from_the_band() {
        let times: Vec<f64> = (0..=10).map(f64::from).collect();
        // Initial 1: the band is ≤ 0.02; the values re-enter it at t = 3 but leave again
        // at t = 5; from t = 6 on they stay.
        let v = [1.0, 0.5, 0.1, 0.01, 0.01, 0.03, 0.02, 0.01, 0.0, 0.0, 0.0];
        let t = settling_time(&metric_trace(&times, &v), Layout::FORMATION_ERROR, 0.02);
        assert_eq!(t, 6.0);
        let unsettled = [1.0, 0.5, 0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.5];
        assert!(settling_time(
            &metric_trace(&times, &unsettled),
            Layout::FORMATION_ERROR,
            0.02
        )
        .is_nan());
        let flat = [0.0; 11];
        assert!(
            settling_time(&metric_trace(&times, &flat), Layout::FORMATION_ERROR, 0.02).is_nan()
        );
    }

    #[test]
    fn peak_input_is_each_agents_largest_euclidean_input() {
        let layout = Layout {
            n: 2,
            agents: 2,
            estimates: false,
        };
        let mut trace = Trace::with_capacity(layout, 2);
        for (r, (u1, u2)) in [([3.0, 4.0], [0.0, -1.0]), ([1.0, 1.0], [-6.0, 8.0])]
            .iter()
            .enumerate()
        {
            let row = trace.push_row();
            row[Layout::TIME] = r as f64;
            for a in 0..2 {
                row[layout.control(0, a)] = u1[a];
                row[layout.control(1, a)] = u2[a];
            }
        }
        assert_eq!(peak_input(&trace), vec![5.0, 10.0]);
    }
}
