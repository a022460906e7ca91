//! Which figures a run gets, mirroring the paper's:
//!
//! - `observer`: `r_i − r_0` per axis (Figure 4: performance of the distributed observer);
//! - `estimator`: `ζ_i − p_i` per axis (Figures 5, 14, 16: the pseudo position estimator);
//! - `tracking`: `e_i = p_i − r_0 − r_fi` per axis (Figures 6, 9–13, 15, 17);
//! - `trajectories`: the trajectories with the leader path dashed, start points circled
//!   and end points squared (Figure 7): for n ≥ 3 as two 2-D projections, top (x–y) and
//!   side (x–z); for n = 2 the plane (x–y); for n = 1 the position against time;
//! - `convergence`: the four metrics of [`crate::metrics`] on a log scale, with the
//!   certified rate as a dashed reference line when the run is certified (not in the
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

/// The planes the trajectories are drawn in, as `(horizontal axis, vertical axis, view
/// name)`: for n = 1 the position against time (both axes 0, the horizontal one being
/// time), for n = 2 the one plane there is, for n ≥ 3 the top view (axes 1–2) and the
/// side view (axes 1–3).
fn projections(n: usize) -> Vec<(usize, usize, String)> {
    let plane = |a: usize, b: usize| format!("({}–{})", axis_name(n, a), axis_name(n, b));
    match n {
        0 => Vec::new(),
        1 => vec![(0, 0, "position".into())],
        2 => vec![(0, 1, format!("plane {}", plane(0, 1)))],
        _ => vec![
            (0, 1, format!("top view {}", plane(0, 1))),
            (0, 2, format!("side view {}", plane(0, 2))),
        ],
    }
}

