//! Output helpers of the CLI: readable rendering of matrices and designs, and the safe
//! writing of output files.
//!
//! Output policy (one for every command; `README` section "Output files"):
//!
//! - every file is written atomically (a temporary `.<name>.coreg-tmp-<pid>` in the same
//!   directory, then a rename), so an interrupted or failed run never leaves a
//!   half-written file; a temporary left by a killed run is removed by the next write of
//!   the same file;
//! - an existing path is replaced only if coreg wrote it: a single output file
//!   (`design --out`, `certify --report`) carries [`GENERATED_MARKER`] (the Markdown
//!   report on its first line, the JSON document in its `generated_by` key); a
//!   `simulate --out` directory keeps a manifest [`MANIFEST`] listing each file coreg
//!   wrote there with the hash of its contents, and a file is replaced only if it is
//!   listed with its current contents' hash (so a hand-edited file is kept too);
//! - an output that exists and is not a regular file (directory, FIFO, device, symlink)
//!   is refused, and so is an output that is the same file as an input scenario (same
//!   device and inode, so also through a symlink or hard link);
//! - file names made from scenario text go through [`file_stem`], so nothing is written
//!   outside the output directory.
//!
//! Every refusal is [`CliError::Refused`] (exit status 2), naming the file.

use crate::commands::CliError;
use coreg_codegen::hash::fnv1a64;
use coreg_codegen::write::{process_running, temporary_owner};
pub use coreg_codegen::GENERATED_MARKER;
use coreg_design::design::Design;
use coreg_design::linalg::Complex;
use faer::MatRef;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// File name of the manifest of a `simulate --out` directory.
pub const MANIFEST: &str = ".coreg-manifest";

/// Longest file stem [`file_stem`] returns (bytes), leaving room for the longest suffix
/// (`-trajectories.svg`) within the usual 255-byte file-name limit.
pub const MAX_STEM: usize = 200;

fn refused(path: &Path, reason: impl Into<String>) -> CliError {
    CliError::Refused {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

/// A file name stem made from scenario text (a scenario or experiment name): ASCII
/// letters, digits, `-`, `_` and `.` are kept, every other character (path separators,
/// NUL and other control characters, spaces, non-ASCII) becomes `_`, a leading `.`
/// becomes `_` (no hidden files, no `..`), the result is cut to [`MAX_STEM`] bytes, and
/// an empty name becomes `run`. The stem never contains a path separator.
pub fn file_stem(name: &str) -> String {
    let mut stem: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if stem.starts_with('.') {
        stem.replace_range(0..1, "_");
    }
    stem.truncate(MAX_STEM);
    if stem.is_empty() {
        stem.push_str("run");
    }
    stem
}

/// Whether `a` and `b` are the same existing file (same device and inode; compared by
/// canonical path where inodes are not available).
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt as _;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Checks that `path` may be written: it is not one of `inputs`, and if it exists it is
/// a regular file (not a symlink) that `ours` recognizes as coreg's. `what` names the
/// option, for the messages.
///
/// # Errors
/// [`CliError::Refused`] naming the file and the reason.
pub fn check_replaceable(
    path: &Path,
    inputs: &[PathBuf],
    what: &str,
    ours: impl Fn(&Path) -> bool,
) -> Result<(), CliError> {
    if let Some(input) = inputs.iter().find(|i| same_file(path, i)) {
        return Err(refused(
            path,
            format!(
                "{what} is the scenario file {} (it would be replaced)",
                input.display()
            ),
        ));
    }
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(source) => Err(CliError::Write {
            path: path.to_owned(),
            source,
        }),
        Ok(m) if m.file_type().is_symlink() => Err(refused(
            path,
            format!("{what} is a symlink; coreg writes only regular files it created"),
        )),
        Ok(m) if !m.is_file() => Err(refused(
            path,
            format!(
                "{what} exists and is not a regular file ({}); choose another path",
                kind_of(&m)
            ),
        )),
        Ok(_) if !ours(path) => Err(refused(
            path,
            format!(
                "{what} exists and was not written by coreg (no \"{GENERATED_MARKER}\" marker); \
                 move it away or choose another path"
            ),
        )),
        Ok(_) => Ok(()),
    }
}

fn kind_of(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        let t = m.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if m.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Whether the file's first line carries [`GENERATED_MARKER`] (Markdown outputs).
pub fn first_line_marked(path: &Path) -> bool {
    use std::io::{BufRead as _, Read as _};
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut first = String::new();
    std::io::BufReader::new(file.take(4096))
        .read_line(&mut first)
        .is_ok_and(|_| first.contains(GENERATED_MARKER))
}

/// Whether the file is a JSON object whose `generated_by` string carries
/// [`GENERATED_MARKER`] (JSON outputs).
pub fn json_marked(path: &Path) -> bool {
    std::fs::read(path)
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .and_then(|v| v.get("generated_by")?.as_str().map(str::to_owned))
        .is_some_and(|s| s.contains(GENERATED_MARKER))
}

/// Removes temporaries `.<name>.coreg-tmp-<pid>` next to `path` left by killed runs.
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let stale = temporary_owner(&file_name, name, "tmp").is_some_and(|p| !process_running(p));
        if stale && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Creates the temporary `tmp` as a new file, never through an existing entry: whatever
/// sits at that name (a symlink planted to redirect the write, a leftover) is removed —
/// the entry itself, never what a link points to — and the creation is exclusive
/// (`O_CREAT | O_EXCL`, which does not follow a symlink), so no other file can receive
/// the bytes.
fn create_temporary(tmp: &Path) -> std::io::Result<std::fs::File> {
    let open = || {
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(tmp)
    };
    match open() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let meta = std::fs::symlink_metadata(tmp)?;
            if meta.is_dir() {
                return Err(e);
            }
            std::fs::remove_file(tmp)?;
            open()
        }
        other => other,
    }
}

