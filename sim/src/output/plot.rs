//! A small, self-contained SVG plotting module: figures of one or more panels, each with
//! line / dashed / marker series, axis labels, "nice" ticks, a grid, a legend, and an
//! optional log-scale y axis or equal aspect ratio.
//!
//! Long series are reduced for drawing by min/max decimation (per pixel-column bucket
//! the first, smallest, largest and last point are kept in time order), which preserves
//! the envelope of oscillating signals; NaN values (and non-positive ones on a log axis)
//! break a line.

use std::fmt::Write as _;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Solid polyline.
    Line,
    /// Dashed polyline.
    Dashed,
    /// A circle at each point.
    Circles,
    /// A square at each point.
    Squares,
}

/// One data series.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label (an empty label is left out of the legend).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (same length as `x`).
    pub y: Vec<f64>,
    /// Palette index.
    pub color: usize,
    /// Drawing style.
    pub style: Style,
}

/// One panel (a set of axes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Logarithmic y axis (base 10).
    pub log_y: bool,
    /// Same scale on both axes.
    pub equal_aspect: bool,
}

/// A figure: panels laid out on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title on top.
    pub title: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (≥ 1).
    pub columns: usize,
    /// Width of one panel cell, px.
    pub panel_width: f64,
    /// Height of one panel cell, px.
    pub panel_height: f64,
}

/// The palette (colour-blind friendly, Okabe–Ito plus black and grey).
pub const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#999999",
];

const MARGIN_LEFT: f64 = 70.0;
/// Right margin (legend) for the longest legend label of a panel.
fn margin_right(panel: &Panel) -> f64 {
    let longest = panel
        .series
        .iter()
        .map(|s| s.label.chars().count())
        .max()
        .unwrap_or(0);
    (40.0 + 6.3 * longest as f64).max(30.0)
}
const MARGIN_TOP: f64 = 30.0;
const MARGIN_BOTTOM: f64 = 45.0;
const TITLE_HEIGHT: f64 = 34.0;
const MAX_BUCKETS: usize = 600;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// "Nice" tick positions covering `[lo, hi]` (about `target` of them).
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return vec![lo];
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn format_tick(x: f64, step: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{x:.0e}");
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    format!("{x:.decimals$}")
}

/// Min/max decimation of `(x, y)` into at most about `4 * buckets` points.
fn decimate(x: &[f64], y: &[f64], buckets: usize) -> Vec<(f64, f64)> {
    let len = x.len().min(y.len());
    if len <= 4 * buckets {
        return x.iter().zip(y).map(|(a, b)| (*a, *b)).collect();
    }
    let per = len.div_ceil(buckets);
    let mut out = Vec::with_capacity(4 * buckets + 4);
    for start in (0..len).step_by(per) {
        let end = (start + per).min(len);
        let mut idx = vec![start, end - 1];
        let finite = (start..end).filter(|&k| y[k].is_finite());
        if let Some(kmin) = finite.clone().min_by(|&a, &b| y[a].total_cmp(&y[b])) {
            idx.push(kmin);
        }
        if let Some(kmax) = finite.max_by(|&a, &b| y[a].total_cmp(&y[b])) {
            idx.push(kmax);
        }
        // Any NaN in the bucket must still break the line.
        if let Some(knan) = (start..end).find(|&k| !y[k].is_finite()) {
            idx.push(knan);
        }
        idx.sort_unstable();
        idx.dedup();
        out.extend(idx.into_iter().map(|k| (x[k], y[k])));
    }
    out
}

struct Axes {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    xlo: f64,
    xhi: f64,
    ylo: f64,
    yhi: f64,
    log_y: bool,
}

impl Axes {
    fn tx(&self, x: f64) -> f64 {
        self.x0 + (x - self.xlo) / (self.xhi - self.xlo) * self.w
    }

    fn ty(&self, y: f64) -> Option<f64> {
        let v = if self.log_y {
            if y > 0.0 {
                y.log10()
            } else {
                return None;
            }
        } else {
            y
        };
        v.is_finite()
            .then(|| self.y0 + self.h - (v - self.ylo) / (self.yhi - self.ylo) * self.h)
    }
}

fn data_range(panel: &Panel) -> (f64, f64, f64, f64) {
    let (mut xlo, mut xhi, mut ylo, mut yhi) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &panel.series {
        for (&x, &y) in s.x.iter().zip(&s.y) {
            let yv = if panel.log_y {
                if y > 0.0 {
                    y.log10()
                } else {
                    f64::NAN
                }
            } else {
                y
            };
            if x.is_finite() && yv.is_finite() {
                xlo = xlo.min(x);
                xhi = xhi.max(x);
                ylo = ylo.min(yv);
                yhi = yhi.max(yv);
            }
        }
    }
    if !xlo.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        if hi - lo < 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
            let d = 0.5 * (1.0 + lo.abs() * 0.1);
            (lo - d, hi + d)
        } else {
            (lo, hi)
        }
    };
    let (xlo, xhi) = pad(xlo, xhi);
    let (ylo, yhi) = pad(ylo, yhi);
    let (ylo, yhi) = if panel.log_y {
        (ylo.floor(), yhi.ceil().max(ylo.floor() + 1.0))
    } else {
        let m = 0.05 * (yhi - ylo);
        (ylo - m, yhi + m)
    };
    (xlo, xhi, ylo, yhi)
}

