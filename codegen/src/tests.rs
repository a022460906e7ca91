//! Unit tests of rendering on synthetic tables (no design needed).

use super::*;
use coreg_design::discrete::GainTable;

/// Tables of the given sizes with varied, deterministic entries.
pub(crate) fn synthetic_tables(n: usize, m: usize, agents: usize, sets: usize, seed: u64) -> ControllerTables {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let x = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        match state % 5 {
            0 => 0.0,
            1 => (x * 40.0).round() / 2.0,
            2 => x * 1e-9,
            _ => x * 300.0,
        }
    };
    let mut inverse_factorials = vec![1.0];
    for j in 1..=m + 1 {
        let last = inverse_factorials[j - 1];
        inverse_factorials.push(last / j as f64);
    }
    ControllerTables {
        dimension: n,
        order: m,
        agent_count: agents,
        observer_mu: 10.0,
        estimator_mu: 10.0,
        sample_time: 0.001,
        observer_injection: (0..=m).map(|k| 1.0 + k as f64 * 0.7320508075688772).collect(),
        inverse_factorials,
        gains: (0..sets)
            .map(|_| GainTable {
                state_gain: (0..n).map(|_| (0..2 * n).map(|_| next()).collect()).collect(),
                compensator_gain: (0..n)
                    .map(|_| (0..n * (m + 1)).map(|_| next()).collect())
                    .collect(),
            })
            .collect(),
        agent_gain: (0..agents).map(|i| i % sets).collect(),
        offsets: (0..agents).map(|_| (0..n).map(|_| next()).collect()).collect(),
    }
}

pub(crate) fn options(name: &str) -> CodegenOptions {
    CodegenOptions {
        crate_name: name.into(),
        standalone: false,
    }
}

#[test]
fn renders_every_file_with_the_marker() {
    let t = synthetic_tables(3, 1, 4, 1, 1);
    let p = Provenance::new("paper", "text", None);
    let c = generate(&t, &p, &options("coreg-controller-x")).expect("renders");
    let paths: Vec<_> = c.files.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(paths, ["Cargo.toml", "README.md", "examples/usage.rs", "src/lib.rs"]);
    for f in &c.files {
        let first = f.contents.lines().next().unwrap_or_default();
        assert!(first.contains(GENERATED_MARKER), "{}: {first}", f.path);
    }
    std::fs::write("/tmp/cg_lib.rs", &c.files[3].contents).ok();
    std::fs::write("/tmp/cg_readme.md", &c.files[1].contents).ok();
    std::fs::write("/tmp/cg_cargo.toml", &c.files[0].contents).ok();
}

#[test]
fn dump_standalone_for_manual_check() {
    let t = synthetic_tables(2, 3, 3, 2, 5);
    let p = Provenance::new("n2m3 \"quoted\" name", "text", Some("PASS: all 7 claims".into()));
    let mut o = options("coreg-controller-manual");
    o.standalone = true;
    let c = generate(&t, &p, &o).expect("renders");
    let dir = std::path::Path::new("/tmp/cg_manual");
    let _ = std::fs::remove_dir_all(dir);
    write::write_crate(dir, &c).expect("writes");
}
