//! Safe outputs of every command: nothing is replaced that coreg did not write (a
//! marker in single files, a manifest in `simulate --out`), no output may be an input
//! scenario or a non-regular file, file names made from scenario text stay inside
//! `--out`, and a crate update killed at any moment leaves the old or the new crate
//! complete (plus at most a recognizable staging or backup directory, cleaned up by the
//! next run).

use super::support::{coreg, files_under, repo, text, tools_required, Rng, TempDir, EXAMPLES};
use coreg_codegen::write::{write_crate, write_crate_observed};
use coreg_codegen::{GeneratedCrate, GeneratedFile, GENERATED_MARKER};
use std::collections::BTreeMap;
use std::io::BufRead as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// Asserts exit status 2 and a refusal naming `file` on stderr.
fn assert_refused(out: &Output, file: &str) {
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("refusing to write") && stderr.contains(file),
        "{stderr}"
    );
}

/// `specs/paper.toml` with its name replaced and a 1 s horizon (a quick simulation),
/// written into `dir` as `scenario.toml`.
fn quick_paper(dir: &Path, name: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("specs/paper.toml")).expect("paper.toml");
    assert_eq!(text.matches("name = \"paper\"").count(), 1);
    assert_eq!(text.matches("horizon = 30.0").count(), 1);
    std::fs::create_dir_all(dir).expect("temporary directory");
    let path = dir.join("scenario.toml");
    let text = text
        .replace("name = \"paper\"", &format!("name = {name:?}"))
        .replace("horizon = 30.0", "horizon = 1.0");
    std::fs::write(&path, text).expect("write scenario");
    path
}

/// Creates a FIFO with `mkfifo` (coreutils); `None` (and a message naming the tool) if
/// it is missing — a failure instead under `COREG_REQUIRE_TOOLS=1` (`.ci/run`).
fn mkfifo(path: &Path) -> Option<()> {
    match Command::new("mkfifo").arg(path).status() {
        Ok(s) if s.success() => Some(()),
        other => {
            assert!(
                !tools_required(),
                "`mkfifo` (coreutils) failed or is missing and COREG_REQUIRE_TOOLS=1 is set: {other:?}"
            );
            eprintln!("SKIPPED the FIFO case: `mkfifo` (coreutils) is not available ({other:?})");
            None
        }
    }
}

fn is_fifo(path: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt as _;
    std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_fifo())
}

#[test]
fn simulate_refuses_files_it_did_not_write_and_keeps_names_inside_out() {
    let tmp = TempDir::new("safe-sim");
    let scenario = quick_paper(tmp.path(), "../escaped");
    let out = tmp.path().join("out");
    let s = scenario.as_os_str();
    let simulate = || coreg(&["simulate".as_ref(), s, "--out".as_ref(), out.as_os_str()]);
    // A user's summary.md in the directory: refused before anything runs, kept.
    std::fs::create_dir_all(&out).expect("out");
    std::fs::write(out.join("summary.md"), "my notes").expect("user file");
    assert_refused(&simulate(), "summary.md");
    assert_eq!(
        std::fs::read_to_string(out.join("summary.md")).expect("kept"),
        "my notes"
    );
    std::fs::remove_file(out.join("summary.md")).expect("remove");

    // The scenario name "../escaped" becomes a file name inside --out.
    let first = simulate();
    assert!(first.status.success(), "{}", text(&first.stderr));
    assert!(!tmp.path().join("escaped.csv").exists());
    let written = files_under(&out);
    assert!(
        written.contains(&"_._escaped.csv".to_owned())
            && written.contains(&"summary.md".to_owned())
            && written.contains(&".coreg-manifest".to_owned()),
        "{written:?}"
    );
    assert!(written.iter().all(|f| !f.contains('/')), "{written:?}");
    // Its own files are replaced by a second run.
    let again = simulate();
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(files_under(&out), written);

    // A file coreg wrote but someone edited is no longer coreg's.
    let csv = out.join("_._escaped.csv");
    let edited = std::fs::read_to_string(&csv).expect("csv") + "# my note\n";
    std::fs::write(&csv, &edited).expect("edit");
    assert_refused(&simulate(), "_._escaped.csv");
    assert_eq!(std::fs::read_to_string(&csv).expect("kept"), edited);
    // Nor is a CSV that was never listed (another run name's file).
    std::fs::remove_file(&csv).expect("remove");
    let foreign = tmp.path().join("out2");
    std::fs::create_dir_all(&foreign).expect("out2");
    std::fs::write(foreign.join("_._escaped.csv"), "t,x\n0,1\n").expect("user csv");
    let out2 = coreg(&[
        "simulate".as_ref(),
        s,
        "--out".as_ref(),
        foreign.as_os_str(),
    ]);
    assert_refused(&out2, "_._escaped.csv");
    // A manifest someone else wrote is not trusted.
    std::fs::write(foreign.join(".coreg-manifest"), "_._escaped.csv\n").expect("fake");
    let out2 = coreg(&[
        "simulate".as_ref(),
        s,
        "--out".as_ref(),
        foreign.as_os_str(),
    ]);
    assert_refused(&out2, ".coreg-manifest");
}

