//! `coreg tradeoff`: the Pareto front of LMI gain synthesis (certified box scale s*,
//! certified decay rate α*, ‖K‖₂, and with `--h-max` the certified largest sample time
//! h_max of each fastest-decay gain) for the scenario's agent models, with the
//! scenario's own design marked on it; as a table, a JSON document, or an SVG plot.
//!
//! The front comes from `coreg_certify::synthesis::front`; the scenario's own design
//! (whatever its `[control]` method) is certified for its continuous-time α*, s* with
//! `coreg_certify::agent_robustness`, and a front point **dominates** it when it reaches
//! at least its figure with no larger ‖K‖₂: α* over the same box, or s* at a decay rate
//! α_req ≥ the certificate's strictness (so at least as demanding). `--svg FILE` writes
//! the plot only to a new path or over a plot coreg wrote (its first line carries the
//! marker).

use super::{load_scenario, CliError};
use crate::output::{check_replaceable, first_line_marked, write_atomically, GENERATED_MARKER};
use coreg_certify::sampled::largest_certified_sample_time;
use coreg_certify::synthesis::front::{Front, FrontPoint, TradeoffOptions};
use coreg_certify::synthesis::{design, LmiSynthesizer};
use coreg_certify::{agent_robustness, CertifyOptions};
use coreg_design::design::{AgentDesign, Design};
use coreg_design::scenario::{GainDesign, LmiObjective};
use coreg_sim::output::plot::{Figure, Panel, Series, Style};
use faer::Mat;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

/// The command line's settings.
pub struct TradeoffArgs<'a> {
    /// Gain bounds on the front.
    pub points: usize,
    /// α_req of the s* front (default: the scenario's `[control.lmi]` decay rate, or 0.1).
    pub decay_rate: Option<f64>,
    /// The box scale of the α* front.
    pub scale: f64,
    /// Print JSON.
    pub json: bool,
    /// Write the plot here.
    pub svg: Option<&'a Path>,
    /// Certify h_max of the fastest-decay gains and of the scenario's own.
    pub h_max: bool,
}

/// The scenario's own design of one agent model, certified.
struct Marked {
    agents: Vec<usize>,
    source: &'static str,
    gain_norm: f64,
    certified_scale: f64,
    decay_rate: Option<f64>,
    /// Certified h_max of the scenario's gain (with `--h-max`).
    h_max: Option<f64>,
}

/// The sampled-data figure of a front: h_max of each fastest-decay gain (`None` where
/// the point has no gain or `--h-max` was not given).
type SampleTimes = Vec<Option<f64>>;

/// The certified largest sample time of `agent` with its gain replaced by `gain`
/// (`coreg_certify::sampled::largest_certified_sample_time` with the settings of
/// `coreg certify`; 0 if none is certified).
fn certified_h_max(design: &Design, agent: &AgentDesign, gain: &Mat<f64>) -> Result<f64, CliError> {
    let candidate = AgentDesign {
        gain: gain.clone(),
        ..agent.clone()
    };
    // The certificate's own settings, so the scenario's figure is the one `certify`
    // reports.
    let (h_max, _, _) =
        largest_certified_sample_time(design, &candidate, &CertifyOptions::default().sampled)?;
    Ok(h_max)
}

/// h_max of every fastest-decay gain of `front`, on two threads.
fn front_sample_times(design: &Design, front: &Front) -> Result<SampleTimes, CliError> {
    let Some(agent) = design.agents.iter().find(|a| a.agent == front.agent) else {
        return Ok(vec![None; front.gains.len()]);
    };
    let half = front.gains.len().div_ceil(2);
    let run = |gains: &[coreg_certify::synthesis::front::PointGains]| {
        gains
            .iter()
            .map(|g| {
                g.fastest_decay
                    .as_ref()
                    .map(|k| certified_h_max(design, agent, k))
                    .transpose()
            })
            .collect::<Result<SampleTimes, CliError>>()
    };
    let (first, second) = front.gains.split_at(half);
    let (a, b) = std::thread::scope(|scope| {
        let other = scope.spawn(|| run(second));
        let mine = run(first);
        let other = other
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (mine, other)
    });
    let mut all = a?;
    all.extend(b?);
    Ok(all)
}

fn spectral_norm(a: &AgentDesign) -> f64 {
    a.gain
        .singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or(f64::NAN)
}

