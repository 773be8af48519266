//! `grasp bounds` and `grasp merge` as a user runs them: formats, files, exit statuses.
//! Reference bounds: docs/theory.md §12 (Table 4.1, Clarabel reference, 4 decimals).

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{grasp, json_of, root, stderr, stdout};

/// A fresh directory under the target directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn example(name: &str) -> String {
    std::fs::read_to_string(root().join("examples").join(name)).unwrap()
}

/// The files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn table_4_1_json_has_the_reference_bounds() {
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // Not a terminal: no progress bar, nothing on stderr.
    assert!(out.stderr.is_empty(), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["vertices"], 16);
    assert_eq!(v["feasible_vertices"], 16);
    assert_eq!(v["bounds_over"], "all vertices");
    let p0 = &v["parameters"][0];
    assert_eq!(p0["parameter"], "contact.1.position.x");
    assert!((p0["lower"].as_f64().unwrap() + 0.11).abs() < 1e-12);
    assert!((p0["upper"].as_f64().unwrap() + 0.09).abs() < 1e-12);
    // docs/theory.md §12, Table 4.1 reference (Clarabel).
    let want = [[2.4609, 2.9801], [0.0, 0.0], [3.4609, 3.9801], [0.0, 0.0]];
    let contacts = v["contacts"].as_array().unwrap();
    assert_eq!(contacts.len(), 4);
    for (c, w) in contacts.iter().zip(want) {
        let lo = c["normal"]["lower"].as_f64().unwrap();
        let hi = c["normal"]["upper"].as_f64().unwrap();
        assert!((lo - w[0]).abs() < 1e-4 && (hi - w[1]).abs() < 1e-4, "{c}");
        assert_eq!(c["components"].as_array().unwrap().len(), 4);
        // The attaining vertex is given by number, signs and values.
        let at = &c["normal"]["lower_at"];
        assert_eq!(at["signs"].as_str().unwrap().len(), 4);
        assert_eq!(at["values"].as_array().unwrap().len(), 4);
    }
    let obj = &v["objective"];
    assert!((obj["lower"].as_f64().unwrap() - 5.9217).abs() < 1e-4);
    assert!((obj["upper"].as_f64().unwrap() - 6.9602).abs() < 1e-4);
    assert_eq!(v["nominal"]["status"], "optimal");
    assert!((v["nominal"]["objective"].as_f64().unwrap() - 6.3964687).abs() < 1e-6);
}

