//! Which figures a run gets, mirroring the paper's:
//!
//! - `observer`: `r_i − r_0` per axis (Figure 4: performance of the distributed observer);
//! - `estimator`: `ζ_i − p_i` per axis (Figures 5, 14, 16: the pseudo position estimator);
//! - `tracking`: `e_i = p_i − r_0 − r_fi` per axis (Figures 6, 9–13, 15, 17);
//! - `trajectories`: the 3-D trajectories as two 2-D projections, top (x–y) and side
//!   (x–z), with the leader path dashed, start points circled and end points squared
//!   (Figure 7);
//! - `convergence`: the four metrics of [`crate::metrics`] on a log scale (not in the
//!   paper; what the verification tests check).
//!
//! The observer and estimator figures need estimates and are left out for the
//! comparison law.

use super::plot::{Figure, Panel, Series, Style};
use crate::engine::Run;
use crate::metrics::METRICS;
use crate::trace::{axis_name, Layout, Trace};

fn per_axis_figure(
    trace: &Trace,
    title: &str,
    quantity: &str,
    value: &dyn Fn(&[f64], usize, usize) -> f64,
) -> Figure {
    let l = *trace.layout();
    let t = trace.times();
    let panels = (0..l.n)
        .map(|a| Panel {
            title: format!("{quantity}, axis {}", axis_name(l.n, a)),
            x_label: "t (s)".into(),
            y_label: format!("{quantity} ({})", axis_name(l.n, a)),
            series: (0..l.agents)
                .map(|i| Series {
                    label: format!("agent {}", i + 1),
                    x: t.clone(),
                    y: (0..trace.rows())
                        .map(|r| value(trace.row(r), i, a))
                        .collect(),
                    color: i,
                    style: Style::Line,
                })
                .collect(),
            ..Panel::default()
        })
        .collect();
    Figure {
        title: title.into(),
        panels,
        columns: 1,
        panel_width: 820.0,
        panel_height: 230.0,
    }
}

fn trajectories(trace: &Trace, title: &str, offsets: &[Vec<f64>]) -> Figure {
    let l = *trace.layout();
    let second = if l.n >= 3 { 2 } else { 1.min(l.n - 1) };
    let views: Vec<(usize, usize, &str)> = if l.n >= 2 {
        vec![(0, 1, "top view (x–y)"), (0, second, "side view (x–z)")]
    } else {
        vec![(0, 0, "position")]
    };
    let rows = trace.rows();
    let panels = views
        .into_iter()
        .filter(|(a, b, _)| a != b || l.n == 1)
        .map(|(a, b, name)| {
            let col = |c: usize| trace.column_vec(c);
            let mut series = Vec::new();
            let xs = if l.n == 1 {
                trace.times()
            } else {
                col(l.path(a))
            };
            series.push(Series {
                label: "path r₀".into(),
                x: xs,
                y: col(l.path(b)),
                color: 6,
                style: Style::Dashed,
            });
            for i in 0..l.agents {
                let x = if l.n == 1 {
                    trace.times()
                } else {
                    col(l.position(i, a))
                };
                let y = col(l.position(i, b));
                let ends = |k: usize| {
                    (
                        x.get(k).copied().unwrap_or(f64::NAN),
                        y.get(k).copied().unwrap_or(f64::NAN),
                    )
                };
                let (s0, s1) = (ends(0), ends(rows.saturating_sub(1)));
                let off = offsets
                    .get(i)
                    .map(|o| {
                        let v: Vec<String> = o.iter().map(|x| format!("{x}")).collect();
                        format!(", r_f = ({})", v.join(", "))
                    })
                    .unwrap_or_default();
                series.push(Series {
                    label: format!("agent {}{off}", i + 1),
                    x,
                    y,
                    color: i,
                    style: Style::Line,
                });
                series.push(Series {
                    label: String::new(),
                    x: vec![s0.0],
                    y: vec![s0.1],
                    color: i,
                    style: Style::Circles,
                });
                series.push(Series {
                    label: String::new(),
                    x: vec![s1.0],
                    y: vec![s1.1],
                    color: i,
                    style: Style::Squares,
                });
            }
            Panel {
                title: format!("{name}; ○ start, ■ end"),
                x_label: if l.n == 1 {
                    "t (s)".into()
                } else {
                    axis_name(l.n, a)
                },
                y_label: axis_name(l.n, b),
                series,
                log_y: false,
                equal_aspect: l.n > 1,
            }
        })
        .collect();
    Figure {
        title: title.into(),
        panels,
        columns: 1,
        panel_width: 900.0,
        panel_height: 380.0,
    }
}

fn convergence(trace: &Trace, title: &str) -> Figure {
    let t = trace.times();
    let series = METRICS
        .iter()
        .enumerate()
        .filter(|(_, (_, c))| trace.column(*c).any(|v| v.is_finite()))
        .map(|(k, &(name, c))| Series {
            label: name.into(),
            x: t.clone(),
            y: trace.column_vec(c),
            color: k,
            style: if c == Layout::FORMATION_ERROR {
                Style::Dashed
            } else {
                Style::Line
            },
        })
        .collect();
    Figure {
        title: title.into(),
        panels: vec![Panel {
            title: "convergence metrics (log scale)".into(),
            x_label: "t (s)".into(),
            y_label: "metric".into(),
            series,
            log_y: true,
            equal_aspect: false,
        }],
        columns: 1,
        panel_width: 820.0,
        panel_height: 360.0,
    }
}

/// The figures of `run` as `(name, svg)`; `label` heads every title (experiment name and
/// the paper figure it mirrors), `offsets` are the formation offsets for the legend.
pub fn figures(run: &Run, label: &str, offsets: &[Vec<f64>]) -> Vec<(String, String)> {
    let trace = &run.trace;
    let l = *trace.layout();
    let mut out = Vec::new();
    if l.estimates {
        let obs = |row: &[f64], i: usize, a: usize| {
            row[l.path_estimate(i, a).unwrap_or(0)] - row[l.path(a)]
        };
        out.push((
            "observer",
            per_axis_figure(
                trace,
                &format!("{label}: distributed observer error r_i − r_0"),
                "r_i − r_0",
                &obs,
            ),
        ));
        let est = |row: &[f64], i: usize, a: usize| {
            row[l.pseudo_position(i, a).unwrap_or(0)] - row[l.position(i, a)]
        };
        out.push((
            "estimator",
            per_axis_figure(
                trace,
                &format!("{label}: pseudo position estimator ζ_i − p_i"),
                "ζ_i − p_i",
                &est,
            ),
        ));
    }
    let offsets_flat: Vec<f64> = offsets.iter().flatten().copied().collect();
    let err = |row: &[f64], i: usize, a: usize| {
        row[l.position(i, a)]
            - row[l.path(a)]
            - offsets_flat.get(i * l.n + a).copied().unwrap_or(0.0)
    };
    out.push((
        "tracking",
        per_axis_figure(
            trace,
            &format!("{label}: absolute tracking error e_i = p_i − r_0 − r_fi"),
            "e_i",
            &err,
        ),
    ));
    out.push((
        "trajectories",
        trajectories(trace, &format!("{label}: trajectories"), offsets),
    ));
    out.push((
        "convergence",
        convergence(trace, &format!("{label}: convergence")),
    ));
    out.into_iter()
        .map(|(n, f)| (n.to_string(), f.to_svg()))
        .collect()
}
