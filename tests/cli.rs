//! The `grasp` command line: exit statuses and JSON fields as docs/interface.md says, on the
//! examples and on bad input. Reference optima: docs/theory.md §9 (Example 1, 2.5·sqrt(2)), §10
//! and §11 (Example 2, 6.3964687; the box table), the published SDPLIB/Netlib optima in
//! crates/ipm/tests/data/{sdplib,netlib}/optima.tsv for `sdp`/`lp`.

use std::path::PathBuf;

mod common;
use common::{grasp, json_of, root, stderr, stdout};

/// A fresh directory under the target directory for one test's files.
fn tempdir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A spec file under the target directory, for bad-input tests.
fn temp_spec(name: &str, text: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn solve_thesis_lp_json() {
    let out = grasp(&["solve", "examples/thesis-lp.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["model"], "point-pyramid");
    let p = v["objective"].as_f64().unwrap();
    assert!(rel(p, 2.5 * 2f64.sqrt()) < 1e-8, "p* = {p}");
    assert!(v["iterations"].as_u64().unwrap() > 0);
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 4);
    assert_eq!(contacts[0]["force"].as_array().unwrap().len(), 3);
    for key in ["equilibrium", "friction", "gap"] {
        assert!(v["residuals"][key].as_f64().unwrap() <= 1e-8, "{key}");
    }
}

#[test]
fn solve_thesis_sdp_json_reaches_the_true_optimum() {
    let out = grasp(&["solve", "examples/thesis-sdp.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["status"], "optimal");
    assert_eq!(v["model"], "soft-elliptic");
    let p = v["objective"].as_f64().unwrap();
    assert!(rel(p, 6.3964687356) < 1e-7, "p* = {p} (docs/theory.md §10)");
    let forces: Vec<Vec<f64>> = v["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            c["force"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(forces[0].len(), 4);
    // docs/theory.md §10 (Clarabel, SCS, CVXOPT): C1* = (2.698234, -1.631621, 0.5, 0), C2* = C4* = 0.
    assert!((forces[0][0] - 2.698234).abs() < 1e-5 && (forces[0][1] + 1.631621).abs() < 1e-5);
    assert!(forces[1].iter().chain(&forces[3]).all(|x| x.abs() < 1e-6));
}

#[test]
fn solve_table_lists_contacts_and_p_star() {
    let out = grasp(&["solve", "examples/thesis-sdp.toml"]);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("finger 1") && text.contains("torsion"),
        "{text}"
    );
    assert!(text.contains("p* = 6.39646873"), "{text}");
}

#[test]
fn box_examples_match_the_reference_table() {
    // docs/theory.md §11, column f_ext = [1,1,-1,0,0.5,0.5] (Clarabel at 1e-11).
    for (file, reference) in [
        ("examples/box-point-pyramid.toml", 29.840144117),
        ("examples/box-point-cone.toml", 23.128749745),
        ("examples/box-point-cone-margin.toml", 23.725556132),
        ("examples/box-soft-linear.toml", 6.718117177),
        ("examples/box-soft-elliptic.toml", 6.396468736),
    ] {
        let out = grasp(&["solve", file, "--format", "json"]);
        assert_eq!(out.status.code(), Some(0), "{file}: {}", stderr(&out));
        let p = json_of(&out)["objective"].as_f64().unwrap();
        assert!(rel(p, reference) < 1e-7, "{file}: {p} vs {reference}");
    }
}

#[test]
fn infeasible_grasp_exits_1_with_the_wrench_direction() {
    let out = grasp(&[
        "solve",
        "examples/infeasible-floor.toml",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let v = json_of(&out);
    assert_eq!(v["status"], "infeasible");
    let w: Vec<f64> = v["wrench_direction"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // the floor contacts can only push up (+z): the certificate is the force direction z
    assert!((w[2].abs() - 1.0).abs() < 1e-6, "{w:?}");
    let msg = stderr(&out);
    assert!(
        msg.contains("infeasible") && msg.lines().count() == 1,
        "{msg}"
    );
    // The message names the direction with the JSON's sign (docs/theory.md §7).
    assert!(w[2] > 0.0, "{w:?}");
    assert!(
        msg.contains("cannot resist the external wrench along force (0, 0, 1)"),
        "{msg}"
    );
    assert!(
        v["reason"]
            .as_str()
            .unwrap()
            .contains("along force (0, 0, 1)"),
        "{v}"
    );
}

#[test]
fn rank_deficient_grasp_names_the_axis() {
    let out = grasp(&["solve", "examples/rank-deficient-two-fingers.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let msg = stderr(&out);
    assert!(
        msg.contains("rank 5") && msg.contains("torque about the axis through contact 1"),
        "{msg}"
    );
    assert!(
        msg.contains("the external wrench has the component (0, 0, 0, 0.01, 0, 0)"),
        "{msg}"
    );
    let out = grasp(&["check", "examples/rank-deficient-two-fingers.toml"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn a_parallel_jaw_pinch_holds_a_load_through_its_jaw_line() {
    // examples/parallel-jaw.toml: p* = m g / mu = 4.905 / 0.6 (the example's header).
    let out = grasp(&["solve", "examples/parallel-jaw.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    let p = v["objective"].as_f64().unwrap();
    assert!((p - 4.905 / 0.6).abs() < 1e-8, "{p}");
    assert_eq!(
        v["unresisted"]["description"],
        "torque about the axis through contact 1 (\"left pad\") and contact 2 (\"right pad\")"
    );
    let out = grasp(&["solve", "examples/parallel-jaw.toml"]);
    assert!(
        stdout(&out).contains("note: rank W < 6"),
        "{}",
        stdout(&out)
    );
    let out = grasp(&["check", "examples/parallel-jaw.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0));
    let v = json_of(&out);
    assert_eq!(
        (v["rank"].as_u64(), v["load_balanceable"].as_bool()),
        (Some(5), Some(true))
    );
}

#[test]
fn a_mixed_hand_shows_each_contacts_model() {
    let out = grasp(&["solve", "examples/mixed-hand.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    let models: Vec<&str> = v["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["model"].as_str().unwrap())
        .collect();
    assert_eq!(models, ["soft-linear", "point-cone", "point-cone"]);
    let forces: Vec<usize> = v["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["force"].as_array().unwrap().len())
        .collect();
    assert_eq!(forces, [4, 3, 3]);
    let table = stdout(&grasp(&["solve", "examples/mixed-hand.toml"]));
    assert!(
        table.contains("soft-linear") && table.contains("point-cone"),
        "{table}"
    );
}

#[test]
fn force_limits_bind_and_an_infeasible_answer_names_them() {
    let out = grasp(&["solve", "examples/force-limits.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    let c1 = v["contacts"][1]["force"][0].as_f64().unwrap();
    assert!((c1 - 1.0).abs() < 1e-7, "finger 2 at its max_normal: {c1}");
    let text = std::fs::read_to_string(root().join("examples/force-limits.toml"))
        .unwrap()
        .replace("force  = [0.3, 0.0, -2.0]", "force  = [0.3, 0.0, -2.4]");
    let dir = tempdir("limits");
    let path = dir.join("heavier.toml");
    std::fs::write(&path, text).unwrap();
    let out = grasp(&["solve", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let msg = stderr(&out);
    assert!(
        msg.contains("with the normal-force limits") && msg.contains("max_normal = 1 of contact 2"),
        "{msg}"
    );
}

#[test]
fn questionable_input_gets_a_warning_on_stderr() {
    let text = std::fs::read_to_string(root().join("examples/three-finger.toml")).unwrap();
    let dir = tempdir("warnings");
    let path = dir.join("torsion.toml");
    std::fs::write(
        &path,
        text.replacen("[[contact]]", "[[contact]]\ntorsion = 0.1", 1),
    )
    .unwrap();
    let out = grasp(&["solve", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("warning: contact 1") && stderr(&out).contains("is ignored"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn rank_deficient_json_has_the_documented_fields() {
    // The pinch of examples/rank-deficient-two-fingers.toml loaded with a torque about the
    // axis through its contacts, which no contact force can balance (docs/theory.md §6).
    let text = std::fs::read_to_string(root().join("examples/rank-deficient-two-fingers.toml"))
        .unwrap()
        .replace("torque = [0.0, 0.0, 0.0]", "torque = [0.01, 0.0, 0.0]");
    let path = temp_spec("rank-deficient-torque.toml", &text);
    let out = grasp(&["solve", path.to_str().unwrap(), "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["status"], "rank_deficient");
    assert_eq!(v["rank"], 5);
    assert!(v["reason"].as_str().unwrap().contains("rank 5"), "{v}");
    let dirs = v["unresisted_directions"].as_array().unwrap();
    assert_eq!(dirs.len(), 1);
    let d: Vec<f64> = dirs[0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    // [force; torque]: the torque about x, up to sign.
    assert_eq!(d.len(), 6);
    assert!((d[3].abs() - 1.0).abs() < 1e-9, "{d:?}");
    assert!(
        d.iter().enumerate().all(|(i, x)| i == 3 || x.abs() < 1e-9),
        "{d:?}"
    );
}

#[test]
fn check_reports_rank_and_sizes() {
    let out = grasp(&["check", "examples/thesis-sdp.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0));
    let v = json_of(&out);
    assert_eq!(v["rank"], 6);
    assert_eq!(v["reduced_problem"]["variables"], 10); // n - 6 = 16 - 6 (docs/theory.md §5)
    let out = grasp(&["check", "examples/thesis-lp.toml", "--format", "json"]);
    assert_eq!(json_of(&out)["reduced_problem"]["variables"], 6);
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let base = std::fs::read_to_string(root().join("examples/thesis-lp.toml")).unwrap();
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown-key.toml",
            format!("colour = \"red\"\n{base}"),
            "unknown field",
        ),
        (
            "bad-friction.toml",
            base.replacen("friction = 0.4", "friction = -0.4", 1),
            "friction",
        ),
        (
            "bad-normal.toml",
            base.replacen(
                "normal   = [0.0, 1.0, 0.0]",
                "normal   = [0.0, 2.0, 0.0]",
                1,
            ),
            "normal",
        ),
        ("not-toml.toml", "this is [not toml".to_string(), "line 1"),
        ("empty.toml", String::new(), ""),
    ];
    for (name, text, fragment) in cases {
        assert_ne!(text, base, "{name}: the case must change the spec");
        let path = temp_spec(name, &text);
        let out = grasp(&["solve", path.to_str().unwrap()]);
        let msg = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {msg}");
        assert!(msg.contains(fragment), "{name}: {msg}");
        assert!(msg.contains(name), "{name}: message names the file: {msg}");
        assert!(!msg.contains("panicked"), "{name}: {msg}");
        assert!(out.stdout.is_empty(), "{name}: nothing on stdout");
    }
    let out = grasp(&["solve", "no/such/file.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let out = grasp(&["solve"]);
    assert_eq!(out.status.code(), Some(2), "usage error");
    let out = grasp(&["solve", "examples/thesis-lp.toml", "--gamma", "1.5"]);
    assert_eq!(out.status.code(), Some(2), "invalid setting");
}

#[test]
fn sdp_and_lp_commands_on_public_instances() {
    // SDPLIB truss1: -8.999996; Netlib afiro: -464.75314286 (published optima,
    // crates/ipm/tests/data/{sdplib,netlib}/optima.tsv)
    let out = grasp(&[
        "sdp",
        "crates/ipm/tests/data/sdplib/truss1.dat-s",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["status"], "optimal");
    assert!(rel(v["objective"].as_f64().unwrap(), -8.999996) < 1e-6);
    let out = grasp(&[
        "lp",
        "crates/ipm/tests/data/netlib/afiro.mps",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(
        rel(
            json_of(&out)["objective"].as_f64().unwrap(),
            -4.6475314286e2
        ) < 1e-6
    );
    // infeasible instances exit 1 and say which side
    let out = grasp(&[
        "sdp",
        "crates/ipm/tests/data/sdplib/infp1.dat-s",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(json_of(&out)["status"], "primal_infeasible");
    assert!(
        json_of(&out)["objective"].is_null(),
        "no number from a run without an optimum"
    );
    assert_eq!(json_of(&out)["attempts"][0]["status"], "primal_infeasible");
    let out = grasp(&[
        "sdp",
        "crates/ipm/tests/data/sdplib/infd1.dat-s",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(json_of(&out)["status"], "dual_infeasible");
}

#[test]
fn iteration_limit_is_a_solver_failure_without_numbers() {
    let out = grasp(&[
        "solve",
        "examples/thesis-sdp.toml",
        "--max-iter",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["status"], "not_converged");
    assert!(v.get("objective").is_none() && v.get("contacts").is_none());
}

#[test]
fn basic_variant_reaches_the_same_optimum() {
    let out = grasp(&[
        "solve",
        "examples/thesis-sdp.toml",
        "--variant",
        "basic",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let p = json_of(&out)["objective"].as_f64().unwrap();
    assert!(rel(p, 6.3964687356) < 1e-7, "{p}");
}

#[test]
fn repeat_adds_timing_to_the_json() {
    let out = grasp(&[
        "solve",
        "examples/thesis-lp.toml",
        "--format",
        "json",
        "--repeat",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["timing"]["repeats"], 5);
    let (med, min) = (
        v["timing"]["median_us"].as_f64().unwrap(),
        v["timing"]["min_us"].as_f64().unwrap(),
    );
    assert!(min > 0.0 && min <= med, "{min} {med}");
    assert!(
        json_of(&grasp(&[
            "solve",
            "examples/thesis-lp.toml",
            "--format",
            "json"
        ]))
        .get("timing")
        .is_none()
    );
    let out = grasp(&["solve", "examples/thesis-lp.toml", "--repeat", "0"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_dash_reads_the_spec_from_standard_input() {
    let text = std::fs::read(root().join("examples/thesis-sdp.toml")).unwrap();
    let out = common::grasp_with_stdin(&["solve", "-", "--format", "json"], &text);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let p = json_of(&out)["objective"].as_f64().unwrap();
    assert!(rel(p, 6.3964687356) < 1e-7, "p* = {p} (docs/theory.md §10)");
    let out = common::grasp_with_stdin(&["check", "-", "--format", "json"], &text);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(json_of(&out)["rank"], 6);
    let table = std::fs::read(root().join("examples/thesis-table-4-1.toml")).unwrap();
    let out = common::grasp_with_stdin(&["bounds", "-", "--format", "json"], &table);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(json_of(&out)["vertices"], 16);
    // Errors name the input `<stdin>`.
    let out = common::grasp_with_stdin(&["solve", "-"], b"model = \"point-cone\"\nfoo = 1\n");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with("grasp: <stdin>: "),
        "{}",
        stderr(&out)
    );
    let out = common::grasp_with_stdin(&["bounds", "-"], b"model = 3\n");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).starts_with("grasp: <stdin>: "),
        "{}",
        stderr(&out)
    );
}

/// The objectives of the last line of a `--verbose` iteration log.
fn last_logged_objectives(log: &str) -> (f64, f64) {
    let line = log
        .lines()
        .rfind(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<u32>().is_ok())
        })
        .unwrap_or_else(|| panic!("no iteration lines in {log}"));
    let mut words = line.split_whitespace().skip(1);
    let mut next = || words.next().unwrap().parse::<f64>().unwrap();
    (next(), next())
}

#[test]
fn verbose_log_prints_the_grasps_objective() {
    // thesis-lp's load is scaled by 1/4 and the reduced problem drops w'c0 from its
    // objective; the log shows p of the grasp itself (docs/theory.md §9: 2.5·sqrt(2)).
    for (spec, p) in [
        ("examples/thesis-lp.toml", 2.5 * 2f64.sqrt()),
        ("examples/thesis-sdp.toml", 6.3964687356),
    ] {
        for formulation in ["reduced", "full-space", "structured"] {
            let out = grasp(&["solve", spec, "--verbose", "--formulation", formulation]);
            assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
            let (pcost, dcost) = last_logged_objectives(&stderr(&out));
            assert!(rel(pcost, p) < 1e-6, "{spec} {formulation}: pcost {pcost}");
            assert!(rel(dcost, p) < 1e-6, "{spec} {formulation}: dcost {dcost}");
        }
    }
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn cross(a: &[f64], b: &[f64]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The spec's wrench and contact positions, as the library reads them.
fn wrench_and_positions(spec: &str) -> ([f64; 6], Vec<[f64; 3]>) {
    let text = std::fs::read_to_string(root().join(spec)).unwrap();
    let g = grasp_model::Grasp::from_spec(&grasp_model::parse_spec(&text).unwrap()).unwrap();
    (g.wrench, g.contacts.iter().map(|c| c.position).collect())
}

#[test]
fn solve_json_gives_forces_in_the_object_frame() {
    // The contacts' wrench from force_xyz and the torsion moments balances the load,
    // W c = -f_ext (docs/theory.md §2), on a point and a soft-finger grasp, with given
    // tangents (thesis-sdp) and the default rule (three-finger).
    for spec in [
        "examples/thesis-sdp.toml",
        "examples/three-finger.toml",
        "examples/box-soft-linear.toml",
    ] {
        let out = grasp(&["solve", spec, "--format", "json"]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let v = json_of(&out);
        let (f_ext, positions) = wrench_and_positions(spec);
        let soft = v["model"].as_str().unwrap().starts_with("soft");
        let s = match v["torsion_axis"].as_str() {
            Some("inward") => 1.0,
            Some("outward") => -1.0,
            _ => {
                assert!(!soft, "{spec}: no torsion_axis");
                0.0
            }
        };
        let mut total = [0.0; 6];
        for (c, p) in v["contacts"].as_array().unwrap().iter().zip(&positions) {
            let (comp, xyz) = (floats(&c["force"]), floats(&c["force_xyz"]));
            let n = floats(&c["normal"]);
            let t: Vec<Vec<f64>> = c["tangents"]
                .as_array()
                .unwrap()
                .iter()
                .map(floats)
                .collect();
            for r in 0..3 {
                let want = comp[0] * n[r] + comp[1] * t[0][r] + comp[2] * t[1][r];
                assert!((xyz[r] - want).abs() < 1e-12, "{spec}: {c}");
            }
            let m = c["torsion_moment"].as_f64();
            assert_eq!(m.is_some(), soft, "{spec}: {c}");
            let torque = cross(p, &xyz);
            for r in 0..3 {
                total[r] += xyz[r];
                total[3 + r] += torque[r] + m.unwrap_or(0.0) * s * n[r];
            }
        }
        for r in 0..6 {
            assert!(
                (total[r] + f_ext[r]).abs() < 1e-7,
                "{spec}: {total:?} vs {f_ext:?}"
            );
        }
    }
    // thesis-sdp: n = (0, 1, 0), t1 = (1, 0, 0), t2 = (0, 0, 1) for finger 1, so
    // force_xyz = (c2, c1, c3); fingers 2 and 4 carry nothing and print exact zeros
    // (docs/theory.md §10: C1* = (2.698234, -1.631621, 0.5, 0)).
    let v = json_of(&grasp(&[
        "solve",
        "examples/thesis-sdp.toml",
        "--format",
        "json",
    ]));
    let f1 = floats(&v["contacts"][0]["force_xyz"]);
    for (a, b) in f1.iter().zip([-1.631621, 2.698234, 0.5]) {
        assert!((a - b).abs() < 1e-6, "{f1:?}");
    }
    for i in [1, 3] {
        let c = &v["contacts"][i];
        assert!(floats(&c["force"]).iter().all(|x| *x == 0.0), "{c}");
        assert!(floats(&c["force_xyz"]).iter().all(|x| *x == 0.0), "{c}");
        assert_eq!(c["torsion_moment"].as_f64(), Some(0.0), "{c}");
    }
    assert!(v["zero_threshold"].as_f64().unwrap() <= 1e-7);
}

#[test]
fn check_prints_the_contact_frames() {
    let out = grasp(&["check", "examples/three-finger.toml", "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    let thumb = &v["contact_frames"][0];
    assert_eq!(thumb["tangents_from"], "default rule");
    // The default rule for n = (0, -1, 0): t1 = (1, 0, 0), t2 = t1 x n = (0, 0, -1)
    // (docs/interface.md §1).
    assert_eq!(floats(&thumb["tangents"][0]), [1.0, 0.0, 0.0]);
    assert_eq!(floats(&thumb["tangents"][1]), [0.0, 0.0, -1.0]);
    let out = grasp(&["check", "examples/thesis-sdp.toml"]);
    let text = common::stdout(&out);
    assert!(
        text.contains("finger 3  normal (0, -1, 0)  t1 (1, 0, 0)  t2 (0, 0, 1)  (tangents: given)"),
        "{text}"
    );
}

#[test]
fn coulomb_coefficients_and_float32_normals_are_read_as_documented() {
    // examples/box-soft-elliptic.toml reads friction = mu as the thesis' coefficient; the same
    // spec with friction_law = "coulomb" and friction = sqrt(mu), torsion = sqrt(mu_t) is the
    // same grasp (docs/interface.md §1, the table per model): the same p*.
    let text = std::fs::read_to_string(root().join("examples/box-soft-elliptic.toml")).unwrap();
    let spec = grasp_model::parse_spec(&text).unwrap();
    let g = grasp_model::Grasp::from_spec(&spec).unwrap();
    let mut coulomb = spec.clone();
    coulomb.friction_law = Some(grasp_model::FrictionLaw::Coulomb);
    for (c, gc) in coulomb.contacts.iter_mut().zip(&g.contacts) {
        c.friction = Some(gc.mu.sqrt());
        c.torsion = gc.mu_t.map(f64::sqrt);
    }
    let dir = tempdir("coulomb");
    let objective = |spec: &grasp_model::Spec, name: &str| {
        let path = dir.join(name);
        std::fs::write(&path, spec.to_toml().unwrap()).unwrap();
        let out = grasp(&["solve", path.to_str().unwrap(), "--format", "json"]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        (json_of(&out)["objective"].as_f64().unwrap(), stderr(&out))
    };
    let (p_thesis, _) = objective(&spec, "thesis.toml");
    let (p_coulomb, warnings) = objective(&coulomb, "coulomb.toml");
    assert!(
        (p_thesis - p_coulomb).abs() <= 1e-9 * p_thesis,
        "{p_thesis} vs {p_coulomb}"
    );
    assert!(!warnings.contains("friction_law"), "{warnings}");
    // Normals as float32 gives them: accepted, normalised.
    let text = std::fs::read_to_string(root().join("examples/three-finger.toml"))
        .unwrap()
        .replace(
            "normal   = [0.8660254037844386, 0.5, 0.0]",
            "normal   = [0.86602540, 0.50000000, 0.0]",
        )
        .replace(
            "normal   = [0.0, -1.0, 0.0]",
            "normal   = [0.0, -1.0000004, 0.0]",
        );
    let path = dir.join("float32.toml");
    std::fs::write(&path, text).unwrap();
    let out = grasp(&["check", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
}