#[test]
fn simulate_refuses_a_fifo_output_and_names_that_collide_after_sanitizing() {
    let tmp = TempDir::new("safe-sim-fifo");
    let scenario = quick_paper(tmp.path(), "paper");
    // Two experiments whose file names differ only in case.
    let mut body = std::fs::read_to_string(&scenario).expect("scenario");
    body.push_str(
        "\n[experiments.Run]\nlaw = \"continuous\"\n[experiments.run]\nlaw = \"continuous\"\n",
    );
    std::fs::write(&scenario, body).expect("write");
    let out = tmp.path().join("out");
    let collide = coreg(&[
        "simulate".as_ref(),
        scenario.as_os_str(),
        "--experiment".as_ref(),
        "all".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_refused(&collide, "same file name");
    assert!(files_under(&out).is_empty());

    if mkfifo(&out.join("summary.md")).is_none() {
        return;
    }
    let fifo = coreg(&[
        "simulate".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_refused(&fifo, "summary.md");
    assert!(text(&fifo.stderr).contains("FIFO"));
    assert!(is_fifo(&out.join("summary.md")));
    // --out itself a FIFO.
    let fifo_dir = tmp.path().join("fifo-dir");
    mkfifo(&fifo_dir).expect("mkfifo worked above");
    let out = coreg(&[
        "simulate".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        fifo_dir.as_os_str(),
    ]);
    assert_refused(&out, "not a directory");
    assert!(is_fifo(&fifo_dir));
}

#[test]
fn design_and_certify_refuse_to_replace_the_scenario_or_foreign_or_special_files() {
    let tmp = TempDir::new("safe-single");
    let scenario = quick_paper(tmp.path(), "paper");
    let original = std::fs::read(&scenario).expect("scenario");
    let s = scenario.as_os_str();
    let link = tmp.path().join("link.toml");
    std::os::unix::fs::symlink(&scenario, &link).expect("symlink");
    let hard = tmp.path().join("hard.toml");
    std::fs::hard_link(&scenario, &hard).expect("hard link");
    for target in [&scenario, &link, &hard] {
        let t = target.as_os_str();
        let design = coreg(&["design".as_ref(), s, "--out".as_ref(), t]);
        assert_refused(&design, "scenario file");
        let certify = coreg(&["certify".as_ref(), s, "--report".as_ref(), t]);
        assert_refused(&certify, "scenario file");
    }
    assert_eq!(std::fs::read(&scenario).expect("kept"), original);

    // A file coreg did not write.
    let foreign = tmp.path().join("mine.json");
    std::fs::write(&foreign, "{\"mine\": true}\n").expect("user file");
    let f = foreign.as_os_str();
    assert_refused(
        &coreg(&["design".as_ref(), s, "--out".as_ref(), f]),
        "not written by coreg",
    );
    assert_refused(
        &coreg(&["certify".as_ref(), s, "--report".as_ref(), f]),
        "not written by coreg",
    );
    assert_eq!(
        std::fs::read_to_string(&foreign).expect("kept"),
        "{\"mine\": true}\n"
    );
    // A directory where a file is expected.
    let d = tmp.path().as_os_str();
    assert_refused(
        &coreg(&["design".as_ref(), s, "--out".as_ref(), d]),
        "a directory",
    );
    // Its own output is replaced; it carries the marker.
    let json = tmp.path().join("design.json");
    for _ in 0..2 {
        let out = coreg(&["design".as_ref(), s, "--out".as_ref(), json.as_os_str()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    assert!(std::fs::read_to_string(&json)
        .expect("written")
        .contains(GENERATED_MARKER));
    let report = tmp.path().join("report.md");
    for _ in 0..2 {
        let out = coreg(&[
            "certify".as_ref(),
            s,
            "--report".as_ref(),
            report.as_os_str(),
        ]);
        assert!(out.status.code() == Some(0), "{}", text(&out.stderr));
    }
    let first_line = std::fs::read_to_string(&report)
        .expect("written")
        .lines()
        .next()
        .map(str::to_owned);
    assert!(first_line.is_some_and(|l| l.contains(GENERATED_MARKER)));
    // A FIFO is neither read nor replaced.
    let fifo = tmp.path().join("fifo");
    if mkfifo(&fifo).is_none() {
        return;
    }
    let out = coreg(&["design".as_ref(), s, "--out".as_ref(), fifo.as_os_str()]);
    assert_refused(&out, "FIFO");
    let out = coreg(&["certify".as_ref(), s, "--report".as_ref(), fifo.as_os_str()]);
    assert_refused(&out, "FIFO");
    assert!(is_fifo(&fifo));
}

/// A process id that cannot be running: Linux's `pid_max` is at most 2^22.
const DEAD_PID: u32 = 999_999_999;

fn copy_crate(from: &Path, to: &Path) {
    for f in files_under(from) {
        let dst = to.join(&f);
        std::fs::create_dir_all(dst.parent().expect("parent")).expect("mkdir");
        std::fs::copy(from.join(&f), dst).expect("copy");
    }
}

#[test]
fn codegen_cleans_up_after_a_killed_run() {
    let tmp = TempDir::new("safe-stale");
    let dir = tmp.path().join("paper");
    copy_crate(&repo().join(EXAMPLES[0].dir), &dir);
    // The empty per-file temporary an old coreg left when killed, and a staging
    // directory of a killed run (marker and a partly written file).
    std::fs::write(dir.join(format!("src/.lib.rs.coreg-tmp-{DEAD_PID}")), "").expect("temp");
    let staging = tmp.path().join(format!(".paper.coreg-staging-{DEAD_PID}"));
    std::fs::create_dir_all(staging.join("src")).expect("staging");
    std::fs::write(staging.join(".coreg-staging"), "").expect("marker");
    std::fs::write(staging.join("src/lib.rs"), "// @gen").expect("partial");
    let out = coreg(&[
        "codegen".as_ref(),
        EXAMPLES[0].scenario.as_ref(),
        "--out".as_ref(),
        dir.as_os_str(),
        "--name".as_ref(),
        EXAMPLES[0].name.as_ref(),
    ]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("removed stale temporary file")
            && stderr.contains("removed stale staging directory"),
        "{stderr}"
    );
    assert_eq!(
        files_under(&dir),
        files_under(&repo().join(EXAMPLES[0].dir))
    );
    assert_eq!(
        std::fs::read_dir(tmp.path()).expect("list").count(),
        1,
        "only the crate is left"
    );
}

/// Every file of the crate in `dir` with its contents; `None` if `dir` is missing.
fn snapshot(dir: &Path) -> Option<BTreeMap<String, Vec<u8>>> {
    dir.exists().then(|| {
        files_under(dir)
            .into_iter()
            .map(|f| {
                let bytes = std::fs::read(dir.join(&f)).expect("read");
                (f, bytes)
            })
            .collect()
    })
}

fn as_files(c: &GeneratedCrate) -> BTreeMap<String, Vec<u8>> {
    c.files
        .iter()
        .map(|f| (f.path.clone(), f.contents.clone().into_bytes()))
        .collect()
}

/// The siblings of the crate directory `dir` other than itself.
fn leftovers(dir: &Path) -> Vec<PathBuf> {
    let name = dir
        .file_name()
        .expect("name")
        .to_string_lossy()
        .into_owned();
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir.parent().expect("parent"))
        .expect("list")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.file_name().is_some_and(|n| *n != *name))
        .collect();
    v.sort();
    v
}

/// The checked-in paper crate (`old`) or a variant of it (`new`: every file changed,
/// the example removed, a file added), as crates to write.
fn kill_test_crate(which: &str) -> GeneratedCrate {
    let dir = repo().join(EXAMPLES[0].dir);
    let mut files: Vec<GeneratedFile> = files_under(&dir)
        .into_iter()
        .map(|path| {
            let contents = std::fs::read_to_string(dir.join(&path)).expect("read");
            GeneratedFile { path, contents }
        })
        .collect();
    if which == "new" {
        files.retain(|f| !f.path.starts_with("examples/"));
        for f in &mut files {
            f.contents.push_str("\n// variant\n");
        }
        files.push(GeneratedFile {
            path: "src/extra.rs".into(),
            contents: format!("// {GENERATED_MARKER}\n// added by the variant\n"),
        });
    }
    GeneratedCrate {
        name: EXAMPLES[0].name.into(),
        files,
    }
}

/// Child process of the kill test (runs only when the test binary re-runs itself with
/// `COREG_KILL_TEST_OUT` set): writes crate `COREG_KILL_TEST_CRATE` into that directory,
/// sleeping `COREG_KILL_TEST_DELAY_MS` before each step so the parent can kill it midway.
#[test]
#[ignore = "child process of writes_killed_at_any_moment_leave_the_old_or_the_new_crate"]
fn kill_test_child() {
    let Ok(out) = std::env::var("COREG_KILL_TEST_OUT") else {
        return;
    };
    let which = std::env::var("COREG_KILL_TEST_CRATE").expect("crate");
    let delay: u64 = std::env::var("COREG_KILL_TEST_DELAY_MS")
        .expect("delay")
        .parse()
        .expect("number");
    let krate = kill_test_crate(&which);
    eprintln!("write phase");
    write_crate_observed(Path::new(&out), &krate, &mut |_| {
        std::thread::sleep(Duration::from_millis(delay));
    })
    .expect("writes");
}

/// Starts `cmd` with stderr piped, waits for a stderr line containing `ready`, sleeps
/// `delay`, kills it (SIGKILL) and reaps it.
fn kill_during_write(mut cmd: Command, ready: &str, delay: Duration) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("child starts");
    let mut stderr = std::io::BufReader::new(child.stderr.take().expect("stderr"));
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        let n = stderr.read_line(&mut line).expect("stderr");
        assert!(n > 0, "child ended before its write phase:\n{seen}");
        seen.push_str(&line);
        if line.contains(ready) {
            break;
        }
    }
    std::thread::sleep(delay);
    // Ok also if it has already finished (then it is only reaped).
    let _ = child.kill();
    child.wait().expect("reaped");
}

/// Asserts the state after a kill while writing `to` over `from`: the directory holds
/// exactly `from` or exactly `to`, or (killed between the two renames) it is missing and
/// its only sibling is a backup holding exactly `from`; otherwise the only sibling
/// allowed is a staging directory. Returns a word for the state.
fn assert_old_or_new(
    dir: &Path,
    from: &BTreeMap<String, Vec<u8>>,
    to: &BTreeMap<String, Vec<u8>>,
) -> &'static str {
    let name = dir
        .file_name()
        .expect("name")
        .to_string_lossy()
        .into_owned();
    let siblings = leftovers(dir);
    let sibling_names: Vec<String> = siblings
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().into_owned())
        .collect();
    match snapshot(dir) {
        None => {
            // The backup holds the old crate, the staging directory the complete new one.
            assert_eq!(siblings.len(), 2, "{sibling_names:?}");
            for (path, name_of) in siblings.iter().zip(&sibling_names) {
                if name_of.starts_with(&format!(".{name}.coreg-backup-")) {
                    assert!(
                        snapshot(path).as_ref() == Some(from),
                        "backup is not the old crate"
                    );
                } else {
                    assert!(
                        name_of.starts_with(&format!(".{name}.coreg-staging-")),
                        "{sibling_names:?}"
                    );
                    assert!(
                        snapshot(path).as_ref() == Some(to),
                        "staging is not the new crate"
                    );
                }
            }
            "between renames"
        }
        Some(now) => {
            assert!(siblings.len() <= 2, "{sibling_names:?}");
            assert!(
                sibling_names
                    .iter()
                    .all(|n| n.starts_with(&format!(".{name}.coreg-staging-"))
                        || n.starts_with(&format!(".{name}.coreg-backup-"))),
                "{sibling_names:?}"
            );
            if now == *from {
                "old"
            } else if now == *to {
                "new"
            } else {
                let mixed: Vec<&String> = now.keys().collect();
                panic!("the crate is neither the old nor the new one: {mixed:?}");
            }
        }
    }
}

#[test]
fn writes_killed_at_any_moment_leave_the_old_or_the_new_crate() {
    let tmp = TempDir::new("safe-kill");
    let dir = tmp.path().join("paper");
    let crates = [kill_test_crate("old"), kill_test_crate("new")];
    write_crate(&dir, &crates[0]).expect("initial crate");
    let mut rng = Rng::new(0x6b69_6c6c);
    let mut states: BTreeMap<&str, usize> = BTreeMap::new();
    // Part 1, many kills: the test binary re-runs itself to write the crate, 20 ms
    // before each of its ~8 steps; the kill comes 0–200 ms after its write phase starts,
    // so it falls before, inside or after the update.
    const STEP_MS: u64 = 20;
    const KILLS: usize = 16;
    for k in 0..KILLS {
        let (from, to) = (&crates[k % 2], &crates[(k + 1) % 2]);
        let mut cmd = Command::new(std::env::current_exe().expect("test binary"));
        cmd.args([
            "--exact",
            "codegen::output_safety::kill_test_child",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("COREG_KILL_TEST_OUT", &dir)
        .env(
            "COREG_KILL_TEST_CRATE",
            if k % 2 == 0 { "new" } else { "old" },
        )
        .env("COREG_KILL_TEST_DELAY_MS", STEP_MS.to_string());
        let delay = Duration::from_millis(rng.range(0, 200) as u64);
        kill_during_write(cmd, "write phase", delay);
        let state = assert_old_or_new(&dir, &as_files(from), &as_files(to));
        *states.entry(state).or_default() += 1;
        // The next write recovers and succeeds, leaving only the crate.
        write_crate(&dir, to).expect("the next write succeeds");
        assert_eq!(snapshot(&dir), Some(as_files(to)));
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    }
    eprintln!("states after {KILLS} kills: {states:?}");

    // Part 2, the real command: `coreg codegen` (which certifies first, seconds) killed
    // in its write phase (slowed by its test hook), then run again to the end.
    write_crate(&dir, &crates[1]).expect("the variant, so that codegen changes it");
    let old = snapshot(&dir).expect("crate");
    let codegen = |hook: Option<u64>| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_coreg"));
        cmd.current_dir(repo())
            .args(["codegen", EXAMPLES[0].scenario, "--out"])
            .arg(&dir)
            .args(["--name", EXAMPLES[0].name]);
        if let Some(ms) = hook {
            cmd.env("COREG_TEST_WRITE_DELAY_MS", ms.to_string());
        }
        cmd
    };
    let delay = Duration::from_millis(rng.range(0, 8 * 50) as u64);
    kill_during_write(codegen(Some(50)), "test hook: write phase", delay);
    let after_kill = snapshot(&dir);
    let out = codegen(None).output().expect("coreg runs");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let new = snapshot(&dir).expect("crate");
    assert_eq!(new, {
        let checked_in = repo().join(EXAMPLES[0].dir);
        snapshot(&checked_in).expect("checked-in crate")
    });
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // `None`: killed between the renames; the rerun restored the backup, then updated.
    if let Some(s) = after_kill {
        assert!(
            s == old || s == new,
            "mixed crate after killing coreg codegen"
        );
    }
}

/// A file the manifest lists that was since replaced by a FIFO is forgotten, not opened
/// (opening a FIFO blocks until a writer comes): a run writing other names finishes.
#[test]
fn simulate_forgets_a_listed_file_replaced_by_a_fifo() {
    let tmp = TempDir::new("safe-fifo-listed");
    let out = tmp.path().join("out");
    let first = quick_paper(&tmp.path().join("a"), "paper");
    let run = |scenario: &Path| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_coreg"))
            .current_dir(repo())
            .args([
                "simulate".as_ref(),
                scenario.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("coreg runs");
        let start = std::time::Instant::now();
        loop {
            if let Some(status) = child.try_wait().expect("wait") {
                return status;
            }
            if start.elapsed() > Duration::from_secs(120) {
                let _ = child.kill();
                panic!("coreg simulate did not finish within 120 s (blocked on the FIFO?)");
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    };
    assert!(run(&first).success());
    std::fs::remove_file(out.join("paper.csv")).expect("listed file");
    if mkfifo(&out.join("paper.csv")).is_none() {
        return;
    }
    let second = quick_paper(&tmp.path().join("b"), "other");
    assert!(run(&second).success());
    assert!(is_fifo(&out.join("paper.csv")), "the FIFO is left alone");
    assert!(out.join("other.csv").is_file());
}

/// `codegen` replaces its crate directory as a whole, so a scenario kept inside it is
/// refused before anything runs (it would be removed as a stale file).
#[test]
fn codegen_refuses_a_scenario_inside_its_crate_directory() {
    let tmp = TempDir::new("safe-codegen-input");
    let dir = tmp.path().join("crate");
    let scenario = quick_paper(&dir, "paper");
    let mut text = format!("# {GENERATED_MARKER} (a copied header)\n");
    text.push_str(&std::fs::read_to_string(&scenario).expect("scenario"));
    std::fs::write(&scenario, &text).expect("scenario with a marker");
    let out = coreg(&[
        "codegen".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text_of(&out));
    assert!(
        text_of(&out).contains("inside the crate directory"),
        "{}",
        text_of(&out)
    );
    assert_eq!(std::fs::read_to_string(&scenario).expect("kept"), text);
}

fn text_of(out: &Output) -> String {
    text(&out.stderr)
}
