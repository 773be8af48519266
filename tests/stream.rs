//! `grasp solve --stream` and `grasp solve A.toml B.toml ...` (docs/interface.md §2): one JSON
//! line per update or per spec, answers equal to one-off solves, bad lines and bad specs
//! reported in place.

mod common;

use common::{grasp, grasp_with_stdin, stderr, stdout};
use serde_json::Value;

fn lines(out: &std::process::Output) -> Vec<Value> {
    stdout(out)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

/// The objective `grasp solve` gives for the spec with `wrench` (a one-off, cold solve).
fn one_off(spec: &str, wrench: [f64; 6]) -> f64 {
    let text = std::fs::read_to_string(common::root().join(spec)).unwrap();
    let mut spec = grasp_model::parse_spec(&text).unwrap();
    spec.wrench.force = [wrench[0], wrench[1], wrench[2]];
    spec.wrench.torque = [wrench[3], wrench[4], wrench[5]];
    let out = grasp_with_stdin(
        &["solve", "-", "--format", "json"],
        spec.to_toml().unwrap().as_bytes(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    serde_json::from_str::<Value>(&stdout(&out)).unwrap()["objective"]
        .as_f64()
        .unwrap()
}

#[test]
fn a_stream_answers_every_line_and_goes_on_after_a_bad_one() {
    let w = |fz: f64| [1.0, 1.0, fz, 0.0, 0.5, 0.5];
    let line = |w: [f64; 6]| format!("{{\"wrench\": {w:?}}}\n");
    let input = [
        line(w(-1.0)),
        line(w(-1.05)),
        "{\"wrench\": [1.0, 2.0]}\n".to_string(),
        "not json\n".to_string(),
        "{\"normals\": [[0, 2, 0], [0, 1, 0], [0, -1, 0], [0, -1, 0]]}\n".to_string(),
        line(w(-1.1)),
    ]
    .concat();
    let out = grasp_with_stdin(
        &["solve", "examples/thesis-sdp.toml", "--stream"],
        input.as_bytes(),
    );
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = lines(&out);
    assert_eq!(v.len(), 6);
    let status: Vec<&str> = v.iter().map(|x| x["status"].as_str().unwrap()).collect();
    assert_eq!(
        status,
        ["optimal", "optimal", "error", "error", "error", "optimal"]
    );
    let steps: Vec<u64> = v.iter().map(|x| x["step"].as_u64().unwrap()).collect();
    assert_eq!(steps, [1, 2, 3, 4, 5, 6]);
    assert!(v[2]["reason"].as_str().unwrap().starts_with("line 3: "));
    assert!(
        v[4]["reason"]
            .as_str()
            .unwrap()
            .contains("must have unit length"),
        "{}",
        v[4]
    );
    // The SDP model is warm-started; every answer is the one-off solve's (p* to 1e-9).
    assert_eq!(v[0]["start"], "cold");
    assert_eq!(v[1]["start"], "warm");
    for (k, fz) in [(0, -1.0), (1, -1.05), (5, -1.1)] {
        let p = v[k]["objective"].as_f64().unwrap();
        let q = one_off("examples/thesis-sdp.toml", w(fz));
        assert!((p - q).abs() <= 1e-9 * q, "step {}: {p} vs {q}", k + 1);
    }
    // The bad normals were not kept: the last answer has the spec's normals.
    assert_eq!(
        v[5]["contacts"][0]["normal"],
        serde_json::json!([0.0, 1.0, 0.0])
    );
}

#[test]
fn a_stream_reports_infeasible_steps_and_solves_an_lp_cold() {
    let input = "{\"wrench\": [0, 0, -1, 0, 0, 0]}\n{\"wrench\": [0, 0, 1, 0, 0, 0]}\n";
    let out = grasp_with_stdin(
        &["solve", "examples/infeasible-floor.toml", "--stream"],
        input.as_bytes(),
    );
    let v = lines(&out);
    assert_eq!(v.len(), 2, "{}", stderr(&out));
    assert_eq!(v[0]["status"], "optimal");
    assert_eq!(v[1]["status"], "infeasible");
    // The LP is solved cold at every step (its returned point would depend on the history).
    let input = "{\"wrench\": [0, 0, -1, 0, 0, 0]}\n{\"wrench\": [0.1, 0, -1, 0, 0, 0]}\n";
    let out = grasp_with_stdin(
        &["solve", "examples/thesis-lp.toml", "--stream"],
        input.as_bytes(),
    );
    let v = lines(&out);
    assert_eq!(v.len(), 2, "{}", stderr(&out));
    assert!(
        v.iter()
            .all(|x| x["start"] == "cold" && x["status"] == "optimal")
    );
    // One spec only, and not from standard input.
    let out = grasp(&[
        "solve",
        "examples/thesis-lp.toml",
        "examples/thesis-sdp.toml",
        "--stream",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = grasp_with_stdin(&["solve", "-", "--stream"], b"");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn many_specs_give_one_line_each_and_the_worst_exit_status() {
    let out = grasp(&[
        "solve",
        "examples/thesis-lp.toml",
        "examples/infeasible-floor.toml",
        "tests/bad_specs/friction-zero.toml",
        "examples/parallel-jaw.toml",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let v = lines(&out);
    let files: Vec<&str> = v.iter().map(|x| x["file"].as_str().unwrap()).collect();
    assert_eq!(
        files,
        [
            "examples/thesis-lp.toml",
            "examples/infeasible-floor.toml",
            "tests/bad_specs/friction-zero.toml",
            "examples/parallel-jaw.toml"
        ]
    );
    let status: Vec<&str> = v.iter().map(|x| x["status"].as_str().unwrap()).collect();
    assert_eq!(status, ["optimal", "infeasible", "error", "optimal"]);
    assert!(stderr(&out).contains("2 of 4 specs without an answer"));
    // A directory: its *.toml files in name order; every example answers or says why.
    let out = grasp(&["solve", "examples", "--format", "json"]);
    let v = lines(&out);
    let mut names: Vec<String> = std::fs::read_dir(common::root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| format!("examples/{}", p.file_name().unwrap().to_str().unwrap()))
        .collect();
    names.sort();
    let files: Vec<String> = v
        .iter()
        .map(|x| x["file"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(files, names);
    // Two examples have no solution (infeasible-floor, rank-deficient-two-fingers): exit 1.
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let unanswered = v.iter().filter(|x| x["status"] != "optimal").count();
    assert_eq!(unanswered, 2);
}
