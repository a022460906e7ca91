//! Validation of the two optimization-based ways to obtain K: `[control.lqr]` (weights Q
//! and R) and `[control.lmi]` (the objective and constraints of the LMI synthesis).
//!
//! A weight is given as a list (its diagonal) or as a list of rows (the full matrix). A
//! full weight must be symmetric to rounding and semidefinite (Q) or definite (R); its
//! eigenvalues come from faer's symmetric eigensolver, whose error is bounded by a small
//! multiple of `k·ε·‖M‖₂` (Golub & Van Loan §8.1), so "≥ 0" is decided to
//! `8·k·ε·‖M‖₂` and "> 0" beyond it.

use super::limits::{short, MAX_BOX_SCALE, MAX_GAIN_ENTRY, MAX_POLE_MAGNITUDE, MAX_WEIGHT};
use super::raw::{RawDisk, RawInputBound, RawLmi, RawLqr, RawWeight};
use super::{GainDesign, InputBound, LmiObjective, LmiSynthesisSpec, PoleDisk};
use coreg_input::{join, Problems};
use faer::{Mat, Side};

/// Which definiteness a weight needs.
#[derive(Clone, Copy, PartialEq)]
enum Definiteness {
    /// Q ⪰ 0.
    Semidefinite,
    /// R ≻ 0.
    Definite,
}

/// `[control.lqr]`: Q of size k = n(m+3) and R of size n, both checked.
pub(super) fn lqr(
    p: &mut Problems,
    raw: &RawLqr,
    size: Option<usize>,
    n: Option<usize>,
) -> Option<GainDesign> {
    let q = weight(
        p,
        "control.lqr.q",
        &raw.q,
        size,
        "k = n(m+3)",
        Definiteness::Semidefinite,
    );
    let r = weight(p, "control.lqr.r", &raw.r, n, "n", Definiteness::Definite);
    Some(GainDesign::Lqr { q: q?, r: r? })
}

/// One weight matrix of `size` (when known), every entry finite with |x| ≤ [`MAX_WEIGHT`].
fn weight(
    p: &mut Problems,
    field: &str,
    raw: &Option<RawWeight>,
    size: Option<usize>,
    size_name: &str,
    need: Definiteness,
) -> Option<Mat<f64>> {
    let raw = p.required(field, raw)?;
    let mut ok = true;
    let mut entry = |p: &mut Problems, at: String, x: f64| -> f64 {
        match p.within(&at, x, -MAX_WEIGHT, MAX_WEIGHT) {
            Some(x) => x,
            None => {
                ok = false;
                0.0
            }
        }
    };
    let matrix = match raw {
        RawWeight::Diagonal(d) => {
            if let Some(k) = size.filter(|&k| k != d.len()) {
                p.push(
                    field,
                    format!(
                        "a diagonal weight needs {size_name} = {k} entries, got {}",
                        d.len()
                    ),
                );
                return None;
            }
            let diag: Vec<f64> = d
                .iter()
                .enumerate()
                .map(|(i, &x)| entry(p, format!("{field}[{i}]"), x))
                .collect();
            if !ok {
                return None;
            }
            for (i, &x) in diag.iter().enumerate() {
                let bad = match need {
                    Definiteness::Semidefinite => x < 0.0,
                    Definiteness::Definite => x <= 0.0,
                };
                if bad {
                    let what = match need {
                        Definiteness::Semidefinite => "≥ 0 (Q ⪰ 0)",
                        Definiteness::Definite => "> 0 (R ≻ 0)",
                    };
                    p.push(
                        format!("{field}[{i}]"),
                        format!("a diagonal weight entry must be {what}, got {}", short(x)),
                    );
                    ok = false;
                }
            }
            let k = diag.len();
            Mat::from_fn(k, k, |i, j| if i == j { diag[i] } else { 0.0 })
        }
        RawWeight::Full(rows) => {
            let k = rows.len();
            if let Some(want) = size.filter(|&want| want != k) {
                p.push(
                    field,
                    format!("a full weight needs {size_name} = {want} rows, got {k}"),
                );
                return None;
            }
            for (i, row) in rows.iter().enumerate() {
                if row.len() != k {
                    p.push(
                        format!("{field}[{i}]"),
                        format!("must have {k} entries (a square matrix), got {}", row.len()),
                    );
                    return None;
                }
            }
            let m = Mat::from_fn(k, k, |i, j| {
                entry(p, format!("{field}[{i}][{j}]"), rows[i][j])
            });
            if !ok {
                return None;
            }
            m
        }
    };
    if !ok {
        return None;
    }
    check_symmetric_definite(p, field, &matrix, need)
}