fn trajectories(trace: &Trace, title: &str, offsets: &[Vec<f64>]) -> Figure {
    let l = *trace.layout();
    let views = projections(l.n);
    let rows = trace.rows();
    let panels = views
        .into_iter()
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

/// The certified-rate reference `y(t) = y₀ e^{−α (t − t₀)}`, anchored at the largest
/// metric value of the first row, drawn while it stays above the smallest positive
/// value the metrics reach (so it never stretches the log axis); `None` without a rate
/// or a positive anchor.
fn rate_reference(trace: &Trace, metrics: &[Series], rate: f64) -> Option<Series> {
    let t = trace.times();
    let t0 = *t.first()?;
    let anchor = metrics
        .iter()
        .filter_map(|s| s.y.first().copied())
        .filter(|v| v.is_finite())
        .fold(f64::NAN, f64::max);
    let lowest = metrics
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold(f64::INFINITY, f64::min);
    if !(rate.is_finite() && anchor > 0.0 && lowest.is_finite()) {
        return None;
    }
    let y = t
        .iter()
        .map(|ti| {
            let v = anchor * (-rate * (ti - t0)).exp();
            if v >= lowest {
                v
            } else {
                f64::NAN
            }
        })
        .collect();
    Some(Series {
        label: format!("certified rate e^(−{rate:.3} t)"),
        x: t,
        y,
        color: 7,
        style: Style::Dashed,
    })
}

fn convergence(trace: &Trace, title: &str, certified_rate: Option<f64>) -> Figure {
    let t = trace.times();
    let mut series: Vec<Series> = METRICS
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
    if let Some(reference) = certified_rate.and_then(|r| rate_reference(trace, &series, r)) {
        series.push(reference);
    }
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
/// the paper figure it mirrors), `offsets` are the formation offsets for the legend,
/// `certified_rate` (1/s), when the run's configuration is certified, is drawn in the
/// convergence figure as a reference line the metrics should stay below.
pub fn figures(
    run: &Run,
    label: &str,
    offsets: &[Vec<f64>],
    certified_rate: Option<f64>,
) -> Vec<(String, String)> {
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
        convergence(trace, &format!("{label}: convergence"), certified_rate),
    ));
    out.into_iter()
        .map(|(n, f)| (n.to_string(), f.to_svg()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of `agents` agents in dimension `n` whose every recorded coordinate is
    /// distinct: agent i, axis a at row r holds `100·(i+1) + 10·a + r` (the path uses
    /// i = −1), so a panel drawing the wrong axis is told apart by value.
    fn distinct_trace(n: usize, agents: usize) -> Trace {
        let layout = Layout {
            n,
            agents,
            estimates: false,
        };
        let mut trace = Trace::with_capacity(layout, 3);
        for r in 0..3 {
            let row = trace.push_row();
            row[Layout::TIME] = r as f64 * 0.5;
            for a in 0..n {
                row[layout.path(a)] = 10.0 * a as f64 + r as f64;
                for i in 0..agents {
                    row[layout.position(i, a)] =
                        100.0 * (i + 1) as f64 + 10.0 * a as f64 + r as f64;
                }
            }
        }
        trace
    }

    /// The (x, y) data of the first series (the path) and of each agent's line.
    fn lines(panel: &Panel) -> Vec<(&[f64], &[f64])> {
        panel
            .series
            .iter()
            .filter(|s| s.style == Style::Line || s.style == Style::Dashed)
            .map(|s| (s.x.as_slice(), s.y.as_slice()))
            .collect()
    }

    #[test]
    fn a_planar_swarm_gets_one_plane_not_the_same_view_twice() {
        let trace = distinct_trace(2, 2);
        let fig = trajectories(&trace, "t", &[]);
        assert_eq!(fig.panels.len(), 1, "n = 2 has one plane to draw");
        let p = &fig.panels[0];
        assert!(p.title.starts_with("plane (x–y)"), "{}", p.title);
        assert_eq!((p.x_label.as_str(), p.y_label.as_str()), ("x", "y"));
        let l = *trace.layout();
        let drawn = lines(p);
        assert_eq!(
            drawn[0],
            (
                &trace.column_vec(l.path(0))[..],
                &trace.column_vec(l.path(1))[..]
            )
        );
        for i in 0..2 {
            let (x, y) = drawn[1 + i];
            assert_eq!(x, &trace.column_vec(l.position(i, 0))[..]);
            assert_eq!(y, &trace.column_vec(l.position(i, 1))[..]);
        }
    }

    #[test]
    fn a_spatial_swarm_gets_a_top_and_a_side_view_of_different_axes() {
        let trace = distinct_trace(3, 2);
        let fig = trajectories(&trace, "t", &[]);
        let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(titles.len(), 2);
        assert!(
            titles[0].starts_with("top view (x–y)") && titles[1].starts_with("side view (x–z)")
        );
        let l = *trace.layout();
        for (panel, vertical) in fig.panels.iter().zip([1, 2]) {
            assert_eq!(panel.y_label, axis_name(3, vertical));
            for i in 0..2 {
                let (x, y) = lines(panel)[1 + i];
                assert_eq!(x, &trace.column_vec(l.position(i, 0))[..]);
                assert_eq!(y, &trace.column_vec(l.position(i, vertical))[..]);
            }
        }
    }

    #[test]
    fn a_line_swarm_is_drawn_against_time() {
        let trace = distinct_trace(1, 2);
        let fig = trajectories(&trace, "t", &[]);
        assert_eq!(fig.panels.len(), 1);
        let p = &fig.panels[0];
        assert_eq!(p.x_label, "t (s)");
        let (x, y) = lines(p)[1];
        assert_eq!(x, &trace.times()[..]);
        assert_eq!(y, &trace.column_vec(trace.layout().position(0, 0))[..]);
    }

    #[test]
    fn views_are_named_by_their_own_axes_beyond_three_dimensions() {
        let names: Vec<String> = projections(4).into_iter().map(|v| v.2).collect();
        assert_eq!(names, ["top view (a1–a2)", "side view (a1–a3)"]);
        assert!(projections(0).is_empty());
    }

    #[test]
    fn the_certified_rate_is_drawn_from_the_first_metric_value_down_to_the_lowest() {
        let layout = Layout {
            n: 1,
            agents: 2,
            estimates: false,
        };
        let mut trace = Trace::with_capacity(layout, 11);
        for k in 0..=10 {
            let row = trace.push_row();
            row[Layout::TIME] = k as f64;
            row[Layout::ERROR_SPREAD] = 4.0 * (-(k as f64)).exp();
            row[Layout::FORMATION_ERROR] = 2.0 * (-(k as f64)).exp();
            row[Layout::OBSERVER_ERROR] = f64::NAN;
            row[Layout::ZETA_SPREAD] = f64::NAN;
        }
        let fig = convergence(&trace, "t", Some(0.5));
        let series = &fig.panels[0].series;
        let reference = series.last().expect("a reference series");
        assert!(reference.label.contains("0.500"), "{}", reference.label);
        // Anchored at the larger first value (4), e^{−0.5 t}; the lowest metric value
        // is 2e^{−10}, which the reference passes below at 4e^{−0.5t} < 2e^{−10}, i.e.
        // t > 2(10 + ln 2) ≈ 21.4: inside this run it is drawn everywhere.
        for (t, y) in reference.x.iter().zip(&reference.y) {
            assert!(
                (y - 4.0 * (-0.5 * t).exp()).abs() <= 1e-15 * 4.0,
                "t = {t}: {y}"
            );
        }
        // A faster reference is cut where it would fall below the lowest value.
        let fig = convergence(&trace, "t", Some(3.0));
        let cut = &fig.panels[0].series.last().unwrap().y;
        let lowest = 2.0 * (-10.0f64).exp();
        for (k, y) in cut.iter().enumerate() {
            let v = 4.0 * (-3.0 * k as f64).exp();
            assert_eq!(y.is_nan(), v < lowest, "row {k}");
        }
        assert_eq!(convergence(&trace, "t", None).panels[0].series.len(), 2);
    }
}
