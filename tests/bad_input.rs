//! The bad-input catalogue: every rule of docs/interface.md §1's bad-input list, and the
//! hostile files found besides, as one file per case under `tests/bad_specs/`. Each must make
//! `grasp solve`, `grasp check` and `grasp bounds` exit with status 2, print one message on stderr that names
//! the file and contains the expected fragment, print nothing on stdout and never panic.
//! The fragments are the messages of `grasp_model::spec` / `model` (and the TOML parser's);
//! each `.toml` case starts with a comment saying what is wrong in it.

use std::path::PathBuf;
use std::process::{Command, Output};

/// (file under tests/bad_specs/, fragment the message must contain).
const CASES: &[(&str, &str)] = &[
    ("empty.toml", "missing field `model`"),
    ("whitespace-only.toml", "missing field `model`"),
    ("binary-garbage.bin", "not UTF-8 text"),
    ("nul-bytes.toml", "TOML parse error at line 1"),
    ("latin1.toml", "not UTF-8 text (byte 11)"),
    ("not-toml.toml", "TOML parse error at line 2, column 6"),
    ("truncated.toml", "unclosed array"),
    ("deep-nesting.toml", "max recursion depth"),
    ("unknown-key.toml", "unknown field `colour`"),
    ("unknown-contact-key.toml", "unknown field `frction`"),
    ("unknown-wrench-key.toml", "unknown field `moment`"),
    ("unknown-model.toml", "unknown variant `point-pyramids`"),
    ("unknown-torsion-axis.toml", "unknown variant `sideways`"),
    ("missing-model.toml", "missing field `model`"),
    ("missing-wrench.toml", "missing field `wrench`"),
    ("missing-position.toml", "missing field `position`"),
    (
        "model-is-number.toml",
        "TOML parse error at line 2, column 9",
    ),
    ("friction-is-string.toml", "invalid type: string \"high\""),
    ("position-is-string.toml", "invalid type: string \"origin\""),
    (
        "position-two-entries.toml",
        "invalid length 2, expected an array of length 3",
    ),
    (
        "position-four-entries.toml",
        "invalid length 4, expected an array of length 3",
    ),
    (
        "force-four-entries.toml",
        "invalid length 4, expected an array of length 3",
    ),
    (
        "tangent-four-entries.toml",
        "invalid length 4, expected an array of length 3",
    ),
    (
        "uncertain-interval-three-entries.toml",
        "invalid length 3, expected an array of length 2",
    ),
    (
        "tangents-three.toml",
        "invalid length 3, expected an array of length 2",
    ),
    (
        "contact-as-table.toml",
        "invalid type: map, expected a sequence",
    ),
    ("duplicate-key.toml", "duplicate key"),
    ("duplicate-wrench.toml", "duplicate key"),
    ("integer-overflow.toml", "invalid type: integer"),
    ("float-overflow.toml", "floating-point number overflowed"),
    (
        "nan-position.toml",
        "contact 1: position = [NaN, -0.02, 0.0]: every entry must be a finite number",
    ),
    (
        "inf-position.toml",
        "contact 1: position = [-inf, -0.02, 0.0]: every entry must be a finite number",
    ),
    (
        "nan-normal.toml",
        "contact 1: normal = [0.0, NaN, 0.0]: every entry must be a finite number",
    ),
    (
        "nan-tangent.toml",
        "contact 1: tangents = [NaN, 0.0, 0.0]: every entry must be a finite number",
    ),
    (
        "nan-wrench.toml",
        "wrench = [0.0, NaN, -1.0, 0.0, 0.0, 0.0]: every entry must be a finite number",
    ),
    (
        "inf-torque.toml",
        "wrench = [0.0, 0.0, -1.0, 0.0, inf, 0.0]: every entry must be a finite number",
    ),
    (
        "nan-friction.toml",
        "contact 1: friction = NaN: must be > 0",
    ),
    (
        "inf-friction.toml",
        "contact 1: friction = inf: must be > 0",
    ),
    ("nan-torsion.toml", "contact 1: torsion = NaN: must be > 0"),
    (
        "inf-weight.toml",
        "contact 1: weight = inf: must be a finite number >= 0",
    ),
    (
        "nan-margin.toml",
        "margin = NaN: must be a finite number >= 0",
    ),
    ("nan-defaults.toml", "defaults: friction = NaN: must be > 0"),
    (
        "huge-position.toml",
        "contact 1: position = [-1e300, -0.02, 0.0]: every entry must be at most 1e12 in magnitude",
    ),
    (
        "huge-wrench.toml",
        "wrench = [0.0, 0.0, -1e20, 0.0, 0.0, 0.0]: every entry must be at most 1e12 in magnitude",
    ),
    (
        "huge-friction.toml",
        "contact 1: friction = 1e300: must be at most 1e12 in magnitude",
    ),
    (
        "huge-torsion.toml",
        "contact 1: torsion = 1e15: must be at most 1e12 in magnitude",
    ),
    (
        "huge-weight.toml",
        "contact 1: weight = 1e300: must be at most 1e12 in magnitude",
    ),
    (
        "huge-margin.toml",
        "margin = 1e13: must be at most 1e12 in magnitude",
    ),
    (
        "huge-defaults.toml",
        "defaults: weight = 1e200: must be at most 1e12 in magnitude",
    ),
    (
        "zero-normal.toml",
        "contact 1: normal = [0.0, 0.0, 0.0]: must not be zero",
    ),
    (
        "non-unit-normal.toml",
        "contact 1: normal = [0.0, 2.0, 0.0]: must have unit length",
    ),
    (
        "almost-unit-normal.toml",
        "must have unit length (its length is 1.000010000000",
    ),
    (
        "tangents-parallel.toml",
        "the two tangents must be orthogonal",
    ),
    (
        "tangent-along-normal.toml",
        "the first tangent and the normal must be orthogonal",
    ),
    (
        "tangent-not-unit.toml",
        "the second tangent must have unit length",
    ),
    (
        "tangent-zero.toml",
        "the first tangent must have unit length (its length is 0.000000000000;",
    ),
    (
        "no-contacts.toml",
        "no contacts: give at least one [[contact]] table",
    ),
    ("friction-zero.toml", "contact 1: friction = 0: must be > 0"),
    (
        "friction-negative.toml",
        "contact 1: friction = -0.4: must be > 0",
    ),
    (
        "friction-negative-zero.toml",
        "contact 1: friction = -0: must be > 0",
    ),
    ("friction-missing.toml", "contact 1: friction is missing"),
    (
        "defaults-friction-negative.toml",
        "defaults: friction = -0.4: must be > 0",
    ),
    (
        "named-contact-friction.toml",
        "contact 1 (\"thumb\"): friction = -0.4: must be > 0",
    ),
    (
        "torsion-missing.toml",
        "contact 1: torsion is missing: the soft-elliptic model needs torsion > 0",
    ),
    ("torsion-zero.toml", "contact 1: torsion = 0: must be > 0"),
    (
        "weight-negative.toml",
        "contact 1: weight = -1: must be a finite number >= 0",
    ),
    (
        "margin-negative.toml",
        "margin = -0.1: must be a finite number >= 0",
    ),
    (
        "margin-on-lp.toml",
        "margin = 0.05: the point-pyramid model (an LP) has no margin",
    ),
    (
        "uncertain-unknown-parameter.toml",
        "uncertain 1: parameter = \"gravity\": expected contact.N.position.{x,y,z}",
    ),
    (
        "uncertain-contact-out-of-range.toml",
        "contact 9 does not exist: the spec has 4 contacts",
    ),
    ("uncertain-contact-zero.toml", "contact 0 does not exist"),
    (
        "uncertain-contact-not-a-number.toml",
        "\"one\" is not a contact number",
    ),
    (
        "uncertain-contact-huge-index.toml",
        "is not a contact number",
    ),
    (
        "uncertain-bad-axis.toml",
        "the axis must be x, y or z, not \"w\"",
    ),
    (
        "uncertain-torsion-point-model.toml",
        "the point-cone model has no torsion",
    ),
    (
        "uncertain-lo-above-hi.toml",
        "uncertain 1: interval = [2, 1]: needs lo <= hi",
    ),
    (
        "uncertain-two-forms.toml",
        "uncertain 1 = 2 interval forms: give exactly one of relative, absolute or interval",
    ),
    (
        "uncertain-three-forms.toml",
        "uncertain 1 = 3 interval forms",
    ),
    ("uncertain-no-form.toml", "uncertain 1 = 0 interval forms"),
    (
        "uncertain-relative-negative.toml",
        "uncertain 1: relative = -0.1: must be a finite number >= 0",
    ),
    (
        "uncertain-absolute-nan.toml",
        "uncertain 1: absolute = NaN: must be a finite number >= 0",
    ),
    (
        "uncertain-interval-inf.toml",
        "uncertain 1: interval = [-inf, 1]: must be finite",
    ),
    (
        "uncertain-interval-huge.toml",
        "the interval must stay within ±1e12",
    ),
    (
        "uncertain-friction-not-positive.toml",
        "the whole interval must be allowed values",
    ),
    (
        "uncertain-missing-parameter.toml",
        "missing field `parameter`",
    ),
    (
        "uncertain-duplicate.toml",
        "uncertain 3: parameter = \"contact.1.position.x\": already made uncertain by uncertain 1",
    ),
    (
        "vertices-2-21.toml",
        "21 [[uncertain]] parameters would give 2^21 vertices; at most 20 parameters are allowed",
    ),
    (
        "vertices-2-40.toml",
        "40 [[uncertain]] parameters would give 2^40 vertices",
    ),
    (
        "too-many-contacts.toml",
        "contacts = 1001: at most 1000 [[contact]] tables are allowed",
    ),
    // Unknown keys, wrong types and non-finite numbers in the tables and fields the cases
    // above do not reach ([defaults], [[uncertain]], margin, torsion_axis, the wrench itself).
    (
        "unknown-defaults-key.toml",
        "unknown field `frction`, expected one of `friction`, `torsion`, `weight`",
    ),
    (
        "unknown-uncertain-key.toml",
        "unknown field `relativ`, expected one of `parameter`, `relative`, `absolute`, `interval`",
    ),
    (
        "margin-is-string.toml",
        "invalid type: string \"0.05\", expected f64",
    ),
    (
        "torsion-axis-is-number.toml",
        "TOML parse error at line 3, column 16",
    ),
    (
        "uncertain-relative-is-string.toml",
        "invalid type: string \"10%\", expected f64",
    ),
    (
        "uncertain-parameter-is-number.toml",
        "invalid type: integer `1`, expected a string",
    ),
    (
        "wrench-is-array.toml",
        "TOML parse error at line 3, column 11",
    ),
    (
        "inf-margin.toml",
        "margin = inf: must be a finite number >= 0",
    ),
    ("inf-torsion.toml", "contact 1: torsion = inf: must be > 0"),
    (
        "nan-weight.toml",
        "contact 1: weight = NaN: must be a finite number >= 0",
    ),
    (
        "uncertain-relative-inf.toml",
        "uncertain 1: relative = inf: must be a finite number >= 0",
    ),
    (
        "defaults-torsion-nan.toml",
        "defaults: torsion = NaN: must be > 0",
    ),
    // Unknown parameters that look almost right, and a duplicate spelled another way.
    (
        "uncertain-normal-parameter.toml",
        "uncertain 1: parameter = \"contact.1.normal.x\": expected contact.N.position.{x,y,z}",
    ),
    (
        "uncertain-wrench-bad-axis.toml",
        "uncertain 1: parameter = \"wrench.force.w\": the axis must be x, y or z, not \"w\"",
    ),
    (
        "uncertain-duplicate-spelled-differently.toml",
        "uncertain 2: parameter = \"contact.01.friction\": already made uncertain by uncertain 1",
    ),
];

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/bad_specs")
}