/// The symmetry and definiteness of a full weight (a diagonal one is symmetric and its
/// definiteness is read from its entries).
fn check_symmetric_definite(
    p: &mut Problems,
    field: &str,
    m: &Mat<f64>,
    need: Definiteness,
) -> Option<Mat<f64>> {
    let k = m.nrows();
    let largest = (0..k)
        .flat_map(|i| (0..k).map(move |j| (i, j)))
        .map(|(i, j)| m[(i, j)].abs())
        .fold(0.0, f64::max);
    // Symmetric to the rounding of a decimal literal: |m_ij − m_ji| ≤ 4ε·max|m|.
    let tolerance = 4.0 * f64::EPSILON * largest;
    for i in 0..k {
        for j in i + 1..k {
            if (m[(i, j)] - m[(j, i)]).abs() > tolerance {
                p.push(
                    format!("{field}[{i}][{j}]"),
                    format!(
                        "the weight must be symmetric: entry [{i}][{j}] = {} but [{j}][{i}] = {}",
                        short(m[(i, j)]),
                        short(m[(j, i)])
                    ),
                );
                return None;
            }
        }
    }
    let sym = Mat::from_fn(k, k, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let Ok(eigenvalues) = sym.self_adjoint_eigenvalues(Side::Lower) else {
        p.push(field, "its eigenvalues could not be computed");
        return None;
    };
    let top = eigenvalues.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let lowest = eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
    let rounding = 8.0 * k as f64 * f64::EPSILON * top;
    match need {
        Definiteness::Semidefinite if lowest < -rounding => {
            p.push(
                field,
                format!(
                    "Q must be positive semidefinite: its smallest eigenvalue is {}",
                    short(lowest)
                ),
            );
            None
        }
        Definiteness::Definite if lowest <= rounding => {
            p.push(
                field,
                format!(
                    "R must be positive definite: its smallest eigenvalue is {} (≤ {}, zero \
                     to rounding)",
                    short(lowest),
                    short(rounding)
                ),
            );
            None
        }
        _ => Some(sym),
    }
}

/// `[control.lmi]`: the objective with its one parameter, and the optional constraints.
pub(super) fn lmi(p: &mut Problems, raw: &RawLmi) -> Option<LmiSynthesisSpec> {
    let base = "control.lmi";
    let field = |key: &str| join(base, key);
    let not_for = |p: &mut Problems, key: &str, given: bool, objective: &str, why: &str| {
        if given {
            p.push(
                field(key),
                format!("does not apply to objective {objective:?} ({why}); remove it"),
            );
        }
    };
    let objective = match raw.objective.as_deref().unwrap_or("scale") {
        "scale" => {
            not_for(
                p,
                "scale",
                raw.scale.is_some(),
                "scale",
                "the box scale is what it maximizes",
            );
            match raw.decay_rate {
                None => {
                    p.push(
                        field("decay_rate"),
                        "is required for objective \"scale\": the decay rate α every vertex \
                         must keep, 1/s (0 asks for stability only)",
                    );
                    None
                }
                Some(a) => p
                    .non_negative_up_to(&field("decay_rate"), a, MAX_POLE_MAGNITUDE)
                    .map(|decay_rate| LmiObjective::LargestBox { decay_rate }),
            }
        }
        "rate" => {
            not_for(
                p,
                "decay_rate",
                raw.decay_rate.is_some(),
                "rate",
                "the decay rate is what it maximizes",
            );
            let scale = match raw.scale {
                None => Some(1.0),
                Some(s) => p.positive_up_to(&field("scale"), s, MAX_BOX_SCALE),
            };
            if raw.max_gain_norm.is_none() && raw.pole_disk.is_none() && raw.max_input.is_none() {
                p.push(
                    base,
                    "objective \"rate\" needs `max_gain_norm`, `max_input` or `pole_disk`: \
                     without a bound on the gain the certified decay rate grows without limit",
                );
            }
            scale.map(|scale| LmiObjective::FastestDecay { scale })
        }
        other => {
            p.push(
                field("objective"),
                format!("must be \"scale\" or \"rate\", got {other:?}"),
            );
            None
        }
    };
    let max_gain_norm = match raw.max_gain_norm {
        None => Some(None),
        Some(x) => p
            .positive_up_to(&field("max_gain_norm"), x, MAX_GAIN_ENTRY)
            .map(Some),
    };
    let max_input = match &raw.max_input {
        None => Some(None),
        Some(m) => input_bound(p, &field("max_input"), m).map(Some),
    };
    let pole_disk = match &raw.pole_disk {
        None => Some(None),
        Some(d) => disk(p, &field("pole_disk"), d).map(Some),
    };
    let max_damping_angle = match raw.max_damping_angle {
        None => Some(None),
        Some(deg) => {
            let f = field("max_damping_angle");
            match p.finite(&f, deg) {
                Some(deg) if deg > 0.0 && deg < 90.0 => Some(Some(deg.to_radians())),
                Some(deg) => {
                    p.push(
                        f,
                        format!("must be an angle in (0, 90) degrees, got {}", short(deg)),
                    );
                    None
                }
                None => None,
            }
        }
    };
    let spec = LmiSynthesisSpec {
        objective: objective?,
        max_gain_norm: max_gain_norm?,
        max_input: max_input?,
        pole_disk: pole_disk?,
        max_damping_angle: max_damping_angle?,
    };
    if let (LmiObjective::LargestBox { decay_rate }, Some(d)) = (spec.objective, spec.pole_disk) {
        if d.center - d.radius >= -decay_rate {
            p.push(
                field("pole_disk"),
                format!(
                    "lies entirely right of −decay_rate = {}: its leftmost point is {}, so no \
                     pole can be in the disk and decay at the required rate",
                    short(-decay_rate),
                    short(d.center - d.radius)
                ),
            );
            return None;
        }
    }
    Some(spec)
}

/// `pole_disk = { center < 0, radius > 0 }`.
/// `max_input = { bound, initial_error }`, both positive and at most
/// [`MAX_GAIN_ENTRY`] (their ratio bounds ‖K‖₂ like `max_gain_norm`).
fn input_bound(p: &mut Problems, field: &str, raw: &RawInputBound) -> Option<InputBound> {
    let mut read = |name: &str, value: &Option<f64>| {
        let f = join(field, name);
        p.required(&f, value)
            .copied()
            .and_then(|v| p.positive_up_to(&f, v, MAX_GAIN_ENTRY))
    };
    let bound = read("bound", &raw.bound);
    let initial_error = read("initial_error", &raw.initial_error);
    Some(InputBound {
        bound: bound?,
        initial_error: initial_error?,
    })
}

fn disk(p: &mut Problems, field: &str, raw: &RawDisk) -> Option<PoleDisk> {
    let center_field = join(field, "center");
    let radius_field = join(field, "radius");
    let center = p
        .required(&center_field, &raw.center)
        .copied()
        .and_then(|c| p.within(&center_field, c, -MAX_POLE_MAGNITUDE, MAX_POLE_MAGNITUDE));
    let center = match center {
        Some(c) if c >= 0.0 => {
            p.push(
                center_field,
                format!(
                    "must be negative (the disk's centre in the left half-plane), got {}",
                    short(c)
                ),
            );
            None
        }
        c => c,
    };
    let radius = p
        .required(&radius_field, &raw.radius)
        .copied()
        .and_then(|r| p.positive_up_to(&radius_field, r, MAX_POLE_MAGNITUDE));
    Some(PoleDisk {
        center: center?,
        radius: radius?,
    })
}
