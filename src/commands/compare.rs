//! `coreg compare`: the ways to obtain K side by side on one scenario, with numbers.
//!
//! The methods compared: the scenario's own `[control]` (whatever it is); the LQR with
//! Q = I, R = I; and two LMI syntheses held to the scenario's own gain budget
//! (`‖K‖₂ ≤` the scenario gain's norm): the largest box at decay 0.1 and the fastest
//! decay over W. For each: the certified continuous-time figures (α*, s*, s_H, from
//! `coreg_certify::agent_robustness`), the gain's size (‖K‖₂, max |K_ij|), the condition
//! of the nominal closed loop's eigenvectors (of one axis's loop when K is the same on
//! every axis, whose n-fold repeated eigenvalues make the whole loop's basis arbitrary), and the scenario's `[simulation]` run with
//! the deployed discrete law (peak |u|, settling time of the formation error to 2 % of
//! its initial value, final formation and tracking errors). A method that cannot be
//! designed is a row saying why, not a failure of the command. The table is Markdown;
//! `--json` prints one document.

use super::{load_scenario, CliError};
use coreg_certify::synthesis::design;
use coreg_certify::{agent_robustness, CertifyOptions};
use coreg_design::design::Design;
use coreg_design::internal_model::axis_plant;
use coreg_design::linalg::eigenvector_condition;
use coreg_design::place::common_axis_gain;
use coreg_design::scenario::{GainDesign, LmiObjective, LmiSynthesisSpec, Scenario};
use coreg_sim::engine::no_progress;
use coreg_sim::experiment::Experiment;
use coreg_sim::metrics::{peak_input, settling_time};
use coreg_sim::trace::Layout;
use faer::Mat;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

/// One method's figures (first agent design; the simulation over the whole swarm).
struct Row {
    method: String,
    outcome: Result<Figures, String>,
}

struct Figures {
    gain_norm: f64,
    max_entry: f64,
    decay_rate: Option<f64>,
    certified_scale: f64,
    hurwitz_scale: f64,
    eigenvector_condition: Option<f64>,
    run: Option<RunFigures>,
}

struct RunFigures {
    peak_input: f64,
    settling_time: f64,
    final_formation_error: f64,
    final_tracking_error: f64,
}

fn spectral_norm(k: &Mat<f64>) -> f64 {
    k.singular_values()
        .ok()
        .and_then(|s| s.first().copied())
        .unwrap_or(f64::NAN)
}

/// The methods compared, as `[control]` gain designs with their labels.
fn methods(scenario: &Scenario, own: &Design) -> Vec<(String, GainDesign)> {
    let own_source = own.agents[0].gain_source.as_str();
    let budget = own
        .agents
        .iter()
        .map(|a| spectral_norm(&a.gain))
        .fold(0.0, f64::max);
    let (n, k) = (own.dimension, own.agents[0].augmented_a.nrows());
    let mut out = vec![(
        format!("scenario ({own_source})"),
        scenario.control.gain_design.clone(),
    )];
    if !matches!(scenario.control.gain_design, GainDesign::Lqr { .. }) {
        out.push((
            "lqr, Q = I, R = I".into(),
            GainDesign::Lqr {
                q: Mat::identity(k, k),
                r: Mat::identity(n, n),
            },
        ));
    }
    let lmi = |objective| LmiSynthesisSpec {
        objective,
        max_gain_norm: Some(budget),
        max_input: None,
        pole_disk: None,
        max_damping_angle: None,
    };
    out.push((
        format!("lmi, largest box at α = 0.1, ‖K‖₂ ≤ {budget:.4}"),
        GainDesign::Lmi(lmi(LmiObjective::LargestBox { decay_rate: 0.1 })),
    ));
    out.push((
        format!("lmi, fastest decay over W, ‖K‖₂ ≤ {budget:.4}"),
        GainDesign::Lmi(lmi(LmiObjective::FastestDecay { scale: 1.0 })),
    ));
    out
}

