//! Files written by `grasp bounds --output/--plot` are never half written: a run that
//! fails leaves an existing file as it was or replaces it whole, and a run interrupted by
//! Ctrl-C (SIGINT) or SIGKILL at any moment leaves either the old file or the complete new
//! one, byte for byte the file an uninterrupted run writes, and no temporary file.
//!
//! The sweep is examples/thesis-table-4-1.toml (docs/theory.md §12, 4 uncertain offsets) with six
//! more uncertain parameters, 1024 vertices: long enough (a few tenths of a second) to be
//! interrupted part-way.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn grasp_cmd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_grasp"));
    c.args(args).current_dir(root());
    c
}

fn grasp(args: &[&str]) -> Output {
    grasp_cmd(args).output().expect("grasp runs")
}

/// A fresh directory under the target directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Table 4.1's spec with the z positions of the four contacts and the x and y force uncertain
/// as well: 2^10 = 1024 vertices.
fn big_spec(dir: &Path) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join("examples/thesis-table-4-1.toml")).unwrap();
    for n in 1..=4 {
        text.push_str(&format!(
            "\n[[uncertain]]\nparameter = \"contact.{n}.position.z\"\nabsolute = 0.001\n"
        ));
    }
    for a in ["x", "y"] {
        text.push_str(&format!(
            "\n[[uncertain]]\nparameter = \"wrench.force.{a}\"\nabsolute = 0.05\n"
        ));
    }
    let path = dir.join("big.toml");
    std::fs::write(&path, text).unwrap();
    path
}

const OLD: &[u8] = b"old contents, not a report\n";

/// The two tests run `grasp` processes whose timing the second one measures: they take this
/// lock so that neither slows the other down (the harness runs tests on parallel threads).
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn args<'a>(spec: &'a Path, json: &'a Path, svg: &'a Path) -> Vec<&'a str> {
    vec![
        "bounds",
        spec.to_str().unwrap(),
        "--format",
        "json",
        "--output",
        json.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]
}

/// A JSON report and an SVG chart are whole when they parse / close.
fn whole(json: &[u8], svg: &[u8]) -> bool {
    serde_json::from_slice::<serde_json::Value>(json).is_ok()
        && String::from_utf8_lossy(svg).trim_end().ends_with("</svg>")
}

#[test]
fn failed_runs_leave_files_old_or_whole() {
    let _serial = serial();
    let dir = temp_dir("atomic-failed");
    let spec = big_spec(&dir);
    let (json, svg, csv) = (dir.join("r.json"), dir.join("r.svg"), dir.join("r.csv"));
    for f in [&json, &svg, &csv] {
        std::fs::write(f, OLD).unwrap();
    }
    // Bad input: nothing is written at all.
    let bad = root().join("tests/bad_specs/uncertain-duplicate.toml");
    let out = grasp(&args(&bad, &json, &svg));
    assert_eq!(out.status.code(), Some(2));
    let out = grasp(&[
        "bounds",
        bad.to_str().unwrap(),
        "--format",
        "csv",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    for f in [&json, &svg, &csv] {
        assert_eq!(std::fs::read(f).unwrap(), OLD, "{}", f.display());
    }
    // A report that cannot be written (its directory is missing): exit 2, the plot written
    // before it is whole, nothing else left.
    let missing = dir.join("no-such-dir").join("r.json");
    let out = grasp(&args(&spec, &missing, &svg));
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = std::fs::read(&svg).unwrap();
    assert!(s == OLD || String::from_utf8_lossy(&s).trim_end().ends_with("</svg>"));
    // Every solve unconverged (exit 3): the files are replaced by whole reports of that.
    let out = grasp(&[&args(&spec, &json, &svg)[..], &["--max-iter", "2"]].concat());
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (j, s) = (std::fs::read(&json).unwrap(), std::fs::read(&svg).unwrap());
    assert!(whole(&j, &s), "after exit 3 the files are whole");
    assert_eq!(listing(&dir), ["big.toml", "r.csv", "r.json", "r.svg"]);
}

/// Interrupts the sweep at several moments with SIGINT (what Ctrl-C sends) or SIGKILL: each
/// time the two files are either the old contents or exactly the complete run's.
#[cfg(unix)]
#[test]
fn interrupted_runs_leave_old_or_complete_files() {
    let _serial = serial();
    let dir = temp_dir("atomic-interrupted");
    let spec = big_spec(&dir);
    let (json, svg) = (dir.join("r.json"), dir.join("r.svg"));
    // The shorter of two runs (the first may be slowed by a cold cache), so that the kills
    // below land inside a run even when the machine speeds up.
    let mut full_time = std::time::Duration::MAX;
    for _ in 0..2 {
        let t0 = Instant::now();
        let out = grasp(&args(&spec, &json, &svg));
        full_time = full_time.min(t0.elapsed());
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let (full_json, full_svg) = (std::fs::read(&json).unwrap(), std::fs::read(&svg).unwrap());
    assert!(whole(&full_json, &full_svg));

    // This machine's speed drifts (up to 2x between runs): when a round interrupts fewer than
    // two runs, the schedule is repeated at half the moments, at most four rounds.
    let schedule = [
        ("INT", 0.05),
        ("INT", 0.3),
        ("KILL", 0.5),
        ("INT", 0.8),
        ("INT", 1.5),
    ];
    let (mut interrupted, mut runs) = (0, 0);
    for round in 0..4 {
        if interrupted >= 2 {
            break;
        }
        for (signal, f) in schedule {
            let fraction = f * 0.5f64.powi(round);
            runs += 1;
            std::fs::write(&json, OLD).unwrap();
            std::fs::write(&svg, OLD).unwrap();
            let mut child = grasp_cmd(&args(&spec, &json, &svg))
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            std::thread::sleep(full_time.mul_f64(fraction));
            let _ = Command::new("kill")
                .args([format!("-{signal}"), child.id().to_string()])
                .status();
            let status = child.wait().unwrap();
            if status.code().is_none() {
                interrupted += 1;
            }
            let (j, s) = (std::fs::read(&json).unwrap(), std::fs::read(&svg).unwrap());
            let label = format!("SIG{signal} at {fraction} of the run ({status})");
            assert!(
                j == OLD || j == full_json,
                "{label}: the report is neither old nor complete"
            );
            assert!(
                s == OLD || s == full_svg,
                "{label}: the plot is neither old nor complete"
            );
            // A kill inside the last write leaves that write's hidden temporary file
            // (`.r.json.<pid>.tmp`, the process cannot remove it), never anything else.
            let tmp_of_child = |name: &str| {
                name.starts_with('.') && name.ends_with(&format!(".{}.tmp", child.id()))
            };
            let left: Vec<String> = listing(&dir)
                .into_iter()
                .filter(|n| !tmp_of_child(n))
                .collect();
            assert_eq!(
                left,
                ["big.toml", "r.json", "r.svg"],
                "{label}: files left over"
            );
            for n in listing(&dir).iter().filter(|n| tmp_of_child(n)) {
                std::fs::remove_file(dir.join(n)).unwrap();
            }
        }
    }
    // On a machine so fast that every run finished first the test proves less; say so.
    assert!(
        interrupted >= 2,
        "only {interrupted} of {runs} runs were interrupted (a run takes {full_time:?})"
    );
}
