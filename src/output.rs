//! Output helpers of the CLI: readable rendering of matrices and designs, and atomic
//! file writes (a temporary file in the same directory, then a rename), so that an
//! interrupted or failed run never leaves a half-written file behind.

use crate::commands::CliError;
use coreg_design::design::Design;
use coreg_design::linalg::Complex;
use faer::MatRef;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temp file + rename in the same directory).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    let err = |source| CliError::Write {
        path: path.to_owned(),
        source,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.coreg-tmp-{}", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// A labelled matrix, one row per line, aligned columns.
pub fn render_matrix(label: &str, m: MatRef<'_, f64>) -> String {
    let mut s = format!("{label} ({}×{}):\n", m.nrows(), m.ncols());
    for i in 0..m.nrows() {
        s.push_str("  [");
        for j in 0..m.ncols() {
            let _ = write!(s, "{:>11.5}", m[(i, j)]);
        }
        s.push_str(" ]\n");
    }
    s
}

/// A complex number as `a` or `a ± bi`.
pub fn render_complex(z: Complex) -> String {
    if z.im == 0.0 {
        format!("{:.6}", z.re)
    } else {
        format!(
            "{:.6} {} {:.6}i",
            z.re,
            if z.im < 0.0 { "-" } else { "+" },
            z.im.abs()
        )
    }
}

/// The readable summary of a design.
pub fn render_design(d: &Design) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "scenario {}: n = {}, m = {}, {} agents, augmented plant of {} states\n",
        d.scenario_name,
        d.dimension,
        d.order,
        d.agents.len(),
        d.dimension * (d.order + 3)
    );
    s += &render_matrix("χ, observer Riccati solution (eq. 10)", d.chi.as_ref());
    let _ = writeln!(
        s,
        "  relative Riccati residual: {:.3e}\n",
        d.riccati_residual
    );
    s += &render_matrix(
        "L = I_n ⊗ χπᵀ, observer gain (eq. 11)",
        d.observer_gain.as_ref(),
    );
    let _ = writeln!(
        s,
        "  μ = {}, μ' = {}, sample time {} s\n",
        d.observer_mu, d.estimator_mu, d.sample_time
    );
    s += &render_matrix("G1, internal model (eq. 24)", d.internal_model.g1.as_ref());
    s += &render_matrix("G2, internal model (eq. 24)", d.internal_model.g2.as_ref());
    s.push('\n');
    let mut shown: Vec<&coreg_design::design::AgentDesign> = Vec::new();
    for a in &d.agents {
        if let Some(same) = shown
            .iter()
            .find(|b| b.gain == a.gain && b.augmented_a == a.augmented_a)
        {
            let _ = writeln!(
                s,
                "agent {}: same design as agent {}\n",
                a.agent, same.agent
            );
            continue;
        }
        shown.push(a);
        let _ = writeln!(
            s,
            "agent {}: γ° = ({}, {}, {}), gain source: {}",
            a.agent,
            a.nominal.g1,
            a.nominal.g2,
            a.nominal.g3,
            a.gain_source.as_str()
        );
        s += &render_matrix("  Ā°, augmented plant (eq. 26)", a.augmented_a.as_ref());
        s += &render_matrix("  B̄°", a.augmented_b.as_ref());
        s += &render_matrix("  K1 (acts on col(ζ, v))", a.state_gain().as_ref());
        s += &render_matrix("  K2 (acts on z)", a.compensator_gain().as_ref());
        s += "  closed-loop poles, requested → achieved:\n";
        for (k, z) in a.achieved_poles.iter().enumerate() {
            let req = a
                .requested_poles
                .as_ref()
                .and_then(|r| {
                    let mut r = r.clone();
                    coreg_design::linalg::sort_complex(&mut r);
                    r.get(k).copied()
                })
                .map(render_complex)
                .unwrap_or_else(|| "(given gain)".into());
            let _ = writeln!(s, "    {req:>24} → {}", render_complex(*z));
        }
        if let Some(e) = a.max_relative_pole_error {
            let _ = writeln!(s, "  max relative pole error: {e:.3e}");
        }
        if let Some(c) = a.eigenvector_condition {
            let _ = writeln!(s, "  eigenvector condition number: {c:.3e}");
        }
        let _ = writeln!(
            s,
            "  nominal spectral abscissa: {:.6} ({})\n",
            a.nominal_spectral_abscissa(),
            if a.nominal_spectral_abscissa() < 0.0 {
                "Hurwitz"
            } else {
                "NOT Hurwitz"
            }
        );
    }
    s
}