/// Writes `bytes` to `path` atomically (temp file + rename in the same directory). The
/// caller has checked that `path` may be replaced.
///
/// # Errors
/// [`CliError::Write`].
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
    remove_stale_temporaries(dir, &name);
    let tmp = dir.join(format!(".{name}.coreg-tmp-{}", std::process::id()));
    let result = create_temporary(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// The `simulate --out` directory and its manifest of the files coreg wrote there.
#[derive(Debug)]
pub struct OutputDir {
    dir: PathBuf,
    /// File name → hashes of contents coreg wrote (more than one only while a write is
    /// in progress: the old and the new contents).
    listed: BTreeMap<String, BTreeSet<u64>>,
    inputs: Vec<PathBuf>,
}

impl OutputDir {
    /// Opens (creating if missing) the output directory and reads its manifest.
    /// `inputs` are the scenario files the run reads, never to be replaced.
    ///
    /// # Errors
    /// [`CliError::Refused`] if `dir` exists and is not a directory or its manifest is not
    /// coreg's; [`CliError::Write`] if it cannot be created or read.
    pub fn open(dir: &Path, inputs: Vec<PathBuf>) -> Result<Self, CliError> {
        match std::fs::metadata(dir) {
            Ok(m) if !m.is_dir() => {
                return Err(refused(
                    dir,
                    format!("--out exists and is not a directory ({})", kind_of(&m)),
                ))
            }
            Ok(_) => {}
            Err(_) => std::fs::create_dir_all(dir).map_err(|source| CliError::Write {
                path: dir.to_owned(),
                source,
            })?,
        }
        let manifest = dir.join(MANIFEST);
        let mut listed: BTreeMap<String, BTreeSet<u64>> = BTreeMap::new();
        match std::fs::symlink_metadata(&manifest) {
            Err(_) => {}
            Ok(m) if !m.is_file() => {
                return Err(refused(&manifest, "the manifest is not a regular file"))
            }
            Ok(_) => {
                let text = std::fs::read_to_string(&manifest).map_err(|source| CliError::Read {
                    path: manifest.clone(),
                    source,
                })?;
                let mut lines = text.lines();
                if !lines.next().is_some_and(|l| l.contains(GENERATED_MARKER)) {
                    return Err(refused(
                        &manifest,
                        format!("exists and was not written by coreg (its first line lacks \"{GENERATED_MARKER}\")"),
                    ));
                }
                for (k, line) in lines.enumerate() {
                    let entry = line
                        .split_once(' ')
                        .and_then(|(h, n)| Some((u64::from_str_radix(h, 16).ok()?, n)));
                    match entry {
                        Some((hash, name)) if file_stem(name) == name => {
                            listed.entry(name.to_owned()).or_default().insert(hash);
                        }
                        _ => {
                            return Err(refused(
                                &manifest,
                                format!("line {} is not `<hash> <file name>`", k + 2),
                            ))
                        }
                    }
                }
            }
        }
        Ok(Self {
            dir: dir.to_owned(),
            listed,
            inputs,
        })
    }

    /// Checks that the file `name` in the directory may be written (see the module docs).
    ///
    /// # Errors
    /// [`CliError::Refused`] naming the file.
    pub fn check(&self, name: &str) -> Result<(), CliError> {
        let path = self.dir.join(name);
        check_replaceable(&path, &self.inputs, "the output file", |p| {
            self.listed
                .get(name)
                .zip(std::fs::read(p).ok())
                .is_some_and(|(hashes, bytes)| hashes.contains(&fnv1a64(&bytes)))
        })
        .map_err(|e| match e {
            CliError::Refused { path, reason } if reason.contains("not written by coreg") => {
                CliError::Refused {
                    path,
                    reason: format!(
                        "exists and is not a file coreg wrote there with these contents (not in \
                         {MANIFEST}); move it away or choose another --out directory"
                    ),
                }
            }
            other => other,
        })
    }

    fn write_manifest(&self) -> Result<(), CliError> {
        let mut text = format!(
            "# {GENERATED_MARKER} simulate: the files coreg wrote in this directory (FNV-1a 64 \
             hash of their contents); coreg replaces only these\n"
        );
        for (name, hashes) in &self.listed {
            for h in hashes {
                let _ = writeln!(text, "{h:016x} {name}");
            }
        }
        write_atomically(&self.dir.join(MANIFEST), text.as_bytes())
    }

    /// Writes `files` (name, contents): checks every one first (nothing is written if one
    /// is refused), records old and new hashes in the manifest, writes each file
    /// atomically, then records only the new hashes. A run killed at any moment leaves
    /// every file with contents the manifest lists.
    ///
    /// # Errors
    /// [`CliError::Refused`] (nothing written), [`CliError::Write`].
    pub fn write_all(&mut self, files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
        for (name, _) in files {
            self.check(name)?;
        }
        // Forget entries whose file is gone or was changed by someone else.
        let dir = self.dir.clone();
        // Only regular files are read (never opened through a symlink, and a FIFO that
        // replaced a listed file would block the open forever): anything else is forgotten.
        self.listed.retain(|name, hashes| {
            let path = dir.join(name);
            let regular = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_file());
            let now = regular
                .then(|| std::fs::read(&path).ok().map(|b| fnv1a64(&b)))
                .flatten();
            match now {
                Some(h) if hashes.contains(&h) => {
                    hashes.retain(|x| *x == h);
                    true
                }
                _ => false,
            }
        });
        for (name, bytes) in files {
            self.listed
                .entry(name.clone())
                .or_default()
                .insert(fnv1a64(bytes));
        }
        self.write_manifest()?;
        for (name, bytes) in files {
            write_atomically(&self.dir.join(name), bytes)?;
        }
        for (name, bytes) in files {
            if let Some(h) = self.listed.get_mut(name) {
                h.retain(|x| *x == fnv1a64(bytes));
            }
        }
        self.write_manifest()
    }
}