/// The front points that dominate `m` on each front (first one found).
fn dominating(front: &Front, m: &Marked) -> (Option<FrontPoint>, Option<FrontPoint>) {
    let rate = m.decay_rate.and_then(|alpha| {
        front.points.iter().copied().find(|p| {
            p.fastest_decay
                .is_some_and(|(a, norm)| a >= alpha && norm <= m.gain_norm)
        })
    });
    let scale = front.points.iter().copied().find(|p| {
        p.largest_box
            .is_some_and(|(s, norm)| s >= m.certified_scale && norm <= m.gain_norm)
    });
    (scale, rate)
}

/// Runs `coreg tradeoff <scenario>`.
///
/// # Errors
/// [`CliError`] for bad input (including `--points` < 2 or > 200, a negative or
/// non-finite `--decay-rate`, a non-positive `--scale`), an existing `--svg` file coreg
/// did not write, or a failed synthesis.
pub fn run(scenario_path: &Path, args: &TradeoffArgs<'_>) -> Result<ExitCode, CliError> {
    if !(2..=200).contains(&args.points) {
        return Err(CliError::Usage(format!(
            "--points must be between 2 and 200, got {}",
            args.points
        )));
    }
    if args
        .decay_rate
        .is_some_and(|a| !(a.is_finite() && a >= 0.0))
    {
        return Err(CliError::Usage(
            "--decay-rate must be a finite number ≥ 0".to_string(),
        ));
    }
    if !(args.scale.is_finite() && args.scale > 0.0 && args.scale <= 1e6) {
        return Err(CliError::Usage(
            "--scale must be a positive number ≤ 1e6".to_string(),
        ));
    }
    let scenario = load_scenario(scenario_path)?.scenario;
    if let Some(svg) = args.svg {
        check_replaceable(svg, &[scenario_path.to_owned()], "--svg", first_line_marked)?;
    }
    let decay_rate = args
        .decay_rate
        .unwrap_or(match scenario.control.gain_design {
            GainDesign::Lmi(spec) => match spec.objective {
                LmiObjective::LargestBox { decay_rate } => decay_rate,
                LmiObjective::FastestDecay { .. } => 0.1,
            },
            _ => 0.1,
        });
    let own = design(&scenario)?;
    let mut marked = marked_designs(&own)?;
    let options = TradeoffOptions {
        points: args.points,
        decay_rate,
        scale: args.scale,
        // The front reaches past the scenario's own gain, so the plot shows both.
        cover_gain_norm: marked.iter().map(|m| m.gain_norm).reduce(f64::max),
        ..TradeoffOptions::default()
    };
    let fronts = LmiSynthesizer::fronts(&own, &options)?;
    let sample_times: Vec<SampleTimes> = if args.h_max {
        for m in &mut marked {
            if let Some(a) = own.agents.iter().find(|a| a.agent == m.agents[0]) {
                m.h_max = Some(certified_h_max(&own, a, &a.gain)?);
            }
        }
        fronts
            .iter()
            .map(|f| front_sample_times(&own, f))
            .collect::<Result<_, _>>()?
    } else {
        fronts.iter().map(|f| vec![None; f.points.len()]).collect()
    };
    if let Some(svg) = args.svg {
        let text = plot(&scenario.name, &fronts, &marked, &sample_times);
        check_replaceable(svg, &[scenario_path.to_owned()], "--svg", first_line_marked)?;
        write_atomically(svg, text.as_bytes())?;
    }
    if args.json {
        let document = document(&scenario.name, &fronts, &marked, &sample_times);
        println!(
            "{}",
            serde_json::to_string_pretty(&document).unwrap_or_default()
        );
    } else {
        print!("{}", table(&fronts, &marked, &sample_times));
    }
    Ok(ExitCode::SUCCESS)
}

fn marked_designs(d: &Design) -> Result<Vec<Marked>, CliError> {
    let mut out: Vec<Marked> = Vec::new();
    let mut firsts: Vec<&AgentDesign> = Vec::new();
    for a in &d.agents {
        if let Some(i) = firsts
            .iter()
            .position(|f| f.nominal == a.nominal && f.uncertainty == a.uncertainty)
        {
            out[i].agents.push(a.agent);
            continue;
        }
        let r = agent_robustness(d, a, &CertifyOptions::default())?;
        firsts.push(a);
        out.push(Marked {
            agents: vec![a.agent],
            source: a.gain_source.as_str(),
            gain_norm: spectral_norm(a),
            certified_scale: r.certified_scale,
            decay_rate: r.certificate.as_ref().map(|c| c.decay_rate),
            h_max: None,
        });
    }
    Ok(out)
}

