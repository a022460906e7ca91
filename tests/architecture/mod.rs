//! ARCHITECTURE.md's invariants that can be checked by reading the code: which crate may
//! depend on the SDP solver, that no library crate reads the environment or prints, that
//! the design crate's public API carries no TOML values (the simulator reads its own
//! tables), and that the test build enables no dependency feature the main build lacks.
//! (Each test names the file and line that breaks an invariant.)

use std::path::{Path, PathBuf};

/// The workspace root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The library crates: `(directory, package name)`.
const LIBRARIES: [(&str, &str); 6] = [
    ("input", "coreg-input"),
    ("design", "coreg-design"),
    ("certify", "coreg-certify"),
    ("codegen", "coreg-codegen"),
    ("sim", "coreg-sim"),
    ("lapack", "coreg-lapack"),
];

/// The names in a manifest's `[dependencies]` (not dev- or build-dependencies).
fn dependencies(manifest: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).expect("manifest readable");
    let doc: toml::Table = text.parse().expect("manifest is TOML");
    doc.get("dependencies")
        .and_then(toml::Value::as_table)
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn only_the_certify_crate_links_the_sdp_solver() {
    let mut members: Vec<(String, PathBuf)> = LIBRARIES
        .iter()
        .map(|(dir, name)| (name.to_string(), root().join(dir).join("Cargo.toml")))
        .collect();
    members.push(("coreg".into(), root().join("Cargo.toml")));
    for entry in std::fs::read_dir(root().join("generated")).expect("generated/ exists") {
        let dir = entry.expect("readable").path();
        if dir.join("Cargo.toml").is_file() {
            members.push((dir.display().to_string(), dir.join("Cargo.toml")));
        }
    }
    for (name, manifest) in &members {
        let deps = dependencies(manifest);
        let solver: Vec<&String> = deps
            .iter()
            .filter(|d| *d == "coreg-lapack" || *d == "clarabel")
            .collect();
        match name.as_str() {
            "coreg-certify" => assert_eq!(solver, ["coreg-lapack"], "{name}"),
            "coreg-lapack" => assert_eq!(solver, ["clarabel"], "{name}"),
            _ => assert!(solver.is_empty(), "{name} depends on {solver:?}"),
        }
    }
    // The design numerics do not know certification; the simulator knows neither the
    // certificate nor the generated crates.
    assert!(!dependencies(&root().join("design/Cargo.toml")).contains(&"coreg-certify".into()));
    let sim = dependencies(&root().join("sim/Cargo.toml"));
    assert!(
        sim.iter()
            .all(|d| d != "coreg-certify" && !d.starts_with("coreg-controller")),
        "{sim:?}"
    );
}

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable directory") {
        let path = entry.expect("readable entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// What a library must not do outside its tests.
const FORBIDDEN: [&str; 9] = [
    "std::env",
    "env::var",
    "println!",
    "eprintln!",
    "print!(",
    "eprint!(",
    "dbg!",
    "io::stdout",
    "io::stderr",
];

/// The `(line number, line)` pairs of `text` that use a forbidden item, up to its first
/// `#[cfg(test)]` (test modules close each file here) and outside comments.
fn violations(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "#[cfg(test)]")
        .filter(|(_, l)| {
            let code = l.split("//").next().unwrap_or("");
            FORBIDDEN.iter().any(|f| code.contains(f))
        })
        .map(|(i, l)| (i + 1, l.trim().to_string()))
        .collect()
}

#[test]
fn the_scan_finds_what_it_looks_for() {
    let text = "fn a() {\n    let v = std::env::var(\"X\");\n    eprintln!(\"x\"); // ok\n}\n\
                // println!(\"a comment\")\n#[cfg(test)]\nmod tests { fn t() { println!(); } }\n";
    assert_eq!(
        violations(text),
        [
            (2, "let v = std::env::var(\"X\");".to_string()),
            (3, "eprintln!(\"x\"); // ok".to_string())
        ]
    );
}

/// The non-test source files of the library in `dir`, with their text.
fn library_sources(dir: &str) -> Vec<(PathBuf, String)> {
    let mut files = Vec::new();
    rust_files(&root().join(dir).join("src"), &mut files);
    assert!(!files.is_empty(), "{dir}/src has Rust files");
    files
        .into_iter()
        .filter(|file| {
            let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
            let in_tests = name == "tests.rs" || name.ends_with("_tests.rs");
            !in_tests && !file.components().any(|c| c.as_os_str() == "tests")
        })
        .map(|file| {
            let text = std::fs::read_to_string(&file).expect("readable source");
            (file, text)
        })
        .collect()
}