fn figures(scenario: &Scenario, d: &Design) -> Result<Figures, String> {
    let a = &d.agents[0];
    let r = agent_robustness(d, a, &CertifyOptions::default()).map_err(|e| e.to_string())?;
    // A gain I_n ⊗ K_a (LQR, LMI, per-axis placement) gives n copies of one axis loop,
    // every eigenvalue repeated n times and the eigenvectors of the whole loop an
    // arbitrary basis of each eigenspace: its condition is then the axis loop's.
    let nominal = match common_axis_gain(d.dimension, d.order, &a.gain) {
        Some(k_axis) => {
            let (a_axis, b_axis) = axis_plant(d.order, a.nominal);
            &a_axis + &b_axis * &k_axis
        }
        None => &a.augmented_a + &a.augmented_b * &a.gain,
    };
    let max_entry = (0..a.gain.nrows())
        .flat_map(|i| (0..a.gain.ncols()).map(move |j| (i, j)))
        .map(|(i, j)| a.gain[(i, j)].abs())
        .fold(0.0, f64::max);
    let run = match &scenario.simulation {
        None => None,
        Some(_) => {
            let run = Experiment::plain(scenario)
                .run(scenario, d, &mut no_progress)
                .map_err(|e| format!("simulation: {e}"))?;
            let summary = &run.summary;
            let final_of = |name: &str| summary.metric(name).map_or(f64::NAN, |m| m.final_value);
            Some(RunFigures {
                peak_input: peak_input(&run.trace).into_iter().fold(0.0, f64::max),
                settling_time: settling_time(&run.trace, Layout::FORMATION_ERROR, 0.02),
                final_formation_error: final_of("formation error"),
                final_tracking_error: summary.tracking_error.final_value,
            })
        }
    };
    Ok(Figures {
        gain_norm: spectral_norm(&a.gain),
        max_entry,
        decay_rate: r.certificate.as_ref().map(|c| c.decay_rate),
        certified_scale: r.certified_scale,
        hurwitz_scale: r.hurwitz_scale,
        eigenvector_condition: eigenvector_condition(nominal.as_ref()).ok(),
        run,
    })
}

/// Runs `coreg compare <scenario> [--json]`.
///
/// # Errors
/// [`CliError`] if the scenario cannot be read or its own design fails (the other
/// methods' failures are rows of the table).
pub fn run(scenario_path: &Path, json: bool) -> Result<ExitCode, CliError> {
    let scenario = load_scenario(scenario_path)?.scenario;
    let own = design(&scenario)?;
    let mut rows = Vec::new();
    for (method, gain_design) in methods(&scenario, &own) {
        let mut variant = scenario.clone();
        variant.control.gain_design = gain_design;
        let outcome = design(&variant)
            .map_err(|e| e.to_string())
            .and_then(|d| figures(&variant, &d));
        rows.push(Row { method, outcome });
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&document(&scenario.name, &rows)).unwrap_or_default()
        );
    } else {
        print!("{}", table(&scenario.name, &rows));
    }
    Ok(ExitCode::SUCCESS)
}

fn num(x: f64, digits: usize) -> String {
    if x.is_nan() {
        "—".into()
    } else if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
        format!("{x:.2e}")
    } else {
        format!("{x:.digits$}")
    }
}

fn table(name: &str, rows: &[Row]) -> String {
    let mut s = format!(
        "Design methods compared on {name} (first agent design; the run is the scenario's \
         [simulation] with the deployed discrete law)\n\n"
    );
    s += "| method | ‖K‖₂ | max \\|K_ij\\| | α* (1/s) | s* | s_H | cond(V) | peak \\|u\\| | settling 2 % (s) | final formation error | final tracking error |\n";
    s += "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for row in rows {
        match &row.outcome {
            Ok(f) => {
                let run = f.run.as_ref();
                let r = |g: fn(&RunFigures) -> f64, d: usize| {
                    run.map_or("—".into(), |x| num(g(x), d))
                };
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                    row.method,
                    num(f.gain_norm, 2),
                    num(f.max_entry, 2),
                    f.decay_rate.map_or("not certified".into(), |a| num(a, 4)),
                    num(f.certified_scale, 3),
                    num(f.hurwitz_scale, 3),
                    f.eigenvector_condition.map_or("—".into(), |c| num(c, 1)),
                    r(|x| x.peak_input, 2),
                    r(|x| x.settling_time, 2),
                    r(|x| x.final_formation_error, 6),
                    r(|x| x.final_tracking_error, 6),
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "| {} | no design: {} |||||||||| ",
                    row.method,
                    e.replace('|', "/")
                );
            }
        }
    }
    s += "\nsettling: the first time after which the formation error stays below 2 % of its \
          initial value (— if it does not within the run).\n";
    s
}

fn finite(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn document(name: &str, rows: &[Row]) -> Value {
    let items: Vec<Value> = rows
        .iter()
        .map(|row| match &row.outcome {
            Ok(f) => json!({
                "method": row.method,
                "gain_norm": finite(f.gain_norm),
                "max_gain_entry": finite(f.max_entry),
                "decay_rate": f.decay_rate,
                "certified_scale": finite(f.certified_scale),
                "hurwitz_scale": finite(f.hurwitz_scale),
                "eigenvector_condition": f.eigenvector_condition.map(finite),
                "run": f.run.as_ref().map(|r| json!({
                    "peak_input": finite(r.peak_input),
                    "settling_time": finite(r.settling_time),
                    "final_formation_error": finite(r.final_formation_error),
                    "final_tracking_error": finite(r.final_tracking_error),
                })),
            }),
            Err(e) => json!({ "method": row.method, "error": e }),
        })
        .collect();
    json!({ "scenario": name, "methods": items })
}