fn fmt(x: Option<(f64, f64)>) -> (String, String) {
    x.map_or(("infeasible".into(), "—".into()), |(v, k)| {
        (format!("{v:.4}"), format!("{k:.2}"))
    })
}

fn agents_text(agents: &[usize]) -> String {
    let list: Vec<String> = agents.iter().map(usize::to_string).collect();
    if agents.len() == 1 {
        format!("agent {}", list[0])
    } else {
        format!("agents {}", list.join(", "))
    }
}

fn h_max_text(h: Option<f64>) -> String {
    h.map_or("—".into(), |h| {
        if h > 0.0 {
            format!("{h:.3e}")
        } else {
            "not certified".into()
        }
    })
}

fn table(fronts: &[Front], marked: &[Marked], sample_times: &[SampleTimes]) -> String {
    let mut s = String::new();
    let with_h = sample_times.iter().flatten().any(Option::is_some);
    for ((front, m), times) in fronts.iter().zip(marked).zip(sample_times) {
        let _ = writeln!(
            s,
            "LMI synthesis trade-off, {} (smallest ‖K‖₂ for decay {} on the nominal plant: {:.4}; {} SDPs)\n",
            agents_text(&m.agents),
            front.decay_rate,
            front.smallest_gain_norm,
            front.solves
        );
        let _ = writeln!(
            s,
            "| bound κ on ‖K‖₂ | s* at α = {} | its ‖K‖₂ | α* over {}·W | its ‖K‖₂ |{}",
            front.decay_rate,
            front.scale,
            if with_h { " its h_max (s) |" } else { "" }
        );
        let _ = writeln!(
            s,
            "| ---: | ---: | ---: | ---: | ---: |{}",
            if with_h { " ---: |" } else { "" }
        );
        for (p, h) in front.points.iter().zip(times) {
            let (bs, bk) = fmt(p.largest_box);
            let (ra, rk) = fmt(p.fastest_decay);
            let h = if with_h {
                format!(" {} |", h_max_text(*h))
            } else {
                String::new()
            };
            let _ = writeln!(s, "| {:.2} | {bs} | {bk} | {ra} | {rk} |{h}", p.gain_bound);
        }
        let alpha = m
            .decay_rate
            .map_or("not certified".to_string(), |a| format!("{a:.4}"));
        let h = m.h_max.map_or(String::new(), |h| {
            format!(", h_max = {} s", h_max_text(Some(h)))
        });
        let _ = writeln!(
            s,
            "\nThe scenario's design ({}): ‖K‖₂ = {:.2}, s* = {:.4}, α* = {alpha} 1/s{h}.",
            m.source, m.gain_norm, m.certified_scale
        );
        let (by_scale, by_rate) = dominating(front, m);
        match by_rate {
            Some(p) => {
                let (a, k) = p.fastest_decay.unwrap_or((f64::NAN, f64::NAN));
                let _ = writeln!(
                    s,
                    "Dominated in decay: κ = {:.2} certifies α* = {a:.4} ≥ {alpha} over {}·W with ‖K‖₂ = {k:.2} ≤ {:.2}.",
                    p.gain_bound, front.scale, m.gain_norm
                );
            }
            None => {
                let _ = writeln!(s, "Not dominated in decay by any point of the front.");
            }
        }
        match by_scale {
            Some(p) => {
                let (b, k) = p.largest_box.unwrap_or((f64::NAN, f64::NAN));
                let _ = writeln!(
                    s,
                    "Dominated in box size: κ = {:.2} certifies s* = {b:.4} ≥ {:.4} (at decay {}) with ‖K‖₂ = {k:.2} ≤ {:.2}.",
                    p.gain_bound, m.certified_scale, front.decay_rate, m.gain_norm
                );
            }
            None => {
                let _ = writeln!(s, "Not dominated in box size by any point of the front.");
            }
        }
        s.push('\n');
    }
    s
}

fn pair(x: Option<(f64, f64)>) -> Value {
    x.map_or(Value::Null, |(v, k)| json!({ "value": v, "gain_norm": k }))
}

/// [`pair`] with the gain's certified h_max (`null` without `--h-max`).
fn pair_with_h(x: Option<(f64, f64)>, h: Option<f64>) -> Value {
    x.map_or(
        Value::Null,
        |(v, k)| json!({ "value": v, "gain_norm": k, "h_max": h }),
    )
}