fn grasp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_grasp"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("grasp runs")
}

/// What went wrong with one run, or `None` when it behaved.
fn misbehaviour(command: &str, file: &str, fragment: &str) -> Option<String> {
    let path = dir().join(file);
    let out = grasp(&[command, path.to_str().unwrap()]);
    let msg = String::from_utf8_lossy(&out.stderr);
    let mut wrong = Vec::new();
    if out.status.code() != Some(2) {
        wrong.push(format!("exit status {:?}, expected 2", out.status.code()));
    }
    if !msg.contains(fragment) {
        wrong.push(format!("no fragment {fragment:?}"));
    }
    if !msg.contains(file) {
        wrong.push("the message does not name the file".to_string());
    }
    if msg.contains("panicked") {
        wrong.push("panicked".to_string());
    }
    if !out.stdout.is_empty() {
        wrong.push(format!(
            "stdout not empty: {}",
            String::from_utf8_lossy(&out.stdout)
        ));
    }
    (!wrong.is_empty()).then(|| {
        let shown: String = msg.chars().take(600).collect();
        format!(
            "grasp {command} {file}: {}\n  stderr: {shown}",
            wrong.join("; ")
        )
    })
}

/// `grasp bounds` reads specs with its own vertex limit (`--max-vertices`, default 2^24):
/// 2^21 vertices is a valid sweep there, and 2^40 is refused with an estimate of the time.
fn bounds_fragment(file: &str, fragment: &'static str) -> Option<&'static str> {
    match file {
        "vertices-2-21.toml" => None,
        "vertices-2-40.toml" => Some("40 uncertain parameters give 2^40 = 1099511627776 vertices"),
        _ => Some(fragment),
    }
}

#[test]
fn every_bad_spec_exits_2_with_a_message_naming_the_file() {
    let mut runs = 0;
    let mut failures = Vec::new();
    for &(file, fragment) in CASES {
        let mut commands = vec![("solve", fragment), ("check", fragment)];
        if let Some(f) = bounds_fragment(file, fragment) {
            commands.push(("bounds", f));
        }
        for (command, fragment) in commands {
            runs += 1;
            failures.extend(misbehaviour(command, file, fragment));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {runs} runs misbehaved:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_catalogue_lists_every_file_once() {
    let mut listed: Vec<&str> = CASES.iter().map(|c| c.0).collect();
    listed.sort_unstable();
    let n = listed.len();
    listed.dedup();
    assert_eq!(listed.len(), n, "a file is listed twice");
    let mut on_disk: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|f| f != "README.md")
        .collect();
    on_disk.sort_unstable();
    assert_eq!(on_disk, listed, "tests/bad_specs/ and CASES differ");
}

#[test]
fn unreadable_paths_exit_2() {
    // A directory where one spec is read (`check`; `solve` reads a directory's *.toml
    // files), a missing file, a directory without specs: the message names the path and
    // says why.
    for (command, path, fragment) in [
        ("check", "tests/bad_specs", "cannot read"),
        ("solve", "tests/bad_specs/no-such-file.toml", "cannot read"),
        ("solve", "crates", "a directory without *.toml specs"),
    ] {
        let out = grasp(&[command, path]);
        let msg = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{path}: {msg}");
        assert!(
            msg.contains(path) && msg.contains(fragment),
            "{path}: {msg}"
        );
        assert!(out.stdout.is_empty() && !msg.contains("panicked"), "{path}");
    }
}

/// `grasp sdp` and `grasp lp` on malformed files: exit 2, the file and the line in the
/// message. The huge block is the fuzzer's first find (fuzz/README.md): a few header bytes
/// that declare a block large enough to make the SDPA conversion ask for 320 GB.
#[test]
fn malformed_sdpa_and_mps_files_exit_2() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("bad-readers");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: &[(&str, &str, &[u8], &str)] = &[
        (
            "sdp",
            "huge-block.dat-s",
            b"1\n1\n200000\n1.0\n1 1 1 1 1.0\n",
            "line 3: blocks 1..=1 have 40000000000 matrix entries",
        ),
        (
            "sdp",
            "empty.dat-s",
            b"",
            "line 1: missing number of constraint matrices",
        ),
        (
            "sdp",
            "garbage.dat-s",
            b"\xff\xfe\x00\x01",
            "not UTF-8 text",
        ),
        (
            "sdp",
            "nan.dat-s",
            b"1\n1\n2\nnan\n",
            "line 4: objective entry c_1: non-finite number 'nan'",
        ),
        ("sdp", "truncated.dat-s", b"2\n1\n2\n1.0", "truncated file"),
        ("lp", "empty.mps", b"", "missing ENDATA"),
        (
            "lp",
            "no-endata.mps",
            b"NAME x\nROWS\n N obj\nCOLUMNS\n    x obj 1.0\n",
            "line 5: missing ENDATA",
        ),
        (
            "lp",
            "unknown-row.mps",
            b"NAME x\nROWS\n N obj\nCOLUMNS\n    x nope 1.0\nENDATA\n",
            "line 5: unknown row 'nope'",
        ),
    ];
    for &(command, name, bytes, fragment) in cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = grasp(&[command, path.to_str().unwrap()]);
        let msg = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {msg}");
        assert!(
            msg.contains(fragment) && msg.contains(name),
            "{name}: {msg}"
        );
        assert!(
            out.stdout.is_empty() && !msg.contains("panicked"),
            "{name}: {msg}"
        );
    }
}

/// An answer is verified against `10 tol`, so a loose `--tol` would turn the starting point
/// into an "optimum": with `--tol 0.5`, `examples/thesis-lp.toml` would be "optimal after 0
/// iterations" with p* = -1.1e-17 (the optimum is 2.5 sqrt 2 = 3.5355, docs/theory.md §9) and
/// a friction residual of 0.28, `examples/thesis-sdp.toml` would get p* = -0.807 with a normal
/// force of -2.004, and `--tol 0.1` still a normal force of -0.134. So `--tol` above 1e-5 is
/// refused as bad usage (exit 2), and no negative normal force and no p* below the optimum is
/// ever reported as optimal.
#[test]
fn a_loose_tolerance_does_not_make_the_start_an_optimum() {
    for (file, reference) in [
        ("examples/thesis-lp.toml", 2.5 * 2f64.sqrt()),
        ("examples/thesis-sdp.toml", 6.3964687356),
    ] {
        for tol in ["0.5", "0.1"] {
            let out = grasp(&["solve", file, "--tol", tol, "--format", "json"]);
            assert_eq!(
                out.status.code(),
                Some(2),
                "{file} --tol {tol}: refused as bad usage"
            );
            if out.status.code() != Some(0) {
                continue; // refused or not converged: a clear status
            }
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let p = v["objective"].as_f64().unwrap();
            let min_normal = v["contacts"]
                .as_array()
                .unwrap()
                .iter()
                .map(|c| c["force"][0].as_f64().unwrap())
                .fold(f64::INFINITY, f64::min);
            assert!(
                min_normal >= 0.0 && p >= reference * (1.0 - 1e-3),
                "{file} --tol {tol}: reported optimal with p* = {p} (optimum {reference}) and a \
                 normal force of {min_normal}"
            );
        }
    }
}