fn draw_panel(svg: &mut String, panel: &Panel, cell_x: f64, cell_y: f64, cell_w: f64, cell_h: f64) {
    let (mut xlo, mut xhi, mut ylo, mut yhi) = data_range(panel);
    let (x0, y0) = (cell_x + MARGIN_LEFT, cell_y + MARGIN_TOP);
    let (w, h) = (
        cell_w - MARGIN_LEFT - margin_right(panel),
        cell_h - MARGIN_TOP - MARGIN_BOTTOM,
    );
    if panel.equal_aspect && !panel.log_y {
        let (sx, sy) = ((xhi - xlo) / w, (yhi - ylo) / h);
        if sx > sy {
            let c = 0.5 * (ylo + yhi);
            ylo = c - 0.5 * sx * h;
            yhi = c + 0.5 * sx * h;
        } else {
            let c = 0.5 * (xlo + xhi);
            xlo = c - 0.5 * sy * w;
            xhi = c + 0.5 * sy * w;
        }
    }
    let ax = Axes {
        x0,
        y0,
        w,
        h,
        xlo,
        xhi,
        ylo,
        yhi,
        log_y: panel.log_y,
    };
    let _ = writeln!(
        svg,
        r##"<rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{h:.1}" fill="#ffffff" stroke="#333333" stroke-width="1"/>"##
    );
    // Ticks and grid.
    let xt = nice_ticks(xlo, xhi, 6);
    let xstep = if xt.len() > 1 { xt[1] - xt[0] } else { 1.0 };
    for &t in &xt {
        let px = ax.tx(t);
        let _ = writeln!(
            svg,
            r##"<line x1="{px:.1}" y1="{y0:.1}" x2="{px:.1}" y2="{:.1}" stroke="#e0e0e0" stroke-width="0.8"/><text x="{px:.1}" y="{:.1}" font-size="11" text-anchor="middle">{}</text>"##,
            y0 + h,
            y0 + h + 15.0,
            format_tick(t, xstep)
        );
    }
    if panel.log_y {
        let (a, b) = (ylo as i64, yhi as i64);
        let every = ((b - a) / 8 + 1).max(1);
        for e in (a..=b).filter(|e| (e - a) % every == 0) {
            let py = y0 + h - (e as f64 - ylo) / (yhi - ylo) * h;
            let _ = writeln!(
                svg,
                r##"<line x1="{x0:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#e0e0e0" stroke-width="0.8"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">1e{e}</text>"##,
                x0 + w,
                x0 - 5.0,
                py + 4.0
            );
        }
    } else {
        let yt = nice_ticks(ylo, yhi, 5);
        let ystep = if yt.len() > 1 { yt[1] - yt[0] } else { 1.0 };
        for &t in &yt {
            if let Some(py) = ax.ty(t) {
                let _ = writeln!(
                    svg,
                    r##"<line x1="{x0:.1}" y1="{py:.1}" x2="{:.1}" y2="{py:.1}" stroke="#e0e0e0" stroke-width="0.8"/><text x="{:.1}" y="{:.1}" font-size="11" text-anchor="end">{}</text>"##,
                    x0 + w,
                    x0 - 5.0,
                    py + 4.0,
                    format_tick(t, ystep)
                );
            }
        }
    }
    let _ = writeln!(
        svg,
        r##"<rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{h:.1}" fill="none" stroke="#333333" stroke-width="1"/>"##
    );
    // Clip the data to the axes.
    let clip = format!("clip{}_{}", cell_x as i64, cell_y as i64);
    let _ = writeln!(
        svg,
        r#"<clipPath id="{clip}"><rect x="{x0:.1}" y="{y0:.1}" width="{w:.1}" height="{h:.1}"/></clipPath><g clip-path="url(#{clip})">"#
    );
    for s in &panel.series {
        let color = PALETTE[s.color % PALETTE.len()];
        let points = decimate(&s.x, &s.y, MAX_BUCKETS);
        match s.style {
            Style::Line | Style::Dashed => {
                let dash = if s.style == Style::Dashed {
                    r#" stroke-dasharray="6,4""#
                } else {
                    ""
                };
                let mut d = String::new();
                let mut pen_down = false;
                for (x, y) in points {
                    match ax.ty(y).filter(|_| x.is_finite()) {
                        Some(py) => {
                            let _ = write!(
                                d,
                                "{}{:.1},{:.1} ",
                                if pen_down { "L" } else { "M" },
                                ax.tx(x),
                                py
                            );
                            pen_down = true;
                        }
                        None => pen_down = false,
                    }
                }
                let _ = writeln!(
                    svg,
                    r#"<path d="{}" fill="none" stroke="{color}" stroke-width="1.4"{dash}/>"#,
                    d.trim_end()
                );
            }
            Style::Circles | Style::Squares => {
                for (x, y) in points {
                    if let Some(py) = ax.ty(y).filter(|_| x.is_finite()) {
                        let px = ax.tx(x);
                        if s.style == Style::Circles {
                            let _ = writeln!(
                                svg,
                                r#"<circle cx="{px:.1}" cy="{py:.1}" r="4" fill="none" stroke="{color}" stroke-width="1.5"/>"#
                            );
                        } else {
                            let _ = writeln!(
                                svg,
                                r#"<rect x="{:.1}" y="{:.1}" width="7" height="7" fill="{color}"/>"#,
                                px - 3.5,
                                py - 3.5
                            );
                        }
                    }
                }
            }
        }
    }
    svg.push_str("</g>\n");
    // Labels.
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="13" font-weight="bold" text-anchor="middle">{}</text>"#,
        x0 + w / 2.0,
        y0 - 10.0,
        escape(&panel.title)
    );
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
        x0 + w / 2.0,
        y0 + h + 34.0,
        escape(&panel.x_label)
    );
    let (lx, ly) = (cell_x + 16.0, y0 + h / 2.0);
    let _ = writeln!(
        svg,
        r#"<text x="{lx:.1}" y="{ly:.1}" font-size="12" text-anchor="middle" transform="rotate(-90 {lx:.1} {ly:.1})">{}</text>"#,
        escape(&panel.y_label)
    );
    // Legend.
    let mut row = 0.0;
    for s in panel.series.iter().filter(|s| !s.label.is_empty()) {
        let color = PALETTE[s.color % PALETTE.len()];
        let (lx, ly) = (x0 + w + 10.0, y0 + 12.0 + row * 17.0);
        let dash = if s.style == Style::Dashed {
            r#" stroke-dasharray="6,4""#
        } else {
            ""
        };
        let _ = writeln!(
            svg,
            r#"<line x1="{lx:.1}" y1="{ly:.1}" x2="{:.1}" y2="{ly:.1}" stroke="{color}" stroke-width="2"{dash}/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
            lx + 22.0,
            lx + 27.0,
            ly + 4.0,
            escape(&s.label)
        );
        row += 1.0;
    }
}