fn document(
    name: &str,
    fronts: &[Front],
    marked: &[Marked],
    sample_times: &[SampleTimes],
) -> Value {
    let items: Vec<Value> = fronts
        .iter()
        .zip(marked)
        .zip(sample_times)
        .map(|((f, m), times)| {
            let (by_scale, by_rate) = dominating(f, m);
            json!({
                "agents": m.agents,
                "decay_rate": f.decay_rate,
                "scale": f.scale,
                "smallest_gain_norm": f.smallest_gain_norm,
                "sdp_solves": f.solves,
                "points": f.points.iter().zip(times).map(|(p, h)| json!({
                    "gain_bound": p.gain_bound,
                    "largest_box": pair(p.largest_box),
                    "fastest_decay": pair_with_h(p.fastest_decay, *h),
                })).collect::<Vec<_>>(),
                "scenario_design": {
                    "source": m.source,
                    "gain_norm": m.gain_norm,
                    "certified_scale": m.certified_scale,
                    "decay_rate": m.decay_rate,
                    "h_max": m.h_max,
                    "dominated_in_decay_by": by_rate.map(|p| p.gain_bound),
                    "dominated_in_box_by": by_scale.map(|p| p.gain_bound),
                },
            })
        })
        .collect();
    json!({ "scenario": name, "fronts": items })
}

fn plot(name: &str, fronts: &[Front], marked: &[Marked], sample_times: &[SampleTimes]) -> String {
    let mut box_panel = Panel {
        title: "largest certified box".into(),
        x_label: "log10 ‖K‖₂".into(),
        y_label: "s*".into(),
        ..Panel::default()
    };
    let mut rate_panel = Panel {
        title: "fastest certified decay".into(),
        x_label: "log10 ‖K‖₂".into(),
        y_label: "α* (1/s)".into(),
        ..Panel::default()
    };
    let mut h_panel = Panel {
        title: "largest certified sample time of the α* gains".into(),
        x_label: "log10 ‖K‖₂".into(),
        y_label: "log10 h_max (s)".into(),
        ..Panel::default()
    };
    for (i, ((f, m), times)) in fronts.iter().zip(marked).zip(sample_times).enumerate() {
        let label = agents_text(&m.agents);
        let certified: Vec<(f64, f64)> = f
            .points
            .iter()
            .zip(times)
            .filter_map(|(p, h)| match (p.fastest_decay, h) {
                (Some((_, k)), Some(h)) if *h > 0.0 => Some((k.log10(), h.log10())),
                _ => None,
            })
            .collect();
        if !certified.is_empty() {
            h_panel.series.push(Series {
                label: format!("LMI, {label} ({}·W)", f.scale),
                x: certified.iter().map(|p| p.0).collect(),
                y: certified.iter().map(|p| p.1).collect(),
                color: 2 * i,
                style: Style::Line,
            });
        }
        if let Some(h) = m.h_max.filter(|h| *h > 0.0) {
            h_panel.series.push(Series {
                label: format!("scenario's {} gain", m.source),
                x: vec![m.gain_norm.log10()],
                y: vec![h.log10()],
                color: 2 * i + 1,
                style: Style::Squares,
            });
        }
        let series = |get: fn(&FrontPoint) -> Option<(f64, f64)>, what: String| {
            let pts: Vec<(f64, f64)> = f.points.iter().filter_map(get).collect();
            Series {
                label: what,
                x: pts.iter().map(|&(_, k)| k.log10()).collect(),
                y: pts.iter().map(|&(v, _)| v).collect(),
                color: 2 * i,
                style: Style::Line,
            }
        };
        box_panel.series.push(series(
            |p| p.largest_box,
            format!("LMI, {label} (α = {})", f.decay_rate),
        ));
        rate_panel.series.push(series(
            |p| p.fastest_decay,
            format!("LMI, {label} ({}·W)", f.scale),
        ));
        let design_point = |y: f64| Series {
            label: format!("scenario's {} gain", m.source),
            x: vec![m.gain_norm.log10()],
            y: vec![y],
            color: 2 * i + 1,
            style: Style::Squares,
        };
        box_panel.series.push(design_point(m.certified_scale));
        if let Some(a) = m.decay_rate {
            rate_panel.series.push(design_point(a));
        }
    }
    let mut panels = vec![box_panel, rate_panel];
    if !h_panel.series.is_empty() {
        panels.push(h_panel);
    }
    let figure = Figure {
        title: format!("{name}: what a gain bound buys (LMI synthesis)"),
        columns: panels.len(),
        panels,
        panel_width: 520.0,
        panel_height: 380.0,
    };
    format!("<!-- {GENERATED_MARKER} tradeoff -->\n{}", figure.to_svg())
}