#[test]
fn table_and_csv_formats() {
    let out = grasp(&["bounds", "examples/thesis-table-3-1.toml"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let t = stdout(&out);
    let header = t
        .lines()
        .find(|l| l.starts_with("finger "))
        .expect("the thesis-style table");
    for col in ["nominal c*", "sigma", "lower", "upper"] {
        assert!(header.contains(col), "{header}");
    }
    let row = t.lines().find(|l| l.starts_with("finger 1 ")).unwrap();
    assert!(row.contains("x 0.1"), "{row}");
    assert!(t.contains("p*: nominal 3.5355339"), "{t}");

    let out = grasp(&[
        "bounds",
        "examples/thesis-table-3-1.toml",
        "--format",
        "csv",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let csv = stdout(&out);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "contact,component,nominal,lower,upper,lower_vertex,upper_vertex"
    );
    // One row per contact and component: 4 contacts x 3 components.
    assert_eq!(lines.len(), 1 + 12);
    let f1: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(&f1[..2], ["finger 1", "normal"]);
    let lo: f64 = f1[3].parse().unwrap();
    // Within 0.03 of the published 0.9741 (docs/theory.md §9, §12: non-unique LP minimiser).
    assert!((lo - 0.9741).abs() < 0.03, "{lo}");
}

#[test]
fn plot_and_output_files_are_written_whole() {
    let dir = temp_dir("bounds-files");
    let svg = dir.join("table-4-1.svg");
    let report = dir.join("table-4-1.json");
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
        "--output",
        report.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(text.trim_end().ends_with("</svg>"));
    // Per finger: a name, a nominal dot and a bar.
    for f in 1..=4 {
        assert!(text.contains(&format!(">finger {f}</text>")));
    }
    assert_eq!(text.matches("<circle").count(), 4);
    // Bar labels to 4 significant digits (Table 4.1: 2.4609, 3.9801), the axis with its
    // label and unit, the uncertain parameters with their intervals.
    assert!(
        text.contains(">2.461</text>") && text.contains(">3.980</text>"),
        "bar labels: {text}"
    );
    assert!(!text.contains("2.460874"), "{text}");
    assert!(text.contains(">normal force [N]</text>"), "{text}");
    assert!(
        text.contains(">contact.1.position.x in [-0.11, -0.09] m (relative 0.1)</text>"),
        "{text}"
    );
    assert_eq!(text.matches(" in [").count(), 4, "{text}");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(v["vertices"], 16);
    // No temporary files left behind.
    assert_eq!(listing(&dir), ["table-4-1.json", "table-4-1.svg"]);

    // A plot into a directory that does not exist: exit 2, no report, nothing left over.
    let missing = dir.join("no-such-dir").join("x.svg");
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--plot",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("cannot write"), "{}", stderr(&out));
    assert!(out.stdout.is_empty());
    assert_eq!(listing(&dir), ["table-4-1.json", "table-4-1.svg"]);
}

/// examples/infeasible-floor.toml (contacts on the floor, object pulled up) with the vertical
/// load uncertain in [-1, 1]: the push down (-1) is feasible, the pull (+1) is not.
#[test]
fn an_infeasible_vertex_is_reported_and_exits_1() {
    let dir = temp_dir("bounds-infeasible");
    let spec = write(
        &dir,
        "floor.toml",
        &(example("infeasible-floor.toml")
            + "\n[[uncertain]]\nparameter = \"wrench.force.z\"\ninterval = [-1.0, 1.0]\n"),
    );
    let out = grasp(&["bounds", &spec]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let t = stdout(&out);
    assert!(
        t.contains("INFEASIBLE at 1 of 2 vertices") && t.contains("over the 1 feasible vertex"),
        "{t}"
    );
    assert!(stderr(&out).contains("infeasible"), "{}", stderr(&out));
    let out = grasp(&["bounds", &spec, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let v = json_of(&out);
    assert_eq!(v["feasible_vertices"], 1);
    assert_eq!(v["infeasible_vertices"], 1);
    assert_eq!(v["infeasible"][0]["values"][0], 1.0);
    assert!(
        v["bounds_over"]
            .as_str()
            .unwrap()
            .contains("feasible vertices only")
    );
    // p* = 1 at the feasible vertex (the four normal forces carry the push down).
    assert!((v["objective"]["lower"].as_f64().unwrap() - 1.0).abs() < 1e-7);
}

#[test]
fn unconverged_vertices_exit_3_and_give_no_bounds() {
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--max-iter",
        "2",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["unconverged_vertices"], 16);
    assert_eq!(v["feasible_vertices"], 0);
    assert!(v["contacts"].is_null() && v["objective"].is_null());
    assert!(stderr(&out).contains("did not converge"));
}

#[test]
fn sharded_then_merged_equals_unsharded() {
    let dir = temp_dir("bounds-shards");
    let common = ["--chunk", "4", "--samples", "6", "--seed", "5"];
    let mut shards = vec![];
    for i in 1..=3 {
        let file = dir.join(format!("shard-{i}.json"));
        let shard = format!("{i}/3");
        let mut args = vec![
            "bounds",
            "examples/thesis-table-4-2.toml",
            "--shard",
            &shard,
        ];
        args.extend(common);
        args.extend(["--output", file.to_str().unwrap()]);
        let out = grasp(&args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        shards.push(file.to_string_lossy().into_owned());
    }
    for format in ["json", "table", "csv"] {
        let mut args = vec![
            "bounds",
            "examples/thesis-table-4-2.toml",
            "--format",
            format,
        ];
        args.extend(common);
        let whole = grasp(&args);
        assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
        // Merged in another order: the same bytes.
        let merged = grasp(&[
            "merge", &shards[2], &shards[0], &shards[1], "--format", format,
        ]);
        assert_eq!(merged.status.code(), Some(0), "{}", stderr(&merged));
        assert_eq!(stdout(&merged), stdout(&whole), "{format}");
    }
    // A missing shard is refused.
    let out = grasp(&["merge", &shards[0], &shards[1]]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("3 shards"), "{}", stderr(&out));
}

/// Shards 1..=n of `spec` (extra `args`) written to `dir`; their vertex ranges and files.
fn run_shards(dir: &Path, spec: &str, n: u64, args: &[&str]) -> (Vec<(u64, u64)>, Vec<String>) {
    let (mut ranges, mut files) = (vec![], vec![]);
    for i in 1..=n {
        let file = dir.join(format!("shard-{i}.json"));
        let shard = format!("{i}/{n}");
        let mut all = vec!["bounds", spec, "--shard", &shard];
        all.extend(args);
        all.extend(["--output", file.to_str().unwrap()]);
        let out = grasp(&all);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let r = &v["result"]["vertex_range"];
        ranges.push((r[0].as_u64().unwrap(), r[1].as_u64().unwrap()));
        files.push(file.to_string_lossy().into_owned());
    }
    (ranges, files)
}

#[test]
fn shards_share_the_vertices_evenly() {
    // The LP of Table 3.1 with 6 uncertain parameters: 64 vertices, one chunk of 64, each
    // solved cold (no warm start for an LP): 3 shards hold 21, 21 and 22.
    let dir = temp_dir("bounds-balanced-shards");
    let mut text = example("thesis-table-3-1.toml");
    for i in 1..=2 {
        text += &format!("\n[[uncertain]]\nparameter = \"contact.{i}.friction\"\nrelative = 0.2\n");
    }
    let spec = write(&dir, "k6.toml", &text);
    let (ranges, files) = run_shards(&dir, &spec, 3, &[]);
    assert_eq!(ranges, [(0, 21), (21, 42), (42, 64)]);
    let whole = grasp(&["bounds", &spec, "--format", "json"]);
    assert_eq!(whole.status.code(), Some(0), "{}", stderr(&whole));
    let merged = grasp(&["merge", &files[1], &files[2], &files[0], "--format", "json"]);
    assert_eq!(merged.status.code(), Some(0), "{}", stderr(&merged));
    assert_eq!(stdout(&merged), stdout(&whole));
    // Warm-started chains (the SDP of Table 4.1, k = 6) are not cut: with --chunk 16 the
    // 4 chains go 1, 1, 2; a shard without a vertex says why.
    let mut text = example("thesis-table-4-1.toml");
    for i in 1..=2 {
        text += &format!("\n[[uncertain]]\nparameter = \"contact.{i}.friction\"\nrelative = 0.2\n");
    }
    let spec = write(&dir, "k6-sdp.toml", &text);
    let (ranges, files) = run_shards(&dir, &spec, 3, &["--chunk", "16"]);
    assert_eq!(ranges, [(0, 16), (16, 32), (32, 64)]);
    let whole = grasp(&["bounds", &spec, "--chunk", "16", "--format", "json"]);
    let merged = grasp(&["merge", &files[0], &files[1], &files[2], "--format", "json"]);
    assert_eq!(merged.status.code(), Some(0), "{}", stderr(&merged));
    assert_eq!(stdout(&merged), stdout(&whole));
    let file = dir.join("empty.json");
    let out = grasp(&[
        "bounds",
        &spec,
        "--shard",
        "1/3",
        "--output",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(stderr(&out).contains("holds no vertex"), "{}", stderr(&out));
}

#[test]
fn threads_do_not_change_the_result() {
    let dir = temp_dir("bounds-threads");
    let mut text = example("thesis-table-4-1.toml");
    for i in 1..=2 {
        text += &format!("\n[[uncertain]]\nparameter = \"contact.{i}.friction\"\nrelative = 0.2\n");
    }
    let spec = write(&dir, "k6.toml", &text);
    let run = |threads: &str| {
        let out = grasp(&[
            "bounds",
            &spec,
            "--chunk",
            "8",
            "--threads",
            threads,
            "--format",
            "json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        out.stdout
    };
    let serial = run("1");
    assert_eq!(json_of_bytes(&serial)["vertices"], 64);
    assert_eq!(serial, run("3"));
}

fn json_of_bytes(b: &[u8]) -> Value {
    serde_json::from_slice(b).unwrap()
}

#[test]
fn samples_report_forces_beyond_the_vertex_bounds() {
    let out = grasp(&[
        "bounds",
        "examples/three-finger-thumb-slides.toml",
        "--samples",
        "20",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    let beyond = v["samples"]["beyond_vertex_bounds"].as_array().unwrap();
    // p* is 4.392624 at both vertices and 3.924 at x = 0 (the example's header).
    let p = beyond
        .iter()
        .find(|e| e["component"] == "objective")
        .expect("p* below its vertex bound");
    assert_eq!(p["side"], "below");
    assert!(p["sample_value"].as_f64().unwrap() < 4.2);
    let widened = v["samples"]["widened"]["objective"]["lower"]
        .as_f64()
        .unwrap();
    assert_eq!(widened, p["sample_value"].as_f64().unwrap());
    let table = stdout(&grasp(&[
        "bounds",
        "examples/three-finger-thumb-slides.toml",
        "--samples",
        "20",
    ]));
    assert!(
        table.contains("SAMPLES BEYOND THE VERTEX BOUNDS"),
        "{table}"
    );
}

#[test]
fn too_many_vertices_are_refused_with_an_estimate() {
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--max-vertices",
        "8",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("2^4 = 16 vertices")
            && e.contains("would take about")
            && e.contains("--max-vertices 16"),
        "{e}"
    );
    // k = 25 (more than `grasp solve` accepts): refused by the default limit 2^24.
    let dir = temp_dir("bounds-k25");
    let mut text = example("thesis-table-4-1.toml");
    text.truncate(text.find("[[uncertain]]").unwrap());
    for i in 1..=4 {
        for p in [
            "position.x",
            "position.y",
            "position.z",
            "friction",
            "torsion",
            "weight",
        ] {
            text += &format!("[[uncertain]]\nparameter = \"contact.{i}.{p}\"\nabsolute = 0.005\n");
        }
    }
    text += "[[uncertain]]\nparameter = \"wrench.force.x\"\nabsolute = 0.05\n";
    let spec = write(&dir, "k25.toml", &text);
    let out = grasp(&["bounds", &spec]);
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(
        e.contains("2^25 = 33554432 vertices") && e.contains("would take about"),
        "{e}"
    );
}

#[test]
fn bad_bounds_usage_exits_2() {
    for (args, fragment) in [
        (
            vec!["bounds", "examples/thesis-table-4-1.toml", "--face"],
            "--face",
        ),
        (
            vec!["bounds", "examples/thesis-table-4-1.toml", "--shard", "0/4"],
            "between 1 and N",
        ),
        (
            vec![
                "bounds",
                "examples/thesis-table-4-1.toml",
                "--shard",
                "1/4",
                "--format",
                "table",
            ],
            "grasp merge",
        ),
        (vec!["merge", "examples/thesis-table-4-1.toml"], "not JSON"),
    ] {
        let out = grasp(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(
            stderr(&out).contains(fragment),
            "{args:?}: {}",
            stderr(&out)
        );
    }
}

#[test]
fn verbose_prints_a_line_per_vertex_and_the_nominal() {
    let quiet = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--format",
        "json",
    ]);
    let out = grasp(&[
        "bounds",
        "examples/thesis-table-4-1.toml",
        "--verbose",
        "--format",
        "json",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    // The report does not depend on --verbose.
    assert_eq!(stdout(&out), stdout(&quiet));
    let log = stderr(&out);
    let vertices: Vec<&str> = log
        .lines()
        .filter(|l| l.starts_with("grasp: vertex "))
        .collect();
    assert_eq!(vertices.len(), 16, "{log}");
    for n in 0..16 {
        assert!(
            vertices
                .iter()
                .any(|l| l.starts_with(&format!("grasp: vertex {n} ("))),
            "vertex {n}: {log}"
        );
    }
    // Vertex 1 (+---): a1 = -0.09, the upper objective bound 6.9602 (docs/theory.md §12).
    let v1 = vertices
        .iter()
        .find(|l| l.starts_with("grasp: vertex 1 (+---) = [-0.09, "))
        .unwrap();
    let p: f64 = v1.split("p* = ").nth(1).unwrap()[..12].parse().unwrap();
    assert!((p - 6.9602).abs() < 1e-4, "{v1}");
    let nominal = log
        .lines()
        .find(|l| l.starts_with("grasp: nominal: optimal, p* = "))
        .unwrap();
    assert!(nominal.contains("6.39646873"), "{nominal}");
}

#[test]
fn the_nominal_is_the_answer_of_solve() {
    // Same tolerance, same formulation, a cold solve: the same numbers, bit for bit.
    for spec in [
        "examples/thesis-table-3-1.toml",
        "examples/thesis-table-4-1.toml",
        "examples/three-finger-thumb-slides.toml",
    ] {
        let solve = grasp(&["solve", spec, "--format", "json"]);
        assert_eq!(solve.status.code(), Some(0), "{}", stderr(&solve));
        let bounds = grasp(&["bounds", spec, "--format", "json"]);
        assert_eq!(bounds.status.code(), Some(0), "{}", stderr(&bounds));
        let (s, b) = (json_of(&solve), json_of(&bounds));
        assert_eq!(b["nominal"]["objective"], s["objective"], "{spec}");
        for (bc, sc) in b["nominal"]["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .zip(s["contacts"].as_array().unwrap())
        {
            assert_eq!(bc["force"], sc["force"], "{spec}");
        }
    }
}

/// A mixed hand (a soft thumb, point fingers) with an uncertain thumb normal (two tilts) and
/// an uncertain thumb force limit: the parameters as given, each contact's own number of
/// components in the JSON and the CSV, and the vertices where the lower limit cannot carry
/// the load reported infeasible with the limit named.
#[test]
fn a_mixed_hand_sweeps_tilted_normals_and_force_limits() {
    let dir = temp_dir("bounds-mixed");
    let text = example("mixed-hand.toml").replace(
        "torsion  = 0.01                 # m (soft-linear: a length)",
        "torsion  = 0.01\nmax_normal = 5.0",
    ) + "\n[[uncertain]]\nparameter = \"contact.1.normal\"\nabsolute = 0.05\n\n\
         [[uncertain]]\nparameter = \"contact.1.max_normal\"\ninterval = [1.95, 5.0]\n";
    let spec = write(&dir, "mixed.toml", &text);
    let out = grasp(&["bounds", &spec, "--format", "json"]);
    let v = json_of(&out);
    let params: Vec<&str> = v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["parameter"].as_str().unwrap())
        .collect();
    assert_eq!(
        params,
        [
            "contact.1.normal.t1",
            "contact.1.normal.t2",
            "contact.1.max_normal"
        ]
    );
    assert_eq!(v["vertices"], 8);
    let comps: Vec<usize> = v["contacts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["components"].as_array().unwrap().len())
        .collect();
    assert_eq!(comps, [4, 3, 3]);
    // The thumb carries 1.962 at the nominal; tilted, it needs a little more than 1.95 at some
    // vertices: those are infeasible (exit 1), the bounds over the others.
    let infeasible = v["infeasible_vertices"].as_u64().unwrap();
    assert!(infeasible > 0 && infeasible < 8, "{infeasible}");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let first = v["infeasible"][0]["reason"].as_str().unwrap();
    assert!(first.contains("max_normal = 1.95 of contact 1"), "{first}");
    let thumb_hi = v["contacts"][0]["normal"]["upper"].as_f64().unwrap();
    assert!(thumb_hi <= 5.0 + 1e-9);
    let csv = stdout(&grasp(&["bounds", &spec, "--format", "csv"]));
    assert_eq!(csv.lines().count(), 1 + 4 + 3 + 3, "{csv}");
    assert!(
        csv.lines().nth(4).unwrap().starts_with("thumb,torsion,"),
        "{csv}"
    );
    // The chart lists every parameter with the entry it comes from.
    let svg = dir.join("mixed.svg");
    grasp(&["bounds", &spec, "--plot", svg.to_str().unwrap()]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("contact.1.normal.t2 in") && text.contains("(interval [1.95, 5])"),
        "{text}"
    );
}

/// A parallel-jaw pinch in a sweep: each vertex follows the rule of `solve` (docs/theory.md
/// §6). A heavier or lighter box through the jaw line is held at every vertex; a pad moved
/// off the line through the centre of mass gives the load a torque about the jaw line, and
/// those vertices have no solution, with the reason named.
#[test]
fn a_pinch_sweep_applies_the_rank_rule_at_every_vertex() {
    let dir = temp_dir("bounds-pinch");
    let text = example("parallel-jaw.toml")
        + "\n[[uncertain]]\nparameter = \"wrench.force.z\"\nrelative = 0.2\n";
    let spec = write(&dir, "held.toml", &text);
    let out = grasp(&["bounds", &spec, "--format", "json"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["feasible_vertices"], 2);
    // p* = m g / mu at each end: 4.905 (1 ± 0.2) / 0.6.
    let (lo, hi) = (
        v["objective"]["lower"].as_f64().unwrap(),
        v["objective"]["upper"].as_f64().unwrap(),
    );
    assert!((lo - 0.8 * 4.905 / 0.6).abs() < 1e-8 && (hi - 1.2 * 4.905 / 0.6).abs() < 1e-8);
    let text = example("parallel-jaw.toml")
        + "\n[[uncertain]]\nparameter = \"contact.1.position.x\"\nabsolute = 0.001\n";
    let spec = write(&dir, "moved.toml", &text);
    let out = grasp(&["bounds", &spec, "--format", "json"]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json_of(&out);
    assert_eq!(v["infeasible_vertices"], 2);
    let reason = v["infeasible"][0]["reason"].as_str().unwrap();
    assert!(
        reason.contains("rank 5") && reason.contains("the external wrench has the component"),
        "{reason}"
    );
}
