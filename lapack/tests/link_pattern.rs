//! The linking pattern for crates that depend on `clarabel` directly (not
//! through the `coreg_lapack::clarabel` re-export): naming this crate once
//! in the target's root is enough for the linker to resolve Clarabel's
//! BLAS/LAPACK references (`dgemm_`, `dpotrf_`, `dsyevr_`, `dgesdd_`, …).
//! Without the `use` line below this test binary fails to link with
//! `undefined symbol: dgemm_` and seven more (verified with rust-lld and
//! with GNU ld via `-C linker-features=-lld`).
#![allow(non_snake_case)]

use coreg_lapack as _;

use clarabel::algebra::*;
use clarabel::solver::*;

/// min trace(X) s.t. X ⪰ 0 on a 5×5 cone (dense BLAS/LAPACK path):
/// optimum 0 at X = 0.
#[test]
fn clarabel_used_directly_links_and_solves() {
    let n = 5;
    let nvec = n * (n + 1) / 2;
    let P = CscMatrix::<f64>::zeros((nvec, nvec));
    // svec(I): ones at the diagonal positions j(j+1)/2 + j
    let mut c = vec![0.0; nvec];
    for j in 0..n {
        c[j * (j + 1) / 2 + j] = 1.0;
    }
    let mut A = CscMatrix::<f64>::identity(nvec);
    A.negate();
    let b = vec![0.0; nvec];
    let cones = [PSDTriangleConeT(n)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .unwrap();
    let mut solver = DefaultSolver::new(&P, &c, &A, &b, &cones, settings).unwrap();
    solver.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    assert!(solver.info.cost_primal.abs() < 1e-7);
    assert!(solver.solution.x.iter().all(|x| x.abs() < 1e-6));
}

/// `SYMBOLS` (what `link()` references and the docs promise) is exactly the set of
/// `#[no_mangle] extern "C"` functions the crate's sources define: a symbol added
/// without listing it, or listed without defining it, fails here.
#[test]
fn symbols_list_is_exactly_the_exported_functions() {
    coreg_lapack::link();
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut defined = Vec::new();
    for entry in std::fs::read_dir(&src).expect("lapack/src") {
        let path = entry.expect("dir entry").path();
        let text = std::fs::read_to_string(&path).expect("source file");
        let mut lines = text.lines();
        while let Some(line) = lines.next() {
            if line.trim() == "#[no_mangle]" {
                let decl = lines.next().unwrap_or("");
                let name = decl
                    .split("fn ")
                    .nth(1)
                    .and_then(|rest| rest.split('(').next())
                    .unwrap_or_else(|| panic!("{}: no fn after #[no_mangle]", path.display()));
                defined.push(name.trim().to_string());
            }
        }
    }
    defined.sort();
    let mut listed: Vec<String> = coreg_lapack::SYMBOLS
        .iter()
        .map(|s| s.to_string())
        .collect();
    listed.sort();
    assert_eq!(defined, listed);
}