#[test]
fn no_library_crate_reads_the_environment_or_prints() {
    let mut found = Vec::new();
    for (dir, _) in LIBRARIES {
        for (file, text) in library_sources(dir) {
            for (line, code) in violations(&text) {
                found.push(format!("{}:{line}: {code}", file.display()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "library code reads the environment or prints (configuration belongs in options, \
         output in the CLI):\n{}",
        found.join("\n")
    );
}

/// The `(line number, line)` pairs of `text` (up to its test module) that declare a
/// public item naming a `toml::` type, or re-export the input reader beyond its plain
/// data (`Problem`, `MAX_PROBLEMS`, `short`).
fn toml_in_public_api(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .take_while(|(_, l)| l.trim() != "#[cfg(test)]")
        .filter(|(_, l)| {
            let code = l.split("//").next().unwrap_or("").trim();
            let public = code.starts_with("pub ") || code.starts_with("pub(crate) ");
            let reader = code.starts_with("pub use coreg_input::")
                && !["Problem;", "MAX_PROBLEMS;", "short;"]
                    .iter()
                    .any(|ok| code.ends_with(&format!("coreg_input::{ok}")));
            (public && code.contains("toml::")) || reader
        })
        .map(|(i, l)| (i + 1, l.trim().to_string()))
        .collect()
}

#[test]
fn the_toml_scan_finds_what_it_looks_for() {
    let text = "pub use coreg_input::Problem;\npub use coreg_input::Problems;\n\
                pub fn from_toml_str(text: &str) {}\n\
                pub experiments: BTreeMap<String, toml::Value>,\nuse toml::Table;\n\
                fn f(t: &toml::Table) {}\n#[cfg(test)]\npub fn t(v: toml::Value) {}\n";
    let lines: Vec<usize> = toml_in_public_api(text).iter().map(|(l, _)| *l).collect();
    assert_eq!(lines, [2, 4]);
}

/// coreg-design reads TOML privately: none of its public items (nor their fields) is
/// or holds a TOML value, so the simulator's tables cannot ride in its types.
#[test]
fn the_design_crate_s_public_api_carries_no_toml() {
    let mut found = Vec::new();
    for (file, text) in library_sources("design") {
        for (line, code) in toml_in_public_api(&text) {
            found.push(format!("{}:{line}: {code}", file.display()));
        }
    }
    assert!(
        found.is_empty(),
        "TOML in coreg-design's public API:\n{}",
        found.join("\n")
    );
    assert_eq!(dependencies(&root().join("input/Cargo.toml")), ["toml"]);
}

/// `cargo tree` lines `package version [features]` of the given selection.
fn feature_sets(args: &[&str]) -> std::collections::BTreeSet<String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .current_dir(root())
        .args(["tree", "--offline", "--locked", "--prefix", "none"])
        .args(["-f", "{p} [{f}]"])
        .args(args)
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| l.trim_end_matches(" (*)").to_string())
        .filter(|l| !l.contains("(/"))
        .collect()
}

#[test]
fn the_test_build_enables_no_dependency_feature_the_main_build_lacks() {
    // If it did, the test command would recompile that dependency and everything above
    // it (faer, Clarabel, …) after the first `cargo run`: minutes on a 2-core machine.
    let main = feature_sets(&["-p", "coreg", "-e", "normal,build"]);
    let test = feature_sets(&["--workspace", "-e", "normal,build,dev"]);
    let names = |set: &std::collections::BTreeSet<String>| -> std::collections::BTreeSet<String> {
        set.iter()
            .filter_map(|l| l.split(" [").next().map(str::to_string))
            .collect()
    };
    let shared = names(&main);
    let differing: Vec<&String> = test
        .iter()
        .filter(|l| l.split(" [").next().is_some_and(|p| shared.contains(p)))
        .filter(|l| !main.contains(*l))
        .collect();
    assert!(
        differing.is_empty(),
        "features the test build adds to dependencies of the main build: {differing:?}"
    );
}