impl Figure {
    /// The figure as a standalone SVG document.
    pub fn to_svg(&self) -> String {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let width = cols as f64 * self.panel_width;
        let height = TITLE_HEIGHT + rows as f64 * self.panel_height;
        let mut svg = String::with_capacity(64 * 1024);
        let _ = writeln!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="Helvetica, Arial, sans-serif">"#
        );
        let _ = writeln!(
            svg,
            r##"<rect width="100%" height="100%" fill="#ffffff"/>"##
        );
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="22" font-size="15" font-weight="bold" text-anchor="middle">{}</text>"#,
            width / 2.0,
            escape(&self.title)
        );
        for (k, p) in self.panels.iter().enumerate() {
            let (r, c) = (k / cols, k % cols);
            draw_panel(
                &mut svg,
                p,
                c as f64 * self.panel_width,
                TITLE_HEIGHT + r as f64 * self.panel_height,
                self.panel_width,
                self.panel_height,
            );
        }
        svg.push_str("</svg>\n");
        svg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 30.0, 6),
            vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0]
        );
        let t = nice_ticks(-0.37, 0.81, 5);
        assert!(t.first().is_some_and(|x| *x >= -0.37) && t.last().is_some_and(|x| *x <= 0.81));
        assert!(t.len() >= 4);
    }

    #[test]
    fn decimation_keeps_extremes_and_nan_breaks() {
        let x: Vec<f64> = (0..100_000).map(|k| k as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|t| (t * 0.01).sin()).collect();
        y[5000] = 7.0;
        y[6000] = f64::NAN;
        let d = decimate(&x, &y, 100);
        assert!(d.len() <= 500);
        assert!(d.iter().any(|p| p.1 == 7.0));
        assert!(d.iter().any(|p| p.1.is_nan()));
    }

    #[test]
    fn svg_is_well_formed_enough() {
        let fig = Figure {
            title: "T & <x>".into(),
            panels: vec![Panel {
                title: "p".into(),
                x_label: "t (s)".into(),
                y_label: "err".into(),
                series: vec![Series {
                    label: "a".into(),
                    x: vec![0.0, 1.0, 2.0],
                    y: vec![1.0, 0.1, 0.0],
                    color: 0,
                    style: Style::Line,
                }],
                log_y: true,
                equal_aspect: false,
            }],
            columns: 1,
            panel_width: 600.0,
            panel_height: 300.0,
        };
        let s = fig.to_svg();
        assert!(s.starts_with("<svg") && s.trim_end().ends_with("</svg>"));
        assert!(s.contains("T &amp; &lt;x&gt;"));
        assert_eq!(s.matches("<path").count(), 1);
    }
}
