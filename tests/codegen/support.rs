//! Helpers shared by the codegen tests: repository paths, temporary directories, a small
//! seeded random number generator and the checked-in examples.

use coreg_codegen::{Language, Precision};
use coreg_design::rng::SplitMix64;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The repository root (the root package's manifest directory).
pub fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// One checked-in example crate.
pub struct Example {
    /// Scenario file, relative to the repository root.
    pub scenario: &'static str,
    /// Output directory, relative to the repository root.
    pub dir: &'static str,
    /// Cargo package name.
    pub name: &'static str,
    /// The floating-point type it is generated in.
    pub precision: Precision,
    /// The language it is generated in.
    pub language: Language,
}

/// Every checked-in example under `generated/`.
pub const EXAMPLES: [Example; 9] = [
    Example {
        scenario: "specs/paper.toml",
        dir: "generated/paper",
        name: "coreg-controller-paper",
        precision: Precision::F64,
        language: Language::Rust,
    },
    Example {
        scenario: "specs/comparative.toml",
        dir: "generated/comparative",
        name: "coreg-controller-comparative",
        precision: Precision::F64,
        language: Language::Rust,
    },
    Example {
        scenario: "codegen/scenarios/n2m3.toml",
        dir: "generated/n2m3",
        name: "coreg-controller-n2m3",
        precision: Precision::F64,
        language: Language::Rust,
    },
    Example {
        scenario: "specs/paper-lmi.toml",
        dir: "generated/paper-lmi",
        name: "coreg-controller-paper-lmi",
        precision: Precision::F64,
        language: Language::Rust,
    },
    Example {
        scenario: "specs/paper.toml",
        dir: "generated/paper-f32",
        name: "coreg-controller-paper-f32",
        precision: Precision::F32,
        language: Language::Rust,
    },
    Example {
        scenario: "specs/comparative.toml",
        dir: "generated/comparative-f32",
        name: "coreg-controller-comparative-f32",
        precision: Precision::F32,
        language: Language::Rust,
    },
    Example {
        scenario: "codegen/scenarios/n2m3.toml",
        dir: "generated/n2m3-f32",
        name: "coreg-controller-n2m3-f32",
        precision: Precision::F32,
        language: Language::Rust,
    },
    Example {
        scenario: "specs/paper.toml",
        dir: "generated/paper-c",
        name: "coreg-controller-paper",
        precision: Precision::F64,
        language: Language::C,
    },
    Example {
        scenario: "specs/paper.toml",
        dir: "generated/paper-c-f32",
        name: "coreg-controller-paper-f32",
        precision: Precision::F32,
        language: Language::C,
    },
];

impl Example {
    /// The command that regenerates this example.
    pub fn refresh_command(&self) -> String {
        let precision = match self.precision {
            Precision::F64 => "",
            Precision::F32 => " --precision f32",
        };
        let language = match self.language {
            Language::Rust => "",
            Language::C => " --lang c",
        };
        format!(
            "cargo run --release -- codegen {} --out {} --name {}{language}{precision}",
            self.scenario, self.dir, self.name
        )
    }

    /// The scenario text.
    pub fn scenario_text(&self) -> String {
        std::fs::read_to_string(repo().join(self.scenario))
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", self.scenario))
    }
}

/// A fresh temporary directory (not created), removed again when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// A unique path under the system temporary directory.
    pub fn new(label: &str) -> Self {
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let k = COUNT.fetch_add(1, Ordering::Relaxed);
        let path =
            std::env::temp_dir().join(format!("coreg-test-{label}-{}-{k}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        Self(path)
    }

    /// The path.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Every file under `dir`, as sorted relative `/`-separated paths.
pub fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut pending = vec![(dir.to_owned(), String::new())];
    while let Some((path, rel)) = pending.pop() {
        let entries = std::fs::read_dir(&path)
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", path.display()));
        for entry in entries {
            let entry = entry.expect("directory entry");
            let name = entry.file_name().to_string_lossy().into_owned();
            let child = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            if entry.file_type().expect("file type").is_dir() {
                pending.push((entry.path(), child));
            } else {
                out.push(child);
            }
        }
    }
    out.sort();
    out
}

/// The workspace's seeded stream (`coreg_design::rng`) with the draws these tests use.
pub struct Rng(SplitMix64);

impl Rng {
    /// A generator with this seed.
    pub fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed))
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform_in(lo, hi)
    }

    /// Uniform in `lo..hi` (integers).
    pub fn range(&mut self, lo: usize, hi: usize) -> usize {
        lo + self.0.below(hi - lo)
    }

    /// A vector of `n` entries uniform in `[lo, hi)`.
    pub fn vector(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
}

/// `rustfmt --check --edition 2021` on `files`; panics with its diff if not clean.
pub fn assert_rustfmt_clean(files: &[PathBuf]) {
    let out = std::process::Command::new("rustfmt")
        .args(["--check", "--edition", "2021"])
        .args(files)
        .output()
        .expect("rustfmt is part of the toolchain");
    assert!(
        out.status.success(),
        "generated code is not rustfmt-clean:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Whether the standard library for `target` is installed in the active toolchain.
pub fn target_installed(target: &str) -> bool {
    let Ok(out) = Command::new("rustc").args(["--print", "sysroot"]).output() else {
        return false;
    };
    let sysroot = String::from_utf8_lossy(&out.stdout).trim().to_owned();
    Path::new(&sysroot)
        .join("lib/rustlib")
        .join(target)
        .join("lib")
        .is_dir()
}

/// The C compiler (`$CC` or `cc`), or `None` with a message when there is none and
/// tools are optional (`COREG_REQUIRE_TOOLS` unset); with it set, a missing compiler
/// fails the test naming the tool.
pub fn c_compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    match Command::new(&cc).arg("--version").output() {
        Ok(out) if out.status.success() => Some(cc),
        _ => {
            assert!(
                !tools_required(),
                "C compiler `{cc}` not found (COREG_REQUIRE_TOOLS=1): install one (e.g. gcc)"
            );
            eprintln!("C compiler `{cc}` not found: skipped (install gcc or set CC)");
            None
        }
    }
}

/// Whether a missing tool must fail the test instead of skipping it
/// (`COREG_REQUIRE_TOOLS=1`, set by `.ci/run`, which installs every tool a test uses).
pub fn tools_required() -> bool {
    std::env::var_os("COREG_REQUIRE_TOOLS").is_some_and(|v| v == "1")
}

/// Runs the `coreg` binary with `args` from the repository root.
pub fn coreg(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_coreg"))
        .current_dir(repo())
        .args(args)
        .output()
        .expect("coreg runs")
}

/// Bytes (a process's output) as text, lossily.
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