/// One matrix entry: five decimals, or scientific notation from 10⁶ up (so a row of
/// large gains stays readable).
fn render_entry(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        format!("{x:.5e}")
    } else {
        format!("{x:.5}")
    }
}

/// A labelled matrix, one row per line, columns right-aligned to their widest entry and
/// separated by at least two spaces, whatever the entries' size.
pub fn render_matrix(label: &str, m: MatRef<'_, f64>) -> String {
    let mut s = format!("{label} ({}×{}):\n", m.nrows(), m.ncols());
    let cells: Vec<Vec<String>> = (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| render_entry(m[(i, j)])).collect())
        .collect();
    let widths: Vec<usize> = (0..m.ncols())
        .map(|j| {
            cells
                .iter()
                .map(|row| row[j].chars().count())
                .max()
                .unwrap_or(0)
                .max(9)
        })
        .collect();
    for row in &cells {
        s.push_str("  [");
        for (cell, w) in row.iter().zip(&widths) {
            let _ = write!(s, "  {cell:>w$}");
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
                .unwrap_or_else(|| format!("({} gain)", a.gain_source.as_str()));
            let _ = writeln!(s, "    {req:>24} → {}", render_complex(*z));
        }
        if let Some(e) = a.max_relative_pole_error {
            let _ = writeln!(s, "  max relative pole error: {e:.3e}");
        }
        if let Some(c) = a.eigenvector_condition {
            let _ = writeln!(s, "  eigenvector condition number: {c:.3e}");
        }
        if let Some(f) = a.synthesis {
            let _ = writeln!(
                s,
                "  LMI synthesis: one Lyapunov function proves decay rate {:.6} over {:.6}·W \
                 (checked in f64), ‖K‖₂ = {:.6}, peak ‖u‖₂ ≤ {:.6} per unit initial \
                 error, {} SDPs",
                f.decay_rate, f.box_scale, f.gain_norm, f.peak_input_per_unit_error, f.solves
            );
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

#[cfg(test)]
mod tests {
    //! File names from scenario text.

    use super::*;

    /// A symlink planted at the temporary's name (to redirect the write to another
    /// file) is removed, not followed: the target keeps its contents and the output is a
    /// regular file.
    #[test]
    fn a_planted_symlink_at_the_temporary_name_is_not_followed() {
        let dir = std::env::temp_dir().join(format!("coreg-planted-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("scratch");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "precious").expect("victim");
        let out = dir.join("out.json");
        let planted = dir.join(format!(".out.json.coreg-tmp-{}", std::process::id()));
        std::os::unix::fs::symlink(&victim, &planted).expect("symlink");
        write_atomically(&out, b"coreg output").expect("written");
        assert_eq!(
            std::fs::read_to_string(&victim).expect("victim"),
            "precious"
        );
        let meta = std::fs::symlink_metadata(&out).expect("out");
        assert!(meta.file_type().is_file(), "out is {:?}", meta.file_type());
        assert_eq!(std::fs::read(&out).expect("out"), b"coreg output");
        assert!(!planted.exists() && std::fs::symlink_metadata(&planted).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn file_stems_never_leave_the_directory_or_hide() {
        for (name, stem) in [
            ("paper", "paper"),
            ("proposed-switching-0.3", "proposed-switching-0.3"),
            ("../escaped", "_._escaped"),
            ("/etc/passwd", "_etc_passwd"),
            ("C:\\x", "C__x"),
            ("a\0b\n\u{1b}c", "a_b__c"),
            ("..", "_."),
            (".hidden", "_hidden"),
            ("", "run"),
            ("naïve run", "na_ve_run"),
        ] {
            assert_eq!(file_stem(name), stem, "{name:?}");
        }
        let long = "x".repeat(1000);
        assert_eq!(file_stem(&long).len(), MAX_STEM);
        for stem in ["../escaped", "/abs", "a/../../b", "\0"].map(file_stem) {
            assert!(!stem.contains('/') && !stem.contains('\0') && !stem.starts_with('.'));
            assert_eq!(Path::new(&stem).components().count(), 1);
        }
    }

    /// Entries of every size stay separate and aligned: each row's tokens read back to the
    /// entries (to the printed precision) and every column ends at the same character.
    #[test]
    fn matrix_columns_stay_apart_and_aligned_for_large_entries() {
        let m = faer::mat![
            [-4019.703831, -4895.248234, 0.5, 1.0],
            [12.0, -3.25e7, f64::NAN, -0.000004]
        ];
        let text = render_matrix("K", m.as_ref());
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), 2, "{text}");
        for (i, row) in rows.iter().enumerate() {
            let inner = row.trim().trim_start_matches('[').trim_end_matches(']');
            let values: Vec<f64> = inner
                .split_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .unwrap_or_else(|e| panic!("{t:?} in {row:?}: {e}"))
                })
                .collect();
            assert_eq!(values.len(), 4, "{row:?}");
            for (j, v) in values.iter().enumerate() {
                let want = m[(i, j)];
                if want.is_nan() {
                    assert!(v.is_nan(), "{row:?}");
                } else {
                    // Five decimals, or six significant digits in scientific notation.
                    let tol = 5e-6_f64.max(want.abs() * 5e-6);
                    assert!(
                        (v - want).abs() <= tol,
                        "({i},{j}): {v} vs {want} in {row:?}"
                    );
                }
            }
        }
        let ends = |row: &str| -> Vec<usize> {
            let chars: Vec<char> = row.chars().collect();
            (1..chars.len())
                .filter(|&k| chars[k] == ' ' && chars[k - 1] != ' ')
                .collect()
        };
        assert_eq!(ends(rows[0]), ends(rows[1]), "columns not aligned:\n{text}");
    }
}
